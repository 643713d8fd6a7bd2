//! The game's own input: actions, the held state they build, and the pure
//! mappings from gilrs (gamepad) and winit (keyboard, mouse) events to
//! actions. The simulation sees only [`TickInput`], quantised so that a
//! replay stores it exactly.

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
    /// Pause the simulation.
    Pause,
    /// Toggle the debug overlay (skeletons, labels).
    Overlay,
    /// Toggle the help overlay.
    Help,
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

/// The mapping from a gilrs event to actions (dispatching to
/// [`gamepad_button`] and [`gamepad_axis`]).
#[must_use]
pub fn from_gilrs(event: &gilrs::EventType) -> Option<Action> {
    use gilrs::EventType;
    match *event {
        EventType::ButtonPressed(b, _) => gamepad_button(b).map(|b| Action::Button(b, true)),
        EventType::ButtonReleased(b, _) => gamepad_button(b).map(|b| Action::Button(b, false)),
        EventType::AxisChanged(axis, v, _) => gamepad_axis(axis, v),
        EventType::Connected => Some(Action::Gamepad(true)),
        EventType::Disconnected => Some(Action::Gamepad(false)),
        _ => None,
    }
}

/// The game's button for a gamepad button.
#[must_use]
pub fn gamepad_button(b: gilrs::Button) -> Option<Button> {
    use gilrs::Button as G;
    Some(match b {
        G::South => Button::Attack,
        G::East | G::RightTrigger | G::RightTrigger2 => Button::Block,
        G::North => Button::Wave,
        G::West => Button::CycleWeapon,
        G::LeftTrigger | G::LeftTrigger2 => Button::CycleArmour,
        G::Start => Button::Pause,
        G::Select => Button::Overlay,
        G::Mode => Button::Help,
        _ => return None,
    })
}

/// The action of a stick axis (dead zone applied; y up is forward).
#[must_use]
pub fn gamepad_axis(axis: gilrs::Axis, value: f32) -> Option<Action> {
    use gilrs::Axis;
    match axis {
        Axis::LeftStickX => Some(Action::MoveX(dead_zone(value))),
        Axis::LeftStickY => Some(Action::MoveY(dead_zone(value))),
        Axis::RightStickX => Some(Action::Orbit(dead_zone(value))),
        _ => None,
    }
}

/// Keys that move (WASD and arrows), as (x, y) directions.
#[must_use]
pub fn key_direction(key: winit::keyboard::KeyCode) -> Option<(i8, i8)> {
    use winit::keyboard::KeyCode as K;
    Some(match key {
        K::KeyW | K::ArrowUp => (0, 1),
        K::KeyS | K::ArrowDown => (0, -1),
        K::KeyA | K::ArrowLeft => (-1, 0),
        K::KeyD | K::ArrowRight => (1, 0),
        _ => return None,
    })
}

/// The mapping from a keyboard key to a button action.
#[must_use]
pub fn key_button(key: winit::keyboard::KeyCode) -> Option<Button> {
    use winit::keyboard::KeyCode as K;
    Some(match key {
        K::Space | K::KeyJ => Button::Attack,
        K::ShiftLeft | K::KeyK => Button::Block,
        K::KeyE => Button::Wave,
        K::KeyQ => Button::CycleWeapon,
        K::KeyR => Button::CycleArmour,
        K::KeyP | K::Escape => Button::Pause,
        K::Tab | K::F3 => Button::Overlay,
        K::F1 => Button::Help,
        _ => return None,
    })
}

/// The keys as the help overlay and README list them.
pub const KEY_HELP: &str = "\
WASD / arrows  move (hold Ctrl to run)
mouse drag     orbit the camera
Space / J      attack
Shift / K      block (hold)
E              wave
Q              next weapon
R              next armour
Tab / F3       debug overlay (over, instead of meshes, off)
P / Esc        pause
F1             this help";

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
}

impl Controls {
    /// Applies an action. Returns the toggles the app handles itself
    /// (pause, overlay, help, gamepad connection) as the action back.
    pub fn apply(&mut self, action: Action) -> Option<Action> {
        match action {
            Action::Button(b, down) => match b {
                Button::Block => self.block = down,
                Button::Attack if down => self.pressed |= bits::ATTACK,
                Button::Wave if down => self.pressed |= bits::WAVE,
                Button::CycleWeapon if down => self.pressed |= bits::WEAPON,
                Button::CycleArmour if down => self.pressed |= bits::ARMOUR,
                Button::Pause | Button::Overlay | Button::Help if down => return Some(action),
                _ => {}
            },
            Action::Move(x, y) => self.stick = (x, y),
            Action::MoveX(x) => self.stick.0 = x,
            Action::MoveY(y) => self.stick.1 = y,
            Action::Orbit(r) => self.orbit_rate = r,
            Action::OrbitBy(d) => self.yaw = wrap(self.yaw + d),
            Action::Gamepad(_) => return Some(action),
        }
        None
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
    use gilrs::{Axis, EventType};

    #[test]
    fn gamepad_buttons_map_to_actions() {
        use gilrs::Button as G;
        assert_eq!(gamepad_button(G::South), Some(Button::Attack));
        assert_eq!(gamepad_button(G::East), Some(Button::Block));
        assert_eq!(gamepad_button(G::North), Some(Button::Wave));
        assert_eq!(gamepad_button(G::West), Some(Button::CycleWeapon));
        assert_eq!(gamepad_button(G::LeftTrigger), Some(Button::CycleArmour));
        assert_eq!(gamepad_button(G::Start), Some(Button::Pause));
        assert_eq!(gamepad_button(G::Select), Some(Button::Overlay));
        assert_eq!(gamepad_button(G::DPadUp), None);
        assert_eq!(from_gilrs(&EventType::Connected), Some(Action::Gamepad(true)));
        assert_eq!(from_gilrs(&EventType::Disconnected), Some(Action::Gamepad(false)));
    }

    #[test]
    fn sticks_have_a_dead_zone() {
        assert_eq!(gamepad_axis(Axis::LeftStickX, 0.1), Some(Action::MoveX(0.0)));
        assert_eq!(gamepad_axis(Axis::LeftStickY, 1.0), Some(Action::MoveY(1.0)));
        assert_eq!(gamepad_axis(Axis::RightStickX, -1.0), Some(Action::Orbit(-1.0)));
        assert_eq!(gamepad_axis(Axis::LeftZ, 1.0), None);
        assert_eq!(dead_zone(-1.0), -1.0);
        assert!((dead_zone(0.59) - 0.5).abs() < 1e-6);
        assert_eq!(dead_zone(f32::NAN), 0.0);
    }

    #[test]
    fn keys_map_to_the_same_actions() {
        use winit::keyboard::KeyCode as K;
        assert_eq!(key_button(K::Space), Some(Button::Attack));
        assert_eq!(key_button(K::KeyQ), Some(Button::CycleWeapon));
        assert_eq!(key_button(K::F1), Some(Button::Help));
        assert_eq!(key_direction(K::KeyW), Some((0, 1)));
        assert_eq!(key_direction(K::ArrowLeft), Some((-1, 0)));
        assert_eq!(key_button(K::KeyZ), None);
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
