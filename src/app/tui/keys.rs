//! The one key table: it binds keys to actions and feeds the help screen, so the two never
//! disagree.
//!
//! [`BINDINGS`] lists, for every [`Action`], the key chords that trigger it and the help text
//! shown by `?`. [`action_for`] reads the same table, and the `keys` label of each row is the
//! chords' labels joined by `/` (a test checks it), so the help can never name a key that does
//! something else.
//!
//! Matching rules: a character key matches whatever the terminal says about Shift (terminals
//! disagree on whether `K` or `+` arrive with the Shift flag; the character itself carries
//! it), but Ctrl and Alt must be exactly as listed; a non-character key (arrows) matches its
//! modifiers exactly, so Shift+↑ and ↑ are different chords. Key releases are ignored.

use crate::app::tui::app::Action;
use crossterm::event::{KeyCode, KeyEvent, KeyEventKind, KeyModifiers};

/// One key chord: a key and the modifiers held with it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Chord {
    pub code: KeyCode,
    pub mods: KeyModifiers,
}

impl Chord {
    /// A plain key.
    pub const fn key(code: KeyCode) -> Chord {
        Chord {
            code,
            mods: KeyModifiers::NONE,
        }
    }

    /// A character key.
    pub const fn ch(c: char) -> Chord {
        Chord::key(KeyCode::Char(c))
    }

    /// A key with Shift.
    pub const fn shift(code: KeyCode) -> Chord {
        Chord {
            code,
            mods: KeyModifiers::SHIFT,
        }
    }

    /// A character with Ctrl.
    pub const fn ctrl(c: char) -> Chord {
        Chord {
            code: KeyCode::Char(c),
            mods: KeyModifiers::CONTROL,
        }
    }

    /// Does `event` press this chord? (See the module doc for the Shift rule.)
    pub fn matches(&self, event: &KeyEvent) -> bool {
        let relevant = |m: KeyModifiers| match self.code {
            KeyCode::Char(_) => m & (KeyModifiers::CONTROL | KeyModifiers::ALT),
            _ => m & (KeyModifiers::CONTROL | KeyModifiers::ALT | KeyModifiers::SHIFT),
        };
        let code = match (event.code, self.code) {
            // Some terminals send Ctrl-R as Char('R') with Ctrl (and Shift): fold the case
            // of Ctrl chords only, since `K` and `k` are different plain keys.
            (KeyCode::Char(c), KeyCode::Char(_))
                if event.modifiers.contains(KeyModifiers::CONTROL) =>
            {
                KeyCode::Char(c.to_ascii_lowercase())
            }
            (code, _) => code,
        };
        code == self.code && relevant(event.modifiers) == relevant(self.mods)
    }

    /// The chord as the help shows it: `↑`, `Shift+↑`, `Ctrl-r`, `k`.
    #[cfg(test)]
    pub fn label(&self) -> String {
        let key = match self.code {
            KeyCode::Up => "↑".to_string(),
            KeyCode::Down => "↓".to_string(),
            KeyCode::Left => "←".to_string(),
            KeyCode::Right => "→".to_string(),
            KeyCode::Esc => "Esc".to_string(),
            KeyCode::Enter => "Enter".to_string(),
            KeyCode::Char(c) => c.to_string(),
            other => format!("{other:?}"),
        };
        let mut out = String::new();
        if self.mods.contains(KeyModifiers::CONTROL) {
            out.push_str("Ctrl-");
        }
        if self.mods.contains(KeyModifiers::ALT) {
            out.push_str("Alt-");
        }
        if self.mods.contains(KeyModifiers::SHIFT) {
            out.push_str("Shift+");
        }
        out.push_str(&key);
        out
    }
}

/// One row of the key table.
#[derive(Clone, Copy, Debug)]
pub struct Binding {
    /// The keys as shown in the help, e.g. `"↑/k"`: the chords' labels joined by `/`.
    pub keys: &'static str,
    /// The chords that trigger `action`.
    pub chords: &'static [Chord],
    pub action: Action,
    /// What the action does, for the help screen.
    pub help: &'static str,
}

/// Every key binding, in the order the help lists them.
pub const BINDINGS: &[Binding] = &[
    Binding {
        keys: "↑/k",
        chords: &[Chord::key(KeyCode::Up), Chord::ch('k')],
        action: Action::SelectUp,
        help: "select the fragment above",
    },
    Binding {
        keys: "↓/j",
        chords: &[Chord::key(KeyCode::Down), Chord::ch('j')],
        action: Action::SelectDown,
        help: "select the fragment below",
    },
    Binding {
        keys: "+/=",
        chords: &[Chord::ch('+'), Chord::ch('=')],
        action: Action::EpsUp,
        help: "raise ε by 0.02",
    },
    Binding {
        keys: "-/_",
        chords: &[Chord::ch('-'), Chord::ch('_')],
        action: Action::EpsDown,
        help: "lower ε by 0.02",
    },
    Binding {
        keys: "Shift+↑/K",
        chords: &[Chord::shift(KeyCode::Up), Chord::ch('K')],
        action: Action::EpsUpFine,
        help: "raise ε by 0.005",
    },
    Binding {
        keys: "Shift+↓/J",
        chords: &[Chord::shift(KeyCode::Down), Chord::ch('J')],
        action: Action::EpsDownFine,
        help: "lower ε by 0.005",
    },
    Binding {
        keys: "m",
        chords: &[Chord::ch('m')],
        action: Action::MergeEq6,
        help: "merge (Eq. 6 neighbour)",
    },
    Binding {
        keys: "[",
        chords: &[Chord::ch('[')],
        action: Action::MergeBelow,
        help: "merge with the one below",
    },
    Binding {
        keys: "]",
        chords: &[Chord::ch(']')],
        action: Action::MergeAbove,
        help: "merge with the one above",
    },
    Binding {
        keys: "x",
        chords: &[Chord::ch('x')],
        action: Action::Split,
        help: "split a merged fragment",
    },
    Binding {
        keys: "a",
        chords: &[Chord::ch('a')],
        action: Action::AutoMerge,
        help: "automatic merging on/off",
    },
    Binding {
        keys: "s",
        chords: &[Chord::ch('s')],
        action: Action::CycleSegment,
        help: "cuts for fidelity / paper",
    },
    Binding {
        keys: "t",
        chords: &[Chord::ch('t')],
        action: Action::ToggleCut,
        help: "toggle the crossing above",
    },
    Binding {
        keys: "</,",
        chords: &[Chord::ch('<'), Chord::ch(',')],
        action: Action::SeamLeft,
        help: "rotate the seam −15°",
    },
    Binding {
        keys: ">/.",
        chords: &[Chord::ch('>'), Chord::ch('.')],
        action: Action::SeamRight,
        help: "rotate the seam +15°",
    },
    Binding {
        keys: "v",
        chords: &[Chord::ch('v')],
        action: Action::CycleModel,
        help: "cycle the surface model",
    },
    Binding {
        keys: "f",
        chords: &[Chord::ch('f')],
        action: Action::Flip,
        help: "turn the pot upside down",
    },
    Binding {
        keys: "p",
        chords: &[Chord::ch('p')],
        action: Action::TogglePreview,
        help: "show/hide the preview",
    },
    Binding {
        keys: "g",
        chords: &[Chord::ch('g')],
        action: Action::CycleGraphics,
        help: "cycle preview graphics",
    },
    Binding {
        keys: "e",
        chords: &[Chord::ch('e')],
        action: Action::Export,
        help: "export sheet and files",
    },
    Binding {
        keys: "u",
        chords: &[Chord::ch('u')],
        action: Action::Undo,
        help: "undo the last change",
    },
    Binding {
        keys: "Ctrl-r",
        chords: &[Chord::ctrl('r')],
        action: Action::Redo,
        help: "redo",
    },
    Binding {
        keys: "?",
        chords: &[Chord::ch('?')],
        action: Action::Help,
        help: "show/hide this help",
    },
    Binding {
        keys: "q",
        chords: &[Chord::ch('q')],
        action: Action::Quit,
        help: "quit (asks first)",
    },
    Binding {
        keys: "Ctrl-c",
        chords: &[Chord::ctrl('c')],
        action: Action::ForceQuit,
        help: "quit now",
    },
];

/// The action `event` triggers, from [`BINDINGS`]; `None` for unbound keys and releases.
pub fn action_for(event: &KeyEvent) -> Option<Action> {
    if event.kind == KeyEventKind::Release {
        return None;
    }
    BINDINGS
        .iter()
        .find(|b| b.chords.iter().any(|c| c.matches(event)))
        .map(|b| b.action)
}

/// The help screen's rows, `(keys, what they do)`, in table order.
pub fn help_rows() -> impl Iterator<Item = (&'static str, &'static str)> {
    BINDINGS.iter().map(|b| (b.keys, b.help))
}

/// The binding of `action` (for a short hint in the status line).
pub fn binding_of(action: Action) -> Option<&'static Binding> {
    BINDINGS.iter().find(|b| b.action == action)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn press(code: KeyCode, mods: KeyModifiers) -> KeyEvent {
        KeyEvent::new(code, mods)
    }

    #[test]
    fn every_chord_maps_back_to_its_own_action() {
        for b in BINDINGS {
            assert!(!b.chords.is_empty(), "{:?} has no key", b.action);
            for c in b.chords {
                assert_eq!(
                    action_for(&press(c.code, c.mods)),
                    Some(b.action),
                    "{}",
                    c.label()
                );
            }
        }
    }

    #[test]
    fn the_help_label_is_exactly_the_chords() {
        for b in BINDINGS {
            let label: Vec<String> = b.chords.iter().map(Chord::label).collect();
            assert_eq!(b.keys, label.join("/"), "{:?}", b.action);
            assert!(!b.help.is_empty());
        }
        assert_eq!(help_rows().count(), BINDINGS.len());
        // The steps the help quotes are the ones `update` uses.
        let help = |a| binding_of(a).map_or("", |b| b.help);
        use crate::app::tui::app::{EPS_FINE_STEP, EPS_STEP, SEAM_STEP_DEG};
        assert!(help(Action::EpsUp).contains(&EPS_STEP.to_string()));
        assert!(help(Action::EpsDown).contains(&EPS_STEP.to_string()));
        assert!(help(Action::EpsUpFine).contains(&EPS_FINE_STEP.to_string()));
        assert!(help(Action::EpsDownFine).contains(&EPS_FINE_STEP.to_string()));
        assert!(help(Action::SeamLeft).contains(&format!("{SEAM_STEP_DEG}°")));
        assert!(help(Action::SeamRight).contains(&format!("{SEAM_STEP_DEG}°")));
    }

    #[test]
    fn no_two_bindings_share_a_key_and_every_action_is_bound_once() {
        let chords: Vec<(usize, Chord)> = BINDINGS
            .iter()
            .enumerate()
            .flat_map(|(i, b)| b.chords.iter().map(move |c| (i, *c)))
            .collect();
        for (i, a) in &chords {
            for (j, b) in &chords {
                if i != j {
                    // Not the same chord, and no event presses both.
                    assert!(!a.matches(&press(b.code, b.mods)), "{}", a.label());
                }
            }
        }
        let actions = [
            Action::SelectUp,
            Action::SelectDown,
            Action::EpsUp,
            Action::EpsDown,
            Action::EpsUpFine,
            Action::EpsDownFine,
            Action::MergeEq6,
            Action::MergeBelow,
            Action::MergeAbove,
            Action::Split,
            Action::AutoMerge,
            Action::CycleSegment,
            Action::ToggleCut,
            Action::SeamLeft,
            Action::SeamRight,
            Action::CycleModel,
            Action::Flip,
            Action::TogglePreview,
            Action::CycleGraphics,
            Action::Export,
            Action::Undo,
            Action::Redo,
            Action::Help,
            Action::Quit,
            Action::ForceQuit,
        ];
        assert_eq!(actions.len(), BINDINGS.len());
        for a in actions {
            assert_eq!(
                BINDINGS.iter().filter(|b| b.action == a).count(),
                1,
                "{a:?}"
            );
            assert_eq!(binding_of(a).map(|b| b.action), Some(a));
        }
    }

    #[test]
    fn shift_and_ctrl_follow_the_terminal_quirks() {
        let s = KeyModifiers::SHIFT;
        let c = KeyModifiers::CONTROL;
        // Shifted characters arrive with or without the Shift flag.
        assert_eq!(
            action_for(&press(KeyCode::Char('K'), s)),
            Some(Action::EpsUpFine)
        );
        assert_eq!(
            action_for(&press(KeyCode::Char('+'), s)),
            Some(Action::EpsUp)
        );
        assert_eq!(
            action_for(&press(KeyCode::Char('?'), s)),
            Some(Action::Help)
        );
        // Arrows: Shift changes the action.
        assert_eq!(
            action_for(&press(KeyCode::Up, KeyModifiers::NONE)),
            Some(Action::SelectUp)
        );
        assert_eq!(
            action_for(&press(KeyCode::Down, s)),
            Some(Action::EpsDownFine)
        );
        // Ctrl is required and exact; Ctrl-R with Shift is still redo.
        assert_eq!(
            action_for(&press(KeyCode::Char('r'), c)),
            Some(Action::Redo)
        );
        assert_eq!(
            action_for(&press(KeyCode::Char('R'), c | s)),
            Some(Action::Redo)
        );
        assert_eq!(
            action_for(&press(KeyCode::Char('r'), KeyModifiers::NONE)),
            None
        );
        assert_eq!(
            action_for(&press(KeyCode::Char('c'), c)),
            Some(Action::ForceQuit)
        );
        assert_eq!(action_for(&press(KeyCode::Char('q'), c)), None);
        assert_eq!(
            action_for(&press(KeyCode::Char('q'), KeyModifiers::ALT)),
            None
        );
        // Releases do nothing.
        let mut release = press(KeyCode::Char('q'), KeyModifiers::NONE);
        release.kind = KeyEventKind::Release;
        assert_eq!(action_for(&release), None);
        assert_eq!(
            action_for(&press(KeyCode::Char('z'), KeyModifiers::NONE)),
            None
        );
    }
}
