//! Ossos, the game: its content loading (point files, transition tables),
//! the authoring of its assets, and the `ossos` command line.

pub mod app;
pub mod author;
pub mod check;
pub mod cli;
pub mod content;
pub mod error;
pub mod replay;
pub mod sim;
pub mod table;
