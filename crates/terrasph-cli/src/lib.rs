//! The `terrasph` command line as a library: [`main_with_args`] parses the
//! arguments, sets up logging, runs the command and turns its outcome into
//! an exit code.
//!
//! Exit codes: 0 success; 1 a run that failed while stepping (e.g. an
//! instability — frames written so far and `summary.json` stay) or a
//! validation check outside its tolerance; 2 bad
//! input (scenario problems, missing file, bad `--set`, unwritable output,
//! bad command-line arguments). Errors are printed to stderr as
//! `error: <message>`; a user mistake never panics.
#![deny(missing_docs)]

pub mod check_cmd;
pub mod cli;
pub mod drive;
pub mod error;
pub mod logging;
pub mod progress;
pub mod ranks;
pub mod render_cmd;
pub mod resume_cmd;
pub mod run_cmd;
pub mod study_cmd;
pub mod validate_cmd;

use std::ffi::OsString;
use std::io::Write as _;
use std::process::ExitCode;

use clap::Parser as _;

pub use cli::{Cli, Command};
pub use error::{CliError, FailureKind};

/// Parses `args` (program name first), runs the command and returns the
/// exit code; errors are printed to stderr.
pub fn main_with_args(args: impl IntoIterator<Item = OsString>) -> ExitCode {
    install_panic_hook();
    let cli = match Cli::try_parse_from(args) {
        Ok(cli) => cli,
        Err(e) => {
            // --help and --version print to stdout and exit 0; usage errors exit 2.
            let _ = e.print();
            return ExitCode::from(e.exit_code().clamp(0, 255) as u8);
        }
    };
    logging::init(cli.verbosity);
    match run(&cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            let _ = writeln!(std::io::stderr(), "error: {e}");
            e.exit_code()
        }
    }
}

/// Runs the parsed command.
pub fn run(cli: &Cli) -> Result<(), CliError> {
    if !matches!(cli.command, Command::Run(_))
        && let Some(n) = ranks::launched_size().filter(|&n| n > 1)
    {
        // every rank would do the whole command, into the same files
        return Err(CliError::bad_input(anyhow::anyhow!(
            "launched as one of {n} MPI ranks: only `terrasph run` runs over several ranks; run this command without mpirun"
        )));
    }
    match &cli.command {
        Command::Run(args) => run_cmd::run(args, cli.verbosity),
        Command::Check(args) => check_cmd::check(args),
        Command::Validate(args) => validate_cmd::validate(args, cli.verbosity),
        Command::Study(args) => study_cmd::study(args, cli.verbosity),
        Command::Render(args) => render_cmd::render(args, cli.verbosity),
    }
}

/// Replaces the default panic message (which invites the user to set
/// `RUST_BACKTRACE`) with a short note that this is a bug. A backtrace is
/// still printed when `RUST_BACKTRACE` asks for one.
fn install_panic_hook() {
    std::panic::set_hook(Box::new(|info| {
        let payload = info
            .payload()
            .downcast_ref::<&str>()
            .map(|s| (*s).to_string())
            .or_else(|| info.payload().downcast_ref::<String>().cloned())
            .unwrap_or_else(|| "unknown cause".to_string());
        let place = info.location().map(|l| format!(" at {}:{}", l.file(), l.line())).unwrap_or_default();
        let backtrace = std::backtrace::Backtrace::capture();
        let mut stderr = std::io::stderr();
        let _ = writeln!(stderr, "error: internal error{place}: {payload}");
        let _ = writeln!(stderr, "this is a bug in terrasph, please report it");
        if backtrace.status() == std::backtrace::BacktraceStatus::Captured {
            let _ = writeln!(stderr, "{backtrace}");
        }
    }));
}
