//! The demo window's keys and device actions: the controls, the toggles, the pause menu's choices.

use web_time::Instant;

use sim::input::{Action, Button};
use winit::keyboard::KeyCode;

use super::App;
use crate::app::menu::{Choice, Menu, MenuInput};
use crate::devices::{key_button, key_direction};

impl App {
    /// One action of a device. While the menu is open, presses choose in
    /// it and reach nothing else (releases and sticks still reach the
    /// controls, so nothing stays held).
    pub(super) fn handle(&mut self, action: Action) {
        if let Some(menu) = &mut self.menu {
            let input = match action {
                Action::Button(Button::Interp, true) => Some(MenuInput::Up),
                Action::Button(Button::Feet, true) => Some(MenuInput::Down),
                Action::Button(Button::Attack, true) => Some(MenuInput::Take),
                Action::Button(Button::Pause | Button::Block, true) => Some(MenuInput::Back),
                Action::MoveY(y) => {
                    let step = if y > 0.5 {
                        1
                    } else if y < -0.5 {
                        -1
                    } else {
                        0
                    };
                    let fresh = step != self.stick_step;
                    self.stick_step = step;
                    self.controls.apply(action);
                    match step {
                        1 if fresh => Some(MenuInput::Up),
                        -1 if fresh => Some(MenuInput::Down),
                        _ => None,
                    }
                }
                Action::Button(_, true) => None,
                other => {
                    self.controls.apply(other);
                    None
                }
            };
            if let Some(choice) = input.and_then(|i| menu.input(i)) {
                self.take(choice);
            }
            return;
        }
        if let Some(toggle) = self.controls.apply(action) {
            match toggle {
                Action::Button(Button::Pause, _) => self.open_menu(),
                Action::Button(Button::Overlay, _) => self.overlay = (self.overlay + 1) % 3,
                Action::Button(Button::Help, _) => self.help = !self.help,
                Action::Button(Button::ZoomIn, _) => self.orbit.zoom_by(1.0),
                Action::Button(Button::ZoomOut, _) => self.orbit.zoom_by(-1.0),
                Action::Button(Button::Recentre, _) => self.recentre = true,
                Action::Tilt(rate) => {
                    self.orbit.rate = rate;
                    self.camera_moved = Instant::now();
                }
                Action::Gamepad(on) => {
                    let notice = if on {
                        "gamepad connected"
                    } else {
                        "gamepad disconnected"
                    };
                    log::info!("{notice}");
                    self.notices.push((notice.to_owned(), Instant::now()));
                }
                _ => {}
            }
        }
    }

    fn open_menu(&mut self) {
        log::info!("pause menu opened");
        self.menu = Some(Menu::default());
    }

    fn take(&mut self, choice: Choice) {
        match choice {
            Choice::Resume => {
                log::info!("pause menu closed: resume");
                self.menu = None;
                self.last = Instant::now();
            }
            Choice::Quit => {
                log::info!("quit from the pause menu");
                self.quit = true;
            }
        }
    }

    /// The direction keys held, as the controls' sum.
    fn held_keys(&self) -> (i8, i8) {
        let (x, y) = self
            .held
            .iter()
            .filter_map(|&k| key_direction(k))
            .fold((0i8, 0i8), |(x, y), (dx, dy)| (x + dx, y + dy));
        (x.clamp(-1, 1), y.clamp(-1, 1))
    }

    pub(super) fn key(&mut self, code: KeyCode, down: bool, repeat: bool) {
        let command = self.modifiers.control_key() || self.modifiers.super_key();
        if code == KeyCode::KeyQ && down && !repeat && command {
            // Ctrl+Q (Cmd+Q on a Mac) quits, menu or not.
            log::info!(
                "quit by {}+Q",
                if self.modifiers.super_key() { "Cmd" } else { "Ctrl" }
            );
            self.quit = true;
            return;
        }
        if matches!(code, KeyCode::ControlLeft | KeyCode::ControlRight) {
            self.controls.run = down;
            return;
        }
        if !down {
            self.held.retain(|&k| k != code);
            self.controls.keys = self.held_keys();
            if let Some(b) = key_button(code) {
                // Releases reach the controls even in the menu.
                let _ = self.controls.apply(Action::Button(b, false));
            }
            return;
        }
        if let Some(menu) = &mut self.menu {
            let input = match code {
                KeyCode::ArrowUp | KeyCode::KeyW => Some(MenuInput::Up),
                KeyCode::ArrowDown | KeyCode::KeyS => Some(MenuInput::Down),
                KeyCode::Enter | KeyCode::NumpadEnter | KeyCode::Space => Some(MenuInput::Take),
                KeyCode::Escape | KeyCode::KeyP => Some(MenuInput::Back),
                _ => None,
            };
            if let Some(choice) = input.filter(|_| !repeat).and_then(|i| menu.input(i)) {
                self.take(choice);
            }
            return;
        }
        if key_direction(code).is_some() {
            if !self.held.contains(&code) {
                self.held.push(code);
            }
            self.controls.keys = self.held_keys();
        } else if let Some(b) = key_button(code)
            && !repeat
        {
            self.handle(Action::Button(b, true));
        }
    }
}
