//! Reading typed fields out of a parsed JSON value, collecting every problem with its JSON path
//! instead of stopping at the first. Numbers are read as f64 and checked to stay finite in the
//! tracer's precision, so `1e39` is rejected in the f32 build rather than becoming infinity.

use crate::diagnostics::Diagnostic;
use crate::real::Real;
use serde_json::{Map, Value};

/// The most errors, and the most warnings, a report lists: past them a scene's problems are only
/// counted, and the report ends with one more diagnostic saying how many were left out (at the
/// first of them). A scene of a million broken objects must not make a million messages.
pub const MAX_LISTED: usize = 100;

/// The diagnostics of one kind (errors or warnings): the first `MAX_LISTED`, and how many there
/// were in all.
#[derive(Default)]
struct Tally {
    count: usize,
    /// The path of the first diagnostic past `MAX_LISTED`.
    first_unlisted: Option<String>,
}

#[derive(Default)]
pub struct Reader {
    /// The first `MAX_LISTED` errors (`error_count` counts them all).
    pub errors: Vec<Diagnostic>,
    /// The first `MAX_LISTED` warnings.
    pub warnings: Vec<Diagnostic>,
    error_tally: Tally,
    warning_tally: Tally,
}

/// The path of member `key` of the value at `path` (`a.b`). Built by hand, not by `format!`:
/// every field read makes one, and a scene of 100,000 objects spent a fifth of its validation
/// in the formatting machinery.
///
/// An empty key is written `""`, so that a member named `""` has a path of its own and is not
/// mistaken for the object holding it (json_locate builds member paths with this function too).
pub fn join(path: &str, key: &str) -> String {
    let key = if key.is_empty() { "\"\"" } else { key };
    if path.is_empty() {
        return key.to_string();
    }
    let mut s = String::with_capacity(path.len() + 1 + key.len());
    s.push_str(path);
    s.push('.');
    s.push_str(key);
    s
}

/// The path of item `i` of the array at `path` (`a[3]`).
pub fn index(path: &str, i: usize) -> String {
    let mut digits = [0u8; 20];
    let mut n = digits.len();
    let mut x = i;
    loop {
        n -= 1;
        digits[n] = b'0' + (x % 10) as u8;
        x /= 10;
        if x == 0 {
            break;
        }
    }
    let mut s = String::with_capacity(path.len() + 2 + digits.len() - n);
    s.push_str(path);
    s.push('[');
    // ASCII digits.
    s.extend(digits[n..].iter().map(|&d| d as char));
    s.push(']');
    s
}

pub fn type_name(v: &Value) -> &'static str {
    match v {
        Value::Null => "null",
        Value::Bool(_) => "a boolean",
        Value::Number(_) => "a number",
        Value::String(_) => "a string",
        Value::Array(_) => "an array",
        Value::Object(_) => "an object",
    }
}

fn record(
    list: &mut Vec<Diagnostic>,
    tally: &mut Tally,
    path: String,
    message: impl FnOnce() -> String,
) {
    tally.count += 1;
    if list.len() < MAX_LISTED {
        list.push(Diagnostic::new(path, message()));
    } else if tally.first_unlisted.is_none() {
        tally.first_unlisted = Some(path);
    }
}

/// The closing diagnostic of a list that was cut at `MAX_LISTED`, placed at the first one left out.
fn unlisted(tally: &Tally, what: &str) -> Option<Diagnostic> {
    let path = tally.first_unlisted.clone()?;
    let more = tally.count - MAX_LISTED;
    Some(Diagnostic::new(
        path,
        format!("and {more} more {what}, the first of them here (a report lists only the first {MAX_LISTED})"),
    ))
}

impl Reader {
    pub fn error(&mut self, path: impl Into<String>, message: impl Into<String>) {
        record(&mut self.errors, &mut self.error_tally, path.into(), || {
            message.into()
        });
    }

    /// `error` with a message that is only made if it will be listed (a costly one: a search).
    pub fn error_with(&mut self, path: impl Into<String>, message: impl FnOnce() -> String) {
        record(
            &mut self.errors,
            &mut self.error_tally,
            path.into(),
            message,
        );
    }

    pub fn warn(&mut self, path: impl Into<String>, message: impl Into<String>) {
        record(
            &mut self.warnings,
            &mut self.warning_tally,
            path.into(),
            || message.into(),
        );
    }

    /// Every error raised so far, listed or not.
    pub fn error_count(&self) -> usize {
        self.error_tally.count
    }

    /// The listed errors and warnings, each list closed by a count of those left out.
    pub fn into_lists(self) -> (Vec<Diagnostic>, Vec<Diagnostic>) {
        let (mut errors, mut warnings) = (self.errors, self.warnings);
        errors.extend(unlisted(&self.error_tally, "errors"));
        warnings.extend(unlisted(&self.warning_tally, "warnings"));
        (errors, warnings)
    }

    /// Reads `v` as an object and reports every key not in `allowed` (a typo must not be ignored).
    pub fn object<'v>(
        &mut self,
        v: &'v Value,
        path: &str,
        allowed: &[&str],
    ) -> Option<&'v Map<String, Value>> {
        let Some(map) = v.as_object() else {
            self.error(path, format!("must be an object, found {}", type_name(v)));
            return None;
        };
        for key in map.keys() {
            if !allowed.contains(&key.as_str()) {
                self.error(
                    join(path, key),
                    format!("unknown field (expected one of: {})", allowed.join(", ")),
                );
            }
        }
        Some(map)
    }

    pub fn required<'v>(
        &mut self,
        map: &'v Map<String, Value>,
        path: &str,
        key: &str,
    ) -> Option<&'v Value> {
        let v = map.get(key);
        if v.is_none() {
            self.error(join(path, key), "required field is missing");
        }
        v
    }

    /// A finite number (finite in the tracer's precision too).
    pub fn number(&mut self, v: &Value, path: &str) -> Option<f64> {
        match v.as_f64() {
            Some(x) if x.is_finite() && (x as Real).is_finite() => Some(x),
            Some(_) => {
                self.error(path, "must be a finite number (too large)");
                None
            }
            None => {
                self.error(path, format!("must be a number, found {}", type_name(v)));
                None
            }
        }
    }

    /// A number within `[lo, hi]`; `what` describes the range in the message.
    pub fn number_in(
        &mut self,
        v: &Value,
        path: &str,
        lo: f64,
        hi: f64,
        what: &str,
    ) -> Option<f64> {
        let x = self.number(v, path)?;
        if x < lo || x > hi {
            self.error(path, format!("must be {what}, found {x}"));
            return None;
        }
        Some(x)
    }

    pub fn integer_in(&mut self, v: &Value, path: &str, lo: u64, hi: u64) -> Option<u64> {
        let Some(x) = v.as_f64() else {
            self.error(path, format!("must be an integer, found {}", type_name(v)));
            return None;
        };
        if x.fract() != 0.0 || !x.is_finite() {
            self.error(path, format!("must be an integer, found {x}"));
            return None;
        }
        if x < lo as f64 || x > hi as f64 {
            self.error(
                path,
                format!("must be an integer from {lo} to {hi}, found {x}"),
            );
            return None;
        }
        Some(x as u64)
    }

    pub fn boolean(&mut self, v: &Value, path: &str) -> Option<bool> {
        let b = v.as_bool();
        if b.is_none() {
            self.error(
                path,
                format!("must be true or false, found {}", type_name(v)),
            );
        }
        b
    }

    pub fn string<'v>(&mut self, v: &'v Value, path: &str) -> Option<&'v str> {
        let s = v.as_str();
        if s.is_none() {
            self.error(path, format!("must be a string, found {}", type_name(v)));
        }
        s
    }

    /// A point or direction: exactly three finite numbers.
    pub fn vec3(&mut self, v: &Value, path: &str) -> Option<[f64; 3]> {
        let Some(items) = v.as_array() else {
            self.error(path, format!("must be [x, y, z], found {}", type_name(v)));
            return None;
        };
        if items.len() != 3 {
            self.error(path, format!("must have 3 numbers, found {}", items.len()));
            return None;
        }
        let mut out = [0.0; 3];
        let mut ok = true;
        for (i, item) in items.iter().enumerate() {
            match self.number(item, &index(path, i)) {
                Some(x) => out[i] = x,
                None => ok = false,
            }
        }
        ok.then_some(out)
    }

    /// A colour or coefficient: a number (grey) or `[r, g, b]`, every channel ≥ 0.
    pub fn color(&mut self, v: &Value, path: &str) -> Option<[f64; 3]> {
        let rgb = if v.is_number() {
            let x = self.number(v, path)?;
            [x, x, x]
        } else if v.is_array() {
            self.vec3(v, path)?
        } else {
            self.error(
                path,
                format!("must be a number or [r, g, b], found {}", type_name(v)),
            );
            return None;
        };
        if rgb.iter().any(|&c| c < 0.0) {
            self.error(path, "must not be negative");
            return None;
        }
        Some(rgb)
    }
}
