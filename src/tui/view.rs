//! Rendering: a pure function of [`crate::tui::app::App`].
//!
//! OWNER: tui-view helper.
