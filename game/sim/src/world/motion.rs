//! A character's motion through its machine, per layer (D11): stepping a
//! track's transition, choosing the next pose and state on arrival,
//! starting the upper layer and releasing it, interruptions (D7), and the
//! smooth form (D9) that carries the velocity across every pose.

use std::num::NonZeroU32;
use std::sync::Arc;

use engine::rotation::{AxisAngle, right_jacobian, right_jacobian_inverse};
use engine::transition::{Velocity, step_fraction};
use engine::{Pose, Transition};
use glam::DVec3;
use rand::RngExt;

use super::tick::Context;
use super::{Character, Curve, FADE_TICKS, Fade, Motion, Track};

/// The velocities a decision reads (D9), kept between ticks so that none
/// allocates: the motion's now, the upper layer's (for composing), and
/// the one wanted at the pose reached.
#[derive(Debug, Clone)]
pub(super) struct Velocities {
    now: Velocity,
    upper: Velocity,
    end: Velocity,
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
use crate::content::Content;
use crate::input::bits;
use crate::machine::{self, Condition, Effect, Gait, Interp, Layer};

/// Steps a track's transition by one and gives its rotations: the
/// content's step shown where the content's steps hold the curve at the
/// motion's divisor (the same bits), sampled else.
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
        track.root_offset = track.locals.show(b, m.step);
        return;
    }
    let t = step_fraction(m.step, divisor(m.divisor));
    // The curve borrows the track; its rotations are written aside.
    let mut locals = std::mem::take(track.locals.write());
    track.root_offset = curve_of(track, content, kind).sample(t, &mut locals);
    *track.locals.write() = locals;
}

/// Asks the cache for the first lines of what stepping `c`'s body reads
/// where it samples a transition of its own (the rotations it starts from
/// and its curves). Changes nothing.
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

/// Composes the layers into the character's rotations: the body's, with
/// the upper layer's on its subtree, or the blend back into the body's
/// while the upper layer fades.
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
fn velocity_of(track: &Track, content: &Content, kind: usize, out: &mut Velocity) {
    let tr = curve_of(track, content, kind);
    out.angular.resize(track.locals.len(), DVec3::ZERO);
    let t = step_fraction(track.motion.step, divisor(track.motion.divisor));
    out.root = tr.velocity(t, &mut out.angular);
}

/// The velocity of the composed character, into `out`: the body's, with
/// the upper layer's (found in `upper`) on its subtree, or there the
/// blend's own while it fades.
fn composed_velocity(c: &Character, content: &Content, out: &mut Velocity, upper: &mut Velocity) {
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

/// The velocity a state wants at its pose `k` (D9), into `out`: its
/// sequence's there; for a linear state, its first segment's constant
/// speed (so that the way in joins it without a kink); at rest for a
/// state of one pose.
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

/// Starts a track on the pose `seq` of its state, coming from pose `from`
/// where it stands now; with `smooth`, `velocity` is how it moves now.
///
/// Inside a smooth state (in smooth motion) the state's sequence plays;
/// inside a linear one, or anywhere in the paper's form, the table's row,
/// provided the track stands exactly on the row's first pose (after a
/// layer took over or let go it stands elsewhere). Otherwise a transition
/// of its own starts from where the track is: with its velocity in smooth
/// motion (D7 + D9), the paper's from the current rotations (D7) else.
/// `velocity` is given in smooth motion only; `end` is scratch.
fn start(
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

/// A transition of the track's own from where it stands to pose `to`,
/// written into [`Track::own`]: the paper's (D7) from the current
/// rotations, or with `smooth` a Hermite from the current rotations and
/// velocity (given in smooth motion only) to the state's velocity there
/// (found in `end`).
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

/// The body layer has reached its pose: the state's effect (on the first
/// arrival), then the next pose and maybe the next state. An exit to an
/// upper state starts it on the upper layer (when free) while the body
/// goes on with its own state; entering a whole-body one-shot ends the
/// upper layer. Returns the effect to apply.
pub(super) fn arrived_base(
    c: &mut Character,
    content: &Content,
    context: &Context,
    smooth: bool,
    v: &mut Velocities,
) -> Option<Effect> {
    let machine = &content.machines[c.kind];
    let state = &machine.states[c.base.state];
    let effect = first_effect(&mut c.base, state);
    let upper_free = c.upper.is_none();
    let holds = holding(state, |e| {
        e.when.is_none_or(|w| context.holds(c, w))
            && (upper_free || machine.states[e.to].layer == Layer::Body)
    });
    let player = context.input.is_some();
    let chosen = decide(c, c.base.seq, state, holds, player);
    if player {
        consume(c, chosen.map(|k| &state.exits[k]), upper_free);
    }
    let mut next = match chosen {
        Some(k) => Some(state.exits[k].to),
        None if !state.looping && c.base.seq + 1 >= state.poses.len() => Some(machine.start),
        None => None,
    };
    if let Some(s) = next
        && machine.states[s].layer == Layer::Upper
    {
        start_upper(c, content, s, smooth, v);
        // The body goes on: round its loop, or from a one-shot to the
        // machine's start.
        next = if state.looping { None } else { Some(machine.start) };
    }
    match next {
        Some(s) => {
            let from = c.base.motion.to.clone();
            // A one-shot that does not walk is a whole-body action: it
            // starts from the composed rotations and their velocity; any
            // other state from the body's own.
            let whole = !machine.states[s].looping && machine.states[s].gait == Gait::None;
            if smooth {
                if whole {
                    composed_velocity(c, content, &mut v.now, &mut v.upper);
                } else {
                    velocity_of(&c.base, content, c.kind, &mut v.now);
                }
            }
            if whole {
                take_whole_body(c);
            }
            c.base.state = s;
            c.base.seq = 0;
            c.base.ticks = 0;
            let velocity = smooth.then_some(&v.now);
            start(&mut c.base, content, c.kind, from, smooth, velocity, &mut v.end);
        }
        None if state.looping && state.poses.len() == 1 => {}
        None => {
            let from = c.base.motion.to.clone();
            if smooth {
                velocity_of(&c.base, content, c.kind, &mut v.now);
            }
            c.base.seq = (c.base.seq + 1) % state.poses.len();
            let velocity = smooth.then_some(&v.now);
            start(&mut c.base, content, c.kind, from, smooth, velocity, &mut v.end);
        }
    }
    effect
}

/// The upper layer has reached its pose: its effect, then the next pose,
/// another upper state, or the release back into the body's motion.
pub(super) fn arrived_upper(
    c: &mut Character,
    content: &Content,
    context: &Context,
    smooth: bool,
    v: &mut Velocities,
) -> Option<Effect> {
    let machine = &content.machines[c.kind];
    let mut upper = c.upper.take()?;
    let state = &machine.states[upper.state];
    let effect = first_effect(&mut upper, state);
    let holds = holding(state, |e| e.when.is_none_or(|w| context.holds(c, w)));
    let player = context.input.is_some();
    let last = upper.seq + 1 >= state.poses.len();
    let chosen = decide(c, upper.seq, state, holds, player);
    let onward = chosen.filter(|&k| machine.states[state.exits[k].to].layer == Layer::Upper);
    if player && onward.is_some() {
        // Going on to another upper state takes its press (an attack
        // chained to an attack); other presses wait for the body layer.
        consume(c, onward.map(|k| &state.exits[k]), false);
    }
    if let Some(k) = onward {
        let from = upper.motion.to.clone();
        if smooth {
            velocity_of(&upper, content, c.kind, &mut v.now);
        }
        upper.state = state.exits[k].to;
        upper.seq = 0;
        upper.ticks = 0;
        let velocity = smooth.then_some(&v.now);
        start(&mut upper, content, c.kind, from, smooth, velocity, &mut v.end);
    } else if chosen.is_some() || (!state.looping && last) {
        // Released: blend back into the body's motion.
        end_fade(c);
        let mut from = std::mem::take(&mut c.spare.fade);
        from.clear();
        from.extend_from_slice(&upper.locals);
        c.fade = Some(Fade { from, step: 0 });
        c.spare.track = Some(upper);
        return effect;
    } else if !(state.looping && state.poses.len() == 1) {
        let from = upper.motion.to.clone();
        if smooth {
            velocity_of(&upper, content, c.kind, &mut v.now);
        }
        upper.seq = (upper.seq + 1) % state.poses.len();
        let velocity = smooth.then_some(&v.now);
        start(&mut upper, content, c.kind, from, smooth, velocity, &mut v.end);
    }
    c.upper = Some(upper);
    effect
}

/// The exits of `state` for which `holds` is true, as bits (a machine's
/// state has at most [`machine::MAX_EXITS`] exits, so no allocation).
fn holding(state: &machine::State, holds: impl Fn(&machine::Exit) -> bool) -> u32 {
    state
        .exits
        .iter()
        .enumerate()
        .filter(|(_, e)| holds(e))
        .fold(0, |bits, (k, _)| bits | 1 << k)
}

/// The player's presses after a decision that took `exit` (or none): the
/// press that led to it is used up; with none taken and the upper layer
/// free, nothing can take the others now, so they go too (a press is for
/// now, not for later); while the upper layer is busy they wait for it.
fn consume(c: &mut Character, exit: Option<&machine::Exit>, upper_free: bool) {
    match exit.and_then(|e| e.when).map(press_bit) {
        Some(bit) => c.pending &= !bit,
        None if upper_free => c.pending = 0,
        None => {}
    }
}

/// The press bit a condition reads (0 for conditions on anything else).
fn press_bit(condition: Condition) -> u8 {
    match condition {
        Condition::Attack => bits::ATTACK,
        Condition::Wave => bits::WAVE,
        Condition::Weapon => bits::WEAPON,
        Condition::Armour => bits::ARMOUR,
        _ => 0,
    }
}

/// The state's effect, on the first arrival at its pose.
fn first_effect(track: &mut Track, state: &machine::State) -> Option<Effect> {
    let first = !track.motion.arrived;
    track.motion.arrived = true;
    state
        .effect
        .filter(|(at, _)| first && *at == track.seq)
        .map(|(_, e)| e)
}

/// Starts upper state `s` from the character's composed rotations (and
/// velocity), so nothing pops where the layer takes over. The track is
/// the spare one ([`super::Spare`]), rewritten.
fn start_upper(c: &mut Character, content: &Content, s: usize, smooth: bool, v: &mut Velocities) {
    if smooth {
        composed_velocity(c, content, &mut v.now, &mut v.upper);
    }
    // Every character is spawned with its spare track; should it lack one,
    // the body's serves as storage (its every field is rewritten below).
    let mut track = c.spare.track.take().unwrap_or_else(|| Box::new(c.base.clone()));
    track.state = s;
    track.seq = 0;
    if c.alone {
        track.locals.show_as(&c.base.locals);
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
fn take_whole_body(c: &mut Character) {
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

/// The fade ends; its rotations' storage is kept for the next.
fn end_fade(c: &mut Character) {
    if let Some(f) = c.fade.take() {
        c.spare.fade = f.from;
    }
}

/// The exit (its index) a track standing on pose `seq` of `state` takes:
/// a loop weighs its exits against `stay` at every pose, a one-shot at its
/// last pose only. `None` means go on (or, for a one-shot's last pose, no
/// exit held).
fn decide(c: &mut Character, seq: usize, state: &machine::State, holds: u32, player: bool) -> Option<usize> {
    if state.looping {
        choose(c, state.stay, holds, state, player)
    } else if seq + 1 >= state.poses.len() {
        choose(c, 0, holds, state, player)
    } else {
        None
    }
}

/// Picks an exit (its index) among those set in `holds` against a `stay`
/// weight: the first that holds for the player, weighted at random
/// otherwise. `None` means stay.
fn choose(c: &mut Character, stay: u32, holds: u32, state: &machine::State, player: bool) -> Option<usize> {
    let held = || (0..state.exits.len()).filter(move |k| holds & (1 << k) != 0);
    if player {
        return held().next();
    }
    let total: u32 = stay + held().map(|k| state.exits[k].weight).sum::<u32>();
    if total == 0 {
        return None;
    }
    let mut r = c.rng.random_range(0..total);
    if r < stay {
        return None;
    }
    r -= stay;
    for k in held() {
        let w = state.exits[k].weight;
        if r < w {
            return Some(k);
        }
        r -= w;
    }
    None
}

/// Interrupts whatever runs with the whole-body state `state` (D7: from
/// the current rotations, and in smooth motion the current velocity, so
/// nothing pops or kinks).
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
