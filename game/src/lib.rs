//! Ossos, the game: the window and its presenter, headless shots, the
//! devices (gamepad and keyboard mapped to the simulation's actions), the
//! bodies' meshes, the asset generator and the `ossos` command line. What
//! the game decides lives in the `sim` crate; what it draws, in the
//! engine's renderer.

pub mod app;
pub mod author;
pub mod bodies;
pub mod check;
pub mod cli;
pub mod devices;
pub mod feet;
pub mod headless;
pub mod import;
pub mod output;
pub mod poses;
pub mod trace;
pub mod view;
