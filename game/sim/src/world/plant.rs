//! Planted feet (D10): each foot on the ground is held where it landed, the leg solved to it.
//!
//! This runs after the layers have composed a character's pose; the leg is
//! solved analytically ([`engine::ik::solve_two_bone`], the two legs at once:
//! [`engine::ik::solve_two_bone_pair`]).
//!
//! Each foot has two contact points, the ankle (heel) and the toe, with a
//! lock each. A point *engages* when its animated position comes within
//! [`ENTER`] of its rest height above the ground while moving slowly over
//! it, or, while the body stands, against the body ([`SPEED`] a tick), and
//! is then held on the ground at its rest height, where the foot is drawn;
//! a point engaging while the other holds is placed at the foot's exact
//! length from it. It is *released* when the animation lifts it past
//! [`EXIT`] (the heel past [`HEEL_OFF`] while the toe holds: the foot then
//! turns about the toe). A held foot *steps* instead (both locks let go,
//! the ankle carried over [`STEP_TICKS`] on an arc [`STEP_LIFT`] high to
//! where the animation has it) when the animation drags it faster than
//! [`FAST`], when the animated ankle is [`STRETCH`] from where the locks
//! hold it, when holding it would lower the hip more than [`MAX_DROP`], or
//! when the body has turned [`MAX_TURN`] from it; one foot steps at a time.
//! A lock's weight steps from 0 to 1 over [`IN_TICKS`] and back over
//! [`OUT_TICKS`]; its horizontal part leads going in and lags coming out,
//! so a point at the ground does not slide while it blends. The hip lowers
//! when a held point is out of the leg's reach (at once, rising back
//! [`RISE`] a tick). Thresholds scale with the body (its root scale), but
//! for [`CLEAR`]. Nothing sinks: a held ankle or toe never goes below its
//! rest height above the ground under it, a free one never below [`CLEAR`]
//! above it.
//!
//! The pass runs last in the tick, on the body's own skeleton (D6), and
//! writes the solved thigh, shin and foot rotations back into the
//! character's local rotations (by the skeleton joints that drive them), so
//! the state hash, the trace and the renderer all see the planted feet.
//! Every number is f64 with the same bits on every machine. It allocates
//! nothing, and walks forward kinematics down the legs alone.

use engine::ik::solve_two_bone_pair;
use engine::pair::{DQuatLanes, DVec3Lanes, Pair};
use engine::rotation::arc_pair;
use engine::{JointId, Skeleton};
use glam::{DQuat, DVec3};

use super::terrain::{flat_near, ground_height};
use super::{Character, Foot, Lock};
use crate::body::Leg;
use crate::content::Content;
use crate::machine::Gait;

/// A point engages within this height above its rest height (metres at
/// the skeleton's scale).
pub const ENTER: f64 = 0.02;
/// ... and moving at most this far over the ground in a tick.
pub const SPEED: f64 = 0.012;
/// A held point is released when the animation lifts it past this height.
pub const EXIT: f64 = 0.025;
/// A held foot steps when the animation moves it this fast over the ground (metres a tick).
///
/// A foot the animation drags is not standing.
pub const FAST: f64 = 0.04;
/// A held heel is released past this height when the toe holds (heel-off).
pub const HEEL_OFF: f64 = 0.008;
/// A held foot steps once its animated ankle is this far from where the locks hold it.
///
/// Say, after a shuffle or a push. It also steps when holding it would lower
/// the hip more than [`MAX_DROP`], when the animation drags it faster than
/// [`FAST`], or when the body has turned [`MAX_TURN`] from the held foot: it is
/// let go and steps to where the animation has it.
pub const STRETCH: f64 = 0.25;
/// The most a held foot may lower the hip before it steps instead.
pub const MAX_DROP: f64 = 0.05;
/// The most the body may turn from a held foot before it steps (radians).
pub const MAX_TURN: f64 = 0.6;
/// `libm::cos(MAX_TURN)`, to the bit (a test holds it to that).
const COS_MAX_TURN: f64 = 0.825_335_614_909_678_3;
/// Ticks a step takes.
pub const STEP_TICKS: u32 = 8;
/// How high a step lifts the ankle at its middle.
pub const STEP_LIFT: f64 = 0.05;
/// How far from a foot point the ground may hold it up (a sole's
/// overhang over a step's edge), metres.
pub const SUPPORT: f64 = 0.04;
/// How far above its rest height a free ankle or toe is kept, metres whatever the body.
///
/// What "off the ground" means does not scale.
pub const CLEAR: f64 = 0.01;
/// Ticks for a lock to blend in.
pub const IN_TICKS: f64 = 3.0;
/// Ticks for a lock to blend out.
pub const OUT_TICKS: f64 = 4.0;
/// How fast a lowered hip rises back, metres a tick at the skeleton's scale.
pub const RISE: f64 = 0.004;
/// The share of the leg's full length a held point may need: a straight
/// knee is never asked for.
const REACH: f64 = 0.999;

impl Lock {
    /// Steps the weight toward `held`.
    fn step(&mut self) {
        self.weight = if self.held {
            (self.weight + 1.0 / IN_TICKS).min(1.0)
        } else {
            (self.weight - 1.0 / OUT_TICKS).max(0.0)
        };
    }

    /// The vertical and horizontal blend factors; the horizontal leads (full at half the weight).
    ///
    /// So a point locks in place before it is pulled down, and stays in place
    /// until it has been lifted.
    fn factors(&self) -> (f64, f64) {
        (smoothstep(self.weight), smoothstep((2.0 * self.weight).min(1.0)))
    }

    /// `free` pulled toward the held point.
    fn pull(&self, free: DVec3) -> DVec3 {
        if self.weight <= 0.0 {
            return free;
        }
        let (v, h) = self.factors();
        DVec3::new(
            free.x + (self.point.x - free.x) * h,
            free.y + (self.point.y - free.y) * v,
            free.z + (self.point.z - free.z) * h,
        )
    }
}

fn smoothstep(t: f64) -> f64 {
    t * t * (3.0 - 2.0 * t)
}

fn horizontal(v: DVec3) -> f64 {
    (v.x * v.x + v.z * v.z).sqrt()
}

/// `from` + a point at `length` from it toward `toward` horizontally, at height `y`.
///
/// On the sphere of that radius; straight above or below when the heights
/// differ by more.
fn at_length(from: DVec3, toward: DVec3, length: f64, y: f64, fallback: DVec3) -> DVec3 {
    let d = DVec3::new(toward.x - from.x, 0.0, toward.z - from.z)
        .try_normalize()
        .unwrap_or(fallback);
    let dy = (y - from.y).clamp(-length, length);
    from + d * (length * length - dy * dy).max(0.0).sqrt() + DVec3::Y * dy
}

/// Where the ankle goes with the foot's locks.
///
/// Where the animation has it (`ankle`, `toe`), or while the toe holds, where
/// the animated foot puts it from the held toe, then pulled toward the held
/// heel.
#[inline(always)]
fn held_ankle(foot: &Foot, ankle: DVec3, toe: DVec3, len: f64, forward: DVec3) -> DVec3 {
    let mut free = ankle;
    if foot.toe.weight > 0.0 {
        // The heel turns about the held toe, as near the animated ankle as
        // the foot's length allows.
        let dir = (ankle - foot.toe.point)
            .try_normalize()
            .or_else(|| (ankle - toe).try_normalize())
            .unwrap_or(-forward);
        let pivot = foot.toe.point + dir * len;
        free += (pivot - free) * smoothstep(foot.toe.weight);
    }
    let pulled = foot.ankle.pull(free);
    if foot.toe.weight <= 0.0 {
        return pulled;
    }
    // Between the pivot and the held heel, stay at the foot's length from
    // the held toe, so the toe does not move while the heel comes down.
    let Some(dir) = (pulled - foot.toe.point).try_normalize() else {
        return pulled;
    };
    pulled + (foot.toe.point + dir * len - pulled) * smoothstep(foot.toe.weight)
}

/// The lowest a joint may go: its rest height above ground when held, [`CLEAR`] above when free.
///
/// In between while its lock blends; a swinging foot never skims the ground.
fn floor(lock: &Lock, ground: f64, rest: f64) -> f64 {
    ground + rest + CLEAR * (1.0 - lock.factors().0)
}

/// How far the hip at `hip` must come down for `target` to lie within `reach` of it.
///
/// 0 when it does; as far as lowering can help when the target is too far to
/// the side.
fn drop_for(hip: DVec3, target: DVec3, reach: f64) -> f64 {
    let (dx, dy) = (horizontal(target - hip), hip.y - target.y);
    if (target - hip).length() <= reach || dx >= reach {
        return 0.0;
    }
    (dy - (reach * reach - dx * dx).sqrt()).max(0.0)
}

/// Whether the body's `forward` has turned more than [`MAX_TURN`] from the held foot's heading.
///
/// The heading is the line from held heel to held toe, over the ground; false
/// unless both hold.
fn turned(foot: &Foot, forward: DVec3) -> bool {
    if foot.ankle.weight <= 0.0 || foot.toe.weight <= 0.0 {
        return false;
    }
    let d = foot.toe.point - foot.ankle.point;
    let (held, facing) = (DVec3::new(d.x, 0.0, d.z), DVec3::new(forward.x, 0.0, forward.z));
    let n = (held.length_squared() * facing.length_squared()).sqrt();
    n > 0.0 && held.dot(facing) < n * COS_MAX_TURN
}

/// The toe at the foot's length from `ankle`, as near `target` as that
/// allows, but never below `floor`.
fn place_toe(ankle: DVec3, target: DVec3, len: f64, floor: f64, forward: DVec3) -> DVec3 {
    let toe = ankle + (target - ankle).try_normalize().unwrap_or(forward) * len;
    if toe.y >= floor {
        toe
    } else {
        at_length(ankle, target, len, floor, forward)
    }
}

/// The height a foot point at `p` stands on: the highest ground within [`SUPPORT`] of it.
///
/// So a sole over a step's edge stands on the step rather than flipping between
/// the two heights.
fn support(p: DVec3) -> f64 {
    // Most of a crowd stands away from every piece: one test, the same 0.
    if flat_near(p.x, p.z, SUPPORT) {
        return 0.0;
    }
    sampled_support(p)
}

/// [`support`] by its definition: the highest of the ground's heights at
/// `p` and [`SUPPORT`] from it along x and z.
fn sampled_support(p: DVec3) -> f64 {
    [
        (0.0, 0.0),
        (SUPPORT, 0.0),
        (-SUPPORT, 0.0),
        (0.0, SUPPORT),
        (0.0, -SUPPORT),
    ]
    .iter()
    .map(|(dx, dz)| ground_height(p.x + dx, p.z + dz))
    .fold(f64::MIN, f64::max)
}

/// A point at `length` from `from` toward `toward`, standing `rest` above the ground under it.
///
/// Placed once, then again against the ground it ended over: a step's edge may
/// lie between.
fn on_ground(from: DVec3, toward: DVec3, length: f64, rest: f64, fallback: DVec3) -> DVec3 {
    let first = at_length(from, toward, length, support(toward) + rest, fallback);
    at_length(from, toward, length, support(first) + rest, fallback)
}

/// Holds `c`'s planted feet and solves its legs (see the module's doc).
pub(super) fn plant(c: &mut Character, content: &Content) {
    let def = &content.bodies[c.body];
    let Some(legs) = &def.legs else {
        return;
    };
    let own = &def.own;
    let scale = def.retarget.root_scale;
    let root_offset = def.retarget.root_offset(c.root_offset);
    let turn = c.turn();
    let forward = turn * DVec3::Z;
    let position = c.position;
    let standing = content.machines[c.kind].states[c.base.state].gait == Gait::None;
    // Per leg (a lane each): the animated hip, knee, ankle and toe, their
    // world rotations; and the ankle's target, the hip's drop.
    let (rotations, chain) = leg_kinematics(legs, own, c.composed(), root_offset, turn, position);
    // The legs one after the other, each from its lane's hip, ankle and
    // toe (one foot steps at a time: the left sees whether the right
    // stepped at the last tick, the right whether the left steps now).
    let pass = Pass {
        scale,
        forward,
        position,
        standing,
    };
    let points = |k: usize| [chain[0].lane(k), chain[2].lane(k), chain[3].lane(k)];
    let (left, left_drop) = one_leg(0, &mut c.feet, &legs[0], points(0), pass);
    let (right, right_drop) = one_leg(1, &mut c.feet, &legs[1], points(1), pass);
    let targets = [left, right];
    let need = 0.0f64.max(left_drop).max(right_drop);
    c.hip_drop = if need >= c.hip_drop {
        need
    } else {
        need.max(c.hip_drop - RISE * scale)
    };
    c.root_offset.y -= c.hip_drop / scale;
    // The two legs in the two lanes of each quaternion and vector
    // (`engine::pair`: the bits of one leg at a time), but for the toe's
    // placing, which branches.
    let down = DVec3Lanes::splat(DVec3::Y * c.hip_drop);
    let ik = solve_two_bone_pair(
        chain[0] - down,
        chain[1] - down,
        chain[2] - down,
        DVec3Lanes::lanes(targets),
        forward,
    );
    let w = |j: usize| DQuatLanes::splat(turn) * rotations[j];
    let (upper, lower) = (
        DQuatLanes::lanes([ik[0].upper, ik[1].upper]),
        DQuatLanes::lanes([ik[0].lower, ik[1].lower]),
    );
    let thigh = (upper * w(1)).normalize();
    let shin = (lower * w(2)).normalize();
    let carried = (lower * w(3)).normalize();
    let bone = carried.rotate(DVec3Lanes::lanes([
        own.bone(legs[0].joints[3]),
        own.bone(legs[1].joints[3]),
    ]));
    let place = |k: usize| {
        let (leg, end, bone) = (&legs[k], ik[k].end, bone.lane(k));
        let wanted = c.feet[k].toe.pull(end + bone);
        let lowest = |at: DVec3| floor(&c.feet[k].toe, support(at), leg.rest[1]);
        let under = lowest(wanted);
        let first = place_toe(end, wanted, leg.lengths[2], under, forward);
        // Placed, the toe may stand over higher ground (a ramp, a step's
        // riser): placed again against the higher of the two floors, so a
        // toe over a riser's edge does not flip between them.
        let higher = under.max(lowest(first));
        if first.y < higher {
            place_toe(
                end,
                DVec3::new(first.x, higher, first.z),
                leg.lengths[2],
                higher,
                forward,
            )
        } else {
            first
        }
    };
    let toe = [place(0), place(1)];
    let end = DVec3Lanes::lanes([ik[0].end, ik[1].end]);
    let sole = (arc_pair(bone, DVec3Lanes::lanes(toe) - end) * carried).normalize();
    let solved = [
        (w(0).conjugate() * thigh).normalize(),
        (thigh.conjugate() * shin).normalize(),
        (shin.conjugate() * sole).normalize(),
    ];
    let [l, r] = legs.each_ref().map(|leg| leg.driven);
    c.solved = Some([
        (l[0], solved[0].lane(0)),
        (l[1], solved[1].lane(0)),
        (l[2], solved[2].lane(0)),
        (r[0], solved[0].lane(1)),
        (r[1], solved[1].lane(1)),
        (r[2], solved[2].lane(1)),
    ]);
}

/// What the feet pass knows of the character for each leg.
#[derive(Clone, Copy)]
struct Pass {
    /// The body's root scale.
    scale: f64,
    /// The body's facing.
    forward: DVec3,
    /// The character's position.
    position: DVec3,
    /// Whether its body stands (no gait).
    standing: bool,
}

/// Leg `k`'s locks stepped, from its animated `[hip, ankle, toe]`.
///
/// Gives its ankle's target, and how far the hip must come down for it to be in
/// reach. Inlined into each of its two calls, so each leg's code is its own (no
/// leg's data picked out by an index).
#[inline(always)]
fn one_leg(
    k: usize,
    feet: &mut [Foot; 2],
    leg: &Leg,
    [hip, ankle, toe]: [DVec3; 3],
    pass: Pass,
) -> (DVec3, f64) {
    let Pass {
        scale,
        forward,
        position,
        standing,
    } = pass;
    // The other foot's step as it stands (its leg not yet stepped this
    // tick, or already): this leg may not step while it does.
    let other_steps = feet[1 - k].step > 0;
    let foot = &mut feet[k];
    let ground = [support(ankle), support(toe)];
    let above = [ankle.y - ground[0] - leg.rest[0], toe.y - ground[1] - leg.rest[1]];
    // A point is slow over the ground, or, while the body stands (no
    // gait), slow against it: a foot standing still while the body is
    // pushed. (A swinging foot passes the body's speed mid-swing.)
    let speed = if foot.seen {
        let moved = if standing {
            position - foot.last_body
        } else {
            DVec3::ZERO
        };
        let slow = |now: DVec3, was: DVec3| horizontal(now - was).min(horizontal(now - was - moved));
        [slow(ankle, foot.last[0]), slow(toe, foot.last[1])]
    } else {
        [0.0; 2]
    };
    foot.last = [ankle, toe];
    foot.last_body = position;
    foot.seen = true;
    let len = leg.lengths[2];
    if foot.step == 0 {
        // The toe first: a heel that lifts while the toe holds turns about it.
        let toe_enters = above[1] <= ENTER * scale && speed[1] <= SPEED * scale;
        if !foot.toe.held && toe_enters {
            // A lock still blending out is taken up where it holds.
            if foot.toe.weight <= 0.0 {
                // At the foot's length from the heel, where the foot
                // is drawn (not where the animation sinks the toe).
                let heel = if foot.ankle.weight > 0.0 {
                    foot.ankle.point
                } else {
                    ankle
                };
                foot.toe.point = on_ground(heel, toe, len, leg.rest[1], forward);
            }
            foot.toe.held = true;
        } else if foot.toe.held && (above[1] > EXIT * scale) {
            foot.toe.held = false;
        }
        let heel_exit = if foot.toe.held { HEEL_OFF } else { EXIT };
        let ankle_enters = above[0] <= ENTER * scale && speed[0] <= SPEED * scale;
        if !foot.ankle.held && ankle_enters && !(foot.toe.held && above[0] > HEEL_OFF * scale) {
            if foot.ankle.weight <= 0.0 {
                // From the held toe (engaged this tick too) at the foot's length.
                foot.ankle.point = if foot.toe.held || foot.toe.weight > 0.0 {
                    on_ground(foot.toe.point, ankle, len, leg.rest[0], -forward)
                } else {
                    DVec3::new(ankle.x, ground[0] + leg.rest[0], ankle.z)
                };
            }
            foot.ankle.held = true;
        } else if foot.ankle.held && (above[0] > heel_exit * scale) {
            foot.ankle.held = false;
        }
        foot.toe.step();
        foot.ankle.step();
    }
    let reach = REACH * (leg.lengths[0] + leg.lengths[1]);
    // Where the locks hold the ankle (found once: the target when the
    // foot does not step).
    let mut held_at = None;
    if foot.step == 0 && !other_steps && (foot.ankle.held || foot.toe.held) {
        let held = *held_at.insert(held_ankle(foot, ankle, toe, len, forward));
        let dragged =
            (foot.ankle.held && speed[0] > FAST * scale) || (foot.toe.held && speed[1] > FAST * scale);
        let strays = dragged
            || horizontal(held - ankle) > STRETCH * scale
            || drop_for(hip, held, reach) > MAX_DROP * scale
            || turned(foot, forward);
        if strays {
            // Step from where the foot stands to where the animation has it.
            foot.step_from = held;
            foot.ankle = Lock::default();
            foot.toe = Lock::default();
            foot.step = 1;
        }
    }
    let mut target = if foot.step > 0 {
        let t = f64::from(foot.step) / f64::from(STEP_TICKS);
        let lift = DVec3::Y * (4.0 * t * (1.0 - t) * STEP_LIFT * scale);
        foot.step = if foot.step >= STEP_TICKS { 0 } else { foot.step + 1 };
        foot.step_from + (ankle - foot.step_from) * smoothstep(t) + lift
    } else {
        held_at.unwrap_or_else(|| held_ankle(foot, ankle, toe, len, forward))
    };
    target.y = target.y.max(floor(&foot.ankle, support(target), leg.rest[0]));
    (target, drop_for(hip, target, reach))
}

/// Forward kinematics of the legs, from the rotations `locals` of the body's own skeleton `own`.
///
/// Per leg (a lane each): the world rotations in body space of hip, knee, ankle
/// and toe, and their world positions (the body at `position`, turned by
/// `turn`, root offset `root_offset`). The legs share the lanes where their
/// chains from the root are of one length, as a biped's are; else each is
/// walked alone, in both lanes.
#[inline(always)]
fn leg_kinematics(
    legs: &[Leg; 2],
    own: &Skeleton,
    locals: &[DQuat],
    root_offset: DVec3,
    turn: DQuat,
    position: DVec3,
) -> ([DQuatLanes<Pair>; 4], [DVec3Lanes<Pair>; 4]) {
    if legs[0].chain.len() == legs[1].chain.len() {
        return walk([&legs[0], &legs[1]], own, locals, root_offset, turn, position);
    }
    let one = |leg| walk([leg, leg], own, locals, root_offset, turn, position);
    let (left, right) = (one(&legs[0]), one(&legs[1]));
    (
        std::array::from_fn(|m| DQuatLanes::lanes([left.0[m].lane(0), right.0[m].lane(1)])),
        std::array::from_fn(|m| DVec3Lanes::lanes([left.1[m].lane(0), right.1[m].lane(1)])),
    )
}

/// [`leg_kinematics`] down two chains of one length, a lane each.
#[inline(always)]
fn walk(
    legs: [&Leg; 2],
    own: &Skeleton,
    locals: &[DQuat],
    root_offset: DVec3,
    turn: DQuat,
    position: DVec3,
) -> ([DQuatLanes<Pair>; 4], [DVec3Lanes<Pair>; 4]) {
    let [a, b] = legs;
    let rotation = |da: JointId, db: JointId| DQuatLanes::lanes([locals[da], locals[db]]);
    let bone = |ja: JointId, jb: JointId| DVec3Lanes::lanes([own.bone(ja), own.bone(jb)]);
    // The chain starts at the root (the joint without a parent).
    let ((ja, da), (jb, db)) = (a.chain[0], b.chain[0]);
    let mut w = rotation(da, db);
    let rest = |j: JointId| own.joints()[j].rest + root_offset;
    let mut at = DVec3Lanes::lanes([rest(ja), rest(jb)]);
    for m in 1..a.chain.len() {
        let ((ja, da), (jb, db)) = (a.chain[m], b.chain[m]);
        w = w * rotation(da, db);
        at = at + w.rotate(bone(ja, jb));
    }
    let (turn, position) = (DQuatLanes::splat(turn), DVec3Lanes::splat(position));
    let mut rotations = [w; 4];
    let mut positions = [turn.rotate(at) + position; 4];
    for m in 1..4 {
        w = w * rotation(a.driven[m - 1], b.driven[m - 1]);
        at = at + w.rotate(bone(a.joints[m], b.joints[m]));
        rotations[m] = w;
        positions[m] = turn.rotate(at) + position;
    }
    (rotations, positions)
}

/// Asks the cache for what [`plant`] reads first of `c`; changes nothing.
///
/// Called while the pass solves the character before it: its feet, and its
/// composed rotations of the root and of each leg's first and last driven
/// joints (a leg's joints are neighbours in most skeletons, so these lines hold
/// the rest).
pub(super) fn prefetch(c: &Character, content: &Content) {
    let Some(legs) = &content.bodies[c.body].legs else {
        return;
    };
    engine::cache::prefetch(&c.feet);
    let composed = c.composed();
    let root = legs[0].chain.first().map(|&(_, d)| d);
    let ends = legs.iter().flat_map(|leg| [leg.driven[0], leg.driven[2]]);
    for j in root.into_iter().chain(ends) {
        if let Some(q) = composed.get(j) {
            engine::cache::prefetch(q);
        }
    }
}

/// Lets go of every lock of `c` (the pass is switched off): its next pass
/// starts afresh.
pub(super) fn release(c: &mut Character) {
    c.solved = None;
    c.feet = [Foot::default(); 2];
    c.hip_drop = 0.0;
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_lock_blends_its_horizontal_part_first() {
        let mut l = Lock {
            point: DVec3::new(1.0, 0.0, 0.0),
            weight: 0.0,
            held: true,
        };
        let free = DVec3::new(0.0, 0.3, 0.0);
        assert_eq!(l.pull(free), free);
        l.step();
        let p = l.pull(free);
        // A third in: the horizontal factor smoothstep(2/3), the vertical one smoothstep(1/3).
        assert!((p.x - smoothstep(2.0 / 3.0)).abs() < 1e-12);
        assert!((p.y - 0.3 * (1.0 - smoothstep(1.0 / 3.0))).abs() < 1e-12);
        l.step();
        l.step();
        assert_eq!(l.pull(free), l.point);
        // Going out, it stays in place until lifted halfway.
        l.held = false;
        l.step();
        l.step();
        let p = l.pull(free);
        assert_eq!((p.x, p.z), (1.0, 0.0));
        assert!(p.y > 0.1);
    }

    #[test]
    fn every_body_has_its_legs_but_one_without_a_hip_height() {
        let content =
            Content::load(&std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets")).unwrap();
        for b in &content.bodies {
            let legs = b.legs.as_ref().expect("the biped's legs");
            for leg in legs {
                assert_eq!(
                    leg.chain.first().map(|c| b.own.parent(c.0)),
                    Some(None),
                    "from the root"
                );
                assert!(leg.lengths.iter().all(|&l| l > 0.0));
            }
            assert!(Leg::of(&b.own, &b.retarget.map, 0.0).is_none());
            assert!(Leg::of(&b.own, &b.retarget.map, f64::NAN).is_none());
        }
    }

    /// `support`'s one test away from the pieces gives the bits of its five samples.
    ///
    /// At points about every edge of the pieces' bounds, just inside and
    /// outside the millimetre `flat_near` keeps, and at NaN and the infinities.
    #[test]
    fn support_s_shortcut_gives_the_five_samples_bits() {
        let mut points = vec![
            DVec3::NAN,
            DVec3::new(f64::INFINITY, 0.0, 11.0),
            DVec3::new(f64::NEG_INFINITY, 0.0, 11.0),
            DVec3::new(0.0, 0.0, f64::INFINITY),
        ];
        // The bounds: x from -2.4 to 1.4, z from 10 to 12; points off each
        // edge by these.
        let offsets = [
            -0.05, -0.041, -0.0405, -0.04, -0.0399, 0.0, 0.0399, 0.04, 0.0405, 0.041, 0.05,
        ];
        for edge in [-2.4, 1.4] {
            for d in offsets {
                points.push(DVec3::new(edge + d, 0.0, 11.0));
            }
        }
        for edge in [10.0, 12.0] {
            for d in offsets {
                points.push(DVec3::new(0.0, 0.0, edge + d));
                points.push(DVec3::new(1.42, 0.0, edge + d));
            }
        }
        let mut shortcuts = 0;
        for p in points {
            shortcuts += usize::from(flat_near(p.x, p.z, SUPPORT));
            assert_eq!(support(p).to_bits(), sampled_support(p).to_bits(), "at {p}");
        }
        // NaN, the three infinities, and the six points 5 cm off an edge.
        assert_eq!(shortcuts, 10, "the shortcut was taken {shortcuts} times");
    }

    #[test]
    fn the_turn_limit_s_cosine_is_libm_s() {
        assert_eq!(COS_MAX_TURN.to_bits(), libm::cos(MAX_TURN).to_bits());
    }

    /// The legs' forward kinematics a leg at a time, with glam's operators.
    ///
    /// The oracle of [`leg_kinematics`].
    fn one_leg_at_a_time(
        legs: &[Leg; 2],
        own: &Skeleton,
        locals: &[DQuat],
        root_offset: DVec3,
        turn: DQuat,
        position: DVec3,
    ) -> [([DQuat; 4], [DVec3; 4]); 2] {
        legs.each_ref().map(|leg| {
            let (mut w, mut at) = (DQuat::IDENTITY, DVec3::ZERO);
            for &(j, driver) in &leg.chain {
                (w, at) = match own.parent(j) {
                    None => (locals[driver], own.joints()[j].rest + root_offset),
                    Some(_) => {
                        let w = w * locals[driver];
                        (w, at + w * own.bone(j))
                    }
                };
            }
            let (mut rotations, mut points) = ([w; 4], [at; 4]);
            for (m, &driver) in leg.driven.iter().enumerate() {
                w *= locals[driver];
                at += w * own.bone(leg.joints[m + 1]);
                (rotations[m + 1], points[m + 1]) = (w, at);
            }
            (rotations, points.map(|p| turn * p + position))
        })
    }

    /// The legs walked in lanes have the bits of a leg at a time.
    ///
    /// For every body of a crowd in motion, and for legs whose chains from the
    /// root differ in length (each then walked alone).
    #[test]
    fn the_legs_walked_in_lanes_have_the_bits_of_one_at_a_time() {
        let content =
            Content::load(&std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets")).unwrap();
        let mut world = crate::World::crowd(&content, 3, 24).unwrap();
        let bits = |q: DQuat, p: DVec3| {
            let [x, y, z, w] = q.to_array();
            [x, y, z, w, p.x, p.y, p.z].map(f64::to_bits)
        };
        let (mut walked, mut uneven) = (0, 0);
        for _ in 0..40 {
            world.step(&content, crate::input::TickInput::default());
            for c in &world.characters {
                let def = &content.bodies[c.body];
                let legs = def.legs.as_ref().unwrap();
                let mut longer = legs.clone();
                // The right leg's chain walks its pelvis twice: one longer.
                longer[1].chain.push(*longer[1].chain.last().unwrap());
                for legs in [legs, &longer] {
                    uneven += usize::from(legs[0].chain.len() != legs[1].chain.len());
                    let root_offset = def.retarget.root_offset(c.root_offset);
                    let turn = DQuat::from_rotation_y(c.heading);
                    let (rotations, points) =
                        leg_kinematics(legs, &def.own, c.composed(), root_offset, turn, c.position);
                    let oracle =
                        one_leg_at_a_time(legs, &def.own, c.composed(), root_offset, turn, c.position);
                    for (k, (r, p)) in oracle.iter().enumerate() {
                        for m in 0..4 {
                            let lanes = bits(rotations[m].lane(k), points[m].lane(k));
                            assert_eq!(lanes, bits(r[m], p[m]), "{}: leg {k}, joint {m}", c.name);
                        }
                    }
                    walked += 1;
                }
            }
        }
        assert_eq!((walked, uneven), (40 * 24 * 2, 40 * 24));
    }

    #[test]
    fn a_point_placed_from_another_is_at_the_foot_length() {
        let heel = DVec3::new(0.0, 0.09, 0.0);
        let toe = at_length(heel, DVec3::new(0.5, 0.5, 0.5), 0.17, 0.03, DVec3::Z);
        assert!(((toe - heel).length() - 0.17).abs() < 1e-12);
        assert!((toe.y - 0.03).abs() < 1e-12);
        assert!((toe.x - toe.z).abs() < 1e-12 && toe.x > 0.0);
        // Heights farther apart than the foot: straight below.
        let toe = at_length(heel, DVec3::X, 0.05, -1.0, DVec3::Z);
        assert!((toe - DVec3::new(0.0, 0.04, 0.0)).length() < 1e-12);
    }
}
