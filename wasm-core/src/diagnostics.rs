//! Validation messages: what is wrong, and where (a JSON path, and a line when it can be located).

use serde::Serialize;

/// One problem found in a scene or an option set. `path` is a JSON path such as
/// `objects[3].radius`; `line`/`column` are 1-based positions in the source text when known.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Diagnostic {
    pub path: String,
    pub message: String,
    pub line: Option<usize>,
    pub column: Option<usize>,
}

impl Diagnostic {
    pub fn new(path: impl Into<String>, message: impl Into<String>) -> Self {
        Diagnostic {
            path: path.into(),
            message: message.into(),
            line: None,
            column: None,
        }
    }
}

impl std::fmt::Display for Diagnostic {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let place = if self.path.is_empty() {
            "scene"
        } else {
            &self.path
        };
        match self.line {
            Some(line) => write!(f, "{place}: {} (line {line})", self.message),
            None => write!(f, "{place}: {}", self.message),
        }
    }
}

/// The outcome of validating a scene: the errors (if any, the scene was rejected) and warnings.
#[derive(Debug, Clone, Default, Serialize)]
pub struct Report {
    pub ok: bool,
    pub errors: Vec<Diagnostic>,
    pub warnings: Vec<Diagnostic>,
}
