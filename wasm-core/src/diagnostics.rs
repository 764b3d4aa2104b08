//! Validation messages: what is wrong, and where (a JSON path, and a line when it can be located).

use serde::Serialize;

/// One problem found in a scene or an option set. `path` is a JSON path such as
/// `objects[3].radius`; `line`/`column` are 1-based positions in the source text when known.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[cfg_attr(test, derive(ts_rs::TS))]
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
#[cfg_attr(test, derive(ts_rs::TS), ts(rename = "ValidationResult"))]
pub struct Report {
    pub ok: bool,
    pub errors: Vec<Diagnostic>,
    pub warnings: Vec<Diagnostic>,
}

/// The one shape of every error that crosses the wasm boundary: a failing call throws the JSON of
/// a `CoreError` (a scene that does not load: its report without `ok`; a bad option set, camera or
/// pixel: its errors, no warnings).
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
#[cfg_attr(test, derive(ts_rs::TS))]
pub struct CoreError {
    pub errors: Vec<Diagnostic>,
    pub warnings: Vec<Diagnostic>,
}

impl CoreError {
    /// The JSON text that is thrown.
    pub fn to_json(&self) -> String {
        // Serialising strings and integers cannot fail; the fallback keeps the shape regardless.
        serde_json::to_string(self).unwrap_or_else(|e| {
            let message = serde_json::Value::from(format!("could not serialise an error: {e}"));
            format!(
                r#"{{"errors":[{{"path":"","message":{message},"line":null,"column":null}}],"warnings":[]}}"#
            )
        })
    }
}

impl From<Report> for CoreError {
    fn from(r: Report) -> Self {
        CoreError {
            errors: r.errors,
            warnings: r.warnings,
        }
    }
}

impl From<Vec<Diagnostic>> for CoreError {
    fn from(errors: Vec<Diagnostic>) -> Self {
        CoreError {
            errors,
            warnings: Vec::new(),
        }
    }
}

impl From<Diagnostic> for CoreError {
    fn from(d: Diagnostic) -> Self {
        vec![d].into()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_core_error_is_a_report_without_ok() {
        let d = Diagnostic {
            line: Some(3),
            ..Diagnostic::new("camera.fov_y_deg", "must be from 0.01 to 179 degrees")
        };
        let w = Diagnostic::new(
            "lights",
            "no lights: only emission and ambient light the scene",
        );
        let report = Report {
            ok: false,
            errors: vec![d.clone()],
            warnings: vec![w.clone()],
        };
        let mut want = serde_json::to_value(&report).unwrap();
        want.as_object_mut().unwrap().remove("ok");
        let got: serde_json::Value =
            serde_json::from_str(&CoreError::from(report).to_json()).unwrap();
        assert_eq!(got, want);
        let got: serde_json::Value = serde_json::from_str(&CoreError::from(d).to_json()).unwrap();
        assert_eq!(
            got,
            serde_json::json!({"errors": [{"path": "camera.fov_y_deg",
                "message": "must be from 0.01 to 179 degrees", "line": 3, "column": null}],
                "warnings": []})
        );
    }
}
