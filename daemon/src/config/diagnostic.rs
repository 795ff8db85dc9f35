//! Diagnostics: each problem of a configuration file with its line and column, and the error that lists them.

use std::fmt;
use std::path::PathBuf;

/// One thing wrong with a configuration file.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Problem {
    /// 1-based line and column in the file, where known.
    pub line: Option<usize>,
    pub column: Option<usize>,
    /// The key at fault, where there is one (`sac`, `window_s`, an unknown key).
    pub key: Option<String>,
    pub message: String,
}

/// Why a configuration could not be used.
#[derive(Debug)]
pub enum ConfigError {
    Read {
        path: PathBuf,
        error: std::io::Error,
    },
    /// The file was read; these are its problems (at least one), in file order where lines are known.
    Invalid {
        path: PathBuf,
        problems: Vec<Problem>,
    },
}

impl ConfigError {
    /// The problems found (empty for a read error).
    pub fn problems(&self) -> &[Problem] {
        match self {
            ConfigError::Read { .. } => &[],
            ConfigError::Invalid { problems, .. } => problems,
        }
    }
}

impl fmt::Display for ConfigError {
    /// One line per problem: `FILE:LINE:COLUMN: key `KEY`: MESSAGE`.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ConfigError::Read { path, error } => write!(f, "{}: {error}", path.display()),
            ConfigError::Invalid { path, problems } => {
                for (i, problem) in problems.iter().enumerate() {
                    if i > 0 {
                        writeln!(f)?;
                    }
                    write!(f, "{}", path.display())?;
                    if let Some(line) = problem.line {
                        write!(f, ":{line}")?;
                        if let Some(column) = problem.column {
                            write!(f, ":{column}")?;
                        }
                    }
                    f.write_str(": ")?;
                    if let Some(key) = &problem.key {
                        write!(f, "key `{key}`: ")?;
                    }
                    f.write_str(&problem.message)?;
                }
                Ok(())
            }
        }
    }
}

impl std::error::Error for ConfigError {}

/// 1-based line and column of a byte offset.
pub(super) fn line_column(text: &str, offset: usize) -> (usize, usize) {
    let before = &text[..offset.min(text.len())];
    let line = before.matches('\n').count() + 1;
    let column = before
        .rfind('\n')
        .map_or(before.len(), |newline| before.len() - newline - 1)
        + 1;
    (line, column)
}

/// A parse error (syntax, wrong type, unknown or missing key) as a problem at its position.
pub(super) fn syntax_problem(text: &str, error: &toml::de::Error) -> Problem {
    let (line, column) = match error.span() {
        Some(span) => {
            let (line, column) = line_column(text, span.start);
            (Some(line), Some(column))
        }
        None => (None, None),
    };
    let message = error.message().trim().to_owned();
    // serde's messages name the key in backticks: "unknown field `x`, expected ...", "missing field `x`".
    let key = ["unknown field `", "missing field `", "duplicate field `"]
        .iter()
        .find_map(|prefix| {
            let rest = message.strip_prefix(prefix)?;
            Some(rest[..rest.find('`')?].to_owned())
        });
    let key = key.or_else(|| {
        // For a wrong value, the key is the text the span starts on the line of (`sac = "x"` -> `sac`).
        let span = error.span()?;
        let line_start = text[..span.start.min(text.len())].rfind('\n').map_or(0, |i| i + 1);
        let line = &text[line_start..];
        let (key, _) = line.split_once('=')?;
        let key = key.trim();
        (!key.is_empty() && !key.starts_with('[') && !key.contains(char::is_whitespace)).then(|| key.to_owned())
    });
    Problem {
        line,
        column,
        key,
        message,
    }
}
