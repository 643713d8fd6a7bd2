//! The key frames of one transition handed to a model's joints, and their sampling.

use std::num::NonZeroU32;

use glam::{Quat, Vec3};

use super::JobError;
use super::blocks::{Blocks, LinearBlock, SmoothBlock, sample_lanes};
use super::lanes::lanes_of;
use crate::Transition;
use crate::retarget::Retarget;
use crate::transition::{Fraction, clamp_fraction, step_fraction};

/// The key frames of one transition handed to a model's joints (the paper's structure creation).
///
/// As f32 arrays indexed by the model's [`JointId`](crate::JointId)s and, for
/// sampling, as blocks of [`LANES`](super::lanes::LANES) joints (structure of arrays; the last block
/// padded with identities). A smooth transition (D9) brings its cubics'
/// coefficients instead of axes and angles.
#[derive(Debug, Clone, PartialEq)]
pub struct ModelKeys {
    to: Vec<Quat>,
    blocks: Blocks,
    root_from: Vec3,
    root_to: Vec3,
    divisor: NonZeroU32,
    /// The root offset's `[a, b, c]`; `None` for a linear transition.
    root_cubic: Option<[Vec3; 3]>,
}

impl ModelKeys {
    /// The key frames of `transition` for a model retargeted by `retarget` (D6).
    ///
    /// `transition` is over the skeleton's joints; the model's joint `j` takes
    /// the skeleton's `retarget.map[j]`, its root offsets scale by
    /// `retarget.root_scale`.
    ///
    /// # Panics
    /// If the map names a joint the transition lacks.
    #[must_use]
    pub fn new(transition: &Transition, retarget: &Retarget) -> ModelKeys {
        let kf = transition.keyframes();
        let from: Vec<Quat> = retarget
            .gather(transition.from_locals())
            .map(|q| q.as_quat())
            .collect();
        let from = lanes_of(&from, Quat::IDENTITY, Quat::to_array);
        // Build time, not per frame: each input gathered into a Vec of
        // the model's joints, then into blocks.
        let blocks_of = |v: Vec<Vec3>| lanes_of(&v, Vec3::ZERO, Vec3::to_array);
        let blocks = match transition.cubics() {
            None => {
                let axes = blocks_of(retarget.gather(kf).map(|k| k.axis.as_vec3()).collect());
                let halves: Vec<f32> = retarget.gather(kf).map(|k| (k.angle * 0.5) as f32).collect();
                let halves = lanes_of(&halves, 0.0, |&h| [h]);
                Blocks::Linear(
                    from.into_iter()
                        .zip(axes)
                        .zip(halves)
                        .map(|((from, axis), [half_angle])| LinearBlock {
                            from,
                            axis,
                            half_angle,
                        })
                        .collect(),
                )
            }
            Some(c) => {
                let coefficient = |f: fn(&crate::transition::Cubic) -> glam::DVec3| {
                    blocks_of(retarget.gather(c).map(|c| f(c).as_vec3()).collect())
                };
                let (a, b, c) = (coefficient(|c| c.a), coefficient(|c| c.b), coefficient(|c| c.c));
                Blocks::Smooth(
                    from.into_iter()
                        .zip(a.into_iter().zip(b).zip(c))
                        .map(|(from, ((a, b), c))| SmoothBlock {
                            from,
                            cubic: [a, b, c],
                        })
                        .collect(),
                )
            }
        };
        ModelKeys {
            to: retarget
                .gather(transition.to_locals())
                .map(|q| q.as_quat())
                .collect(),
            blocks,
            root_from: retarget.root_offset(transition.root_offset_at(0.0)).as_vec3(),
            root_to: retarget.root_offset(transition.root_offset_at(1.0)).as_vec3(),
            divisor: transition.divisor(),
            root_cubic: transition
                .root_cubic()
                .map(|c| [c.a, c.b, c.c].map(|v| retarget.root_offset(v).as_vec3())),
        }
    }

    /// The paper's divisor.
    #[must_use]
    pub fn divisor(&self) -> NonZeroU32 {
        self.divisor
    }

    /// The local rotations at fraction `t` into `out`; returns the root offset.
    ///
    /// `t` is clamped to `[0, 1]` (NaN gives 0); `t = 1` is exactly B's
    /// rotations (D4, D7). Linear: `L(j) = L_A(j) · rot(axis, t·angle)`;
    /// smooth: `L(j) = L_A(j) · exp(h_j(t))` (D9). Allocates nothing. Rendering
    /// only: the simulation samples in f64.
    ///
    /// [`LANES`](super::lanes::LANES) joints at a time: on x86-64 with AVX2 and FMA within 1e-6 of
    /// the baseline (tested), elsewhere the same bits on every target.
    pub fn sample(&self, t: f32, out: &mut [Quat]) -> Result<Vec3, JobError> {
        JobError::check("locals", self.to.len(), out.len())?;
        // The shared clamp, in f64: f32 → f64 → f32 is exact. The start is
        // computed at t = 0 rather than copied, as it always has been.
        let t = match clamp_fraction(f64::from(t)) {
            Fraction::End => {
                out.copy_from_slice(&self.to);
                return Ok(self.root_to);
            }
            f => f.value() as f32,
        };
        sample_blocks(&self.blocks, t, out);
        Ok(match self.root_cubic {
            Some([ra, rb, rc]) => self.root_from + ((ra * t + rb) * t + rc) * t,
            None => self.root_from.lerp(self.root_to, t),
        })
    }

    /// [`sample`](Self::sample) at step `k` of the divisor (the paper's
    /// `contador`).
    ///
    /// The fraction is [`step_fraction`]'s, rounded to f32: for divisors
    /// below 2²⁴ the same bits as `k as f32 / divisor as f32`.
    pub fn step(&self, k: u32, out: &mut [Quat]) -> Result<Vec3, JobError> {
        self.sample(step_fraction(k, self.divisor) as f32, out)
    }
}

/// [`ModelKeys::sample`]'s rotations, `t` in `[0, 1)`, by the copy this processor takes.
///
/// The copy for AVX2 and FMA where the processor has them (`fused.rs`: the same
/// formulas with fused multiply-adds and shorter polynomials for the sines and
/// cosines, within 1e-6 of the baseline's, tested), else [`sample_lanes`].
fn sample_blocks(blocks: &Blocks, t: f32, out: &mut [Quat]) {
    #[cfg(target_arch = "x86_64")]
    if super::fused::available() {
        // SAFETY: the processor has AVX2 and FMA.
        unsafe { super::fused::sample(blocks, t, out) };
        return;
    }
    sample_lanes(blocks, t, out);
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Skeleton;
    use crate::animate::poly::{exp_one, sin_cos};

    /// The f32 steps through the shared f64 clamp give the bits of a plain f32 division.
    ///
    /// The table's divisors are at most 36000.
    #[test]
    fn f32_steps_keep_the_bits_of_the_f32_division() {
        let divisors = (1..=600).chain([1000, 4096, 35_999, 36_000]);
        for n in divisors {
            let d = NonZeroU32::new(n).unwrap();
            for k in 0..=n + 1 {
                let want = k.min(n) as f32 / n as f32;
                assert_eq!((step_fraction(k, d) as f32).to_bits(), want.to_bits(), "{k}/{n}");
            }
        }
    }

    /// Joint `j`'s local rotation at `t` by the formulas on one `f32` at a time.
    ///
    /// Compiled for the baseline, wherever the job ran.
    fn one_at_a_time(tr: &Transition, j: usize, t: f32) -> [u32; 4] {
        let a = tr.from_locals()[j].as_quat().to_array();
        let r = match tr.cubics() {
            None => {
                let k = &tr.keyframes()[j];
                let (s, c) = sin_cos(t * (k.angle * 0.5) as f32);
                let axis = k.axis.as_vec3();
                [axis.x * s, axis.y * s, axis.z * s, c]
            }
            Some(cubics) => {
                let [ca, cb, cc] = [cubics[j].a, cubics[j].b, cubics[j].c].map(|v| v.as_vec3());
                exp_one(((ca * t + cb) * t + cc) * t).to_array()
            }
        };
        crate::animate::lanes::quat_mul(a, r).map(f32::to_bits)
    }

    /// The baseline copy's blocks give the bits of the one-joint formulas, in every lane.
    ///
    /// Two blocks and a padded third here, on the linear path and on the smooth
    /// one, also where a lane's `|h|` passes π; the copy that runs here is
    /// within 1e-6 of them.
    #[test]
    fn blocks_give_the_bits_of_one_joint_at_a_time() {
        use crate::transition::Velocity;
        use glam::DVec3;
        let mut rest = String::new();
        let mut pose = String::new();
        for j in 0..11 {
            let parent = if j == 0 {
                "-".to_owned()
            } else {
                format!("j{}", j - 1)
            };
            let f = f64::from(j);
            rest.push_str(&format!("j{j} {parent} {} {} 0\n", 0.1 * f, f));
            pose.push_str(&format!(
                "j{j} {parent} {} {} {}\n",
                (0.7 * f).sin(),
                f,
                (1.3 * f).cos()
            ));
        }
        let rest = Skeleton::parse("r.pts", rest.as_bytes()).unwrap();
        let pose =
            crate::Pose::from_skeleton(&rest, &Skeleton::parse("p.pts", pose.as_bytes()).unwrap()).unwrap();
        let n = NonZeroU32::new(12).unwrap();
        let linear = Transition::between(&crate::Pose::rest(&rest), &pose, n);
        let (arm, a, b) = crate::transition::tests::folding_arm();
        let axis = Transition::between(&a, &b, n).keyframes()[2].axis;
        let start = Velocity {
            angular: vec![DVec3::ZERO, DVec3::new(0.02, 0.0, 0.05), axis * 0.45],
            root: DVec3::ZERO,
        };
        let end = Velocity {
            angular: vec![DVec3::ZERO, DVec3::Z * 0.05, axis * -0.15],
            root: DVec3::ZERO,
        };
        let smooth = Transition::hermite(&a.locals, a.root_offset, &start, &b, &end, n);
        for (tr, joints) in [(&linear, 11), (&smooth, arm.len())] {
            let keys = ModelKeys::new(tr, &Retarget::identity(joints));
            let (mut out, mut sampled) = (vec![Quat::IDENTITY; joints], vec![Quat::IDENTITY; joints]);
            for i in 0..120 {
                let t = i as f32 / 120.0;
                sample_lanes(&keys.blocks, t, &mut out);
                for (j, q) in out.iter().enumerate() {
                    assert_eq!(
                        q.to_array().map(f32::to_bits),
                        one_at_a_time(tr, j, t),
                        "joint {j} at {t}"
                    );
                }
                // The copy `sample` runs here (fused where the processor
                // has FMA) within 1e-6 of the baseline; the fused copy's two
                // widths give the same bits.
                keys.sample(t, &mut sampled).unwrap();
                #[cfg(target_arch = "x86_64")]
                if super::super::fused::available() {
                    let mut at = [vec![Quat::IDENTITY; joints], vec![Quat::IDENTITY; joints]];
                    for (four, o) in [false, true].into_iter().zip(&mut at) {
                        // SAFETY: the processor has AVX2 and FMA.
                        unsafe { super::super::fused::sample_at(four, &keys.blocks, t, o) };
                    }
                    let bits = |q: &[Quat]| {
                        q.iter()
                            .map(|q| q.to_array().map(f32::to_bits))
                            .collect::<Vec<_>>()
                    };
                    assert_eq!(bits(&at[1]), bits(&at[0]), "four lanes against eight at {t}");
                }
                for (j, (a, b)) in sampled.iter().zip(&out).enumerate() {
                    let d = glam::Vec4::from(*a) - glam::Vec4::from(*b);
                    assert!(d.abs().max_element() < 1e-6, "joint {j} at {t}: {a} vs {b}");
                }
            }
        }
    }
}
