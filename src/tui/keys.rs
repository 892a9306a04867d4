//! The one key table: it binds keys to actions and feeds the help screen, so the two never
//! disagree.
//!
//! OWNER: tui-logic helper.

// TEMPORARY STUB (tuiview): replaced by the tuilogic branch
use crate::tui::app::Action;
use crossterm::event::{KeyCode, KeyEvent, KeyModifiers};

/// One key binding: the keys as shown in the help, the action, the help text.
pub struct Binding {
    pub keys: &'static str,
    pub action: Action,
    pub help: &'static str,
}

const BINDINGS: &[Binding] = &[
    Binding {
        keys: "↑",
        action: Action::SelectUp,
        help: "select the segment above",
    },
    Binding {
        keys: "↓",
        action: Action::SelectDown,
        help: "select the segment below",
    },
    Binding {
        keys: "+",
        action: Action::EpsUp,
        help: "raise ε",
    },
    Binding {
        keys: "-",
        action: Action::EpsDown,
        help: "lower ε",
    },
    Binding {
        keys: "m",
        action: Action::MergeEq6,
        help: "merge (Eq. 6 neighbour)",
    },
    Binding {
        keys: "[",
        action: Action::MergeBelow,
        help: "merge with the segment below",
    },
    Binding {
        keys: "]",
        action: Action::MergeAbove,
        help: "merge with the segment above",
    },
    Binding {
        keys: "x",
        action: Action::Split,
        help: "split a merged segment",
    },
    Binding {
        keys: "a",
        action: Action::AutoMerge,
        help: "automatic merging on/off",
    },
    Binding {
        keys: "t",
        action: Action::ToggleCut,
        help: "cut above the selection off/on",
    },
    Binding {
        keys: "<",
        action: Action::SeamLeft,
        help: "rotate the seam left",
    },
    Binding {
        keys: ">",
        action: Action::SeamRight,
        help: "rotate the seam right",
    },
    Binding {
        keys: "v",
        action: Action::CycleModel,
        help: "surface model",
    },
    Binding {
        keys: "f",
        action: Action::Flip,
        help: "turn the pot upside down",
    },
    Binding {
        keys: "p",
        action: Action::TogglePreview,
        help: "show/hide the preview",
    },
    Binding {
        keys: "e",
        action: Action::Export,
        help: "export the four files",
    },
    Binding {
        keys: "u",
        action: Action::Undo,
        help: "undo",
    },
    Binding {
        keys: "U",
        action: Action::Redo,
        help: "redo",
    },
    Binding {
        keys: "?",
        action: Action::Help,
        help: "this help",
    },
    Binding {
        keys: "q",
        action: Action::Quit,
        help: "quit",
    },
    Binding {
        keys: "Ctrl-c",
        action: Action::ForceQuit,
        help: "quit now",
    },
];

/// Every binding, in the order the help lists them.
pub fn bindings() -> &'static [Binding] {
    BINDINGS
}

/// The action bound to a key press, if any.
pub fn action_for(ev: &KeyEvent) -> Option<Action> {
    if ev.modifiers.contains(KeyModifiers::CONTROL) {
        return (ev.code == KeyCode::Char('c')).then_some(Action::ForceQuit);
    }
    let key = match ev.code {
        KeyCode::Up => "↑",
        KeyCode::Down => "↓",
        KeyCode::Char(c) => {
            return BINDINGS
                .iter()
                .find(|b| b.keys.len() == c.len_utf8() && b.keys.starts_with(c))
                .map(|b| b.action);
        }
        _ => return None,
    };
    BINDINGS.iter().find(|b| b.keys == key).map(|b| b.action)
}
// END TEMPORARY STUB (tuiview)
