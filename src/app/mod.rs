//! The application around the library: the command line, the terminal UI, collections, session
//! files and the bench. Nothing here computes geometry; both front ends drive
//! [`potroll::pipeline`].

pub mod bench;
pub mod cli;
pub mod collection;
pub mod flags;
pub mod session;
pub mod tui;
