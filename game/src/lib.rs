//! Ossos, the game: the window, the viewer, the devices, the bodies' meshes and the command line.
//!
//! The window and its presenter (`app`), the viewer of imported libraries
//! (`viewer`), the devices (gamepad and keyboard mapped to the simulation's
//! actions), the bodies' meshes, and the `ossos` command line (`cli`) with its
//! subcommands (`command`). What the game decides lives in the `sim` crate;
//! what it draws, in the engine's renderer. In the browser (wasm32) the
//! crate is the window alone: no command line, no viewer.

pub mod app;
#[cfg(not(target_arch = "wasm32"))]
pub mod cli;
#[cfg(not(target_arch = "wasm32"))]
pub mod command;
pub mod devices;
#[cfg(not(target_arch = "wasm32"))]
pub mod library;
pub mod meshes;
pub mod output;
#[cfg(not(target_arch = "wasm32"))]
pub mod viewer;
