//! The devices: pure mappings from gamepad and keyboard events to the simulation's [`Action`]s.
//!
//! The gamepad's come from gilrs, the keyboard's from winit. Nothing here
//! touches the world.

use sim::input::{Action, Button, dead_zone};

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
        G::East | G::RightTrigger2 => Button::Block,
        G::RightTrigger => Button::Challenge,
        G::North => Button::Wave,
        G::West => Button::CycleWeapon,
        G::LeftTrigger | G::LeftTrigger2 => Button::CycleArmour,
        G::Start => Button::Pause,
        G::Select => Button::Overlay,
        G::Mode => Button::Help,
        G::DPadUp => Button::Interp,
        G::DPadDown => Button::Feet,
        G::DPadLeft => Button::ZoomIn,
        G::DPadRight => Button::ZoomOut,
        G::RightThumb => Button::Recentre,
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
        Axis::RightStickY => Some(Action::Tilt(dead_zone(value))),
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
        K::KeyI => Button::Interp,
        K::KeyF => Button::Feet,
        K::KeyC => Button::Challenge,
        K::KeyV => Button::Recentre,
        _ => return None,
    })
}

/// The gamepads' context (gilrs: evdev on Linux, the Gamepad API in the
/// browser), or none with the reason logged at info level: the game then
/// plays on the keyboard and mouse.
#[must_use]
pub fn gamepads() -> Option<gilrs::Gilrs> {
    gilrs::Gilrs::new()
        .inspect_err(|e| log::info!("no gamepads: {e}"))
        .ok()
}

/// Shakes every gamepad that can, for 150 ms at `strength` (0 to 1).
///
/// For a blow the player took or landed; force feedback, where gilrs supports
/// it. The effect plays while the handle returned is kept; none where no
/// gamepad can rumble.
pub fn rumble(gilrs: &mut gilrs::Gilrs, strength: f32) -> Option<gilrs::ff::Effect> {
    use gilrs::ff::{BaseEffect, BaseEffectType, EffectBuilder, Repeat, Replay, Ticks};
    let pads: Vec<gilrs::GamepadId> = gilrs
        .gamepads()
        .filter(|(_, g)| g.is_ff_supported())
        .map(|(id, _)| id)
        .collect();
    if pads.is_empty() {
        return None;
    }
    let length = Ticks::from_ms(150);
    let magnitude = (strength.clamp(0.0, 1.0) * f32::from(u16::MAX)) as u16;
    let effect = EffectBuilder::new()
        .add_effect(BaseEffect {
            kind: BaseEffectType::Strong { magnitude },
            scheduling: Replay {
                play_for: length,
                ..Replay::default()
            },
            envelope: gilrs::ff::Envelope::default(),
        })
        .repeat(Repeat::For(length))
        .gamepads(&pads)
        .finish(gilrs)
        .ok()?;
    effect.play().ok()?;
    Some(effect)
}

/// The keys as the help overlay and README list them.
pub const KEY_HELP: &str = "\
WASD / arrows  move (hold Ctrl to run)
mouse drag     orbit the camera (up and down: tilt)
mouse wheel    zoom (the camera swings back behind you as you move)
V              camera back behind you
Space / J      attack
Shift / K      block (hold)
E              wave
Q              next weapon
R              next armour
I              linear (the paper's) / smooth in-betweens
F              planted feet on / off
C              challenge the nearest sparring partner to a bout
Tab / F3       debug overlay (over, instead of meshes, off)
P / Esc        pause menu (resume, quit)
Ctrl+Q         quit
F1             this help";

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
        assert_eq!(gamepad_button(G::DPadUp), Some(Button::Interp));
        assert_eq!(gamepad_button(G::DPadDown), Some(Button::Feet));
        assert_eq!(gamepad_button(G::DPadLeft), Some(Button::ZoomIn));
        assert_eq!(gamepad_button(G::DPadRight), Some(Button::ZoomOut));
        assert_eq!(gamepad_button(G::RightThumb), Some(Button::Recentre));
        assert_eq!(gamepad_button(G::LeftThumb), None);
        assert_eq!(from_gilrs(&EventType::Connected), Some(Action::Gamepad(true)));
        assert_eq!(from_gilrs(&EventType::Disconnected), Some(Action::Gamepad(false)));
    }

    #[test]
    fn sticks_have_a_dead_zone() {
        assert_eq!(gamepad_axis(Axis::LeftStickX, 0.1), Some(Action::MoveX(0.0)));
        assert_eq!(gamepad_axis(Axis::LeftStickY, 1.0), Some(Action::MoveY(1.0)));
        assert_eq!(gamepad_axis(Axis::RightStickX, -1.0), Some(Action::Orbit(-1.0)));
        assert_eq!(gamepad_axis(Axis::LeftZ, 1.0), None);
    }

    #[test]
    fn keys_map_to_the_same_actions() {
        use winit::keyboard::KeyCode as K;
        assert_eq!(key_button(K::Space), Some(Button::Attack));
        assert_eq!(key_button(K::KeyQ), Some(Button::CycleWeapon));
        assert_eq!(key_button(K::F1), Some(Button::Help));
        assert_eq!(key_button(K::KeyV), Some(Button::Recentre));
        assert_eq!(key_direction(K::KeyW), Some((0, 1)));
        assert_eq!(key_direction(K::ArrowLeft), Some((-1, 0)));
        assert_eq!(key_button(K::KeyZ), None);
    }
}
