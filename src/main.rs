//! The `potroll` binary: parses the command line and maps failures to exit codes
//! (0 success, 1 bad input, 2 bad usage).

use clap::{CommandFactory, FromArgMatches};
use potroll::cli::{Cli, Failure, run};
use std::process::ExitCode;

fn main() -> ExitCode {
    let matches = Cli::command().get_matches();
    let cli = match Cli::from_arg_matches(&matches) {
        Ok(cli) => cli,
        Err(e) => e.exit(),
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
