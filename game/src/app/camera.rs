//! The player's camera: an orbit about the player in yaw (the simulation's
//! input, since "forward" is where the camera looks) and in pitch and
//! distance (presentation only: they change no tick). Limits keep it above
//! the ground and the terrain and out of the player's head; stick rates are
//! applied per frame, so nothing lags behind the hand.

use engine::render::Camera;
use glam::Vec3;

/// The pitch at start, radians above the horizon (the eye 0.55 of the way
/// up for each metre back).
pub const START_PITCH: f32 = 0.503;
/// The distance at start, metres from the player's feet: near enough that
/// the knight stands a quarter of the screen's height (the view of the
/// first frame; the wheel takes it back out).
pub const START_DISTANCE: f32 = 6.4;
/// The lowest and highest pitch, radians.
pub const PITCH: (f32, f32) = (0.06, 1.35);
/// The nearest and farthest distance, metres.
pub const DISTANCE: (f32, f32) = (2.5, 30.0);
/// The least height of the eye above the ground or terrain under it.
pub const ABOVE_GROUND: f32 = 0.4;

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

    /// Zooms by `steps` (a wheel's clicks, or a gamepad press): each step
    /// 12 % nearer (positive) or farther, within [`DISTANCE`].
    pub fn zoom_by(&mut self, steps: f32) {
        self.distance = (self.distance * 0.88f32.powf(steps)).clamp(DISTANCE.0, DISTANCE.1);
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

/// The camera `distance` from `player`'s feet, `pitch` above the horizon,
/// looking along `yaw` at a point ahead of the player's chest; its eye at
/// least [`ABOVE_GROUND`] over `ground` (height at x, z).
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
    let mut eye = player - forward * back + Vec3::Y * (distance * pitch.sin());
    eye.y = eye.y.max(ground(eye.x, eye.z) + ABOVE_GROUND);
    Camera {
        eye,
        target: player + Vec3::Y * 1.0 + forward * (back * (2.0 / 7.5)),
        fov_y: 55f32.to_radians(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn terrain(x: f32, z: f32) -> f32 {
        sim::world::ground_height(f64::from(x), f64::from(z)) as f32
    }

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
            let player = player + Vec3::Y * terrain(player.x, player.z);
            for k in 0..16 {
                let c = orbit.camera(player, k as f32 * 0.4, terrain);
                assert!(
                    c.eye.y >= terrain(c.eye.x, c.eye.z) + ABOVE_GROUND - 1e-5,
                    "{c:?}"
                );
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
}
