//! Ossos in the browser: the game and its simulation, the assets inside the
//! module, run by the page (`index.html`).
//!
//! - [`run`]: what the page asks, as pure functions over an assets folder:
//!   a headless run (its `state-hash` line exactly as `ossos play --headless`
//!   prints it, and its recording), a replay verified.
//! - `exports` (wasm32 only): those functions behind `extern "C"` entry
//!   points; text goes in and out through buffers in the module's memory.
//! - `play` (wasm32 only): the game drawn on a canvas, through wasm-bindgen
//!   (wgpu and winit reach the browser's APIs through it).
//! - [`bundled`]: the assets, built in by `build.rs`, mounted as the files
//!   `engine::file` reads where there is no filesystem.

pub mod run;

#[cfg(target_arch = "wasm32")]
mod exports;
#[cfg(target_arch = "wasm32")]
mod play;

/// The folder the bundled assets lie in (`assets/...`).
pub const ASSETS: &str = "assets";

mod bundle {
    include!(concat!(env!("OUT_DIR"), "/bundle.rs"));
}

/// The bundled assets as an [`engine::bundle::Bundle`].
#[must_use]
pub fn bundled() -> engine::bundle::Bundle {
    let mut b = engine::bundle::Bundle::default();
    for (path, bytes) in bundle::FILES {
        b.insert(path, bytes);
    }
    b
}
