//! The subcommands' work: each loads what it needs through the library and puts what it
//! finds into words. `main.rs` keeps the flags and the dispatch.

pub mod bench;
pub mod check;
pub mod log_lines;
pub mod render;
