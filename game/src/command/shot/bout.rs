//! `ossos shot bout`: the scripted bout of [`sim::bout::Duelist`] as the window shows it.
//!
//! The player walks up to the giant and challenges it, blocks the strikes it
//! reads and strikes the giant when it is open, until one of them has three
//! clean hits, and the winner plays its victory; the camera looks over the player's
//! shoulder (held still where the bout begins), with the bout's line and
//! flashes on blows. An animated PNG (APNG) that loops, one frame every fourth
//! tick (15 a second, the game's speed), from the challenge to two seconds after the win.

use std::path::Path;

use engine::render::ScreenText;
use sim::bout::Duelist;

use super::walk::{rgb_frame, write_apng};
use crate::app::Presenter;
use crate::app::Snapshot;
use crate::app::camera::{Orbit, ground};
use crate::app::{Loaded, offscreen_renderer};
use crate::output::Messages;

/// The seed filmed (the bout's test fights the same).
pub const SEED: u64 = 7;
/// The opponent: the giant, the first sparring character of the arena.
const OPPONENT: &str = "giant";
/// Ticks filmed before the challenge and after the win.
const MARGIN: (u64, u64) = (20, 120);
/// The longest the bout may take.
const LONGEST: u64 = 6000;

/// Renders the bout at `size` into the APNG `out`.
pub fn bout(assets: &Path, out: &Path, size: (u32, u32)) -> Result<(), Messages> {
    let loaded = Loaded::load(assets)?;
    let content = &loaded.content;
    let missing = |what: &str| vec![format!("ossos: the bout needs {what}, which the arena lacks")];
    let mut world = loaded.world(SEED)?;
    let opponent = world
        .characters
        .iter()
        .position(|c| c.name == OPPONENT)
        .ok_or_else(|| missing("the giant"))?;
    let mut duel = Duelist::new(opponent);
    // When the challenge comes and the bout is won.
    let (mut challenged, mut won) = (None, None);
    while world.tick < LONGEST && won.is_none() {
        let input = duel.input(&world, content);
        world.step(content, input);
        let bout = world.bout_of(0);
        challenged = challenged.or(bout.map(|_| world.tick));
        won = bout.and_then(|b| b.won).map(|(_, t)| t);
    }
    let (Some(first), Some(last)) = (challenged, won) else {
        return Err(missing("a bout that ends"));
    };
    let (start, end) = (first.saturating_sub(MARGIN.0), last + MARGIN.1);
    let mut world = loaded.world(SEED)?;
    let mut duel = Duelist::new(opponent);
    while world.tick < start {
        let input = duel.input(&world, content);
        world.step(content, input);
    }
    let (mut renderer, target) = offscreen_renderer(&loaded.models(), size)?;
    let mut cur = Snapshot::default();
    cur.capture(&world, content);
    let mut presenter = Presenter::new(&loaded.bodies, &cur);
    let scale = size.1 as f32 / 720.0;
    let orbit = Orbit {
        pitch: 0.42,
        distance: 6.0,
        rate: 0.0,
    };
    let mut frames = Vec::new();
    // Set once, at the first frame: a still camera (and a still background,
    // which the APNG's frames then leave out).
    let mut camera = None;
    while world.tick < end {
        let input = duel.input(&world, content);
        world.step(content, input);
        if !world.tick.is_multiple_of(4) {
            continue;
        }
        cur.capture(&world, content);
        presenter.update(&loaded.bodies, &cur, &cur, 1.0, false);
        // From the side of the two, both in view.
        let camera = *camera.get_or_insert_with(|| orbit.camera(presenter.player_feet(), -1.2, ground));
        let mut texts: Vec<ScreenText> = crate::app::hud::bout_text(cur.bout(), size.0 as f32 / scale)
            .into_iter()
            .collect();
        crate::app::hud::scaled(&mut texts, scale);
        let (mut draws, mut skeletons) = (Vec::new(), Vec::new());
        let frame = presenter.frame(&cur, camera, false, &texts, &mut draws, &mut skeletons);
        renderer.render(&frame, &target.view);
        frames.push(rgb_frame(&renderer, &target)?);
    }
    write_apng(out, size, &frames, 15).map_err(|e| vec![format!("{}:0: cannot write: {e}", out.display())])
}
