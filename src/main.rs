//! The `potroll` binary: parses the command line and maps failures to exit codes
//! (0 success, 1 bad input, 2 bad usage).
//!
//! The library forbids `unsafe`; the binary denies it but for one measured exception, the
//! allocator's settings ([`tune_malloc`]).
#![deny(unsafe_code)]

use clap::{CommandFactory, FromArgMatches};
use potroll::cli::{Cli, Failure, SHORT_USAGE, run};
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
    match run(cli, &matches) {
        Ok(()) => ExitCode::SUCCESS,
        Err(Failure::Input(e)) => {
            eprintln!("potroll: error: {e}");
            ExitCode::from(1)
        }
        Err(Failure::Usage(e)) => {
            eprintln!("potroll: error: {e}");
            ExitCode::from(2)
        }
    }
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
        _ => {}
    }
    eprintln!("potroll: error: {} (see potroll --help)", one_line(&e));
    ExitCode::from(2)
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
/// of 0.1–30 MB stage after stage, so stage after stage the kernel faulted in and zeroed new
/// pages for memory the process had just freed. With the mmap threshold at 32 MiB (glibc's
/// largest) and the trim threshold at 256 MiB the heap reuses them: measured on the 87.6k
/// vase (`perf stat -e page-faults,task-clock potroll unroll`), page faults 30k → 23k and CPU
/// 453–513 → 430–446 ms; on the 2 M vase system time 0.89–1.63 → 0.71–0.78 s and wall
/// 2.45–3.32 → 2.28–2.37 s, for 1–3 % more peak memory (README, Performance).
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
