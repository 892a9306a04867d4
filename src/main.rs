//! The `potroll` binary: parses the command line and maps failures to exit codes
//! (0 success, 1 bad input, 2 bad usage).
//!
//! The library forbids `unsafe`; the binary denies it but for one measured exception, the
//! allocator's settings ([`tune_malloc`]).
#![deny(unsafe_code)]

mod app;

use app::cli::{Cli, Failure, SHORT_USAGE, run};
use clap::{CommandFactory, FromArgMatches};
use std::process::ExitCode;

fn main() -> ExitCode {
    tune_malloc();
    let matches = match Cli::command().try_get_matches() {
        Ok(m) => m,
        Err(e) => return usage_error(e),
    };
    let cli = match Cli::from_arg_matches(&matches) {
        Ok(cli) => cli,
        Err(e) => return usage_error(e),
    };
    let interactive = match &cli.command {
        None => true,
        Some(command) => matches!(command, app::cli::Command::Tui { .. }),
    };
    if !interactive {
        // The TUI handles these signals itself (it restores the terminal first).
        clean_up_on_signals();
    }
    match run(cli, &matches) {
        Ok(()) => ExitCode::SUCCESS,
        Err(Failure::Input(e)) => {
            eprintln!("potroll: error: {}", app::cli::describe(&e));
            ExitCode::from(1)
        }
        Err(Failure::Usage(e)) => {
            eprintln!("potroll: error: {}", app::cli::describe(&e));
            ExitCode::from(2)
        }
    }
}

/// On SIGINT, SIGTERM or SIGHUP: removes the temporary files being written (a run stopped
/// while writing leaves nothing behind) and exits with 128 + the signal's number, as a shell
/// reports a process ended by a signal.
fn clean_up_on_signals() {
    use signal_hook::consts::{SIGHUP, SIGINT, SIGTERM};
    let Ok(mut signals) = signal_hook::iterator::Signals::new([SIGINT, SIGTERM, SIGHUP]) else {
        return;
    };
    std::thread::spawn(move || {
        if let Some(signal) = signals.forever().next() {
            potroll::io::output::atomic::remove_live_temporaries();
            std::process::exit(128 + signal);
        }
    });
}

/// Help and version print as clap prints them; `potroll` alone prints the short usage
/// ([`SHORT_USAGE`]) on stderr (exit 2); a usage error is one line on stderr (exit 2), like
/// every other error of potroll.
fn usage_error(e: clap::Error) -> ExitCode {
    use clap::error::ErrorKind;
    match e.kind() {
        ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand => {
            eprint!("{SHORT_USAGE}");
            return ExitCode::from(2);
        }
        ErrorKind::DisplayHelp | ErrorKind::DisplayVersion => e.exit(),
        // `potroll unrol pot.obj`: clap takes `unrol` for the model and finds a second one;
        // say what it is (a mistyped command), not that two arguments conflict.
        ErrorKind::ArgumentConflict => {
            if let Some(word) = std::env::args().nth(1).filter(|w| {
                !w.starts_with('-') && !std::path::Path::new(w).exists() && !w.contains('.')
            }) {
                eprintln!(
                    "potroll: error: {} (see potroll --help)",
                    app::cli::not_a_command(&word)
                );
                return ExitCode::from(2);
            }
        }
        _ => {}
    }
    let mut message = one_line(&e);
    if e.kind() == ErrorKind::MissingRequiredArgument {
        message.push_str(&missing_values());
    }
    eprintln!("potroll: error: {message} (see potroll --help)");
    ExitCode::from(2)
}

/// For a command missing a positional argument that takes one of a few values (`potroll
/// sample`): "; KIND is one of vase, bowl, …".
fn missing_values() -> String {
    let command = Cli::command();
    let Some(sub) = std::env::args()
        .nth(1)
        .and_then(|name| command.find_subcommand(&name).cloned())
    else {
        return String::new();
    };
    sub.get_positionals()
        .filter(|a| a.is_required_set())
        .filter_map(|a| {
            let values: Vec<String> = a
                .get_possible_values()
                .iter()
                .filter(|v| !v.is_hide_set())
                .map(|v| v.get_name().to_string())
                .collect();
            let name = a.get_value_names()?.first()?.to_string();
            (!values.is_empty()).then(|| format!("; {name} is one of {}", values.join(", ")))
        })
        .collect()
}

/// clap's message up to its usage block as one line: its own lines joined by spaces, each
/// "tip:" a sentence of its own after "; ".
fn one_line(e: &clap::Error) -> String {
    let text = e.render().to_string();
    let mut message = String::new();
    for line in text
        .lines()
        .take_while(|l| !l.starts_with("Usage:") && !l.starts_with("For more information"))
        .map(str::trim)
        .filter(|l| !l.is_empty())
    {
        if !message.is_empty() {
            message.push_str(if line.starts_with("tip:") { "; " } else { " " });
        }
        message.push_str(line);
    }
    match message.strip_prefix("error: ") {
        Some(rest) => rest.to_string(),
        None => message,
    }
}

/// glibc's malloc maps every block above its mmap threshold (128 KiB at first, raised as
/// mapped blocks are freed) afresh and unmaps it when freed, and gives free memory at the top
/// of the heap back to the system above 128 KiB. A run of potroll allocates and frees buffers
/// of 0.1–30 MB stage after stage, so stage after stage the kernel would fault in and zero
/// new pages for memory the process had just freed. With the mmap threshold at 32 MiB
/// (glibc's largest) and the trim threshold at 256 MiB the heap reuses them, for a little
/// more peak memory.
#[cfg(all(target_os = "linux", target_env = "gnu"))]
#[allow(unsafe_code)]
fn tune_malloc() {
    // SAFETY: `mallopt` takes two integers and only changes malloc's parameters (a value it
    // refuses leaves them as they were); it is called first thing in `main`, before any other
    // thread exists.
    unsafe {
        libc::mallopt(libc::M_MMAP_THRESHOLD, 32 << 20);
        libc::mallopt(libc::M_TRIM_THRESHOLD, 256 << 20);
    }
}

#[cfg(not(all(target_os = "linux", target_env = "gnu")))]
fn tune_malloc() {}
