//! The demo as a player sees it: start-up (`loading`), the snapshot the
//! renderer reads (`snapshot`), the presenter that poses it on the engine's
//! fast path (`presenter`), the heads-up texts (`hud`), the pause menu
//! (`menu`), the window loop (`window`) and headless pictures (`shot`, the
//! walk cycle, linear beside smooth, `walk`, the climb, `climb`, and a
//! bout, `bout`); the viewer of imported libraries (`viewer`).

mod bout;
mod camera;
mod climb;
mod hud;
mod loading;
mod menu;
mod presenter;
mod shot;
mod snapshot;
mod terrain;
mod viewer;
mod walk;
mod window;

pub use bout::bout;
pub use climb::climb;
pub use loading::Loaded;
pub use presenter::Presenter;
pub use shot::{ShotView, contact_sheet, shot};
pub use snapshot::Snapshot;
pub use viewer::{OnBody, ViewFiles, ViewScene, load_scene, run_view, view_pixels, view_shot};
pub use walk::walk_cycle;
pub use window::{WindowRun, run_window};
