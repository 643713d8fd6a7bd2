//! Transition key frames and in-betweens (D4), composition (D7), smooth in-betweens (D9).

use std::num::NonZeroU32;

use glam::{DQuat, DVec3};

use crate::pair::DQuatLanes;
use crate::pose::{Pose, positive_w};
use crate::retarget::Retarget;
use crate::rotation::{AxisAngle, exp, exp_pair, right_jacobian, right_jacobian_inverse};

mod baked;
mod hermite;

pub use baked::Baked;
pub use hermite::{Cubic, Velocity};

/// One joint's key frame for one transition: the paper's *quadro_chave*
/// (`angulo`, `eixo[]`, `divisor`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct KeyFrame {
    /// Unit axis of `Δ_j = L_A(j)⁻¹ · L_B(j)`, in the joint's frame at the transition's start.
    ///
    /// For a transition from the reference pose, the parent's frame.
    /// [`DVec3::X`] when the angle is 0.
    pub axis: DVec3,
    /// Radians, in `[0, π]`.
    pub angle: f64,
    /// Steps the transition takes (the paper's `divisor`).
    pub divisor: NonZeroU32,
}

/// A transition A → B of one skeleton: per-joint key frames and what they start from.
///
/// Every step is computed from the reference coordinates, never from the
/// previous frame. `A` is a library pose ([`Transition::between`]) or a
/// character's current rotations ([`Transition::from_current`], D7); the
/// in-betweens are *linear* (D4: constant angular speed) or *smooth*
/// ([`Transition::hermite`], D9).
///
/// [`set_from_current`](Self::set_from_current) and [`set_hermite`](Self::set_hermite)
/// rewrite it in place, allocating nothing once its storage has held as many
/// joints ([`with_capacity`](Self::with_capacity)).
#[derive(Debug, Clone, PartialEq)]
pub struct Transition {
    from: Vec<DQuat>,
    to: Vec<DQuat>,
    keyframes: Vec<KeyFrame>,
    root_from: DVec3,
    root_to: DVec3,
    divisor: NonZeroU32,
    /// The smooth form's curves (D9), one per joint; empty for linear
    /// in-betweens (its storage kept).
    cubics: Vec<Cubic>,
    /// The smooth form's root curve; `None` for linear in-betweens,
    /// evaluated exactly as D4 always was.
    root_cubic: Option<Cubic>,
}

impl Transition {
    /// The transition between two canonical poses of one skeleton.
    ///
    /// # Panics
    /// If the poses have different joint counts (they belong to different
    /// skeletons).
    #[must_use]
    pub fn between(from: &Pose, to: &Pose, divisor: NonZeroU32) -> Transition {
        Transition::from_current(&from.locals, from.root_offset, to, divisor)
    }

    /// A transition of no joints and one step, with storage for `joints`.
    ///
    /// [`set_from_current`](Self::set_from_current) and [`set_hermite`](Self::set_hermite)
    /// then fill it without allocating.
    #[must_use]
    pub fn with_capacity(joints: usize) -> Transition {
        Transition {
            from: Vec::with_capacity(joints),
            to: Vec::with_capacity(joints),
            keyframes: Vec::with_capacity(joints),
            root_from: DVec3::ZERO,
            root_to: DVec3::ZERO,
            divisor: NonZeroU32::MIN,
            cubics: Vec::with_capacity(joints),
            root_cubic: None,
        }
    }

    /// The transition from a character's current local rotations and root offset to a pose (D7).
    ///
    /// Its step 0 is exactly the current state (no pop) and its last step
    /// exactly `to`'s canonical rotations (no drift).
    ///
    /// # Panics
    /// If `current.len()` differs from `to.locals.len()`.
    #[must_use]
    pub fn from_current(
        current: &[DQuat],
        current_root: DVec3,
        to: &Pose,
        divisor: NonZeroU32,
    ) -> Transition {
        let mut tr = Transition::with_capacity(current.len());
        tr.set_from_current(current, current_root, to, divisor);
        tr
    }

    /// Makes this transition [`from_current`](Self::from_current)'s, in
    /// place.
    ///
    /// # Panics
    /// If `current.len()` differs from `to.locals.len()`.
    pub fn set_from_current(
        &mut self,
        current: &[DQuat],
        current_root: DVec3,
        to: &Pose,
        divisor: NonZeroU32,
    ) {
        assert_eq!(current.len(), to.locals.len(), "poses of different skeletons");
        self.keyframes.clear();
        self.keyframes
            .extend(current.iter().zip(&to.locals).map(|(a, b)| {
                let delta = AxisAngle::from_quat(a.conjugate() * *b);
                KeyFrame {
                    axis: delta.axis,
                    angle: delta.angle,
                    divisor,
                }
            }));
        self.from.clear();
        self.from.extend_from_slice(current);
        self.to.clear();
        self.to.extend_from_slice(&to.locals);
        self.root_from = current_root;
        self.root_to = to.root_offset;
        self.divisor = divisor;
        self.cubics.clear();
        self.root_cubic = None;
    }

    /// A smooth transition (D9) from `from` moving at `start` to the pose `to` arriving at `end`.
    ///
    /// `from` holds local rotations and `from_root` the root offset; velocities
    /// are per tick ([`Velocity`]). It is also D7's interruption, from the
    /// current rotations *and* angular velocity: neither a pop nor a kink.
    ///
    /// - Joint `j` follows `L(s) = L_A(j) · exp(h(s))`, `h` the [`Cubic`]
    ///   Hermite curve from 0 to its key frame's `Δ = axis · angle`
    ///   ([`from_current`](Self::from_current)'s key frames) with slopes
    ///   `m0 = n·ω_start` and `m1 = J_r(Δ)⁻¹ · (n·ω_end)` (`n` the divisor,
    ///   `J_r` the [right Jacobian](crate::rotation::right_jacobian)): its
    ///   body-frame angular velocity is exactly `ω_start` at step 0 and `ω_end`
    ///   at step `n`.
    /// - The root offset follows the Hermite curve with slopes `n·start.root`
    ///   and `n·end.root`.
    /// - Step 0 is exactly `from`, step `n` exactly `to`'s canonical rotations.
    ///
    /// # Panics
    /// If `from`, `start.angular`, `end.angular` and `to.locals` differ in
    /// length.
    #[must_use]
    pub fn hermite(
        from: &[DQuat],
        from_root: DVec3,
        start: &Velocity,
        to: &Pose,
        end: &Velocity,
        divisor: NonZeroU32,
    ) -> Transition {
        let mut tr = Transition::with_capacity(from.len());
        tr.set_hermite(from, from_root, start, to, end, divisor);
        tr
    }

    /// Makes this transition [`hermite`](Self::hermite)'s, in place.
    ///
    /// # Panics
    /// As [`hermite`](Self::hermite).
    pub fn set_hermite(
        &mut self,
        from: &[DQuat],
        from_root: DVec3,
        start: &Velocity,
        to: &Pose,
        end: &Velocity,
        divisor: NonZeroU32,
    ) {
        self.set_from_current(from, from_root, to, divisor);
        assert_eq!(start.angular.len(), from.len(), "one start velocity per joint");
        assert_eq!(end.angular.len(), from.len(), "one end velocity per joint");
        let n = f64::from(divisor.get());
        self.cubics
            .extend(
                self.keyframes
                    .iter()
                    .zip(&start.angular)
                    .zip(&end.angular)
                    .map(|((kf, w0), w1)| {
                        let delta = kf.axis * kf.angle;
                        Cubic::hermite(delta, *w0 * n, right_jacobian_inverse(delta, *w1 * n))
                    }),
            );
        self.root_cubic = Some(Cubic::hermite(
            to.root_offset - from_root,
            start.root * n,
            end.root * n,
        ));
    }

    /// The same transition for a model of other proportions (D6).
    ///
    /// Joint `j` of the model takes the rotations of joint `retarget.map[j]` of
    /// this transition's skeleton, and the root offsets scale by
    /// `retarget.root_scale`.
    ///
    /// # Panics
    /// If the map names a joint this transition lacks.
    #[must_use]
    pub fn retarget(&self, retarget: &Retarget) -> Transition {
        Transition {
            from: retarget.gather(&self.from).copied().collect(),
            to: retarget.gather(&self.to).copied().collect(),
            keyframes: retarget.gather(&self.keyframes).copied().collect(),
            root_from: retarget.root_offset(self.root_from),
            root_to: retarget.root_offset(self.root_to),
            divisor: self.divisor,
            cubics: match self.root_cubic {
                Some(_) => retarget.gather(&self.cubics).copied().collect(),
                None => Vec::new(),
            },
            root_cubic: self.root_cubic.map(|c| c.scaled(retarget.root_scale)),
        }
    }

    /// Whether the in-betweens are D4's linear ones (from
    /// [`between`](Self::between) or [`from_current`](Self::from_current)).
    #[must_use]
    pub fn is_linear(&self) -> bool {
        self.root_cubic.is_none()
    }

    /// A smooth transition's curves (D9), one per joint; `None` for a linear one.
    ///
    /// Indexed by [`JointId`](crate::JointId); a linear one's curves would be
    /// `s · axis · angle`.
    #[must_use]
    pub fn cubics(&self) -> Option<&[Cubic]> {
        self.root_cubic.map(|_| self.cubics.as_slice())
    }

    /// A smooth transition's root curve: the root offset at `s` is A's plus
    /// this cubic at `s`. `None` for a linear one.
    #[must_use]
    pub fn root_cubic(&self) -> Option<&Cubic> {
        self.root_cubic.as_ref()
    }

    /// One key frame per joint, indexed by [`JointId`](crate::JointId).
    #[must_use]
    pub fn keyframes(&self) -> &[KeyFrame] {
        &self.keyframes
    }

    /// The local rotations the transition starts from.
    #[must_use]
    pub fn from_locals(&self) -> &[DQuat] {
        &self.from
    }

    /// The local rotations it ends on.
    #[must_use]
    pub fn to_locals(&self) -> &[DQuat] {
        &self.to
    }

    /// The root offset at fraction `t`: linear from A's to B's (D4), or
    /// A's plus the root's Hermite curve (D9).
    #[must_use]
    pub fn root_offset_at(&self, t: f64) -> DVec3 {
        match (clamp_fraction(t), &self.root_cubic) {
            (Fraction::Start, _) => self.root_from,
            (Fraction::End, _) => self.root_to,
            (Fraction::Between(t), None) => self.root_from.lerp(self.root_to, t),
            (Fraction::Between(t), Some(root)) => self.root_from + root.at(t),
        }
    }

    /// The number of steps (the paper's `divisor`).
    #[must_use]
    pub fn divisor(&self) -> NonZeroU32 {
        self.divisor
    }

    /// Local rotations at fraction `t` of the transition, written into
    /// `locals`; returns the root offset.
    ///
    /// Linear (D4): `L(j) = L_A(j) · rot(axis_j, t · angle_j)`, the same as
    /// `slerp(L_A(j), L_B(j), t)`. Smooth (D9): `L(j) = L_A(j) · exp(h_j(t))`
    /// ([`cubics`](Self::cubics)). `t ≤ 0` (or NaN) gives exactly A, `t ≥ 1`
    /// exactly B's canonical rotations.
    ///
    /// # Panics
    /// If `locals.len()` is not the joint count.
    pub fn sample(&self, t: f64, locals: &mut [DQuat]) -> DVec3 {
        assert_eq!(locals.len(), self.from.len());
        match (clamp_fraction(t), self.cubics()) {
            (Fraction::Start, _) => locals.copy_from_slice(&self.from),
            (Fraction::End, _) => locals.copy_from_slice(&self.to),
            (Fraction::Between(t), None) => {
                for ((out, a), kf) in locals.iter_mut().zip(&self.from).zip(&self.keyframes) {
                    *out = positive_w((*a * DQuat::from_axis_angle(kf.axis, t * kf.angle)).normalize());
                }
            }
            (Fraction::Between(t), Some(cubics)) => {
                // Two joints at a time in the lanes of a pair (`crate::pair`),
                // the last alone when they are odd: the bits of one at a time.
                debug_assert_eq!(cubics.len(), self.from.len());
                let mut outs = locals.chunks_exact_mut(2);
                let (mut froms, mut hs) = (self.from.chunks_exact(2), cubics.chunks_exact(2));
                for ((out, a), h) in (&mut outs).zip(&mut froms).zip(&mut hs) {
                    let e = exp_pair(Cubic::at_pair([&h[0], &h[1]], t));
                    let q = (DQuatLanes::lanes([a[0], a[1]]) * e).normalize();
                    out[0] = positive_w(q.lane(0));
                    out[1] = positive_w(q.lane(1));
                }
                let last = outs
                    .into_remainder()
                    .iter_mut()
                    .zip(froms.remainder())
                    .zip(hs.remainder());
                for ((out, a), h) in last {
                    *out = positive_w((*a * exp(h.at(t))).normalize());
                }
            }
        }
        self.root_offset_at(t)
    }

    /// The local rotation of joint `j` at fraction `t`: what
    /// [`sample`](Self::sample) writes for it, to the bit, without the
    /// others (for a caller that reads a few joints).
    ///
    /// # Panics
    /// If `j` is not one of the transition's joints.
    #[must_use]
    pub fn sample_joint(&self, t: f64, j: crate::JointId) -> DQuat {
        match (clamp_fraction(t), self.cubics()) {
            (Fraction::Start, _) => self.from[j],
            (Fraction::End, _) => self.to[j],
            (Fraction::Between(t), None) => {
                let kf = &self.keyframes[j];
                positive_w((self.from[j] * DQuat::from_axis_angle(kf.axis, t * kf.angle)).normalize())
            }
            (Fraction::Between(t), Some(cubics)) => {
                positive_w((self.from[j] * exp(cubics[j].at(t))).normalize())
            }
        }
    }

    /// The velocities at fraction `t` (clamped to `[0, 1]`, NaN gives 0), per tick.
    ///
    /// Each joint's body-frame angular velocity goes into `angular_out`
    /// ([`Velocity`]); returns the root offset's.
    ///
    /// Linear: `axis · angle / n` throughout (and the root's `(B − A) / n`).
    /// Smooth: `ω = J_r(h(t)) · h'(t) / n`.
    ///
    /// # Panics
    /// If `angular_out.len()` is not the joint count.
    pub fn velocity(&self, t: f64, angular_out: &mut [DVec3]) -> DVec3 {
        assert_eq!(angular_out.len(), self.from.len());
        let s = clamp_fraction(t).value();
        let n = f64::from(self.divisor.get());
        match &self.root_cubic {
            None => {
                for (out, kf) in angular_out.iter_mut().zip(&self.keyframes) {
                    *out = kf.axis * kf.angle / n;
                }
                (self.root_to - self.root_from) / n
            }
            Some(root) => {
                for (out, h) in angular_out.iter_mut().zip(&self.cubics) {
                    *out = right_jacobian(h.at(s), h.slope(s)) / n;
                }
                root.slope(s) / n
            }
        }
    }

    /// Local rotations at step `k` of [`divisor`](Self::divisor) (the paper's
    /// `contador`), i.e. [`sample`](Self::sample) at `k / divisor`; `k` past
    /// the divisor gives the end pose.
    pub fn step(&self, k: u32, locals: &mut [DQuat]) -> DVec3 {
        self.sample(step_fraction(k, self.divisor), locals)
    }
}

/// `k / divisor` as the fraction of a transition.
///
/// `k` past the divisor gives 1, the end ([`clamp_fraction`]'s clamp;
/// `k < divisor` stays below 1 in f64).
#[must_use]
pub fn step_fraction(k: u32, divisor: NonZeroU32) -> f64 {
    clamp_fraction(f64::from(k) / f64::from(divisor.get())).value()
}

/// Where a fraction of a transition falls, from [`clamp_fraction`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Fraction {
    /// At or before the start (`t ≤ 0`, or NaN): exactly the start.
    Start,
    /// Strictly inside `(0, 1)`.
    Between(f64),
    /// At or past the end (`t ≥ 1`): exactly the end.
    End,
}

impl Fraction {
    /// The fraction as a number in `[0, 1]`: 0 at the start, 1 at the end.
    #[must_use]
    pub fn value(self) -> f64 {
        match self {
            Fraction::Start => 0.0,
            Fraction::Between(t) => t,
            Fraction::End => 1.0,
        }
    }
}

/// The one clamp of a transition's fraction `t`, for every path (f64 and f32, reference and fast).
///
/// `t ≥ 1` is the end, `t ≤ 0` or NaN the start, anything else in between.
#[must_use]
pub fn clamp_fraction(t: f64) -> Fraction {
    if t >= 1.0 {
        Fraction::End
    } else if t > 0.0 {
        Fraction::Between(t)
    } else {
        Fraction::Start
    }
}

#[cfg(test)]
pub(crate) mod tests;
