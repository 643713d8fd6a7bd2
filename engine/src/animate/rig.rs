//! The fast path's view of a skeleton (f32, flat arrays) and the key frames
//! of one transition handed to a model's joints.

use std::num::NonZeroU32;

use glam::{Quat, Vec3};

use super::JobError;
use super::lanes::{F4, LANES, Lane, Q, dispatched, lanes_of, quat_mul, store_quats};
use crate::Transition;
use crate::retarget::Retarget;
use crate::skeleton::Skeleton;
use crate::transition::{Fraction, clamp_fraction, step_fraction};

/// Parent of the root in [`Rig::parents`].
pub const NO_PARENT: u16 = u16::MAX;

/// A skeleton compiled for per-frame work: parents-first order, parents,
/// rest positions and rest bones, as flat f32 arrays indexed by
/// [`JointId`](crate::JointId). Built once per model; never changes.
#[derive(Debug, Clone, PartialEq)]
pub struct Rig {
    order: Vec<u16>,
    parents: Vec<u16>,
    rest: Vec<Vec3>,
    bones: Vec<Vec3>,
    /// Each joint's pivot, its parent's rest (the root's own), in blocks.
    pivots: Vec<[F4; 3]>,
    root: u16,
}

impl Rig {
    /// Compiles `skeleton` (at most [`MAX_JOINTS`](crate::skeleton::MAX_JOINTS)
    /// joints, so indices fit `u16`).
    #[must_use]
    pub fn new(skeleton: &Skeleton) -> Rig {
        let joints = skeleton.joints();
        let pivots: Vec<Vec3> = joints
            .iter()
            .map(|j| joints[j.parent.unwrap_or(skeleton.root())].rest.as_vec3())
            .collect();
        Rig {
            pivots: lanes_of(&pivots, Vec3::ZERO, Vec3::to_array),
            order: skeleton.order().iter().map(|&j| j as u16).collect(),
            parents: joints
                .iter()
                .map(|j| j.parent.map_or(NO_PARENT, |p| p as u16))
                .collect(),
            rest: joints.iter().map(|j| j.rest.as_vec3()).collect(),
            bones: (0..joints.len()).map(|j| skeleton.bone(j).as_vec3()).collect(),
            root: skeleton.root() as u16,
        }
    }

    /// Number of joints.
    #[must_use]
    pub fn len(&self) -> usize {
        self.parents.len()
    }

    /// Always false: a rig has its root. Present for clippy.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.parents.is_empty()
    }

    /// Joints, parents first.
    #[must_use]
    pub fn order(&self) -> &[u16] {
        &self.order
    }

    /// Parent of each joint; [`NO_PARENT`] for the root.
    #[must_use]
    pub fn parents(&self) -> &[u16] {
        &self.parents
    }

    /// Reference positions.
    #[must_use]
    pub fn rest(&self) -> &[Vec3] {
        &self.rest
    }

    /// Reference bones `rest(j) − rest(parent)` (zero for the root).
    #[must_use]
    pub fn bones(&self) -> &[Vec3] {
        &self.bones
    }

    /// Each joint's pivot (its parent's rest position, the root's own) in
    /// blocks of [`LANES`] joints, the padding zero.
    #[must_use]
    pub(super) fn pivots(&self) -> &[[F4; 3]] {
        &self.pivots
    }

    /// The root joint.
    #[must_use]
    pub fn root(&self) -> usize {
        usize::from(self.root)
    }

    /// The root's reference height, the measure of D6's root-offset scale.
    #[must_use]
    pub fn hip_height(&self) -> f32 {
        self.rest[usize::from(self.root)].y
    }
}

/// The key frames of one transition handed to a model's joints (the
/// paper's structure creation), as f32 arrays indexed by the model's
/// [`JointId`](crate::JointId)s and, for sampling, as blocks of
/// [`LANES`] joints (structure of arrays; the last block padded with
/// identities). A smooth transition (D9) brings its cubics' coefficients
/// instead of axes and angles.
#[derive(Debug, Clone, PartialEq)]
pub struct Keys {
    to: Vec<Quat>,
    blocks: Blocks,
    root_from: Vec3,
    root_to: Vec3,
    divisor: NonZeroU32,
    /// The root offset's `[a, b, c]`; `None` for a linear transition.
    root_cubic: Option<[Vec3; 3]>,
}

/// [`Keys`]' per-joint data in blocks.
#[derive(Debug, Clone, PartialEq)]
pub(super) enum Blocks {
    Linear(Vec<LinearBlock>),
    Smooth(Vec<SmoothBlock>),
}

/// [`LANES`] joints of a linear transition: `L(j) = L_A(j) · rot(axis,
/// t·angle)`.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub(super) struct LinearBlock {
    pub(super) from: Q<F4>,
    pub(super) axis: [F4; 3],
    pub(super) half_angle: F4,
}

/// [`LANES`] joints of a smooth transition: `L(j) = L_A(j) · exp(h_j(t))`,
/// `h(s) = a·s³ + b·s² + c·s`, each coefficient `[x, y, z]`.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub(super) struct SmoothBlock {
    pub(super) from: Q<F4>,
    pub(super) cubic: [[F4; 3]; 3],
}

impl Keys {
    /// The key frames of `transition` (over the skeleton's joints) for a
    /// model retargeted by `retarget` (D6): its joint `j` takes the
    /// skeleton's `retarget.map[j]`, its root offsets scale by
    /// `retarget.root_scale`.
    ///
    /// # Panics
    /// If the map names a joint the transition lacks.
    #[must_use]
    pub fn new(transition: &Transition, retarget: &Retarget) -> Keys {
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
        Keys {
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

    /// Number of joints.
    #[must_use]
    pub fn len(&self) -> usize {
        self.to.len()
    }

    /// Always false for keys of a real skeleton. Present for clippy.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.to.is_empty()
    }

    /// The paper's divisor.
    #[must_use]
    pub fn divisor(&self) -> NonZeroU32 {
        self.divisor
    }

    /// The local rotations at fraction `t` (clamped to `[0, 1]`; NaN gives
    /// 0) into `out`; returns the root offset. Linear: `L(j) = L_A(j) ·
    /// rot(axis, t·angle)`; smooth: `L(j) = L_A(j) · exp(h_j(t))` (D9). `t = 1`
    /// is exactly B's rotations (D4, D7). Allocates nothing.
    ///
    /// [`LANES`] joints at a time: on x86-64 with AVX2 and FMA with fused
    /// multiply-adds (within 1e-6 of the baseline copy, tested), else
    /// compiled for AVX2 where the processor has it (`lanes::dispatched!`,
    /// never FMA: the same bits on every other target). Rendering only;
    /// the simulation samples in f64.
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

/// [`Keys::sample`]'s rotations, `t` in `[0, 1)`: the copy for AVX2 and FMA
/// where the processor has them (`fused.rs`: the same formulas with fused
/// multiply-adds and shorter polynomials for the sines and cosines, within
/// 1e-6 of the baseline's, tested), else
/// [`sample_lanes`].
fn sample_blocks(blocks: &Blocks, t: f32, out: &mut [Quat]) {
    #[cfg(target_arch = "x86_64")]
    if super::fused::available() {
        // SAFETY: the processor has AVX2 and FMA.
        unsafe { super::fused::sample(blocks, t, out) };
        return;
    }
    sample_lanes(blocks, t, out);
}

dispatched! {
    /// [`Keys::sample`]'s rotations on any processor, `t` in `[0, 1)`.
    pub(super) fn sample_lanes(blocks: &Blocks, t: f32, out: &mut [Quat]) {
        let tt = F4::splat(t);
        match blocks {
            Blocks::Linear(blocks) => {
                for (b, o) in blocks.iter().zip(out.chunks_mut(LANES)) {
                    let (s, c) = sin_cos(tt * b.half_angle);
                    let [x, y, z] = b.axis;
                    store_quats(quat_mul(b.from, [x * s, y * s, z * s, c]), o);
                }
            }
            Blocks::Smooth(blocks) => {
                for (b, o) in blocks.iter().zip(out.chunks_mut(LANES)) {
                    let [ca, cb, cc] = b.cubic;
                    let at = |k: usize| ((ca[k] * tt + cb[k]) * tt + cc[k]) * tt;
                    store_quats(quat_mul(b.from, exp([at(0), at(1), at(2)])), o);
                }
            }
        }
    }
}

/// [`exp_one`] over a block: the polynomials of [`sinc_cos_of_square`] in
/// lanes when every lane's half angle is at most π/2 (no curve of a
/// walking body turns a joint by more than a half turn between two keys),
/// else [`exp_one`] lane by lane. The same bits as [`exp_one`] either way.
#[inline(always)]
fn exp(h: [F4; 3]) -> Q<F4> {
    use std::f32::consts::FRAC_PI_2;
    let [x, y, z] = h;
    let x2 = F4::splat(0.25) * (x * x + y * y + z * z);
    if x2.cmpgt(F4::splat(FRAC_PI_2 * FRAC_PI_2)).any() {
        let mut q = [F4::splat(0.0); 4];
        for l in 0..LANES {
            let one = exp_one(Vec3::new(x[l], y[l], z[l])).to_array();
            for c in 0..4 {
                q[c][l] = one[c];
            }
        }
        return q;
    }
    let (s_over_x, c) = sinc_cos_of_square(x2);
    let k = F4::splat(0.5) * s_over_x;
    [x * k, y * k, z * k, c]
}

/// The unit quaternion of the rotation vector `h` (axis `h/|h|`, angle
/// `|h|`, any size; D9's `exp(h(s))`), by [`sin_cos_quarter_turn`]'s
/// polynomials. A smooth curve's `|h|` may pass π: the half angle is then
/// reduced into `[0, π/2]` (modulo π, with cos's sign), which gives the
/// same rotation; below 2π, the same quaternion as the f64 path's `exp`.
/// `h = 0` gives exactly the identity. Up to a half turn the polynomials
/// take the half angle's square, `|h|²/4`: no square root.
#[must_use]
#[inline]
pub(super) fn exp_one(h: Vec3) -> Quat {
    use std::f32::consts::{FRAC_PI_2, PI};
    let x2 = 0.25 * h.length_squared();
    let (s_over_x, c) = if x2 <= FRAC_PI_2 * FRAC_PI_2 {
        sinc_cos_of_square(x2)
    } else {
        // sin and cos of r = x mod π (the rotation by 2r is the rotation by
        // 2x); past π/2, by π − r.
        let x = x2.sqrt();
        let r = x - PI * (x / PI).floor();
        let (s, c) = if r > FRAC_PI_2 {
            let (s, c) = sin_cos_quarter_turn((PI - r).max(0.0));
            (s, -c)
        } else {
            sin_cos_quarter_turn(r.max(0.0))
        };
        (s / x, c)
    };
    let v = h * (0.5 * s_over_x);
    Quat::from_xyzw(v.x, v.y, v.z, c)
}

/// `(sin x, cos x)` for `x` in `[0, π/2]` (half of an angle in `[0, π]`),
/// by Taylor polynomials to x¹³ and x¹⁴: within 6e-8 of the true values
/// there, and without a libm call.
#[must_use]
#[inline]
pub fn sin_cos_quarter_turn(x: f32) -> (f32, f32) {
    debug_assert!(
        (0.0..=std::f32::consts::FRAC_PI_2).contains(&x),
        "{x} is outside [0, π/2]"
    );
    sin_cos(x)
}

/// [`sin_cos_quarter_turn`] of one joint or of a block.
#[must_use]
#[inline(always)]
fn sin_cos<T: Lane>(x: T) -> (T, T) {
    let (s, c) = sinc_cos_of_square(x * x);
    (x * s, c)
}

/// `(sin x / x, cos x)` from `x2 = x²`, `x` in `[0, π/2]`:
/// [`sin_cos_quarter_turn`]'s polynomials, the sine's without its factor
/// `x` (1 at 0).
#[must_use]
#[inline(always)]
fn sinc_cos_of_square<T: Lane>(x2: T) -> (T, T) {
    let k = T::splat;
    let s = k(1.0)
        + x2 * (k(-1.0 / 6.0)
            + x2 * (k(1.0 / 120.0)
                + x2 * (k(-1.0 / 5040.0)
                    + x2 * (k(1.0 / 362_880.0) + x2 * (k(-1.0 / 39_916_800.0) + x2 / k(6_227_020_800.0))))));
    let c = k(1.0)
        + x2 * (k(-0.5)
            + x2 * (k(1.0 / 24.0)
                + x2 * (k(-1.0 / 720.0)
                    + x2 * (k(1.0 / 40_320.0)
                        + x2 * (k(-1.0 / 3_628_800.0)
                            + x2 * (k(1.0 / 479_001_600.0) - x2 / k(87_178_291_200.0)))))));
    (s, c)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn polynomial_sin_cos_is_accurate_over_a_quarter_turn() {
        let mut worst = 0.0f64;
        for i in 0..=10_000 {
            let x = std::f64::consts::FRAC_PI_2 * f64::from(i) / 10_000.0;
            let (s, c) = sin_cos_quarter_turn(x as f32);
            worst = worst
                .max((f64::from(s) - x.sin()).abs())
                .max((f64::from(c) - x.cos()).abs());
        }
        assert!(worst < 2e-7, "{worst}");
    }

    /// The f32 steps through the shared f64 clamp give the bits of the
    /// f32 division they replaced (the table's divisors are at most 36000).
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

    /// Joint `j`'s local rotation at `t` by the formulas on one `f32` at a
    /// time (compiled for the baseline, wherever the job ran).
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

    /// The baseline copy's blocks give the bits of the one-joint formulas,
    /// in every lane (two blocks and a padded third here), on the linear
    /// path and on the smooth one, also where a lane's `|h|` passes π; the
    /// copy that runs here is within 1e-6 of them.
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
            let keys = Keys::new(tr, &Retarget::identity(joints));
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
                // has FMA) within 1e-6 of the baseline.
                keys.sample(t, &mut sampled).unwrap();
                for (j, (a, b)) in sampled.iter().zip(&out).enumerate() {
                    let d = glam::Vec4::from(*a) - glam::Vec4::from(*b);
                    assert!(d.abs().max_element() < 1e-6, "joint {j} at {t}: {a} vs {b}");
                }
            }
        }
    }

    #[test]
    fn rig_mirrors_the_skeleton() {
        let s = Skeleton::parse("r.pts", b"b a 0 2 0\na - 0 1 0\n").unwrap();
        let rig = Rig::new(&s);
        assert_eq!(rig.root(), 1);
        assert_eq!(rig.parents(), &[1, NO_PARENT]);
        assert_eq!(rig.order(), &[1, 0]);
        assert_eq!(rig.bones()[0], Vec3::Y);
        assert_eq!(rig.hip_height(), 1.0);
    }
    /// The fast path's `exp` agrees with f64's over angles 0 to past 2π,
    /// through the reduction of the half angle past π/2, and is the
    /// identity at 0.
    #[test]
    fn exp_of_a_rotation_vector_covers_every_angle() {
        assert_eq!(exp_one(Vec3::ZERO), Quat::IDENTITY);
        let axis = glam::DVec3::new(0.2, -0.9, 0.4).normalize();
        let v = glam::DVec3::new(0.3, 0.5, -0.8);
        let mut worst = 0.0f64;
        for i in 0..=20_000 {
            let angle = 7.0 * f64::from(i) / 20_000.0;
            let h = axis * angle;
            let q = exp_one(h.as_vec3());
            assert!((q.length() - 1.0).abs() < 1e-6, "{angle}: |q| = {}", q.length());
            let want = crate::rotation::exp(h);
            worst = worst.max((q.as_dquat() * v - want * v).length());
            if angle < 2.0 * std::f64::consts::PI - 1e-3 {
                // The same quaternion, not only the same rotation.
                assert!((q.as_dquat() - want).length() < 1e-6, "{angle}");
            }
        }
        assert!(worst < 1e-6, "{worst}");
    }
}
