//! The Ossos simulation: everything the game *decides*, at a fixed 60 Hz tick.
//!
//! It is a pure function of its content, seed and the player's inputs.
//!
//! - [`content`]: loading the content at start-up (the paper's *leitura de
//!   arquivos* and *criação de estruturas*), all but meshes and fonts.
//! - [`body`]: a body's definition (`body.toml`): its proportions (D6), its
//!   legs (D10) and what it wears.
//! - [`table`]: the transition index table (*tabela de indexação*).
//! - [`machine`]: character state machines, in data, that ask the table.
//! - [`world`]: the arena's characters and the tick (AI, animation,
//!   motion over the ground).
//! - [`input`]: the player's input as actions and per-tick samples; no
//!   device (the game maps gilrs and winit events to [`input::Action`]s).
//! - [`hash`]: the state hash (FNV-1a 64 over exact bits).
//! - [`replay`]: recording, replaying and verifying runs.
//! - [`autopilot`]: a scripted player for tests and demos.
//! - [`bout`]: a headless bout and the scripted players that fight it
//!   (`ossos bout`).
//! - [`files`]: the one directory walk.
//! - [`fnv`]: FNV-1a 64, the hash of everything stored.
//!
//! The crate's dependency tree is its boundary: the engine without its
//! `render` feature, and neither wgpu, winit nor gilrs (a test runs `cargo
//! tree` to keep it so). The game copies a snapshot of the [`world::World`]
//! each tick for its renderer; nothing here reads a device, and no result
//! depends on a clock (only the thread pool's waits are timed).

pub mod autopilot;
pub mod body;
pub mod bout;
pub mod content;
pub mod error;
pub mod files;
pub mod fnv;
pub mod input;
pub mod machine;
pub mod replay;
pub mod table;
pub mod world;

pub use content::Content;
pub use world::{TICK_HZ, World, hash};
