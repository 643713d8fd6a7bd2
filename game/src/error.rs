//! The game's file errors: every file the game reads fails with the file
//! and the line. The type is the engine's, shared by every loader.

pub use engine::error::{FileError, line_of, read_text};
