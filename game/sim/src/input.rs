//! The player's input in the game's own terms: actions, their held state and the per-tick sample.
//!
//! Actions have no device: the game crate maps gilrs and winit events to them.
//! The world sees only [`TickInput`], quantised so that a replay stores it
//! exactly.

/// A button-like action.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Button {
    /// Swing the weapon.
    Attack,
    /// Raise the shield (held).
    Block,
    /// Wave.
    Wave,
    /// Next weapon.
    CycleWeapon,
    /// Next armour.
    CycleArmour,
    /// Switch every character between the paper's linear in-betweens and
    /// smooth ones (D4, D9).
    Interp,
    /// Switch planted feet (D10) on or off for every character.
    Feet,
    /// Challenge the nearest sparring character to a bout.
    Challenge,
    /// Pause the simulation.
    Pause,
    /// Toggle the debug overlay (skeletons, labels).
    Overlay,
    /// Toggle the help overlay.
    Help,
    /// Bring the camera nearer (the window's own).
    ZoomIn,
    /// Take the camera farther (the window's own).
    ZoomOut,
    /// Bring the camera round behind the player (the window's own).
    Recentre,
}

/// One input event, already in the game's terms.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Action {
    /// A button went down (`true`) or up.
    Button(Button, bool),
    /// Movement stick or keys: x right, y forward, each in [-1, 1].
    Move(f32, f32),
    /// One axis of the movement stick.
    MoveX(f32),
    /// One axis of the movement stick.
    MoveY(f32),
    /// Camera orbit rate from the right stick, in [-1, 1].
    Orbit(f32),
    /// Camera orbit by a mouse drag, radians.
    OrbitBy(f32),
    /// Camera tilt rate from the right stick, in [-1, 1] (the window's
    /// own: it changes no tick).
    Tilt(f32),
    /// A gamepad was connected (`true`) or disconnected.
    Gamepad(bool),
}

/// Dead zone of the sticks: smaller deflections count as zero, larger ones
/// are rescaled to start from zero.
pub const DEAD_ZONE: f32 = 0.18;

/// Applies the dead zone to one axis value.
#[must_use]
pub fn dead_zone(v: f32) -> f32 {
    let v = if v.is_finite() { v.clamp(-1.0, 1.0) } else { 0.0 };
    if v.abs() < DEAD_ZONE {
        0.0
    } else {
        (v.abs() - DEAD_ZONE) / (1.0 - DEAD_ZONE) * v.signum()
    }
}

/// What is held right now, built from actions; sampled once per tick.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Controls {
    /// Stick x, y.
    pub stick: (f32, f32),
    /// Keys held for x, y (sum of directions).
    pub keys: (i8, i8),
    /// Running modifier held (keyboard).
    pub run: bool,
    /// Block held.
    pub block: bool,
    /// Presses since the last tick.
    pub pressed: u8,
    /// Camera yaw, radians.
    pub yaw: f32,
    /// Right-stick orbit rate.
    pub orbit_rate: f32,
}

/// Bits of [`TickInput::buttons`].
pub mod bits {
    /// Attack pressed this tick.
    pub const ATTACK: u8 = 1;
    /// Block held.
    pub const BLOCK: u8 = 2;
    /// Wave pressed this tick.
    pub const WAVE: u8 = 4;
    /// Cycle weapon pressed this tick.
    pub const WEAPON: u8 = 8;
    /// Cycle armour pressed this tick.
    pub const ARMOUR: u8 = 16;
    /// Toggle between the paper's linear in-betweens and smooth ones,
    /// pressed this tick.
    pub const INTERP: u8 = 32;
    /// Switches planted feet (D10) on or off for everyone.
    pub const FEET: u8 = 64;
    /// Challenges the nearest sparring character to a bout, pressed this
    /// tick.
    pub const CHALLENGE: u8 = 128;
}

impl Controls {
    /// Applies an action. Returns the toggles the app handles itself
    /// (pause, overlay, help, the camera's tilt and zoom, gamepad
    /// connection) as the action back.
    pub fn apply(&mut self, action: Action) -> Option<Action> {
        match action {
            Action::Button(b, down) => match b {
                Button::Block => self.block = down,
                Button::Attack if down => self.pressed |= bits::ATTACK,
                Button::Wave if down => self.pressed |= bits::WAVE,
                Button::CycleWeapon if down => self.pressed |= bits::WEAPON,
                Button::CycleArmour if down => self.pressed |= bits::ARMOUR,
                Button::Interp if down => self.pressed |= bits::INTERP,
                Button::Feet if down => self.pressed |= bits::FEET,
                Button::Challenge if down => self.pressed |= bits::CHALLENGE,
                Button::Pause
                | Button::Overlay
                | Button::Help
                | Button::ZoomIn
                | Button::ZoomOut
                | Button::Recentre
                    if down =>
                {
                    return Some(action);
                }
                _ => {}
            },
            Action::Move(x, y) => self.stick = (x, y),
            Action::MoveX(x) => self.stick.0 = x,
            Action::MoveY(y) => self.stick.1 = y,
            Action::Orbit(r) => self.orbit_rate = r,
            Action::OrbitBy(d) => self.yaw = wrap(self.yaw + d),
            Action::Gamepad(_) | Action::Tilt(_) => return Some(action),
        }
        None
    }

    /// Whether the stick or the keys push the player along (as the tick will
    /// read them: more than a tenth of the way).
    #[must_use]
    pub fn moving(&self) -> bool {
        let (x, y) = (
            self.stick.0 + f32::from(self.keys.0.signum()),
            self.stick.1 + f32::from(self.keys.1.signum()),
        );
        x * x + y * y > 0.01
    }

    /// The input of one tick (at `dt` seconds per tick); clears presses.
    pub fn sample(&mut self, dt: f32) -> TickInput {
        self.yaw = wrap(self.yaw + self.orbit_rate * 2.5 * dt);
        let (kx, ky) = (f32::from(self.keys.0.signum()), f32::from(self.keys.1.signum()));
        let key_scale = if self.run { 1.0 } else { 0.6 };
        let (mut x, mut y) = (self.stick.0 + kx * key_scale, self.stick.1 + ky * key_scale);
        let len = (x * x + y * y).sqrt();
        if len > 1.0 {
            x /= len;
            y /= len;
        }
        let q = |v: f32| (v * 127.0).round().clamp(-127.0, 127.0) as i8;
        let buttons = self.pressed | if self.block { bits::BLOCK } else { 0 };
        self.pressed = 0;
        TickInput {
            move_x: q(x),
            move_y: q(y),
            yaw: (self.yaw / std::f32::consts::TAU * 65_536.0)
                .round()
                .rem_euclid(65_536.0) as u16,
            buttons,
        }
    }
}

fn wrap(a: f32) -> f32 {
    a.rem_euclid(std::f32::consts::TAU)
}

/// The player's input for one tick, exactly representable in a replay.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Hash)]
pub struct TickInput {
    /// Stick x (right), −127..=127.
    pub move_x: i8,
    /// Stick y (forward, away from the camera), −127..=127.
    pub move_y: i8,
    /// Camera yaw in 1/65536 turns (movement is relative to it).
    pub yaw: u16,
    /// [`bits`].
    pub buttons: u8,
}

impl TickInput {
    /// Stick deflection in [0, 1].
    #[must_use]
    pub fn magnitude(&self) -> f64 {
        let (x, y) = (f64::from(self.move_x) / 127.0, f64::from(self.move_y) / 127.0);
        (x * x + y * y).sqrt().min(1.0)
    }

    /// Whether a bit is set.
    #[must_use]
    pub fn has(&self, bit: u8) -> bool {
        self.buttons & bit != 0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dead_zone_zeroes_small_deflections_and_rescales_the_rest() {
        assert_eq!(dead_zone(0.1), 0.0);
        assert_eq!(dead_zone(-1.0), -1.0);
        assert!((dead_zone(0.59) - 0.5).abs() < 1e-6);
        assert_eq!(dead_zone(f32::NAN), 0.0);
    }

    #[test]
    fn controls_quantise_and_clear_presses() {
        let mut c = Controls::default();
        c.apply(Action::Button(Button::Attack, true));
        c.apply(Action::Button(Button::Block, true));
        c.apply(Action::Move(1.0, 1.0));
        let t = c.sample(1.0 / 60.0);
        assert!(t.has(bits::ATTACK) && t.has(bits::BLOCK));
        assert_eq!((t.move_x, t.move_y), (90, 90));
        let t = c.sample(1.0 / 60.0);
        assert!(!t.has(bits::ATTACK) && t.has(bits::BLOCK));
        assert_eq!(
            c.apply(Action::Button(Button::Pause, true)),
            Some(Action::Button(Button::Pause, true))
        );
        c.keys = (0, 1);
        c.stick = (0.0, 0.0);
        assert_eq!(c.sample(1.0 / 60.0).move_y, 76);
        c.run = true;
        assert_eq!(c.sample(1.0 / 60.0).move_y, 127);
    }
}
