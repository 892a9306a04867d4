//! The one key table: it binds keys to actions and feeds the help screen, so the two never
//! disagree.
//!
//! OWNER: tui-logic helper.
