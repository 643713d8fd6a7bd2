//! Blows that land where they touch: each blade swept through its strike against every other body.
//!
//! A strike's swing is the motion of the layer that plays it into its strike
//! pose (the state's `strike` effect) and on into the pose after it (the
//! follow-through). While a layer swings, every tick, the blade of the weapon
//! the striker holds ([`crate::body::Blade`], carried by its joint) is placed
//! in the world, and the segment it sweeps from the last tick is tested
//! against the capsules of every other character's body
//! ([`crate::body::Capsule`]): the blade's ends move on straight lines through
//! the tick, sampled [`SAMPLES`] times and the first touch found by halving.
//! Where it touches, the striker's layer is set back to the moment of the
//! touch (its own curve sampled at that fraction of the tick, and halved again
//! on the blade itself), so that the blade stops at the body it met instead
//! of passing through; and from there, the blow: a block staggers the
//! striker, a landed blow sends the striker's layer on to its recovery (from
//! rest: the blade stopped) and the one struck into its hit.
//!
//! A blade at rest (or winding up) that lies in another's body pushes the two
//! apart by its depth: blades are solid. Two characters whose bout is won
//! strike each other no more: their blades still stop at each other's
//! bodies, but no blow follows.

use engine::JointId;
use glam::{DQuat, DVec3};

mod at_once;
mod ball;

use ball::Ball;

use super::character::Swing;
use super::grid::{Grid, Window};
use super::layers;
use super::{Blow, Character, Placer, Track, World};
use crate::body::{Blade, Capsule};
use crate::content::Content;
use crate::machine::{Effect, State};

/// Samples of the blade's sweep through a tick.
pub const SAMPLES: u32 = 8;
/// Halvings of the fraction of the tick at which the blade touches.
const HALVINGS: u32 = 10;

/// The strike pose of a state (its `strike` effect's), if it has one.
#[must_use]
pub fn strike_pose(state: &State) -> Option<usize> {
    state
        .effect
        .filter(|(_, e)| *e == Effect::Strike)
        .map(|(at, _)| at)
}

/// Whether `track` swings the strike of `state` (at its pose `at`): moving into the
/// strike pose, or on into the one after it, not yet there.
fn swings(track: &Track, at: usize, state: &State) -> bool {
    let last = (at + 1).min(state.poses.len() - 1);
    track.seq == at || (track.seq == last && !track.motion.arrived)
}

/// The layer of `c` that swings a strike now, if one does.
pub(super) fn swing(c: &Character, content: &Content) -> Option<Swing> {
    let states = &content.machines[c.kind].states;
    if let Some(u) = &c.upper
        && let Some(at) = strike_pose(&states[u.state])
        && swings(u, at, &states[u.state])
    {
        return Some(Swing { upper: true, at });
    }
    let at = strike_pose(&states[c.base.state])?;
    swings(&c.base, at, &states[c.base.state]).then_some(Swing { upper: false, at })
}

/// Whether `c`'s strike (of whichever layer plays a strike state) is winding
/// up or swinging: it has not yet passed its swing.
pub(super) fn winds_up<'c>(c: &'c Character, content: &Content) -> Option<&'c Track> {
    let states = &content.machines[c.kind].states;
    let before = |t: &Track| {
        let state = &states[t.state];
        strike_pose(state).is_some_and(|at| t.seq < at || swings(t, at, state))
    };
    c.upper
        .as_deref()
        .filter(|t| before(t))
        .or(Some(&c.base).filter(|t| before(t)))
}

/// Whether `c` is open to a blow: staggered, or recovering from its swing.
pub(super) fn open(c: &Character, content: &Content) -> bool {
    let states = &content.machines[c.kind].states;
    let recovering = |t: &Track| strike_pose(&states[t.state]).is_some_and(|at| t.seq > at + 1);
    states[c.base.state].name == crate::machine::STAGGER
        || recovering(&c.base)
        || c.upper.as_deref().is_some_and(recovering)
}

/// The closest points of segments `p0 p1` and `q0 q1`: on the first, then on the second.
///
/// Degenerate segments (points) are handled (Ericson, *Real-Time Collision
/// Detection*, 5.1.9).
#[must_use]
pub fn closest_points(p0: DVec3, p1: DVec3, q0: DVec3, q1: DVec3) -> (DVec3, DVec3) {
    let (d1, d2, r) = (p1 - p0, q1 - q0, p0 - q0);
    let (a, e, f) = (d1.dot(d1), d2.dot(d2), d2.dot(r));
    const EPS: f64 = 1e-18;
    let (s, t) = if a <= EPS && e <= EPS {
        (0.0, 0.0)
    } else if a <= EPS {
        (0.0, (f / e).clamp(0.0, 1.0))
    } else {
        let c = d1.dot(r);
        if e <= EPS {
            ((-c / a).clamp(0.0, 1.0), 0.0)
        } else {
            let b = d1.dot(d2);
            let denom = a * e - b * b;
            let mut s = if denom > EPS {
                ((b * f - c * e) / denom).clamp(0.0, 1.0)
            } else {
                0.0
            };
            let mut t = (b * s + f) / e;
            if t < 0.0 {
                t = 0.0;
                s = (-c / a).clamp(0.0, 1.0);
            } else if t > 1.0 {
                t = 1.0;
                s = ((b - c) / a).clamp(0.0, 1.0);
            }
            (s, t)
        }
    };
    (p0 + d1 * s, q0 + d2 * t)
}

/// The closest distance between segments `p0 p1` and `q0 q1`.
#[must_use]
pub fn segment_distance(p0: DVec3, p1: DVec3, q0: DVec3, q1: DVec3) -> f64 {
    let (p, q) = closest_points(p0, p1, q0, q1);
    (p - q).length()
}

/// How deep a blade segment `a b` of radius `radius` lies in the nearest of
/// `capsules` (each its two ends and radius): positive inside, negative the
/// gap.
#[must_use]
pub fn depth(a: DVec3, b: DVec3, radius: f64, capsules: &[([DVec3; 2], f64)]) -> f64 {
    capsules
        .iter()
        .map(|&([p, q], r)| r + radius - segment_distance(a, b, p, q))
        .fold(f64::NEG_INFINITY, f64::max)
}

/// [`depth`], with the direction from the body to the blade where they are
/// deepest (zero where their axes meet).
#[must_use]
pub fn depth_and_normal(a: DVec3, b: DVec3, radius: f64, capsules: &[([DVec3; 2], f64)]) -> (f64, DVec3) {
    capsules
        .iter()
        .map(|&([p, q], r)| {
            let (on_blade, on_body) = closest_points(a, b, p, q);
            let d = on_blade - on_body;
            (r + radius - d.length(), d.normalize_or_zero())
        })
        .fold((f64::NEG_INFINITY, DVec3::ZERO), |best, x| {
            if x.0 > best.0 { x } else { best }
        })
}

/// The first fraction of the sweep from blade `before` to `now` (ends moving on
/// straight lines) at which it touches one of `capsules`, if it does.
/// (Allocates its scratch: not the tick's.)
#[must_use]
pub fn first_touch(
    before: [DVec3; 2],
    now: [DVec3; 2],
    radius: f64,
    capsules: &[([DVec3; 2], f64)],
) -> Option<f64> {
    touch_in(
        &Ball::default(),
        &Sweep::new(before, now, radius),
        capsules,
        &mut Vec::new(),
    )
}

/// A blade's sweep through a tick: its ends on straight lines from `before`
/// to `now`, its radius, and the ball round its two blades.
///
/// Every sample of the blade lies in that ball (its ends on the lines
/// between the sweep's, in the hull of those four), up to rounding far
/// below the ball's margin.
#[derive(Debug, Clone, Copy)]
struct Sweep {
    before: [DVec3; 2],
    now: [DVec3; 2],
    radius: f64,
    ball: Ball,
}

impl Sweep {
    fn new(before: [DVec3; 2], now: [DVec3; 2], radius: f64) -> Sweep {
        Sweep {
            before,
            now,
            radius,
            ball: Ball::around(&[(before, radius), (now, radius)]),
        }
    }
}

/// [`first_touch`] of `sweep` against a body whose capsules `ball` holds
/// ([`Ball::around`] them): the same answer. A sample of the sweep the ball
/// clears lies outside every capsule, its depth below zero, so it is not
/// measured.
///
/// Nor is a capsule that the sweep's ball clears: its depth is below zero
/// at every sample, and only whether a sample's deepest is at least zero is
/// asked. The others are copied into `near` (scratch).
fn touch_in(
    ball: &Ball,
    sweep: &Sweep,
    capsules: &[([DVec3; 2], f64)],
    near: &mut Vec<([DVec3; 2], f64)>,
) -> Option<f64> {
    let &Sweep {
        before, now, radius, ..
    } = sweep;
    near.clear();
    near.extend(
        capsules
            .iter()
            .filter(|&&([p, q], r)| !sweep.ball.clears(p, q, r)),
    );
    if near.is_empty() {
        return None;
    }
    let capsules = &near[..];
    // Only whether the depth is at least zero is asked of a sample.
    first_fraction(|s| {
        let (a, b) = (before[0].lerp(now[0], s), before[1].lerp(now[1], s));
        !ball.clears(a, b, radius) && depth(a, b, radius, capsules) >= 0.0
    })
}

/// The first fraction of a tick's sweep at which `touches` holds: the
/// start, or else the first of [`SAMPLES`] samples that does, halved
/// [`HALVINGS`] times toward the last that did not; `None` where none does.
fn first_fraction(touches: impl Fn(f64) -> bool) -> Option<f64> {
    if touches(0.0) {
        return Some(0.0);
    }
    let mut lo = 0.0;
    for k in 1..=SAMPLES {
        let s = f64::from(k) / f64::from(SAMPLES);
        if touches(s) {
            let mut hi = s;
            for _ in 0..HALVINGS {
                let mid = 0.5 * (lo + hi);
                if touches(mid) {
                    hi = mid;
                } else {
                    lo = mid;
                }
            }
            return Some(hi);
        }
        lo = s;
    }
    None
}

/// How deep a blade lies in a body ([`World::deepest_blade`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Depth {
    /// Metres inside (negative: the gap between them).
    pub depth: f64,
    /// The character whose blade it is.
    pub blade: usize,
    /// The character whose body it is.
    pub body: usize,
    /// Whether the blade swings a strike.
    pub swinging: bool,
}

/// How much of a character a contact pass has placed (since it last moved).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Placed {
    /// Nothing.
    Not,
    /// Its blade alone ([`World::place_blade`]).
    Blade,
    /// Its blade (if it holds one), its capsules and their ball ([`World::place`]).
    Body,
}

/// The scratch of the contact pass: not state.
#[derive(Debug, Clone, Default)]
pub(super) struct Scratch {
    /// The capsules of the character tested, in the world.
    capsules: Vec<([DVec3; 2], f64)>,
    /// The capsules of a body a sweep may touch ([`touch_in`]).
    swept: Vec<([DVec3; 2], f64)>,
    /// The striker's rotations at a fraction of the tick.
    locals: Vec<DQuat>,
    /// A layer's rotations sampled at that fraction.
    layer: Vec<DQuat>,
    /// The skeleton joints of the striker's rotations that its held
    /// joint's placing reads and its swinging layer has.
    swung: Vec<JointId>,
    /// The characters near a blade.
    near: Vec<usize>,
    /// How much of each character is placed this pass.
    placed: Vec<Placed>,
    /// Whether each character has been pushed this pass (the blades pass).
    pushed: Vec<bool>,
    /// The characters pushed this pass, in the order first pushed.
    pushed_list: Vec<usize>,
    /// Whether a character pushed this pass is filed in the cell of each
    /// character or one of its eight neighbours ([`Scratch::mark_pushed`]):
    /// only then can [`World::unpushed_near`] find one near it, as a
    /// blade's search reaches a cell each way at most.
    near_pushed: Vec<bool>,
    /// Whether each character's blade lies in a body near it at the start of
    /// the blades pass, where that is tested at once ([`at_once`]).
    inside: Vec<bool>,
    /// The placers of the helper threads' shares of [`at_once`] (the
    /// calling thread's is the world's).
    placers: Vec<Placer>,
    /// Each character's blade this pass, once placed.
    blades: Vec<[DVec3; 2]>,
    /// Each character's capsules this pass, once placed, at a stride of the
    /// most any body has.
    capsules_of: Vec<([DVec3; 2], f64)>,
    /// Each character's capsules' ball this pass, once placed.
    balls: Vec<Ball>,
    /// The characters filed where they stand, in cells as wide as a blade's
    /// search ([`search_radius`]).
    grid: Grid,
    /// The largest root scale of the content's bodies.
    largest: f64,
    /// The grid's cells' width: the widest search of any body.
    width: f64,
    /// Per body, how far from its root joint any of its capsules can lie
    /// in any pose: the longest chain of bones to a capsule's end, plus its
    /// radius.
    extents: Vec<f64>,
}

impl Scratch {
    /// Scratch for a crowd of `n` on `content`, grown to the most a pass may
    /// need, so that no tick allocates.
    pub(super) fn for_crowd(n: usize, content: &Content) -> Scratch {
        let stride = content.bodies.iter().map(|b| b.capsules.len()).max().unwrap_or(0);
        let joints = content.skeleton.len();
        let largest = content
            .bodies
            .iter()
            .map(|b| b.retarget.root_scale)
            .fold(0.0, f64::max);
        let width = content
            .bodies
            .iter()
            .map(|b| search_radius(b, None, largest))
            .fold(0.0, f64::max);
        Scratch {
            capsules: Vec::with_capacity(stride),
            swept: Vec::with_capacity(stride),
            locals: Vec::with_capacity(joints),
            layer: Vec::with_capacity(joints),
            swung: Vec::with_capacity(joints),
            near: Vec::with_capacity(n),
            placed: Vec::with_capacity(n),
            pushed: Vec::with_capacity(n),
            pushed_list: Vec::with_capacity(n),
            near_pushed: Vec::with_capacity(n),
            inside: Vec::with_capacity(n),
            placers: Vec::new(),
            blades: Vec::with_capacity(n),
            capsules_of: Vec::with_capacity(n * stride),
            balls: Vec::with_capacity(n),
            grid: Grid::with_capacity(n),
            extents: content.bodies.iter().map(extent).collect(),
            largest,
            width,
        }
    }

    /// Marks character `i` pushed this pass, and those filed about it near a push.
    fn mark_pushed(&mut self, i: usize) {
        if !self.pushed[i] {
            self.pushed[i] = true;
            self.pushed_list.push(i);
            self.mark_near_push(i);
        }
    }

    /// Marks every character filed in pushed `j`'s cell or a neighbour of
    /// it near a push.
    fn mark_near_push(&mut self, j: usize) {
        let around = Window::about(self.grid.cell(j), 1);
        let near = &mut self.near_pushed;
        self.grid.filed_in(&around, |i| near[i] = true);
    }

    /// After the characters are filed again where they stand: those near
    /// a push, marked afresh.
    fn mark_near_pushes_again(&mut self) {
        self.near_pushed.fill(false);
        for k in 0..self.pushed_list.len() {
            self.mark_near_push(self.pushed_list[k]);
        }
    }

    /// The capsules of character `j` this pass (`count` of them).
    fn capsules(&self, j: usize, stride: usize, count: usize) -> &[([DVec3; 2], f64)] {
        &self.capsules_of[j * stride..j * stride + count]
    }
}

/// How much farther than the blade's way out a blade at rest pushes two apart, metres.
const PUSH_MARGIN: f64 = 0.002;
/// The most a blade at rest pushes two apart in a tick, metres at a root
/// scale of 1 (the larger body's): what is left, the next ticks push.
const MOST_PUSH: f64 = 0.06;
/// The most sweeps of the blades pass in a tick.
const SWEEPS: u32 = 2;

/// The least push of the body along `-away` (or of the blade along `away`)
/// that takes blade `blade` of radius `radius` out of `capsules`, at most
/// `most`, with [`PUSH_MARGIN`].
fn clearance(blade: [DVec3; 2], radius: f64, capsules: &[([DVec3; 2], f64)], away: DVec3, most: f64) -> f64 {
    let inside = |t: f64| {
        let shift = away * t;
        depth(blade[0] + shift, blade[1] + shift, radius, capsules) > 0.0
    };
    if inside(most) {
        return most;
    }
    let (mut lo, mut hi) = (0.0, most);
    for _ in 0..HALVINGS {
        let mid = 0.5 * (lo + hi);
        if inside(mid) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    (hi + PUSH_MARGIN).min(most)
}

/// How far from its root joint a capsule of `def` can lie in any pose: the
/// longest chain of bones from the root to a capsule's end, plus its radius.
fn extent(def: &crate::body::BodyDef) -> f64 {
    let skeleton = &def.own;
    let mut chain = vec![0.0f64; skeleton.len()];
    for &j in skeleton.order() {
        chain[j] = skeleton
            .parent(j)
            .map_or(0.0, |p| chain[p] + skeleton.bone(j).length());
    }
    def.capsules
        .iter()
        .map(|k| chain[k.parent].max(chain[k.joint]) + k.radius)
        .fold(0.0, f64::max)
}

/// Room in a blade's search for the pushes of the pass since the
/// characters were filed, in the largest body's root scales: a few
/// [`MOST_PUSH`]es.
const FILED_SLACK: f64 = 0.25;

/// How far from a body of `def` holding `blade` (or its longest weapon) to
/// look for bodies its blade may meet: its [`span`], half the largest body
/// (of root scale `largest`) and the slack for pushes since filing.
fn search_radius(def: &crate::body::BodyDef, blade: Option<&Blade>, largest: f64) -> f64 {
    span(def, blade) + (0.5 + FILED_SLACK) * largest
}

/// How far over the ground from where a body of `def` stands its blade can
/// reach (`blade`'s, or its longest weapon's): arm and blade end to end, the
/// shoulder's offset from the root and the lunge of a strike.
fn span(def: &crate::body::BodyDef, blade: Option<&Blade>) -> f64 {
    let longest = def.blades.iter().flatten().map(|b| b.reach).fold(0.0, f64::max);
    let reach = blade.map_or(longest, |b| b.reach);
    reach / crate::body::REACH + 0.5 * def.retarget.root_scale
}

/// The capsules of a body of `def` whose joints stand at `positions`: each
/// its two ends and its radius.
fn placed_capsules<'a>(
    def: &'a crate::body::BodyDef,
    positions: &'a [DVec3],
) -> impl Iterator<Item = ([DVec3; 2], f64)> + 'a {
    def.capsules
        .iter()
        .map(|k: &Capsule| ([positions[k.parent], positions[k.joint]], k.radius))
}

/// The world capsules of `c`, placed by `placer`, into `out`.
fn capsules_of(
    placer: &mut super::Placer,
    c: &Character,
    content: &Content,
    out: &mut Vec<([DVec3; 2], f64)>,
) {
    out.clear();
    let (_, positions) = placer.place(c, content);
    out.extend(placed_capsules(&content.bodies[c.body], positions));
}

/// The world capsules of character `j` of `world` (as it stands now), into `out`.
#[cfg(test)]
pub(super) fn capsules_in_world(
    world: &mut World,
    j: usize,
    content: &Content,
    out: &mut Vec<([DVec3; 2], f64)>,
) {
    let World {
        placer, characters, ..
    } = world;
    capsules_of(placer, &characters[j], content, out);
}

/// Where a character's placing for a contact pass is written: its blade
/// (if its weapon has one), its capsules (into the first slots) and their
/// ball.
struct Slots<'a> {
    blade: &'a mut [DVec3; 2],
    capsules: &'a mut [([DVec3; 2], f64)],
    ball: &'a mut Ball,
}

/// Each character's blade, capsules (at a stride of `stride` slots) and
/// ball, as [`Scratch`] keeps them (or a run of them).
struct AllSlots<'a> {
    blades: &'a mut [[DVec3; 2]],
    capsules: &'a mut [([DVec3; 2], f64)],
    balls: &'a mut [Ball],
    stride: usize,
}

impl AllSlots<'_> {
    /// Character `k`'s.
    fn of(&mut self, k: usize) -> Slots<'_> {
        let stride = self.stride;
        Slots {
            blade: &mut self.blades[k],
            capsules: &mut self.capsules[k * stride..(k + 1) * stride],
            ball: &mut self.balls[k],
        }
    }

    /// Characters `a`'s and `b`'s (`a < b`).
    fn two(&mut self, a: usize, b: usize) -> [Slots<'_>; 2] {
        let stride = self.stride;
        let (b0, b1) = self.blades.split_at_mut(b);
        let (s0, s1) = self.capsules.split_at_mut(b * stride);
        let (l0, l1) = self.balls.split_at_mut(b);
        [
            Slots {
                blade: &mut b0[a],
                capsules: &mut s0[a * stride..(a + 1) * stride],
                ball: &mut l0[a],
            },
            Slots {
                blade: &mut b1[0],
                capsules: &mut s1[..stride],
                ball: &mut l1[0],
            },
        ]
    }
}

/// Places `c` by `placer` into `slots`.
fn place_into(placer: &mut Placer, c: &Character, content: &Content, slots: Slots<'_>) {
    let (held, rest) = held_joint(placer, c, content);
    let (positions, world) = placer.place_touched(c, content, held);
    write_placed(c, content, rest, positions, world, slots);
}

/// [`place_into`] of two characters of one body at once
/// ([`Placer::place_touched_pair`]): the same bits.
fn place_pair_into(placer: &mut Placer, c: [&Character; 2], content: &Content, slots: [Slots<'_>; 2]) {
    let held = c.map(|c| held_joint(placer, c, content));
    let (positions, worlds) = placer.place_touched_pair(c, content, held.map(|h| h.0));
    for (((c, positions), (world, (_, rest))), slots) in c
        .into_iter()
        .zip(positions)
        .zip(worlds.into_iter().zip(held))
        .zip(slots)
    {
        write_placed(c, content, rest, positions, world, slots);
    }
}

/// The joint holding `c`'s blade, if its weapon has one, and where it
/// stands in its body's reference pose.
fn held_joint(placer: &Placer, c: &Character, content: &Content) -> (Option<JointId>, Option<DVec3>) {
    let held = content.bodies[c.body].blades[c.weapon].map(|b| b.joint);
    (held, held.map(|j| placer.skeleton(c.body).joints()[j].rest))
}

/// Writes into `slots` what the contact passes keep of `c` placed (its
/// joints at `positions`, its held joint, at `rest` in the reference pose,
/// turned by `world`, as [`Placer`] gives them).
fn write_placed(
    c: &Character,
    content: &Content,
    rest: Option<DVec3>,
    positions: &[DVec3],
    world: Option<DQuat>,
    slots: Slots<'_>,
) {
    let def = &content.bodies[c.body];
    if let (Some(b), Some(r), Some(w)) = (def.blades[c.weapon], rest, world) {
        *slots.blade = blade_from(&b, r, positions[b.joint], w);
    }
    // Field by field (as `placed_capsules` gives them): a whole slot built
    // aside and copied in was stored in parts and loaded across them, which
    // the store buffer does not forward.
    for (slot, k) in slots.capsules.iter_mut().zip(&def.capsules) {
        slot.0 = [positions[k.parent], positions[k.joint]];
        slot.1 = k.radius;
    }
    *slots.ball = Ball::around(&slots.capsules[..def.capsules.len()]);
}

/// How far over the ground a blade reaches, for [`within_span`].
#[derive(Debug, Clone, Copy)]
struct Reach {
    /// The blade's [`span`].
    mine: f64,
    /// Past the square of this, no body stands near enough, whatever its
    /// size: the span and half the largest body, squared, and a part in a
    /// trillion more (a square that large has a root, rounded, at least the
    /// span and half of any body, rounded).
    beyond: f64,
}

impl Reach {
    /// The reach of a body of `def` holding `blade`, among bodies of root
    /// scales up to `largest`.
    fn new(def: &crate::body::BodyDef, blade: &Blade, largest: f64) -> Reach {
        let mine = span(def, Some(blade));
        let most = mine + 0.5 * largest;
        Reach {
            mine,
            beyond: most * most * (1.0 + 1e-12),
        }
    }
}

/// Whether `t` stands near enough over the ground for the blade of `c`,
/// which reaches `reach`, to meet it: closer than its span and half `t`'s
/// body. Those surely farther are told by the square of their distance,
/// without `t`'s body.
fn within_span(c: &Character, t: &Character, reach: Reach, content: &Content) -> bool {
    let apart = super::locomotion::flat(t.position - c.position);
    if apart.length_squared() > reach.beyond {
        return false;
    }
    let theirs = 0.5 * content.bodies[t.body].retarget.root_scale;
    apart.length() < reach.mine + theirs
}

/// Whether blade `blade`, placed at `at`, can lie in the body of `t`, from
/// `t`'s position alone: over the ground, no capsule of `t` lies farther
/// from its root joint than its body's extent (of `extents`), whatever its
/// pose.
fn may_reach(
    at: [DVec3; 2],
    blade: &Blade,
    t: &Character,
    placer: &Placer,
    extents: &[f64],
    content: &Content,
) -> bool {
    let turned = root_in_world(t, placer, content);
    let flat = |v: DVec3| glam::DVec2::new(v.x, v.z);
    let [a, b] = at.map(flat);
    let at = flat(turned);
    let ab = b - a;
    let along = if ab.length_squared() > 0.0 {
        ((at - a).dot(ab) / ab.length_squared()).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (a + ab * along - at).length() <= extents[t.body] + blade.radius + 1e-9
}

/// Where the root joint of `t`'s body stands in the world: the bits of
/// its placing ([`Placer::place`]).
fn root_in_world(t: &Character, placer: &Placer, content: &Content) -> DVec3 {
    let skeleton = placer.skeleton(t.body);
    let root =
        skeleton.joints()[skeleton.root()].rest + content.bodies[t.body].retarget.root_offset(t.root_offset);
    t.turn() * root + t.position
}

/// The blade `blade` of a body placed at `positions` and `worlds`, in the world.
fn blade_at(blade: &Blade, rest: DVec3, positions: &[DVec3], worlds: &[DQuat]) -> [DVec3; 2] {
    blade_from(blade, rest, positions[blade.joint], worlds[blade.joint])
}

/// The blade `blade` in the world, its joint (at rest at `rest`) placed at
/// `p` and turned by `w`.
fn blade_from(blade: &Blade, rest: DVec3, p: DVec3, w: DQuat) -> [DVec3; 2] {
    [p + w * (blade.from - rest), p + w * (blade.to - rest)]
}

impl World {
    /// The blade `c` holds in the world now, if its weapon has one.
    #[must_use]
    pub fn blade_of(&mut self, i: usize, content: &Content) -> Option<([DVec3; 2], f64)> {
        let c = &self.characters[i];
        let blade = content.bodies[c.body].blades[c.weapon]?;
        let rest = self.placer.skeleton(c.body).joints()[blade.joint].rest;
        let (positions, worlds) = self.placer.place_now(c, content);
        Some((blade_at(&blade, rest, positions, worlds), blade.radius))
    }

    /// How deep the deepest blade lies in another character's body now, with
    /// whose blade it is, whose body, and whether that blade swings a strike;
    /// `None` where no blade is within reach of a body.
    ///
    /// A measure (for tests and `ossos bout`), by the same blades and
    /// capsules as the contact pass; it allocates nothing once grown.
    pub fn deepest_blade(&mut self, content: &Content) -> Option<Depth> {
        let mut deepest: Option<Depth> = None;
        for i in 0..self.characters.len() {
            let Some((blade, radius)) = self.blade_of(i, content) else {
                continue;
            };
            let swinging = swing(&self.characters[i], content).is_some();
            for j in 0..self.characters.len() {
                let (c, t) = (&self.characters[i], &self.characters[j]);
                if j == i || super::locomotion::flat(t.position - c.position).length() > 6.0 {
                    continue;
                }
                let mut capsules = std::mem::take(&mut self.contact.capsules);
                capsules_of(&mut self.placer, t, content, &mut capsules);
                let d = depth(blade[0], blade[1], radius, &capsules);
                self.contact.capsules = capsules;
                if deepest.is_none_or(|best| d > best.depth) {
                    deepest = Some(Depth {
                        depth: d,
                        blade: i,
                        body: j,
                        swinging,
                    });
                }
            }
        }
        deepest
    }

    /// Files every character where it stands, for [`World::near_blade`].
    fn file_for_blades(&mut self) {
        let scratch = &mut self.contact;
        scratch
            .grid
            .file(scratch.width, self.characters.iter().map(|c| c.position));
    }

    /// Starts a contact pass: nobody is placed yet, everyone filed where
    /// they stand.
    fn begin_pass(&mut self, content: &Content) -> usize {
        self.file_for_blades();
        let n = self.characters.len();
        let stride = content.bodies.iter().map(|b| b.capsules.len()).max().unwrap_or(0);
        let scratch = &mut self.contact;
        scratch.placed.clear();
        scratch.placed.resize(n, Placed::Not);
        scratch.blades.resize(n, [DVec3::ZERO; 2]);
        scratch.capsules_of.resize(n * stride, ([DVec3::ZERO; 2], 0.0));
        scratch.balls.resize(n, Ball::default());
        stride
    }

    /// The characters whose bodies `i`'s blade `blade` may meet, by index, into
    /// the scratch's `near` (which the caller gives back).
    fn near_blade(&mut self, i: usize, blade: &Blade, content: &Content) -> Vec<usize> {
        let c = &self.characters[i];
        let mut near = std::mem::take(&mut self.contact.near);
        near.clear();
        let def = &content.bodies[c.body];
        let reach = Reach::new(def, blade, self.contact.largest);
        let (grid, radius) = (
            &self.contact.grid,
            search_radius(def, Some(blade), self.contact.largest),
        );
        let meets = |j: usize| j != i && within_span(c, &self.characters[j], reach, content);
        let Some(wide) = grid.window(c.position, radius) else {
            return near;
        };
        let searched = grid.narrowed(&wide, c.position, radius);
        grid.filed_in(&searched, |j| {
            if meets(j) {
                near.push(j);
            }
        });
        // A body pushed since it was filed stands away from its cell: one
        // filed in the window's cells the search leaves out is met here, as
        // a search of the whole window would meet it. (In the strikes pass
        // the list is the last blades pass's, filed where they stand: none
        // of those is met.)
        for &j in &self.contact.pushed_list {
            let cell = grid.cell(j);
            if wide.holds(cell) && !searched.holds(cell) && meets(j) {
                near.push(j);
            }
        }
        near.sort_unstable();
        near
    }

    /// The strikes pass, right after the layers step: every swinging blade's
    /// sweep through the tick against the bodies near it; where it first
    /// touches one, the swing stops there and the blow follows. Characters
    /// are met in index order.
    pub(super) fn strikes(&mut self, content: &Content) {
        let stride = self.begin_pass(content);
        for i in 0..self.characters.len() {
            let Some(swing) = self.characters[i].swinging else {
                let c = &mut self.characters[i];
                // Most keep none: their blade's line is read, not written.
                if c.blade.is_some() {
                    c.blade = None;
                }
                continue;
            };
            let c = &self.characters[i];
            let Some(blade) = content.bodies[c.body].blades[c.weapon] else {
                continue;
            };
            let near = self.near_blade(i, &blade, content);
            self.place_blade(i, content);
            let now = self.contact.blades[i];
            let before = self.characters[i].blade.unwrap_or(now);
            let mut touch: Option<(f64, usize)> = None;
            let mut swept = std::mem::take(&mut self.contact.swept);
            // Every sample of the blade lies in the ball of its sweep
            // ([`Sweep`]), and every capsule of a body within its extent
            // of its root joint: a body that ball clears by that much is
            // touched nowhere, and is not placed.
            let sweep = Sweep::new(before, now, blade.radius);
            for &j in &near {
                let t = &self.characters[j];
                let root = root_in_world(t, &self.placer, content);
                if sweep.ball.clears(root, root, self.contact.extents[t.body]) {
                    continue;
                }
                self.place(j, content, stride);
                let count = content.bodies[self.characters[j].body].capsules.len();
                let capsules = self.contact.capsules(j, stride, count);
                if let Some(s) = touch_in(&self.contact.balls[j], &sweep, capsules, &mut swept)
                    && touch.is_none_or(|(best, _)| s < best)
                {
                    touch = Some((s, j));
                }
            }
            self.contact.swept = swept;
            self.contact.near = near;
            if let Some((_, j)) = touch {
                let rest = self.placer.skeleton(self.characters[i].body).joints()[blade.joint].rest;
                let point = self.stop_at_touch(i, j, swing, &blade, rest, content);
                self.characters[i].blade = None;
                self.strike_meets(i, j, swing, point, content);
                // Their layers changed: whether they swing, again.
                for k in [i, j] {
                    self.characters[k].swinging = self::swing(&self.characters[k], content);
                }
                self.contact.placed[i] = Placed::Not;
                self.contact.placed[j] = Placed::Not;
            } else {
                self.characters[i].blade = Some(now);
            }
        }
    }

    /// The blades pass, once everyone has moved: a blade that lies in
    /// another's body (moved or turned into it, or resting there) pushes the
    /// two apart by its depth, over the ground, half each: blades are solid.
    /// Characters are met in index order, each placed again after a push.
    ///
    /// After the first sweep, a blade is tested again only where it or a
    /// body it may meet has been pushed this pass: elsewhere every pair
    /// stands as the first sweep found it, clear, so the test would find
    /// the same (the same bits as testing every blade each sweep). On
    /// [`World::threads`] threads, every blade is first tested at once at
    /// the start of the pass ([`at_once`]), and the first sweep too tests
    /// again only the blades found in a body or near a push: the same bits
    /// on any count of threads.
    pub(super) fn blades_apart(&mut self, content: &Content) {
        let stride = self.begin_pass(content);
        let n = self.characters.len();
        self.contact.pushed.clear();
        self.contact.pushed.resize(n, false);
        self.contact.pushed_list.clear();
        self.contact.near_pushed.clear();
        self.contact.near_pushed.resize(n, false);
        let threads = self.shares();
        let at_once = threads > 1;
        if at_once {
            self.test_blades_at_once(content, stride, threads);
        }
        // A push can move a body into another blade: sweeps again while
        // one pushes, a few at most.
        for sweep in 0..SWEEPS {
            if sweep > 0 {
                self.file_for_blades();
                self.contact.mark_near_pushes_again();
            }
            let mut pushed = false;
            for i in 0..n {
                let tested = sweep > 0 || at_once;
                let inside = sweep == 0 && at_once && self.contact.inside[i];
                // Neither pushed nor filed near a push: `unpushed_near`
                // holds, found without reading the character.
                let far = !self.contact.pushed[i] && !self.contact.near_pushed[i];
                if tested && !inside && far {
                    debug_assert!(
                        self.blade_of_holder(i, content)
                            .is_none_or(|b| self.unpushed_near(i, &b, content))
                    );
                    continue;
                }
                let Some(blade) = self.blade_of_holder(i, content) else {
                    continue;
                };
                if tested && !inside && self.unpushed_near(i, &blade, content) {
                    continue;
                }
                // The first sweep on one thread places nearly every body,
                // each first as the next blade's or a neighbour's: the
                // rotations of the one after the next are asked of the
                // cache while this one is tested (a hint, no bits).
                if !tested && let Some(far) = self.characters.get(i + 2) {
                    engine::cache::prefetch(far.composed());
                }
                let near = self.near_blade(i, &blade, content);
                for &j in &near {
                    if self.blade_out(i, j, &blade, content, stride) {
                        pushed = true;
                        self.contact.mark_pushed(i);
                        self.contact.mark_pushed(j);
                    }
                }
                self.contact.near = near;
            }
            if !pushed {
                break;
            }
        }
    }

    /// The blade `i`'s weapon has, if any.
    fn blade_of_holder(&self, i: usize, content: &Content) -> Option<Blade> {
        let c = &self.characters[i];
        content.bodies[c.body].blades[c.weapon]
    }

    /// Whether neither `i` nor any body its blade `blade` may meet now (any
    /// [`World::near_blade`] would give) has been pushed this pass.
    ///
    /// Then the blade, and the bodies it may meet, stand where they stood
    /// at the start of the pass, filed in the cells of then: they are
    /// those it was tested against already (by the first sweep, or at
    /// once), and found clear unless the blade is marked inside (a pair
    /// found otherwise by a sweep is pushed). A body pushed away from the
    /// blade since is not met again, as the test would not.
    fn unpushed_near(&self, i: usize, blade: &Blade, content: &Content) -> bool {
        let scratch = &self.contact;
        if scratch.pushed[i] {
            return false;
        }
        // The pushed are few: where each is filed is looked up, rather than
        // who is filed near; then, as `near_blade`, whether it stands near.
        let c = &self.characters[i];
        let def = &content.bodies[c.body];
        let reach = Reach::new(def, blade, scratch.largest);
        let grid = &scratch.grid;
        grid.window(c.position, search_radius(def, Some(blade), scratch.largest))
            .is_none_or(|window| {
                !scratch.pushed_list.iter().any(|&j| {
                    window.holds(grid.cell(j)) && within_span(c, &self.characters[j], reach, content)
                })
            })
    }

    /// Pushes `i` and `j` apart if `i`'s blade `blade` lies in `j`'s body, by
    /// the push that clears it (found on the blade and the body placed as
    /// they stand: moving one over the ground moves its blade or body
    /// rigidly); returns whether it pushed.
    fn blade_out(&mut self, i: usize, j: usize, blade: &Blade, content: &Content, stride: usize) -> bool {
        self.place_blade(i, content);
        if !self.may_reach(i, j, blade, content) {
            return false;
        }
        self.place(j, content, stride);
        let now = self.contact.blades[i];
        // Clear of the ball, the blade is clear of every capsule in it:
        // what `depth` would find, without it.
        if self.contact.balls[j].clears(now[0], now[1], blade.radius) {
            return false;
        }
        let count = content.bodies[self.characters[j].body].capsules.len();
        let capsules = self.contact.capsules(j, stride, count);
        if depth(now[0], now[1], blade.radius, capsules) <= 0.0 {
            return false;
        }
        let (ci, cj) = (&self.characters[i], &self.characters[j]);
        let away = super::locomotion::flat(ci.position - cj.position).normalize_or(DVec3::X);
        let scale = content.bodies[ci.body]
            .retarget
            .root_scale
            .max(content.bodies[cj.body].retarget.root_scale);
        let push = clearance(now, blade.radius, capsules, away, MOST_PUSH * scale);
        self.push_apart(i, j, away, push);
        self.contact.placed[i] = Placed::Not;
        self.contact.placed[j] = Placed::Not;
        true
    }

    /// Whether `i`'s blade, placed, can lie in `j`'s body, from `j`'s
    /// position alone: over the ground, no capsule of `j` lies farther
    /// from its root joint than its body's extent, whatever its pose.
    fn may_reach(&self, i: usize, j: usize, blade: &Blade, content: &Content) -> bool {
        may_reach(
            self.contact.blades[i],
            blade,
            &self.characters[j],
            &self.placer,
            &self.contact.extents,
            content,
        )
    }

    /// Places character `i` for the pass (its blade and capsules), unless it is placed whole already.
    fn place(&mut self, i: usize, content: &Content, stride: usize) {
        if self.contact.placed[i] == Placed::Body {
            return;
        }
        let scratch = &mut self.contact;
        let mut all = AllSlots {
            blades: &mut scratch.blades,
            capsules: &mut scratch.capsules_of,
            balls: &mut scratch.balls,
            stride,
        };
        place_into(&mut self.placer, &self.characters[i], content, all.of(i));
        self.contact.placed[i] = Placed::Body;
    }

    /// Places the blade of character `i` for the pass (its weapon's, if it
    /// has one), unless it is placed already: forward kinematics down to the
    /// joint that holds it alone ([`Placer::place_held`]), the bits
    /// [`World::place`] gives it. A blade's holder is placed whole only
    /// where a blade may meet its body.
    fn place_blade(&mut self, i: usize, content: &Content) {
        if self.contact.placed[i] != Placed::Not {
            return;
        }
        if let Some(blade) = self.blade_of_holder(i, content) {
            let c = &self.characters[i];
            let rest = self.placer.skeleton(c.body).joints()[blade.joint].rest;
            let (p, w) = self.placer.place_held(c, content, blade.joint);
            self.contact.blades[i] = blade_from(&blade, rest, p, w);
        }
        self.contact.placed[i] = Placed::Blade;
    }

    /// Pushes `i` and `j` apart by `push` over the ground along `away` (from
    /// `j` to `i`), half each.
    fn push_apart(&mut self, i: usize, j: usize, away: DVec3, push: f64) {
        let half = away * (0.5 * push);
        self.characters[i].position += half;
        self.characters[j].position -= half;
    }

    /// Sets striker `i`'s swinging layer back to the moment its blade touches
    /// `j`, found by halving on the blade placed at the layer's own curve;
    /// returns the blade's tip there.
    fn stop_at_touch(
        &mut self,
        i: usize,
        j: usize,
        swing: Swing,
        blade: &Blade,
        rest: DVec3,
        content: &Content,
    ) -> DVec3 {
        let mut capsules = std::mem::take(&mut self.contact.capsules);
        capsules_of(&mut self.placer, &self.characters[j], content, &mut capsules);
        let mut scratch = std::mem::take(&mut self.contact);
        let c = &self.characters[i];
        let track = swing.track(c);
        let mask = &content.uppers[c.kind];
        let step = track.motion.step;
        // Of the tick that brought the layer to `step`, fraction `s`: the
        // steps into its curve; the joints the layer has (the rest are the
        // composed ones); the root offset, from its curve's (`sampled`).
        let steps = |s: f64| f64::from(step) - 1.0 + s;
        let layer_has = |k: usize| !swing.upper || mask[k];
        let root_of = |sampled: DVec3| if swing.upper { c.root_offset } else { sampled };
        // The pose at fraction `s`.
        let pose_at = |s: f64, scratch: &mut Scratch| -> DVec3 {
            let sampled = layers::sample(track, content, c.kind, steps(s), &mut scratch.layer);
            scratch.locals.clear();
            scratch.locals.extend_from_slice(c.composed());
            for (k, l) in scratch.locals.iter_mut().enumerate() {
                if layer_has(k) {
                    *l = scratch.layer[k];
                }
            }
            root_of(sampled)
        };
        // Down to the joint that holds the blade alone (the bits of the
        // whole body's placing for it), from the rotations that placing
        // reads: the composed ones, the swinging layer's sampled over them
        // where it has them (those of `pose_at`, for those joints).
        let retarget = &content.bodies[c.body].retarget;
        scratch.swung.clear();
        scratch.swung.extend(
            self.placer
                .held_joints(c.body, blade.joint)
                .map(|j| retarget.map[j])
                .filter(|&k| layer_has(k)),
        );
        scratch.locals.clear();
        scratch.locals.extend_from_slice(c.composed());
        let place = |s: f64, scratch: &mut Scratch, placer: &mut super::Placer| {
            let sampled = layers::sample_joints(
                track,
                content,
                c.kind,
                steps(s),
                &scratch.swung,
                &mut scratch.locals,
            );
            let (p, w) = placer.place_held_with(c, &scratch.locals, root_of(sampled), content, blade.joint);
            blade_from(blade, rest, p, w)
        };
        let (mut lo, mut hi) = (0.0, 1.0);
        if step == 0 {
            lo = 1.0;
        } else {
            let b = place(0.0, &mut scratch, &mut self.placer);
            if depth(b[0], b[1], blade.radius, &capsules) >= 0.0 {
                hi = 0.0;
            } else {
                for _ in 0..HALVINGS {
                    let mid = 0.5 * (lo + hi);
                    let b = place(mid, &mut scratch, &mut self.placer);
                    if depth(b[0], b[1], blade.radius, &capsules) >= 0.0 {
                        hi = mid;
                    } else {
                        lo = mid;
                    }
                }
            }
        }
        // The last fraction at which the blade was clear (or, touching from
        // the start of the tick, the start).
        let s = if step == 0 { 1.0 } else { lo.min(hi) };
        let root = pose_at(s, &mut scratch);
        let tip = {
            let (p, w) = self
                .placer
                .place_held_with(c, &scratch.locals, root, content, blade.joint);
            blade_from(blade, rest, p, w)[1]
        };
        let c = &mut self.characters[i];
        let track = swing.track_mut(c);
        track.locals.write().clone_from(&scratch.layer);
        if !swing.upper {
            track.root_offset = root;
            c.root_offset = root;
        }
        layers::recompose_over(c, content, swing.upper);
        self.contact = scratch;
        self.contact.capsules = capsules;
        tip
    }

    /// Striker `i`'s blade has met `j` at `point`: blocked, it staggers; landed,
    /// it recovers from where it stopped and `j` takes the blow.
    fn strike_meets(&mut self, i: usize, j: usize, swing: Swing, point: DVec3, content: &Content) {
        // Two whose bout is won touch without a blow: the blade stops.
        let truce = self.bout_won_between(i, j);
        let blocked = !truce && self.blocks(j, i, content);
        let staggers = content.machines[self.characters[i].kind]
            .find(crate::machine::STAGGER)
            .is_some();
        if blocked && staggers {
            self.characters[i].settle_solved();
            layers::interrupt(
                &mut self.characters[i],
                content,
                crate::machine::STAGGER,
                self.smooth,
                &mut self.velocities,
            );
        } else {
            let c = &mut self.characters[i];
            let kind = c.kind;
            let smooth = self.smooth;
            let track = swing.track_mut(c);
            let poses = content.machines[kind].states[track.state].poses.len();
            // The pose after the follow-through: drawn back out of the body.
            let recover = (swing.at + 2).min(poses - 1);
            let from = track.motion.to.clone();
            track.seq = recover;
            layers::at_rest(&mut self.velocities.now, track.locals.len());
            let still = smooth.then_some(&self.velocities.now);
            layers::start(
                track,
                content,
                kind,
                from,
                smooth,
                still,
                &mut self.velocities.end,
            );
        }
        if !truce {
            self.blow(
                i,
                j,
                if blocked { Blow::Blocked } else { Blow::Landed },
                point,
                content,
            );
        }
    }

    /// Whether `j` blocks a blow of `i`: its shield raised (a `block` state
    /// played for [`BLOCK_RAISED`] ticks) and facing `i`.
    pub(super) fn blocks(&self, j: usize, i: usize, content: &Content) -> bool {
        let t = &self.characters[j];
        let states = &content.machines[t.kind].states;
        let raised = |k: &Track| states[k.state].name == "block" && k.ticks >= BLOCK_RAISED;
        let up = raised(&t.base) || t.upper.as_deref().is_some_and(raised);
        let towards = super::locomotion::flat(self.characters[i].position - t.position).normalize_or_zero();
        let facing = DVec3::new(libm::sin(t.heading), 0.0, libm::cos(t.heading));
        up && facing.dot(towards) > 0.2
    }

    /// Whether `i` and `j` fought a bout that is won (and still shown).
    pub(super) fn bout_won_between(&self, i: usize, j: usize) -> bool {
        self.bouts.iter().any(|b| b.won_between(i, j))
    }
}

/// How far over the ground, from where it stands, `c`'s strike meets
/// another's body: its weapon's [`Blade::reach`] (0 for a weapon without a
/// blade), metres.
#[must_use]
pub fn reach(content: &Content, c: &Character) -> f64 {
    content.bodies[c.body].blades[c.weapon].map_or(0.0, |b| b.reach)
}

/// Ticks a `block` state must have played for the shield to stop a blow.
pub const BLOCK_RAISED: u32 = 5;

#[cfg(test)]
mod tests {
    use super::*;

    /// A point (shorter in the tests' worked numbers).
    pub(super) fn v(x: f64, y: f64, z: f64) -> DVec3 {
        DVec3::new(x, y, z)
    }

    #[test]
    fn segments_are_as_far_apart_as_worked_by_hand() {
        // Skew and perpendicular: one along x at the origin, one along z a
        // metre above its middle.
        let d = segment_distance(
            v(0.0, 0.0, 0.0),
            v(1.0, 0.0, 0.0),
            v(0.5, 1.0, -1.0),
            v(0.5, 1.0, 1.0),
        );
        assert!((d - 1.0).abs() < 1e-12, "{d}");
        // Crossing: 0.
        let d = segment_distance(
            v(-1.0, 0.0, 0.0),
            v(1.0, 0.0, 0.0),
            v(0.0, -1.0, 0.0),
            v(0.0, 1.0, 0.0),
        );
        assert!(d.abs() < 1e-12, "{d}");
        // Parallel, side by side 0.3 apart, overlapping halves.
        let d = segment_distance(
            v(0.0, 0.0, 0.0),
            v(2.0, 0.0, 0.0),
            v(1.0, 0.3, 0.0),
            v(3.0, 0.3, 0.0),
        );
        assert!((d - 0.3).abs() < 1e-12, "{d}");
        // End to end along a line: the gap between the ends.
        let d = segment_distance(
            v(0.0, 0.0, 0.0),
            v(1.0, 0.0, 0.0),
            v(1.5, 0.0, 0.0),
            v(2.0, 0.0, 0.0),
        );
        assert!((d - 0.5).abs() < 1e-12, "{d}");
        // A point and a segment: (0, 2, 0) over the middle of x in [-1, 1].
        let p = v(0.0, 2.0, 0.0);
        let d = segment_distance(p, p, v(-1.0, 0.0, 0.0), v(1.0, 0.0, 0.0));
        assert!((d - 2.0).abs() < 1e-12, "{d}");
        let (on_a, on_b) = closest_points(p, p, v(-1.0, 0.0, 0.0), v(1.0, 0.0, 0.0));
        assert_eq!((on_a, on_b), (p, DVec3::ZERO));
    }

    /// A capsule standing on the origin, 2 m tall, 0.2 m round.
    fn post() -> Vec<([DVec3; 2], f64)> {
        vec![([v(0.0, 0.0, 0.0), v(0.0, 2.0, 0.0)], 0.2)]
    }

    /// The first touch by its definition: every capsule measured at every
    /// sample, no ball.
    fn first_touch_by_definition(
        before: [DVec3; 2],
        now: [DVec3; 2],
        radius: f64,
        capsules: &[([DVec3; 2], f64)],
    ) -> Option<f64> {
        first_fraction(|s| {
            depth(
                before[0].lerp(now[0], s),
                before[1].lerp(now[1], s),
                radius,
                capsules,
            ) >= 0.0
        })
    }

    /// A sweep against a body with its ball, and with the capsules its
    /// sweep's ball clears left out, gives what it gives by its
    /// definition: random bodies and sweeps about them, many touching, many
    /// not, many of whose samples the ball clears, many of whose capsules
    /// the sweep's ball clears.
    #[test]
    fn a_sweep_finds_the_same_first_touch_with_the_ball() {
        use rand::{RngExt, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(33);
        let mut point = |spread: f64| {
            v(
                rng.random_range(-spread..spread),
                rng.random_range(-spread..spread),
                rng.random_range(-spread..spread),
            )
        };
        let (mut touched, mut missed, mut cleared, mut left_out) = (0, 0, 0, 0);
        let mut near = Vec::new();
        for round in 0..4_000 {
            let at = point(20.0);
            let count = 1 + round % 11;
            let capsules: Vec<([DVec3; 2], f64)> = (0..count)
                .map(|k| ([at + point(0.8), at + point(0.8)], 0.02 * (1 + k % 9) as f64))
                .collect();
            let ball = Ball::around(&capsules);
            let before = [at + point(2.5), at + point(2.5)];
            let now = [before[0] + point(0.6), before[1] + point(0.6)];
            let radius = 0.01 * (round % 12) as f64;
            let with = touch_in(&ball, &Sweep::new(before, now, radius), &capsules, &mut near);
            let want = first_touch_by_definition(before, now, radius, &capsules).map(f64::to_bits);
            assert_eq!(with.map(f64::to_bits), want, "round {round}");
            assert_eq!(
                first_touch(before, now, radius, &capsules).map(f64::to_bits),
                want,
                "round {round}"
            );
            touched += usize::from(with.is_some());
            missed += usize::from(with.is_none());
            cleared += usize::from(ball.clears(now[0], now[1], radius));
            left_out += count - near.len();
        }
        assert!(
            touched > 500 && missed > 500 && cleared > 500 && left_out > 2_000,
            "{touched} touched, {missed} missed, {cleared} ends cleared, {left_out} capsules left out"
        );
    }

    /// What the strikes pass leaves unplaced, on the bodies of a crowd as
    /// they move: every capsule lies within its body's extent of its root
    /// joint (as [`may_reach`] takes it too), and a sweep whose ball clears
    /// a body's root by that extent touches none of its capsules.
    #[test]
    fn a_body_a_sweep_clears_by_its_extent_is_not_touched() {
        use rand::{RngExt, SeedableRng};
        let content =
            Content::load(&std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets")).unwrap();
        let mut world = World::crowd(&content, 3, 40).unwrap();
        let mut pilot = crate::autopilot::Autopilot::default();
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(34);
        let extents: Vec<f64> = content.bodies.iter().map(extent).collect();
        let (mut capsules, mut cleared, mut close) = (Vec::new(), 0, 0);
        for tick in 0..200 {
            let input = pilot.input(&world, &content);
            world.step(&content, input);
            if tick % 10 != 9 {
                continue;
            }
            for j in 0..world.characters.len() {
                capsules_in_world(&mut world, j, &content, &mut capsules);
                let t = &world.characters[j];
                let (root, most) = (root_in_world(t, &world.placer, &content), extents[t.body]);
                for &([p, q], r) in &capsules {
                    assert!(p.distance(root).max(q.distance(root)) + r <= most + 1e-12);
                }
                for _ in 0..50 {
                    // About a point just past the extent, any way round.
                    let way = v(
                        rng.random_range(-1.0..1.0),
                        rng.random_range(-1.0..1.0),
                        rng.random_range(-1.0..1.0),
                    )
                    .normalize_or(DVec3::X);
                    let centre = root + way * (most + rng.random_range(0.0..0.6));
                    let mut near = || {
                        centre
                            + v(
                                rng.random_range(-0.3..0.3),
                                rng.random_range(-0.3..0.3),
                                rng.random_range(-0.3..0.3),
                            )
                    };
                    let (before, now) = ([near(), near()], [near(), near()]);
                    let radius = rng.random_range(0.0..0.1);
                    let sweep = Sweep::new(before, now, radius).ball;
                    if !sweep.clears(root, root, most) {
                        continue;
                    }
                    cleared += 1;
                    assert_eq!(first_touch_by_definition(before, now, radius, &capsules), None);
                    close += usize::from(!sweep.clears(root, root, most + 0.05));
                }
            }
        }
        assert!(
            cleared > 5_000 && close > 500,
            "{cleared} sweeps cleared, {close} within 5 cm of the bound"
        );
    }

    #[test]
    fn a_sweep_touches_where_the_radii_meet() {
        // A blade along z at 1 m high, 0.05 m round, swept along x from -1 to
        // 1: it touches when its axis is 0.25 m from the post's, at x =
        // -0.25, 3/8 of the way.
        let before = [v(-1.0, 1.0, -0.5), v(-1.0, 1.0, 0.5)];
        let now = [v(1.0, 1.0, -0.5), v(1.0, 1.0, 0.5)];
        let s = first_touch(before, now, 0.05, &post()).expect("it passes through the post");
        assert!((s - 0.375).abs() < 1e-3, "{s}");
        // Moving away, or wholly beside it: no touch.
        assert_eq!(
            first_touch(now, [v(2.0, 1.0, -0.5), v(2.0, 1.0, 0.5)], 0.05, &post()),
            None
        );
        // Already in it: at the start.
        let inside = [v(0.1, 1.0, -0.5), v(0.1, 1.0, 0.5)];
        assert_eq!(first_touch(inside, now, 0.05, &post()), Some(0.0));
        assert!((depth(inside[0], inside[1], 0.05, &post()) - 0.15).abs() < 1e-12);
        let (d, n) = depth_and_normal(inside[0], inside[1], 0.05, &post());
        assert!(
            (d - 0.15).abs() < 1e-12 && (n - DVec3::X).length() < 1e-12,
            "{d} {n}"
        );
    }

    #[test]
    fn the_push_that_clears_a_blade_is_the_least_that_does() {
        // The blade 0.1 m from the post's axis: out at 0.25 m, so 0.15 m more
        // along +x (and the margin).
        let blade = [v(0.1, 1.0, -0.5), v(0.1, 1.0, 0.5)];
        let push = clearance(blade, 0.05, &post(), DVec3::X, 1.0);
        assert!((push - (0.15 + PUSH_MARGIN)).abs() < 1e-3, "{push}");
        // Capped.
        assert_eq!(clearance(blade, 0.05, &post(), DVec3::X, 0.05), 0.05);
    }
}
