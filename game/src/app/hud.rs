//! The heads-up texts of the window: frame rate and tick, pause, device notices, help.
//!
//! Positions and sizes are logical pixels; the window scales them for high-DPI
//! screens.

use engine::render::ScreenText;

use crate::devices::KEY_HELP;

/// What the heads-up display shows.
pub struct Hud<'a, N: Iterator<Item = &'a str>> {
    /// Frames per second, as measured.
    pub fps: f32,
    /// The simulation's tick.
    pub tick: u64,
    /// Whether the in-betweens are smooth (else the paper's linear ones).
    pub smooth: bool,
    /// Whether feet are planted (D10).
    pub feet: bool,
    /// The pause menu's text, while it is open.
    pub menu: Option<String>,
    /// The screen's size, logical pixels (the menu is centred on it).
    pub screen: (f32, f32),
    /// The player's bout, while one is fought.
    pub bout: Option<&'a str>,
    /// Out of a bout, the challenge's prompt, and whether anyone is near
    /// enough to take it up.
    pub prompt: Option<(&'a str, bool)>,
    /// Notices to show (gamepad connected...), oldest first.
    pub notices: N,
    /// Whether the help shows.
    pub help: bool,
}

/// The bout line's text size, pixels.
const BOUT_SIZE: f32 = 24.0;
/// The challenge's prompt's text size, pixels.
const PROMPT_SIZE: f32 = 20.0;
/// The pause menu's text size, pixels.
const MENU_SIZE: f32 = 26.0;

/// Scales `texts` laid out in logical pixels by `by` physical pixels per logical one.
///
/// Both their places and their sizes: for a high-DPI window, or a capture of
/// another height.
pub fn scaled(texts: &mut [ScreenText], by: f32) {
    for t in texts {
        t.x *= by;
        t.y *= by;
        t.size *= by;
    }
}

/// The bout's line, centred near the top of a screen `width` wide.
pub fn bout_text(bout: Option<&str>, width: f32) -> Option<ScreenText> {
    let bout = bout?;
    let (w, _) = engine::render::text_size(bout, BOUT_SIZE);
    Some(ScreenText {
        x: ((width - w) * 0.5).max(12.0),
        y: 44.0,
        size: BOUT_SIZE,
        text: bout.to_owned(),
        color: [1.0, 0.85, 0.35, 1.0],
    })
}

/// The texts of `h`.
pub fn hud<'a, N: Iterator<Item = &'a str>>(h: Hud<'a, N>) -> Vec<ScreenText> {
    let mut texts = vec![ScreenText {
        x: 12.0,
        y: 10.0,
        size: 18.0,
        text: format!(
            "{:.0} fps  tick {}  in-betweens: {} (I)  feet: {} (F)  F1 help",
            h.fps,
            h.tick,
            if h.smooth { "smooth" } else { "linear, the paper's" },
            if h.feet { "planted" } else { "as animated" }
        ),
        color: [1.0, 1.0, 1.0, 1.0],
    }];
    texts.extend(bout_text(h.bout, h.screen.0));
    if let Some((prompt, near)) = h.prompt {
        let (w, _) = engine::render::text_size(prompt, PROMPT_SIZE);
        texts.push(ScreenText {
            x: ((h.screen.0 - w) * 0.5).max(12.0),
            y: 44.0,
            size: PROMPT_SIZE,
            text: prompt.to_owned(),
            color: if near {
                [1.0, 0.85, 0.35, 1.0]
            } else {
                [0.82, 0.82, 0.82, 0.9]
            },
        });
    }
    if let Some(menu) = h.menu {
        let (w, ht) = engine::render::text_size(&menu, MENU_SIZE);
        texts.push(ScreenText {
            x: ((h.screen.0 - w) * 0.5).max(12.0),
            y: ((h.screen.1 - ht) * 0.3).max(40.0),
            size: MENU_SIZE,
            text: menu,
            color: [1.0, 0.85, 0.4, 1.0],
        });
    }
    for (k, n) in h.notices.enumerate() {
        texts.push(ScreenText {
            x: 12.0,
            y: 60.0 + 22.0 * k as f32,
            size: 18.0,
            text: n.to_owned(),
            color: [0.6, 1.0, 0.6, 1.0],
        });
    }
    if h.help {
        texts.push(ScreenText {
            x: 12.0,
            y: 120.0,
            size: 17.0,
            text: format!("{KEY_HELP}\n\nGamepad: left stick move, right stick camera, A attack,\nB / RT block, Y wave, X weapon, LB armour, RB challenge,\nStart pause menu, Select overlay, D-pad up linear / smooth,\nD-pad down feet, D-pad left / right zoom, right stick click camera behind"),
            color: [1.0, 1.0, 0.85, 1.0],
        });
    }
    texts
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shows_pause_notices_and_help_only_when_asked() {
        let plain = hud(Hud {
            fps: 59.6,
            tick: 42,
            smooth: true,
            feet: true,
            menu: None,
            screen: (1280.0, 720.0),
            bout: None,
            prompt: None,
            notices: std::iter::empty(),
            help: false,
        });
        assert_eq!(plain.len(), 1);
        assert_eq!(
            plain[0].text,
            "60 fps  tick 42  in-betweens: smooth (I)  feet: planted (F)  F1 help"
        );
        let all = hud(Hud {
            fps: 30.0,
            tick: 1,
            smooth: false,
            feet: false,
            menu: Some("PAUSED\n\n> Resume".to_owned()),
            screen: (1280.0, 720.0),
            bout: Some("Bout with the giant: you 1 - 0 giant, you lead; first to 3"),
            prompt: None,
            notices: ["gamepad connected", "gamepad disconnected"].into_iter(),
            help: true,
        });
        let texts: Vec<&str> = all.iter().map(|t| t.text.as_str()).collect();
        assert!(texts[0].contains("linear, the paper's"));
        assert!(texts[0].contains("feet: as animated"));
        assert!(texts[1].starts_with("Bout with the giant"));
        assert!(all[1].x > 200.0, "the bout is centred");
        assert!(texts[2].starts_with("PAUSED"));
        assert!(all[2].x > 500.0 && all[2].y > 150.0, "the menu is in the middle");
        assert_eq!(&texts[3..5], ["gamepad connected", "gamepad disconnected"]);
        assert!(texts[5].starts_with(KEY_HELP));
        // Notices stack downwards, one line apart.
        assert!(all[4].y > all[3].y);
    }

    #[test]
    fn out_of_a_bout_the_prompt_says_who_the_challenge_takes_up_or_that_nobody_is_near() {
        let with = |prompt| {
            hud(Hud {
                fps: 60.0,
                tick: 1,
                smooth: true,
                feet: true,
                menu: None,
                screen: (1280.0, 720.0),
                bout: None,
                prompt: Some(prompt),
                notices: std::iter::empty(),
                help: false,
            })
        };
        let near = with(("C / RB: challenge the giant (2.6 m)", true));
        let far = with(("C / RB challenges a sparring partner: nobody within 4 m", false));
        assert_eq!(near[1].text, "C / RB: challenge the giant (2.6 m)");
        assert!(near[1].x > 300.0, "centred");
        assert_ne!(near[1].color, far[1].color, "dimmed when nobody is near");
    }
}
