//! Maps JSON paths (`objects[3].radius`) to line/column positions in the source text, so that a
//! validation error can be shown at its line in an editor. serde_json's `Value` forgets positions,
//! so this is a small separate scanner; it runs only after the text has parsed successfully.

use std::collections::HashMap;

/// Positions (1-based line, column) of every value in a JSON document, keyed by path. For a member
/// of an object the position is that of its key, which is where a reader looks.
pub fn locate_paths(src: &str) -> HashMap<String, (usize, usize)> {
    let mut scanner = Scanner {
        bytes: src.as_bytes(),
        pos: 0,
        line: 1,
        col: 1,
        out: HashMap::new(),
    };
    scanner.skip_ws();
    let here = (scanner.line, scanner.col);
    scanner.value(String::new(), here);
    scanner.out
}

struct Scanner<'a> {
    bytes: &'a [u8],
    pos: usize,
    line: usize,
    col: usize,
    out: HashMap<String, (usize, usize)>,
}

impl Scanner<'_> {
    fn peek(&self) -> Option<u8> {
        self.bytes.get(self.pos).copied()
    }

    fn bump(&mut self) {
        if let Some(b) = self.peek() {
            self.pos += 1;
            if b == b'\n' {
                self.line += 1;
                self.col = 1;
            } else if b & 0xC0 != 0x80 {
                // Count characters, not UTF-8 continuation bytes.
                self.col += 1;
            }
        }
    }

    fn skip_ws(&mut self) {
        while matches!(self.peek(), Some(b' ' | b'\t' | b'\n' | b'\r')) {
            self.bump();
        }
    }

    fn string(&mut self) -> String {
        let mut raw = Vec::new();
        self.bump(); // opening quote
        while let Some(b) = self.peek() {
            match b {
                b'"' => {
                    self.bump();
                    break;
                }
                b'\\' => {
                    self.bump();
                    if let Some(e) = self.peek() {
                        raw.push(e);
                        self.bump();
                    }
                }
                _ => {
                    raw.push(b);
                    self.bump();
                }
            }
        }
        String::from_utf8_lossy(&raw).into_owned()
    }

    fn value(&mut self, path: String, at: (usize, usize)) {
        self.out.entry(path.clone()).or_insert(at);
        match self.peek() {
            Some(b'{') => {
                self.bump();
                loop {
                    self.skip_ws();
                    match self.peek() {
                        Some(b'"') => {
                            let key_at = (self.line, self.col);
                            let key = self.string();
                            self.skip_ws();
                            if self.peek() == Some(b':') {
                                self.bump();
                            }
                            self.skip_ws();
                            let child = if path.is_empty() {
                                key
                            } else {
                                format!("{path}.{key}")
                            };
                            self.value(child, key_at);
                            self.skip_ws();
                            if self.peek() == Some(b',') {
                                self.bump();
                            }
                        }
                        Some(b'}') => {
                            self.bump();
                            return;
                        }
                        None => return,
                        _ => self.bump(),
                    }
                }
            }
            Some(b'[') => {
                self.bump();
                let mut index = 0;
                loop {
                    self.skip_ws();
                    match self.peek() {
                        Some(b']') => {
                            self.bump();
                            return;
                        }
                        None => return,
                        _ => {
                            let item_at = (self.line, self.col);
                            self.value(format!("{path}[{index}]"), item_at);
                            index += 1;
                            self.skip_ws();
                            if self.peek() == Some(b',') {
                                self.bump();
                            }
                        }
                    }
                }
            }
            Some(b'"') => {
                self.string();
            }
            _ => {
                while let Some(b) = self.peek() {
                    if matches!(b, b',' | b'}' | b']' | b' ' | b'\t' | b'\n' | b'\r') {
                        break;
                    }
                    self.bump();
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_nested_members_and_array_items() {
        let src = "{\n  \"objects\": [\n    {\"radius\": 1},\n    {\"radius\": -2}\n  ]\n}";
        let map = locate_paths(src);
        assert_eq!(map["objects"], (2, 3));
        assert_eq!(map["objects[1]"], (4, 5));
        assert_eq!(map["objects[1].radius"], (4, 6));
    }
}
