//! The player's camera: an orbit about the player in yaw, pitch and distance.
//!
//! Yaw is the simulation's input, since "forward" is where the camera looks;
//! pitch and distance are presentation only (they change no tick). Limits keep
//! it above the ground and the terrain, inside the arena's fence and in front
//! of its pillars (the camera moves in rather than look through one), and out
//! of the player's head; stick rates are applied per frame, so nothing lags
//! behind the hand.

use engine::render::Camera;
use glam::Vec3;

/// The pitch at start, radians above the horizon (the eye 0.55 of the way
/// up for each metre back).
pub const START_PITCH: f32 = 0.503;
/// The distance at start, metres from the player's feet.
///
/// Near enough that the knight stands a quarter of the screen's height (the
/// view of the first frame; the wheel takes it back out).
pub const START_DISTANCE: f32 = 6.4;
/// The lowest and highest pitch, radians: from 9 degrees over the horizon
/// (no lower: the view would run along the ground) to 57 (no higher: the
/// fight is seen from the side, not from the sky).
pub const PITCH: (f32, f32) = (0.15, 1.0);
/// The nearest and farthest distance, metres: over the shoulder to the
/// whole arena.
pub const DISTANCE: (f32, f32) = (2.5, 14.0);
/// How much nearer a zoom step takes the camera (a wheel's click).
pub const ZOOM_STEP: f32 = 0.92;
/// Seconds the camera is left alone before it swings back behind a moving player.
pub const SWING_AFTER: f32 = 1.5;
/// How fast it swings back, radians a second at most.
pub const SWING_RATE: f32 = 1.6;
/// The least height of the eye above the ground or terrain under it.
pub const ABOVE_GROUND: f32 = 0.4;
/// The least distance of the eye from the fence and from a pillar.
pub const CLEAR_OF_WALLS: f32 = 0.3;

/// The terrain's height at (x, z) in the renderer's f32.
///
/// As the camera's limits and the player's feet take it ([`sim::world::ground_height`]).
#[must_use]
pub fn ground(x: f32, z: f32) -> f32 {
    sim::world::ground_height(f64::from(x), f64::from(z)) as f32
}

/// Pitch and distance, and the right stick's pitch rate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Orbit {
    /// Radians above the horizon.
    pub pitch: f32,
    /// Metres from the player's feet to the eye.
    pub distance: f32,
    /// Pitch rate from the stick, in [-1, 1].
    pub rate: f32,
}

impl Default for Orbit {
    fn default() -> Orbit {
        Orbit {
            pitch: START_PITCH,
            distance: START_DISTANCE,
            rate: 0.0,
        }
    }
}

impl Orbit {
    /// Tilts by `radians` (a mouse drag), within [`PITCH`].
    pub fn tilt_by(&mut self, radians: f32) {
        self.pitch = (self.pitch + radians).clamp(PITCH.0, PITCH.1);
    }

    /// Zooms by `steps` (a wheel's clicks, or a gamepad press), within [`DISTANCE`].
    ///
    /// Each step is [`ZOOM_STEP`] nearer (positive) or farther: 21 steps from
    /// nearest to farthest.
    pub fn zoom_by(&mut self, steps: f32) {
        self.distance = (self.distance * ZOOM_STEP.powf(steps)).clamp(DISTANCE.0, DISTANCE.1);
    }

    /// Applies the stick's rate over `dt` seconds.
    pub fn update(&mut self, dt: f32) {
        self.tilt_by(self.rate * 1.5 * dt);
    }

    /// The camera about `player` (the feet) at `yaw`, above the ground
    /// given by `ground` (height at x, z).
    #[must_use]
    pub fn camera(&self, player: Vec3, yaw: f32, ground: impl Fn(f32, f32) -> f32) -> Camera {
        orbit_camera(player, yaw, self.pitch, self.distance, ground)
    }
}

/// The shortest turn from angle `from` to angle `to` (radians about +Y), in [-π, π).
#[must_use]
pub fn turn_between(from: f32, to: f32) -> f32 {
    use std::f32::consts::{PI, TAU};
    (to - from + PI).rem_euclid(TAU) - PI
}

/// The camera's yaw `dt` seconds on, swinging back towards `heading` (the
/// player's facing, the same angle about +Y) at up to [`SWING_RATE`].
///
/// Only while the player moves away from the camera or across its view:
/// one walking towards it keeps the camera where it is (turning it round
/// would turn the controls round under the player's thumb).
#[must_use]
pub fn swing_back(yaw: f32, heading: f32, dt: f32) -> f32 {
    let off = turn_between(yaw, heading);
    if off.abs() > 0.6 * std::f32::consts::PI {
        return yaw;
    }
    // Eased: slower as it comes behind, never overshooting.
    let step = (off * (2.0 * dt).min(1.0)).clamp(-SWING_RATE * dt, SWING_RATE * dt);
    yaw + step
}

/// The camera's yaw `dt` seconds on, coming round behind the player (the
/// re-centre key), a quarter turn in a quarter of a second; with whether it
/// is there.
#[must_use]
pub fn come_round(yaw: f32, heading: f32, dt: f32) -> (f32, bool) {
    let off = turn_between(yaw, heading);
    let most = 2.0 * std::f32::consts::PI * dt;
    if off.abs() <= most {
        (heading, true)
    } else {
        (yaw + most * off.signum(), false)
    }
}

/// The camera `distance` from `player`'s feet, `pitch` above the horizon, looking along `yaw`.
///
/// It looks at a point ahead of the player's chest; its eye is at least
/// [`ABOVE_GROUND`] over `ground` (height at x, z).
#[must_use]
pub fn orbit_camera(
    player: Vec3,
    yaw: f32,
    pitch: f32,
    distance: f32,
    ground: impl Fn(f32, f32) -> f32,
) -> Camera {
    let forward = Vec3::new(yaw.sin(), 0.0, yaw.cos());
    let back = distance * pitch.cos();
    let wanted = player - forward * back + Vec3::Y * (distance * pitch.sin());
    let mut eye = in_the_arena(player + Vec3::Y, wanted);
    eye.y = eye.y.max(ground(eye.x, eye.z) + ABOVE_GROUND);
    Camera {
        eye,
        target: player + Vec3::Y * 1.0 + forward * (back * (2.0 / 7.5)),
        fov_y: 55f32.to_radians(),
    }
}

/// The eye wanted at `eye`, brought in toward `from` until clear of the fence and pillars.
///
/// Along the line from `from` (the player's chest, inside the fence), until it
/// is [`CLEAR_OF_WALLS`] inside the fence and short of every pillar that line
/// would pass through below the pillar's top.
#[must_use]
pub fn in_the_arena(from: Vec3, eye: Vec3) -> Vec3 {
    use sim::world::arena::{FENCE, PILLARS};
    let d = eye - from;
    let mut t = 1.0f32;
    let inset = f64::from(CLEAR_OF_WALLS);
    for (lo, hi, o, v) in [
        (FENCE.x.0 + inset, FENCE.x.1 - inset, from.x, d.x),
        (FENCE.z.0 + inset, FENCE.z.1 - inset, from.z, d.z),
    ] {
        let (lo, hi) = (lo as f32, hi as f32);
        if o + v * t > hi && v > 0.0 {
            t = t.min(((hi - o) / v).max(0.0));
        }
        if o + v * t < lo && v < 0.0 {
            t = t.min(((lo - o) / v).max(0.0));
        }
    }
    for p in &PILLARS {
        // Where the line's ground track enters the pillar grown by the
        // clearance: the smaller root of |o + s v - c|² = r².
        let (o, v) = (
            glam::Vec2::new(from.x - p.x as f32, from.z - p.z as f32),
            glam::Vec2::new(d.x, d.z),
        );
        let r = p.radius as f32 + CLEAR_OF_WALLS;
        let (a, b, c) = (v.length_squared(), 2.0 * o.dot(v), o.length_squared() - r * r);
        let disc = b * b - 4.0 * a * c;
        if a < 1e-9 || disc < 0.0 {
            continue;
        }
        let s = (-b - disc.sqrt()) / (2.0 * a);
        if (0.0..t).contains(&s) && from.y + d.y * s < p.height as f32 {
            t = s;
        }
    }
    from + d * t
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_start_looks_down_over_the_players_shoulder() {
        let c = Orbit::default().camera(Vec3::ZERO, 0.0, |_, _| 0.0);
        let back = START_DISTANCE * START_PITCH.cos();
        assert!((c.eye - Vec3::new(0.0, START_DISTANCE * START_PITCH.sin(), -back)).length() < 1e-4);
        assert!((c.eye.y / back - 0.55).abs() < 0.01, "{}", c.eye);
        assert!(
            (c.target - Vec3::new(0.0, 1.0, back * 2.0 / 7.5)).length() < 1e-4,
            "{}",
            c.target
        );
    }

    /// Whether `eye` is inside a wall: beyond the fence's inset or inside a
    /// pillar grown by the clearance (below its top).
    fn in_a_wall(eye: Vec3) -> bool {
        use sim::world::arena::{FENCE, PILLARS};
        let (x, z) = (f64::from(eye.x), f64::from(eye.z));
        let m = f64::from(CLEAR_OF_WALLS) - 1e-3;
        let fence = x < FENCE.x.0 + m || x > FENCE.x.1 - m || z < FENCE.z.0 + m || z > FENCE.z.1 - m;
        fence
            || PILLARS.iter().any(|p| {
                f64::from(eye.y) < p.height && ((x - p.x).powi(2) + (z - p.z).powi(2)).sqrt() < p.radius + m
            })
    }

    #[test]
    fn a_scripted_orbit_stays_inside_the_fence_and_out_of_the_pillars() {
        use sim::world::arena::{FENCE, PILLARS};
        let mut orbit = Orbit::default();
        // Players in the corners, along the fence, beside each pillar; every
        // yaw, pitches and zooms from nearest to farthest.
        let (x0, x1, z0, z1) = (
            FENCE.x.0 as f32,
            FENCE.x.1 as f32,
            FENCE.z.0 as f32,
            FENCE.z.1 as f32,
        );
        let mut players = vec![
            Vec3::new(x0 + 0.5, 0.0, z0 + 0.5),
            Vec3::new(x1 - 0.5, 0.0, z1 - 0.5),
            Vec3::new(0.0, 0.0, z0 + 0.5),
            Vec3::new(x1 - 0.5, 0.0, 5.0),
        ];
        for p in &PILLARS {
            for k in 0..8 {
                let a = k as f32 * 0.785;
                let r = p.radius as f32 + 0.6;
                players.push(Vec3::new(p.x as f32 + r * a.cos(), 0.0, p.z as f32 + r * a.sin()));
            }
        }
        let mut checked = 0;
        for step in 0..120 {
            orbit.tilt_by(if step % 30 < 15 { -0.09 } else { 0.09 });
            orbit.zoom_by(if step % 24 < 12 { -1.0 } else { 1.0 });
            for &player in &players {
                for k in 0..24 {
                    let c = orbit.camera(player, k as f32 * 0.2618, ground);
                    assert!(
                        !in_a_wall(c.eye),
                        "{player} yaw {k}: the eye {} is in a wall",
                        c.eye
                    );
                    checked += 1;
                }
            }
        }
        assert!(checked > 50_000);
        // Looking through a pillar, the camera comes in front of it.
        let p = PILLARS[0];
        let player = Vec3::new(p.x as f32, 0.0, p.z as f32 + 2.0);
        let c = orbit_camera(player, 0.0, 0.2, 10.0, |_, _| 0.0);
        assert!(c.eye.z > p.z as f32 + p.radius as f32, "{}", c.eye);
    }

    #[test]
    fn a_scripted_orbit_never_goes_below_the_ground_or_terrain() {
        let mut orbit = Orbit::default();
        // Everywhere around the ramp and steps, every yaw, the lowest pitch
        // and every zoom, then the stick held down for seconds.
        for step in 0..400 {
            orbit.tilt_by(-0.05);
            orbit.zoom_by(if step % 40 < 20 { 1.0 } else { -1.0 });
            let player = Vec3::new(
                -3.0 + (step % 20) as f32 * 0.3,
                0.0,
                9.0 + (step / 20) as f32 * 0.2,
            );
            let player = player + Vec3::Y * ground(player.x, player.z);
            for k in 0..16 {
                let c = orbit.camera(player, k as f32 * 0.4, ground);
                assert!(c.eye.y >= ground(c.eye.x, c.eye.z) + ABOVE_GROUND - 1e-5, "{c:?}");
                assert!((PITCH.0..=PITCH.1).contains(&orbit.pitch));
                assert!((DISTANCE.0..=DISTANCE.1).contains(&orbit.distance));
            }
        }
        orbit.rate = -1.0;
        for _ in 0..600 {
            orbit.update(1.0 / 60.0);
        }
        assert_eq!(orbit.pitch, PITCH.0);
        orbit.rate = 1.0;
        for _ in 0..600 {
            orbit.update(1.0 / 60.0);
        }
        assert_eq!(orbit.pitch, PITCH.1);
    }

    #[test]
    fn zoom_goes_in_fine_steps_and_tilt_has_a_floor_and_a_ceiling() {
        let mut orbit = Orbit::default();
        let mut steps = 0;
        orbit.distance = DISTANCE.1;
        while orbit.distance > DISTANCE.0 {
            orbit.zoom_by(1.0);
            steps += 1;
        }
        assert_eq!(steps, 21, "nearest to farthest in 21 clicks");
        orbit.tilt_by(-10.0);
        assert_eq!(orbit.pitch, PITCH.0);
        assert!(PITCH.0 > 0.1, "never along the ground");
        orbit.tilt_by(10.0);
        assert!(orbit.pitch <= 1.0, "never from the sky");
    }

    #[test]
    fn the_camera_swings_back_behind_a_player_walking_away_but_not_one_walking_towards_it() {
        let dt = 1.0 / 60.0;
        // Walking off to the right of the view: a second and a half later
        // the camera looks along the player's way.
        let mut yaw = 0.0;
        for _ in 0..90 {
            yaw = swing_back(yaw, 1.2, dt);
        }
        assert!((yaw - 1.2).abs() < 0.1, "{yaw}");
        for _ in 0..600 {
            yaw = swing_back(yaw, 1.2, dt);
        }
        assert!((yaw - 1.2).abs() < 1e-3, "{yaw}: no overshoot");
        // Never faster than the rate, both ways round.
        assert!((swing_back(0.0, 1.8, 1.0) - SWING_RATE).abs() < 1e-6);
        assert!((swing_back(0.0, -1.8, 1.0) + SWING_RATE).abs() < 1e-6);
        assert!(
            (swing_back(0.0, 1.0, 1.0) - 1.0).abs() < 1e-6,
            "not past the heading"
        );
        // Walking towards the camera: it stays.
        assert_eq!(swing_back(0.3, 0.3 + 3.0, dt), 0.3);
        // Asked to, it comes round all the way, within half a second.
        let (mut yaw, mut there, mut ticks) = (0.0, false, 0);
        while !there {
            (yaw, there) = come_round(yaw, 3.0, dt);
            ticks += 1;
        }
        assert_eq!(yaw, 3.0);
        assert!(ticks <= 30, "{ticks} ticks");
    }
}
