//! Errors and validation problems.

use std::fmt;
use std::path::PathBuf;

/// One violated validation rule.
///
/// Displays as `<path>: <message>`, e.g.
/// `materials.water.density: density must be positive, got -1000 kg/m³`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Problem {
    /// Dotted location of the offending value, e.g. `materials.water.density`,
    /// `bodies[1].shape`, `resolution.dx`.
    pub path: String,
    /// Short statement of the rule, e.g. `density > 0`.
    pub rule: String,
    /// Sentence for the user, naming the offending value.
    pub message: String,
}

impl Problem {
    /// A problem at `path` breaking `rule`, explained by `message`.
    pub fn new(path: impl Into<String>, rule: impl Into<String>, message: impl Into<String>) -> Self {
        Problem { path: path.into(), rule: rule.into(), message: message.into() }
    }
}

impl fmt::Display for Problem {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}: {}", self.path, self.message)
    }
}

/// Why a scenario could not be loaded.
#[derive(Debug, thiserror::Error)]
pub enum ScenarioError {
    /// The file could not be read.
    #[error("cannot read scenario {}: {source}", path.display())]
    Read {
        /// The path given to [`crate::load`].
        path: PathBuf,
        /// The operating system's error.
        source: std::io::Error,
    },
    /// The text is not a scenario: a syntax error, an unknown or missing
    /// field, or a value of the wrong type.
    #[error("{source_name}:{line}:{column}: {message}")]
    Parse {
        /// The file name (or other label) of the text.
        source_name: String,
        /// 1-based line of the error.
        line: usize,
        /// 1-based column of the error.
        column: usize,
        /// The RON parser's message.
        message: String,
    },
    /// A `--set PATH=VALUE` override could not be applied.
    #[error("--set {set}: {message}")]
    Override {
        /// The override as given, `PATH=VALUE`.
        set: String,
        /// What is wrong with it.
        message: String,
    },
    /// The scenario parsed but breaks validation rules; every problem found
    /// is listed.
    #[error("{}", format_problems(source_name, problems))]
    Invalid {
        /// The file name (or other label) of the scenario.
        source_name: String,
        /// Every problem found, in schema order.
        problems: Vec<Problem>,
    },
}

fn format_problems(source_name: &str, problems: &[Problem]) -> String {
    let n = problems.len();
    let mut out = format!("{source_name}: {n} problem{} found", if n == 1 { "" } else { "s" });
    for p in problems {
        out.push('\n');
        out.push_str(source_name);
        out.push_str(": ");
        out.push_str(&p.to_string());
    }
    out
}
