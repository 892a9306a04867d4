//! The `potroll` binary: parses the command line and maps failures to exit codes
//! (0 success, 1 bad input, 2 bad usage).

use clap::Parser;
use potroll::cli::{Cli, Failure, run};
use std::process::ExitCode;

fn main() -> ExitCode {
    let cli = Cli::parse();
    match run(cli) {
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
