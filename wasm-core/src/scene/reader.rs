//! Reading typed fields out of a parsed JSON value, collecting every problem with its JSON path
//! instead of stopping at the first. Numbers are read as f64 and checked to stay finite in the
//! tracer's precision, so `1e39` is rejected in the f32 build rather than becoming infinity.

use crate::diagnostics::Diagnostic;
use crate::real::Real;
use serde_json::{Map, Value};

#[derive(Default)]
pub struct Reader {
    pub errors: Vec<Diagnostic>,
    pub warnings: Vec<Diagnostic>,
}

pub fn join(path: &str, key: &str) -> String {
    if path.is_empty() {
        key.to_string()
    } else {
        format!("{path}.{key}")
    }
}

pub fn index(path: &str, i: usize) -> String {
    format!("{path}[{i}]")
}

fn type_name(v: &Value) -> &'static str {
    match v {
        Value::Null => "null",
        Value::Bool(_) => "a boolean",
        Value::Number(_) => "a number",
        Value::String(_) => "a string",
        Value::Array(_) => "an array",
        Value::Object(_) => "an object",
    }
}

impl Reader {
    pub fn error(&mut self, path: impl Into<String>, message: impl Into<String>) {
        self.errors.push(Diagnostic::new(path, message));
    }

    pub fn warn(&mut self, path: impl Into<String>, message: impl Into<String>) {
        self.warnings.push(Diagnostic::new(path, message));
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
