//! Motion over the ground: turning toward a target, walking at the stride's speed, patrol corners.
//!
//! Also keeping characters apart.

use std::f64::consts::{PI, TAU};

use glam::{DQuat, DVec3};

use super::terrain::ground_height;
use super::{CLIMB, Character, MissingContent, TICK_HZ};
use crate::content::{Content, TABLE};
use crate::input::TickInput;
use crate::machine::Gait;

/// Character `c` (the player if `player`, driven by its `input`) turns
/// toward `target` and moves at its gait's speed, `speeds` those of walk and
/// run.
pub(super) fn locomote(
    c: &mut Character,
    player: bool,
    target: Option<DVec3>,
    (walk, run): (f64, f64),
    input: TickInput,
    content: &Content,
) {
    let scale = content.bodies[c.body].retarget.root_scale;
    let gait = content.machines[c.kind].states[c.base.state].gait;
    let speed = match gait {
        Gait::None => 0.0,
        Gait::Walk => walk * scale,
        Gait::Run => run * scale,
    };
    let desired = if player {
        let (x, y) = (f64::from(input.move_x) / 127.0, f64::from(input.move_y) / 127.0);
        if x * x + y * y > 0.01 {
            // Forward is away from the camera, which looks along yaw.
            let yaw = f64::from(input.yaw) / 65_536.0 * TAU;
            let (s, co) = (libm::sin(yaw), libm::cos(yaw));
            let dir = DVec3::new(s * y - co * x, 0.0, co * y + s * x);
            Some(libm::atan2(dir.x, dir.z))
        } else {
            // Standing in a bout, the player squares up to the opponent.
            target.map(|t| {
                let d = t - c.position;
                libm::atan2(d.x, d.z)
            })
        }
    } else {
        target.map(|t| {
            let d = t - c.position;
            libm::atan2(d.x, d.z)
        })
    };
    if let Some(h) = desired {
        let diff = wrap_pi(h - c.heading);
        let max = 6.0 / f64::from(TICK_HZ);
        c.face(wrap_pi(c.heading + diff.clamp(-max, max)));
    }
    if speed > 0.0 {
        c.position += DVec3::new(libm::sin(c.heading), 0.0, libm::cos(c.heading)) * speed;
    }
    knock(c);
    let ground = ground_height(c.position.x, c.position.z);
    c.position.y += (ground - c.position.y).clamp(-CLIMB, CLIMB);
    // Patrols turn at their corners.
    if content.machines[c.kind].name == "patrol" {
        let corner = patrol_corner(c.home, c.waypoint);
        if flat(corner - c.position).length() < 0.6 {
            c.waypoint = (c.waypoint + 1) % 4;
        }
    }
}

/// What is left of a push after each tick.
pub const KNOCK_DECAY: f64 = 0.85;
/// Moves a character by its push and lets the push die away.
pub(super) fn knock(c: &mut Character) {
    if c.knock == DVec3::ZERO {
        return;
    }
    c.position += c.knock;
    c.knock *= KNOCK_DECAY;
    if c.knock.length_squared() < 1e-8 {
        c.knock = DVec3::ZERO;
    }
}

/// Ground speed of a cycle, metres per tick at skeleton scale, so the feet do not slide.
///
/// Two steps (each the distance between the ankles in the contact pose) per
/// cycle of four transitions.
pub(super) fn stride_speed(content: &Content, gait: &str) -> Result<f64, MissingContent> {
    let pose = |n: &str| {
        content
            .poses
            .get(n)
            .ok_or_else(|| MissingContent::new(content, format!("skeleton/{n}.pts"), format!("the pose {n}")))
    };
    let contact = pose(&format!("{gait}_contact_l"))?;
    let s = &content.skeleton;
    let mut worlds = vec![DQuat::IDENTITY; s.len()];
    let mut pos = vec![DVec3::ZERO; s.len()];
    engine::pose::joint_positions(s, &contact.locals, contact.root_offset, &mut worlds, &mut pos);
    let ankle = |n: &str| {
        s.find(n).map(|j| pos[j]).ok_or_else(|| {
            MissingContent::new(
                content,
                format!("skeleton/{}.pts", content.table.rest),
                format!("the joint {n}"),
            )
        })
    };
    let step = (ankle("lshin")?.z - ankle("rshin")?.z).abs();
    let cycle = [
        (format!("{gait}_contact_l"), format!("{gait}_pass_l")),
        (format!("{gait}_pass_l"), format!("{gait}_contact_r")),
        (format!("{gait}_contact_r"), format!("{gait}_pass_r")),
        (format!("{gait}_pass_r"), format!("{gait}_contact_l")),
    ];
    let mut ticks = 0;
    for (a, b) in &cycle {
        let row = content
            .table
            .index(a, b)
            .ok_or_else(|| MissingContent::new(content, TABLE, format!("a row {a} -> {b}")))?;
        ticks += content.table.rows[row].ticks.get();
    }
    Ok(2.0 * step / f64::from(ticks))
}

/// Corner `k` (of four) of the square a patrol walks around `home`.
pub(super) fn patrol_corner(home: DVec3, k: u32) -> DVec3 {
    let offsets = [(-3.0, -3.0), (3.0, -3.0), (3.0, 3.0), (-3.0, 3.0)];
    let (x, z) = offsets[(k % 4) as usize];
    home + DVec3::new(x, 0.0, z)
}

/// `v` over the ground (its y dropped).
pub(super) fn flat(v: DVec3) -> DVec3 {
    DVec3::new(v.x, 0.0, v.z)
}

fn wrap_pi(a: f64) -> f64 {
    (a + PI).rem_euclid(TAU) - PI
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn angles_wrap_into_one_turn_around_zero() {
        assert_eq!(wrap_pi(0.0), 0.0);
        assert!((wrap_pi(3.0 * PI / 2.0) + PI / 2.0).abs() < 1e-12);
        assert!((wrap_pi(-3.0 * PI / 2.0) - PI / 2.0).abs() < 1e-12);
        for k in -20..=20 {
            let a = wrap_pi(f64::from(k) * 0.7);
            assert!((-PI..PI).contains(&a), "{a}");
        }
    }

    #[test]
    fn patrols_walk_a_square_of_six_metres_around_home() {
        let home = DVec3::new(1.0, 0.0, 2.0);
        let corners: Vec<DVec3> = (0..5).map(|k| patrol_corner(home, k)).collect();
        assert_eq!(corners[0], corners[4]);
        for w in corners.windows(2) {
            assert!(((w[1] - w[0]).length() - 6.0).abs() < 1e-12);
        }
        let centre = corners[..4].iter().copied().sum::<DVec3>() / 4.0;
        assert!((centre - home).length() < 1e-12);
    }

    #[test]
    fn the_walk_is_slower_than_the_run_and_both_move() {
        let content =
            Content::load(&std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets")).unwrap();
        let (walk, run) = (
            stride_speed(&content, "walk").unwrap(),
            stride_speed(&content, "run").unwrap(),
        );
        assert!(0.0 < walk && walk < run, "walk {walk}, run {run} m/tick");
        // Metres per second at 60 Hz, for a biped of about 1.8 m.
        assert!((0.5..3.0).contains(&(walk * f64::from(TICK_HZ))), "{walk}");
        assert!(stride_speed(&content, "crawl").is_err());
    }
}
