//! `terrasph validate`: run the validation cases, print the table of checks, write the
//! report; a thin wrapper around [`terrasph_validation::run`].

use std::io::Write as _;

use terrasph_validation::Case;

use crate::cli::{ValidateArgs, Verbosity};
use crate::error::CliError;

/// Runs `terrasph validate`. Exit 0 if every check passes; 1 if one fails (listed with its
/// numbers) or a run fails; 2 if the output folder cannot be written.
pub fn validate(args: &ValidateArgs, verbosity: Verbosity) -> Result<(), CliError> {
    let cases: Vec<Case> = if args.cases.is_empty() { Case::ALL.to_vec() } else { args.cases.clone() };
    let quiet = verbosity.quiet;
    let report = terrasph_validation::run(&cases, &args.out, |msg| {
        if !quiet {
            let _ = writeln!(std::io::stderr(), "{msg}");
        }
    })
    .map_err(|e| if e.is_output_error() { CliError::bad_input(e) } else { CliError::run_failed(e) })?;
    let _ = write!(std::io::stdout(), "{}", report.text_table());
    let _ = writeln!(std::io::stdout(), "report: {}", args.out.join("report.md").display());
    let failures = report.failures();
    if failures.is_empty() {
        return Ok(());
    }
    let list: Vec<String> = failures
        .iter()
        .map(|(case, c)| {
            format!("{case}: {} = {} (error {}, tolerance {})", c.observable, c.value, c.error, c.tolerance)
        })
        .collect();
    Err(CliError::run_failed(anyhow::anyhow!(
        "{} validation check(s) failed:\n  {}",
        failures.len(),
        list.join("\n  ")
    )))
}
