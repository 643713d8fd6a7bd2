//! The demo as a player sees it: start-up, snapshot, presenter, camera, terrain, HUD, menu, window.
//!
//! Start-up (`loading`), the snapshot the renderer reads (`snapshot`), the
//! presenter that poses it on the engine's fast path (`presenter`), the camera
//! (`camera`), the names of swaps over the characters (`callouts`), the
//! terrain's meshes (`terrain`), the heads-up texts (`hud`),
//! the pause menu (`menu`), a window's surface (`surface`, which the viewer
//! shares) and the window loop (`window`).

mod callouts;
pub(crate) mod camera;
pub(crate) mod hud;
mod loading;
mod menu;
mod presenter;
mod snapshot;
pub(crate) mod surface;
mod terrain;
mod window;

#[cfg(not(target_arch = "wasm32"))]
pub use loading::offscreen_renderer;
pub use loading::{Loaded, render_error};
pub use presenter::Presenter;
pub use snapshot::Snapshot;
pub use window::{WindowRun, run_window};
