//! A JSON syntax tree that can say what `serde_json::Value` cannot: duplicate keys, raw number
//! tokens (`NaN`, `1e999`, `01`), huge arrays without building them, and nesting deeper than any
//! parser allows. The writer also records the line every path is written on (the last occurrence
//! of a duplicated key, which is the one a parser keeps), the oracle for diagnostics' lines.

use std::collections::HashMap;

#[derive(Clone, Debug, PartialEq)]
pub enum J {
    Null,
    Bool(bool),
    /// A number token, written as is (it may not be valid JSON: `NaN`, `Infinity`, `1e999`).
    Num(String),
    Str(String),
    Arr(Vec<J>),
    /// Members in order; a key may repeat.
    Obj(Vec<(String, J)>),
    /// An array of `n` copies of one element (a huge array costs nothing until it is written).
    Rep(Box<J>, usize),
    /// `[[[…0…]]]`, `n` deep.
    Deep(usize),
}

/// A finite number, written so that it reads back as the same f64 (`1e30`, `0.5`, `-0.0`).
pub fn f(x: f64) -> J {
    debug_assert!(x.is_finite());
    J::Num(format!("{x:?}"))
}

pub fn int(n: u64) -> J {
    J::Num(n.to_string())
}

pub fn v3(a: [f64; 3]) -> J {
    J::Arr(a.iter().map(|&x| f(x)).collect())
}

pub fn s(x: &str) -> J {
    J::Str(x.to_string())
}

pub fn obj(members: Vec<(&str, J)>) -> J {
    J::Obj(
        members
            .into_iter()
            .map(|(k, v)| (k.to_string(), v))
            .collect(),
    )
}

impl From<&serde_json::Value> for J {
    fn from(v: &serde_json::Value) -> J {
        use serde_json::Value as V;
        match v {
            V::Null => J::Null,
            V::Bool(b) => J::Bool(*b),
            V::Number(n) => J::Num(n.to_string()),
            V::String(x) => J::Str(x.clone()),
            V::Array(a) => J::Arr(a.iter().map(J::from).collect()),
            V::Object(m) => J::Obj(m.iter().map(|(k, x)| (k.clone(), J::from(x))).collect()),
        }
    }
}

/// Arrays longer than this are written without recording their elements' lines.
const RECORD_LIMIT: usize = 4096;

pub struct Written {
    pub text: String,
    /// Path (as the core spells it: `a.b[3].c`) → 1-based line of its key or element.
    pub lines: HashMap<String, usize>,
    /// Paths written more than once in one object (the parser keeps the last).
    pub duplicated: Vec<String>,
    /// Arrays whose elements' lines were not recorded (longer than `RECORD_LIMIT`).
    pub opaque: Vec<String>,
}

impl J {
    /// Pre-order list of the nodes, each as the child indices leading to it (a `Rep` is a leaf).
    pub fn node_paths(&self) -> Vec<Vec<usize>> {
        fn go(j: &J, at: &mut Vec<usize>, out: &mut Vec<Vec<usize>>) {
            out.push(at.clone());
            let n = match j {
                J::Arr(a) => a.len(),
                J::Obj(m) => m.len(),
                _ => 0,
            };
            for i in 0..n {
                at.push(i);
                let child = match j {
                    J::Arr(a) => &a[i],
                    J::Obj(m) => &m[i].1,
                    _ => unreachable!(),
                };
                go(child, at, out);
                at.pop();
            }
        }
        let mut out = Vec::new();
        go(self, &mut Vec::new(), &mut out);
        out
    }

    pub fn at_mut(&mut self, path: &[usize]) -> &mut J {
        let mut j = self;
        for &i in path {
            j = match j {
                J::Arr(a) => &mut a[i],
                J::Obj(m) => &mut m[i].1,
                _ => unreachable!("node paths only lead through containers"),
            };
        }
        j
    }

    /// A scalar or a short array of scalars: written on one line.
    fn is_small(&self) -> bool {
        match self {
            J::Arr(a) => {
                a.len() <= 4
                    && a.iter()
                        .all(|x| !matches!(x, J::Arr(_) | J::Obj(_) | J::Rep(..) | J::Deep(_)))
            }
            J::Obj(_) | J::Rep(..) | J::Deep(_) => false,
            _ => true,
        }
    }

    pub fn write(&self, pretty: bool) -> Written {
        let mut w = Writer {
            out: String::new(),
            line: 1,
            pretty,
            lines: HashMap::new(),
            duplicated: Vec::new(),
            opaque: Vec::new(),
            record: true,
        };
        w.value(self, "", 0);
        Written {
            text: w.out,
            lines: w.lines,
            duplicated: w.duplicated,
            opaque: w.opaque,
        }
    }
}

struct Writer {
    out: String,
    line: usize,
    pretty: bool,
    lines: HashMap<String, usize>,
    duplicated: Vec<String>,
    opaque: Vec<String>,
    record: bool,
}

impl Writer {
    fn push(&mut self, s: &str) {
        self.line += s.bytes().filter(|&b| b == b'\n').count();
        self.out.push_str(s);
    }

    fn newline(&mut self, depth: usize) {
        if self.pretty {
            self.out.push('\n');
            self.line += 1;
            for _ in 0..depth {
                self.out.push_str("  ");
            }
        }
    }

    fn value(&mut self, j: &J, path: &str, depth: usize) {
        match j {
            J::Null => self.push("null"),
            J::Bool(b) => self.push(if *b { "true" } else { "false" }),
            J::Num(t) => self.push(t),
            J::Str(x) => self.push(&serde_json::to_string(x).unwrap()),
            J::Arr(items) => {
                let inline = items.len() <= 4 && items.iter().all(J::is_small);
                self.array(items.iter(), inline, path, depth)
            }
            J::Rep(item, n) => {
                let keep = self.record;
                self.record = keep && *n <= RECORD_LIMIT;
                if keep && !self.record {
                    self.opaque.push(path.to_string());
                }
                let inline = *n <= 4 && item.is_small();
                self.array(std::iter::repeat_n(&**item, *n), inline, path, depth);
                self.record = keep;
            }
            J::Deep(n) => {
                // Never pretty: a thousand levels of indentation would be a megabyte of spaces.
                let mut t = String::with_capacity(2 * n + 1);
                t.extend(std::iter::repeat_n('[', *n));
                t.push('0');
                t.extend(std::iter::repeat_n(']', *n));
                self.push(&t);
            }
            J::Obj(members) => {
                self.push("{");
                let mut seen = std::collections::HashSet::new();
                for (k, (key, v)) in members.iter().enumerate() {
                    if k > 0 {
                        self.push(",");
                    }
                    self.newline(depth + 1);
                    // Paths write an empty key as `""`, as the core's reader::join does.
                    let name = if key.is_empty() { "\"\"" } else { key.as_str() };
                    let child = if path.is_empty() {
                        name.to_string()
                    } else {
                        format!("{path}.{name}")
                    };
                    if self.record {
                        if !seen.insert(key.as_str()) {
                            self.duplicated.push(child.clone());
                        }
                        self.lines.insert(child.clone(), self.line);
                    }
                    self.push(&serde_json::to_string(key).unwrap());
                    self.push(if self.pretty { ": " } else { ":" });
                    self.value(v, &child, depth + 1);
                }
                if !members.is_empty() {
                    self.newline(depth);
                }
                self.push("}");
            }
        }
    }

    fn array<'a>(
        &mut self,
        items: impl Iterator<Item = &'a J>,
        inline: bool,
        path: &str,
        depth: usize,
    ) {
        self.push("[");
        // Short arrays of scalars (vec3s, index triples) stay on one line, as people write them.
        let mut n = 0;
        for (k, item) in items.enumerate() {
            if k > 0 {
                self.push(if inline && self.pretty { ", " } else { "," });
            }
            if !inline {
                self.newline(depth + 1);
            }
            let child = format!("{path}[{k}]");
            if self.record {
                self.lines.insert(child.clone(), self.line);
            }
            self.value(item, &child, depth + 1);
            n += 1;
        }
        if !inline && n > 0 {
            self.newline(depth);
        }
        self.push("]");
    }
}
