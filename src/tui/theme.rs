//! Colour themes (`themes/*.toml`, built in at compile time; `--theme NAME|PATH`; NO_COLOR).
//!
//! OWNER: tui-view helper.
