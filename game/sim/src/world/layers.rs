//! A character's layers (D11) stepped and composed.
//!
//! Stepping a track's transition, starting the next one (from the table, a
//! smooth sequence, or one of its own from where the track stands, D7 + D9),
//! the upper layer taking over and fading back, and whole-body interruptions.

use std::num::NonZeroU32;
use std::sync::Arc;

use engine::rotation::{AxisAngle, right_jacobian, right_jacobian_inverse};
use engine::transition::{Velocity, step_fraction};
use engine::{JointId, Pose, Transition};
use glam::{DQuat, DVec3};

use super::{Character, Curve, FADE_TICKS, Fade, Motion, Track};
use crate::content::Content;
use crate::machine::Interp;

/// The velocities a decision reads (D9), kept between ticks so that none allocates.
///
/// The motion's now, the upper layer's (for composing), and the one wanted at
/// the pose reached.
#[derive(Debug, Clone)]
pub(super) struct Velocities {
    /// The motion's velocity now.
    pub(super) now: Velocity,
    /// The upper layer's, while the layers are composed.
    pub(super) upper: Velocity,
    /// The velocity wanted at the pose reached.
    pub(super) end: Velocity,
}

impl Velocities {
    /// Scratch for skeletons of `joints` joints.
    pub(super) fn new(joints: usize) -> Velocities {
        Velocities {
            now: Velocity::zero(joints),
            upper: Velocity::zero(joints),
            end: Velocity::zero(joints),
        }
    }
}

/// Steps a track's transition by one and gives its rotations.
///
/// The content's step is shown where the content's steps hold the curve at the
/// motion's divisor (the same bits); else it is sampled.
pub(super) fn advance(track: &mut Track, content: &Content, kind: usize) {
    let m = &mut track.motion;
    if m.step < m.divisor {
        m.step += 1;
    }
    let baked = match m.curve {
        Curve::Row(r) => content.steps.rows[r].as_ref(),
        Curve::Segment(k) => content.steps.segments[kind][track.state][k].as_ref(),
        Curve::Own => None,
    };
    if let Some(b) = baked.filter(|b| b.divisor() == m.divisor) {
        track.root_offset = track.locals.set_step(b, m.step);
        return;
    }
    let t = step_fraction(m.step, divisor(m.divisor));
    // The curve borrows the track; its rotations are written aside.
    let mut locals = std::mem::take(track.locals.write());
    track.root_offset = curve_of(track, content, kind).sample(t, &mut locals);
    *track.locals.write() = locals;
}

/// A track's rotations `steps` steps into its transition (a fraction: between
/// two ticks), into `out`; returns its root offset there.
///
/// At a whole step, the rotations [`advance`] gives there.
pub(super) fn sample(
    track: &Track,
    content: &Content,
    kind: usize,
    steps: f64,
    out: &mut Vec<DQuat>,
) -> DVec3 {
    out.clear();
    out.resize(track.locals.len(), DQuat::IDENTITY);
    curve_of(track, content, kind).sample(fraction(track, steps), out)
}

/// The fraction of `track`'s curve `steps` steps in (clamped to `[0, 1]`).
fn fraction(track: &Track, steps: f64) -> f64 {
    (steps / f64::from(divisor(track.motion.divisor).get())).clamp(0.0, 1.0)
}

/// [`sample`]'s rotations of the skeleton joints `joints` alone, written
/// into `out` over what it holds (the others left as they are), on their
/// bits; returns the root offset.
pub(super) fn sample_joints(
    track: &Track,
    content: &Content,
    kind: usize,
    steps: f64,
    joints: &[JointId],
    out: &mut [DQuat],
) -> DVec3 {
    let t = fraction(track, steps);
    let curve = curve_of(track, content, kind);
    for &j in joints {
        out[j] = curve.sample_joint(t, j);
    }
    curve.root_offset_at(t)
}

/// Writes a character's composed rotations again after one layer's changed.
///
/// The upper layer's (`upper`) on its subtree; or the body's, which are the
/// composed ones while it plays alone, and elsewhere outside the subtree (a
/// fade's blend keeps its joints).
pub(super) fn recompose_over(c: &mut Character, content: &Content, upper: bool) {
    if c.alone {
        return;
    }
    let mask = &content.uppers[c.kind];
    let from: &[DQuat] = match (&c.upper, upper) {
        (Some(u), true) => &u.locals,
        _ => &c.base.locals,
    };
    for (j, l) in c.locals.iter_mut().enumerate() {
        if mask[j] == upper {
            *l = from[j];
        }
    }
}

/// A velocity of rest for `joints` joints, into `v` (its storage kept).
pub(super) fn at_rest(v: &mut Velocity, joints: usize) {
    v.angular.clear();
    v.angular.resize(joints, DVec3::ZERO);
    v.root = DVec3::ZERO;
}

/// Asks the cache for the first lines of what stepping `c`'s body reads; changes nothing.
///
/// Where it samples a transition of its own: the rotations it starts from and
/// its curves.
pub(super) fn prefetch(c: &Character) {
    if c.base.motion.curve == Curve::Own {
        let own = &c.base.own;
        if let Some(from) = own.from_locals().get(..4) {
            engine::cache::prefetch(from);
        }
        if let Some(cubics) = own.cubics().and_then(|h| h.get(..4)) {
            engine::cache::prefetch(cubics);
        }
    }
}

/// Composes the layers into the character's rotations.
///
/// The body's, with the upper layer's on its subtree, or the blend back into
/// the body's while the upper layer fades.
pub(super) fn compose(c: &mut Character, content: &Content) {
    let mask = &content.uppers[c.kind];
    c.root_offset = c.base.root_offset;
    c.solved = None;
    c.alone = c.upper.is_none() && c.fade.is_none();
    if c.alone {
        // The body's rotations are the composed ones: nothing to copy.
        return;
    }
    c.locals.copy_from_slice(&c.base.locals);
    if let Some(u) = &c.upper {
        for (j, l) in c.locals.iter_mut().enumerate() {
            if mask[j] {
                *l = u.locals[j];
            }
        }
    } else if let Some(f) = &mut c.fade {
        f.step += 1;
        let x = f64::from(f.step) / f64::from(FADE_TICKS);
        // Smoothstep: the blend starts and ends without a kink.
        let w = x * x * (3.0 - 2.0 * x);
        for (j, l) in c.locals.iter_mut().enumerate() {
            if mask[j] {
                *l = engine::pose::positive_w(f.from[j].slerp(*l, w));
            }
        }
        if f.step >= FADE_TICKS {
            end_fade(c);
        }
    }
}

/// The transition a track is running.
fn curve_of<'a>(track: &'a Track, content: &'a Content, kind: usize) -> &'a Transition {
    match &track.motion.curve {
        Curve::Row(row) => &content.transitions[*row],
        Curve::Segment(k) => &content.sequences[kind][track.state]
            .as_ref()
            .expect("segments belong to smooth states")
            .transitions()[*k],
        Curve::Own => &track.own,
    }
}

fn divisor(d: u32) -> NonZeroU32 {
    NonZeroU32::new(d).unwrap_or(NonZeroU32::MIN)
}

/// The velocity a track moves with now (per tick, body-frame angular),
/// into `out`.
pub(super) fn velocity_of(track: &Track, content: &Content, kind: usize, out: &mut Velocity) {
    let tr = curve_of(track, content, kind);
    out.angular.resize(track.locals.len(), DVec3::ZERO);
    let t = step_fraction(track.motion.step, divisor(track.motion.divisor));
    out.root = tr.velocity(t, &mut out.angular);
}

/// The velocity of the composed character, into `out`.
///
/// The body's, with the upper layer's (found in `upper`) on its subtree, or
/// there the blend's own while it fades.
pub(super) fn composed_velocity(c: &Character, content: &Content, out: &mut Velocity, upper: &mut Velocity) {
    velocity_of(&c.base, content, c.kind, out);
    let mask = &content.uppers[c.kind];
    if let Some(u) = &c.upper {
        velocity_of(u, content, c.kind, upper);
        for (j, w) in out.angular.iter_mut().enumerate() {
            if mask[j] {
                *w = upper.angular[j];
            }
        }
    } else if let Some(f) = &c.fade {
        // The blend is `a · exp(w δ)`, `δ = log(a⁻¹ b)`, `a` the released
        // rotation, `b` the body's, moving at `ω_b`; so its velocity is
        // `J_r(w δ) · (w' δ + w J_r(δ)⁻¹ ω_b)` (per tick).
        let x = f64::from(f.step) / f64::from(FADE_TICKS);
        let w = x * x * (3.0 - 2.0 * x);
        let dw = 6.0 * x * (1.0 - x) / f64::from(FADE_TICKS);
        for (j, o) in out.angular.iter_mut().enumerate() {
            if mask[j] {
                let d = AxisAngle::from_quat(f.from[j].conjugate() * c.base.locals[j]);
                let delta = d.axis * d.angle;
                let moving = right_jacobian_inverse(delta, *o);
                *o = right_jacobian(delta * w, delta * dw + moving * w);
            }
        }
    }
}

/// The velocity a state wants at its pose `k` (D9), into `out`.
///
/// Its sequence's there; for a linear state, its first segment's constant speed
/// (so that the way in joins it without a kink); at rest for a state of one
/// pose.
fn key_velocity(content: &Content, kind: usize, state: usize, k: usize, joints: usize, out: &mut Velocity) {
    if let Some(seq) = &content.sequences[kind][state] {
        let v = &seq.velocities()[k];
        out.angular.clone_from(&v.angular);
        out.root = v.root;
        return;
    }
    out.angular.clear();
    out.angular.resize(joints, DVec3::ZERO);
    out.root = DVec3::ZERO;
    let s = &content.machines[kind].states[state];
    let next = match s.poses.len() {
        1 => return,
        n if k + 1 < n => k + 1,
        _ if s.looping => 0,
        _ => return,
    };
    if let Some(row) = content.table.index(&s.poses[k], &s.poses[next]) {
        out.root = content.transitions[row].velocity(0.0, &mut out.angular);
    }
}

/// Starts a track on pose `seq` of its state, from pose `from`, where it stands now.
///
/// In smooth motion a smooth state plays its sequence; otherwise the table's
/// row plays, if the track stands exactly on its first pose. Else a transition
/// of its own starts where the track is: with its velocity in smooth motion
/// (D7 + D9), the paper's from the current rotations (D7) otherwise. `velocity`,
/// how it moves now, is given with `smooth` only; `end` is scratch.
pub(super) fn start(
    track: &mut Track,
    content: &Content,
    kind: usize,
    from: Arc<str>,
    smooth: bool,
    velocity: Option<&Velocity>,
    end: &mut Velocity,
) {
    let state = &content.machines[kind].states[track.state];
    let n = state.poses.len();
    let to = state.poses[track.seq].clone();
    let (curve, steps) = if from == to {
        // Already there (a state starting on the pose just reached).
        (own(track, content, kind, &to, 1, velocity, end), 1)
    } else {
        let row = content.table.index(&from, &to);
        let steps = row.map_or(12, |r| content.table.rows[r].ticks.get());
        let within = (track.seq > 0 || state.looping) && from == state.poses[(track.seq + n - 1) % n];
        let on = |pose: &str| {
            let p = &content.poses[pose];
            *track.locals == *p.locals && track.root_offset == p.root_offset
        };
        let curve = match row {
            _ if smooth
                && within
                && state.interp == Interp::Smooth
                && content.sequences[kind][track.state].is_some()
                && on(&from) =>
            {
                // Inside a smooth state: its sequence's segment from the
                // pose before, which is exactly where the track stands.
                Curve::Segment((track.seq + n - 1) % n)
            }
            Some(r) if (!smooth || within) && on(&from) => Curve::Row(r),
            // `ossos check` refuses machines that ask for pairs the table
            // lacks; content that got past it blends from where it is.
            _ => own(track, content, kind, &to, steps, velocity, end),
        };
        (curve, steps)
    };
    track.motion = Motion {
        from,
        to,
        curve,
        step: 0,
        divisor: steps,
        arrived: false,
    };
}

/// A transition of the track's own from where it stands to pose `to`, into [`Track::own`].
///
/// The paper's (D7) from the current rotations, or with `smooth` a Hermite from
/// the current rotations and velocity (given in smooth motion only) to the
/// state's velocity there (found in `end`).
fn own(
    track: &mut Track,
    content: &Content,
    kind: usize,
    to: &str,
    steps: u32,
    velocity: Option<&Velocity>,
    end: &mut Velocity,
) -> Curve {
    let target: &Pose = &content.poses[to];
    match velocity {
        Some(v) => {
            key_velocity(content, kind, track.state, track.seq, track.locals.len(), end);
            track
                .own
                .set_hermite(&track.locals, track.root_offset, v, target, end, divisor(steps));
        }
        None => track
            .own
            .set_from_current(&track.locals, track.root_offset, target, divisor(steps)),
    }
    Curve::Own
}

/// Starts upper state `s` from the character's composed rotations (and velocity).
///
/// So nothing pops where the layer takes over. The track is the spare one
/// ([`super::Spare`]), rewritten.
pub(super) fn start_upper(c: &mut Character, content: &Content, s: usize, smooth: bool, v: &mut Velocities) {
    if smooth {
        composed_velocity(c, content, &mut v.now, &mut v.upper);
    }
    // Every character is spawned with its spare track; should it lack one,
    // the body's serves as storage (its every field is rewritten below).
    let mut track = c.spare.track.take().unwrap_or_else(|| Box::new(c.base.clone()));
    track.state = s;
    track.seq = 0;
    if c.alone {
        track.locals.set_like(&c.base.locals);
    } else {
        track.locals.write().clone_from(&c.locals);
    }
    track.root_offset = c.root_offset;
    track.ticks = 0;
    let from = c.base.motion.to.clone();
    let velocity = smooth.then_some(&v.now);
    start(&mut track, content, c.kind, from, smooth, velocity, &mut v.end);
    end_fade(c);
    c.upper = Some(track);
}

/// A whole-body action takes every joint: the upper layer ends, and the
/// body continues from the composed rotations.
pub(super) fn take_whole_body(c: &mut Character) {
    if let Some(track) = c.upper.take() {
        c.spare.track = Some(track);
    }
    end_fade(c);
    // Played alone, the body's rotations are the composed ones already.
    if !c.alone {
        c.base.locals.write().copy_from_slice(&c.locals);
    }
    c.base.root_offset = c.root_offset;
}

/// The upper layer is released: it blends back into the body's motion from its rotations.
///
/// Its track goes back to the spare storage.
pub(super) fn release_upper(c: &mut Character, upper: Box<Track>) {
    end_fade(c);
    let mut from = std::mem::take(&mut c.spare.fade);
    from.clear();
    from.extend_from_slice(&upper.locals);
    c.fade = Some(Fade { from, step: 0 });
    c.spare.track = Some(upper);
}

/// The fade ends; its rotations' storage is kept for the next.
fn end_fade(c: &mut Character) {
    if let Some(f) = c.fade.take() {
        c.spare.fade = f.from;
    }
}

/// Interrupts whatever runs with the whole-body state `state`.
///
/// D7: from the current rotations, and in smooth motion the current velocity,
/// so nothing pops or kinks.
pub(super) fn interrupt(c: &mut Character, content: &Content, state: &str, smooth: bool, v: &mut Velocities) {
    let machine = &content.machines[c.kind];
    let Some(s) = machine.find(state) else {
        return;
    };
    if smooth {
        composed_velocity(c, content, &mut v.now, &mut v.upper);
    }
    take_whole_body(c);
    c.base.state = s;
    c.base.seq = 0;
    c.base.ticks = 0;
    let from = c.base.motion.to.clone();
    let to = machine.states[s].poses[0].clone();
    let steps = content
        .table
        .index(&from, &to)
        .map_or(12, |r| content.table.rows[r].ticks.get());
    let velocity = smooth.then_some(&v.now);
    let curve = own(&mut c.base, content, c.kind, &to, steps, velocity, &mut v.end);
    c.base.motion = Motion {
        from,
        to,
        curve,
        step: 0,
        divisor: steps,
        arrived: false,
    };
}
