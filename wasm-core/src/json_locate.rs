//! Positions in the source text of the JSON paths diagnostics name (`objects[3].radius`), so that
//! an error can be shown at its line in an editor, and the length of the mesh arrays counted on
//! the text before it is parsed. serde_json's `Value` forgets positions, so this is a small
//! separate scanner over text that is already known to be JSON (`locate` runs after a
//! successful parse) or is about to be parsed (`oversized_mesh_arrays`).
//!
//! Both walks are directed: they descend only into the values on the way to what they look for
//! and skip every other value byte by byte, without building anything. Their cost is one pass
//! over the text and memory for the answers only, whatever the size of the file (mapping every
//! path of a 1M-triangle mesh to its line took 7 s and 0.45 GB).

use std::borrow::Cow;

/// The position (1-based line and column, in characters) of each of `paths` in `src`, or of the
/// deepest prefix of it that is written there (a missing field has no position of its own, so
/// it is placed at the object it is missing from); `None` when not even the root is found.
///
/// A path is matched as the readers build it: `join` (`a.b`) for a member, `index` (`a[3]`) for
/// an item. For a member of an object the position is that of its key, which is where a reader
/// looks. A key written twice is placed at its last copy, the one the parser keeps.
pub fn locate(src: &str, paths: &[&str]) -> Vec<Option<(usize, usize)>> {
    let mut order: Vec<usize> = (0..paths.len()).collect();
    order.sort_by(|&a, &b| paths[a].cmp(paths[b]));
    let mut walk = Locate {
        s: Scanner::new(src),
        paths,
        order,
        found: vec![None; paths.len()],
    };
    walk.s.skip_ws();
    if !walk.s.at_end() {
        let here = walk.s.position();
        let all = 0..walk.order.len();
        walk.value(String::new(), all, here);
    }
    walk.found
}

/// A JSON array the scene format bounds, found longer than its bound.
#[derive(Debug, Clone, PartialEq)]
pub struct Oversized {
    /// `objects[i].positions` or `objects[i].triangles`.
    pub path: String,
    /// Which of the two (`positions` or `triangles`).
    pub field: &'static str,
    pub count: usize,
    pub line: usize,
    pub column: usize,
}

/// The `positions` and `triangles` arrays of the entries of the top-level `objects` that hold
/// more than `max` items, counted on the text (no value is built): a mesh over the limit is
/// refused before it costs the memory of its parse. Text that is not JSON yields what was found
/// before the scanner lost its way; the parser reports the syntax error.
pub fn oversized_mesh_arrays(src: &str, max: usize) -> Vec<Oversized> {
    let mut s = Scanner::new(src);
    let mut out = Vec::new();
    s.skip_ws();
    if !s.eat(b'{') {
        return out;
    }
    while let Some((key, _)) = s.next_member() {
        if key != "objects" || !s.eat(b'[') {
            s.skip_value();
            continue;
        }
        let mut i = 0;
        while s.next_item() {
            if s.eat(b'{') {
                while let Some((key, at)) = s.next_member() {
                    let field = match key.as_ref() {
                        "positions" => "positions",
                        "triangles" => "triangles",
                        _ => {
                            s.skip_value();
                            continue;
                        }
                    };
                    s.skip_ws();
                    if s.peek() != Some(b'[') {
                        s.skip_value();
                        continue;
                    }
                    let count = s.count_items();
                    if count > max {
                        let (line, column) = s.resolve(at);
                        out.push(Oversized {
                            path: format!("objects[{i}].{field}"),
                            field,
                            count,
                            line,
                            column,
                        });
                    }
                }
            } else {
                s.skip_value();
            }
            i += 1;
        }
    }
    out
}

/// The bytes a skipped container's scan must look at: quotes, brackets, braces and line breaks;
/// and commas, when it counts the items.
const fn matters(bytes: &[u8]) -> [bool; 256] {
    let mut t = [false; 256];
    let mut k = 0;
    while k < bytes.len() {
        t[bytes[k] as usize] = true;
        k += 1;
    }
    t
}
static MATTERS: [bool; 256] = matters(b"\"{}[]\n");
static MATTERS_COUNTING: [bool; 256] = matters(b"\"{}[]\n,");

/// A byte of the text with its line, its column still to be counted (`Scanner::resolve`).
#[derive(Debug, Clone, Copy)]
struct Mark {
    offset: usize,
    line: usize,
    line_start: usize,
}

/// The byte scanner both walks share: a position in the text, its line, and the column worked
/// out only where it is asked for (counted from the last place asked, so a file of one long line
/// is still read once).
struct Scanner<'a> {
    b: &'a [u8],
    src: &'a str,
    pos: usize,
    line: usize,
    /// The byte where the current line starts.
    line_start: usize,
    /// A known column: `col_at` is a byte of the current line (or before it) whose column is `col`.
    col_at: usize,
    col: usize,
}

impl<'a> Scanner<'a> {
    fn new(src: &'a str) -> Self {
        Scanner {
            b: src.as_bytes(),
            src,
            pos: 0,
            line: 1,
            line_start: 0,
            col_at: 0,
            col: 1,
        }
    }

    fn at_end(&self) -> bool {
        self.pos >= self.b.len()
    }

    fn peek(&self) -> Option<u8> {
        self.b.get(self.pos).copied()
    }

    /// The current byte's place, for `resolve` (cheap: no column is counted).
    fn mark(&self) -> Mark {
        Mark {
            offset: self.pos.min(self.b.len()),
            line: self.line,
            line_start: self.line_start,
        }
    }

    /// The (line, column) of `m`. Marks resolved in the order of the text cost one count of
    /// the characters in all; one out of order is counted from the start of its line.
    fn resolve(&mut self, m: Mark) -> (usize, usize) {
        if self.col_at < m.line_start || self.col_at > m.offset {
            self.col_at = m.line_start;
            self.col = 1;
        }
        // Count characters, not UTF-8 continuation bytes.
        self.col += self.b[self.col_at..m.offset]
            .iter()
            .filter(|&&c| c & 0xC0 != 0x80)
            .count();
        self.col_at = m.offset;
        (m.line, self.col)
    }

    /// The (line, column) of the current byte.
    fn position(&mut self) -> (usize, usize) {
        self.resolve(self.mark())
    }

    fn newline_at(&mut self, i: usize) {
        self.line += 1;
        self.line_start = i + 1;
    }

    fn skip_ws(&mut self) {
        while let Some(c) = self.peek() {
            match c {
                b' ' | b'\t' | b'\r' => self.pos += 1,
                b'\n' => {
                    self.newline_at(self.pos);
                    self.pos += 1;
                }
                _ => break,
            }
        }
    }

    /// Consumes `c` (after white space) if it is next.
    fn eat(&mut self, c: u8) -> bool {
        self.skip_ws();
        if self.peek() == Some(c) {
            self.pos += 1;
            true
        } else {
            false
        }
    }

    /// Skips the string starting at the current `"`; returns its raw text between the quotes
    /// and whether it holds an escape.
    fn skip_string(&mut self) -> (usize, usize, bool) {
        self.pos += 1;
        let start = self.pos;
        let mut escaped = false;
        while let Some(&c) = self.b.get(self.pos) {
            match c {
                b'"' => {
                    let end = self.pos;
                    self.pos += 1;
                    return (start, end, escaped);
                }
                b'\\' => {
                    escaped = true;
                    self.pos += 2;
                }
                b'\n' => {
                    // Not JSON (a raw newline in a string); keep the line count right anyway.
                    self.newline_at(self.pos);
                    self.pos += 1;
                }
                _ => self.pos += 1,
            }
        }
        let end = self.b.len();
        self.pos = end;
        (start, end, escaped)
    }

    /// Skips one value of any kind (and the white space before it).
    fn skip_value(&mut self) {
        self.skip_ws();
        match self.peek() {
            Some(b'"') => {
                self.skip_string();
            }
            Some(b'{' | b'[') => {
                self.skip_container::<false>();
            }
            Some(_) => {
                // A number or a literal.
                while let Some(c) = self.peek() {
                    if matches!(c, b',' | b'}' | b']' | b' ' | b'\t' | b'\n' | b'\r' | b':') {
                        break;
                    }
                    self.pos += 1;
                }
            }
            None => {}
        }
    }

    /// Skips the object or array starting at the current `{` or `[`; with `COUNT`, returns how
    /// many commas separate its own members or items (one less than their count, when there are
    /// any). The one loop the walks spend their time in: locals, not fields, and one test for
    /// the bytes that cannot matter (digits, letters, spaces; commas unless counting).
    fn skip_container<const COUNT: bool>(&mut self) -> usize {
        let table = if COUNT { &MATTERS_COUNTING } else { &MATTERS };
        let b = self.b;
        let mut pos = self.pos;
        let mut depth = 0usize;
        let mut commas = 0usize;
        while pos < b.len() {
            let c = b[pos];
            if !table[c as usize] {
                pos += 1;
                continue;
            }
            match c {
                b'"' => {
                    pos += 1;
                    while pos < b.len() {
                        match b[pos] {
                            b'"' => break,
                            b'\\' => pos += 2,
                            b'\n' => {
                                // Not JSON (a raw newline in a string); keep the lines right.
                                self.newline_at(pos);
                                pos += 1;
                            }
                            _ => pos += 1,
                        }
                    }
                }
                b'{' | b'[' => depth += 1,
                b'}' | b']' => {
                    depth -= 1;
                    if depth == 0 {
                        self.pos = pos + 1;
                        return commas;
                    }
                }
                b',' => commas += usize::from(depth == 1),
                b'\n' => self.newline_at(pos),
                _ => {}
            }
            pos += 1;
        }
        self.pos = b.len();
        commas
    }

    /// The number of items of the array starting at the current `[`, which it skips.
    fn count_items(&mut self) -> usize {
        let start = self.pos;
        let commas = self.skip_container::<true>();
        let inner = &self.b[start + 1..self.pos.saturating_sub(1).max(start + 1)];
        if inner.iter().all(|c| c.is_ascii_whitespace()) {
            0
        } else {
            commas + 1
        }
    }

    /// Inside an object (after its `{` or a member): the next member's key, decoded, and where
    /// it is, with the scanner at its value; `None` at the closing `}` (consumed) or the end.
    fn next_member(&mut self) -> Option<(Cow<'a, str>, Mark)> {
        // The comma before a member or item (never before the first in JSON that parses).
        self.skip_ws();
        if self.peek() == Some(b',') {
            self.pos += 1;
            self.skip_ws();
        }
        match self.peek() {
            Some(b'"') => {
                let at = self.mark();
                let (start, end, escaped) = self.skip_string();
                let src = self.src;
                let raw = &src[start..end];
                let key = if escaped {
                    Cow::Owned(
                        serde_json::from_str::<String>(&src[start - 1..(end + 1).min(src.len())])
                            .unwrap_or_else(|_| raw.to_string()),
                    )
                } else {
                    Cow::Borrowed(raw)
                };
                self.skip_ws();
                if self.peek() == Some(b':') {
                    self.pos += 1;
                }
                self.skip_ws();
                Some((key, at))
            }
            Some(b'}') => {
                self.pos += 1;
                None
            }
            _ => None,
        }
    }

    /// Inside an array (after its `[` or an item): whether another item follows, with the
    /// scanner at it; `false` at the closing `]` (consumed) or the end.
    fn next_item(&mut self) -> bool {
        // The comma before a member or item (never before the first in JSON that parses).
        self.skip_ws();
        if self.peek() == Some(b',') {
            self.pos += 1;
            self.skip_ws();
        }
        match self.peek() {
            Some(b']') => {
                self.pos += 1;
                false
            }
            Some(b'}') | None => false,
            Some(_) => true,
        }
    }
}

/// The walk of `locate`: `order` sorts the paths, so those under one value are a contiguous run.
struct Locate<'a, 'p> {
    s: Scanner<'a>,
    paths: &'p [&'p str],
    order: Vec<usize>,
    found: Vec<Option<(usize, usize)>>,
}

/// Whether `path` is `prefix` or lies under it (`prefix.key`, `prefix[i]`).
fn under(path: &str, prefix: &str) -> bool {
    prefix.is_empty()
        || path
            .strip_prefix(prefix)
            .is_some_and(|rest| rest.is_empty() || rest.starts_with(['.', '[']))
}

impl Locate<'_, '_> {
    /// The run of `order[run]` whose paths start with `prefix` (as text).
    fn narrow(&self, run: std::ops::Range<usize>, prefix: &str) -> std::ops::Range<usize> {
        let slice = &self.order[run.clone()];
        let lo = slice.partition_point(|&i| self.paths[i] < prefix);
        let n = slice[lo..]
            .iter()
            .take_while(|&&i| self.paths[i].starts_with(prefix))
            .count();
        run.start + lo..run.start + lo + n
    }

    /// The value at `path` (the scanner at its first byte, `at` the position to record for it:
    /// its key's, for a member); `run` the paths that start with `path` as text.
    fn value(&mut self, path: String, run: std::ops::Range<usize>, at: (usize, usize)) {
        let mut inside = false;
        for k in run.clone() {
            let i = self.order[k];
            if under(self.paths[i], &path) {
                // Deeper values overwrite this as the walk descends: each path ends at the
                // deepest of its prefixes that is written.
                self.found[i] = Some(at);
                inside |= self.paths[i].len() > path.len();
            }
        }
        if !inside {
            self.s.skip_value();
            return;
        }
        self.s.skip_ws();
        match self.s.peek() {
            Some(b'{') => {
                self.s.eat(b'{');
                while let Some((key, key_at)) = self.s.next_member() {
                    let child = crate::json_reader::join(&path, &key);
                    let sub = self.narrow(run.clone(), &child);
                    if sub.is_empty() {
                        self.s.skip_value();
                    } else {
                        let at = self.s.resolve(key_at);
                        self.value(child, sub, at);
                    }
                }
            }
            Some(b'[') => {
                self.s.eat(b'[');
                let items = format!("{path}[");
                let sub = self.narrow(run, &items);
                // The item numbers asked for, in order.
                let mut wanted: Vec<usize> = self.order[sub.clone()]
                    .iter()
                    .filter_map(|&i| {
                        let rest = &self.paths[i][items.len()..];
                        rest.find(']').and_then(|e| rest[..e].parse().ok())
                    })
                    .collect();
                wanted.sort_unstable();
                wanted.dedup();
                let mut next = wanted.iter().copied().peekable();
                let mut index = 0;
                while self.s.next_item() {
                    if next.peek() == Some(&index) {
                        next.next();
                        let child = format!("{path}[{index}]");
                        let sub = self.narrow(sub.clone(), &child);
                        let item_at = self.s.position();
                        self.value(child, sub, item_at);
                    } else {
                        self.s.skip_value();
                    }
                    index += 1;
                }
            }
            _ => self.s.skip_value(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_nested_members_and_array_items() {
        let src = "{\n  \"objects\": [\n    {\"radius\": 1},\n    {\"radius\": -2}\n  ]\n}";
        let got = locate(
            src,
            &[
                "objects",
                "objects[1]",
                "objects[1].radius",
                "objects[1].center",
                "nope",
                "",
            ],
        );
        assert_eq!(
            got,
            [
                Some((2, 3)),
                Some((4, 5)),
                Some((4, 6)),
                Some((4, 5)),
                Some((1, 1)),
                Some((1, 1))
            ]
        );
    }

    #[test]
    fn keys_are_decoded_and_a_repeated_key_is_placed_at_its_last_copy() {
        let src = "{\"a\\tb\": {\"x\": 1},\n\"c\": 1,\n\"c\": {\"d\": 2}}";
        let got = locate(src, &["a\tb.x", "c.d", "c"]);
        assert_eq!(got, [Some((1, 11)), Some((3, 7)), Some((3, 1))]);
    }

    #[test]
    fn columns_count_characters_on_long_lines() {
        let src = format!("{{\"é\": [{}1, {{\"k\": 0}}]}}", "0, ".repeat(1000));
        let got = locate(&src, &["é[1001].k"]);
        assert_eq!(got, [Some((1, 3 + 4 + 3000 + 3 + 2))]);
    }

    #[test]
    fn mesh_arrays_are_counted_on_the_text() {
        let src = "{\"camera\": {\"eye\": [1, 2, 3]},\n \"objects\": [{\"type\": \"mesh\",\n \"positions\": [[0,0,0],[1,0,0],[0,1,0],[1,1,0]], \"triangles\": [[0,1,2]]}, 5, {\"triangles\": \"x\"}]}";
        assert_eq!(oversized_mesh_arrays(src, 4), []);
        let odd = "{\"objects\": [{\"positions\": [ ], \"triangles\": [\"a,b\", [1, [2, 3]], {\"k\": [4, 5]}]}]}";
        let counted = oversized_mesh_arrays(odd, 0);
        let counts: Vec<usize> = counted.iter().map(|o| o.count).collect();
        assert_eq!(counts, [3], "{counted:?}");
        assert_eq!(
            oversized_mesh_arrays(src, 3),
            [Oversized {
                path: "objects[0].positions".into(),
                field: "positions",
                count: 4,
                line: 3,
                column: 2
            }]
        );
    }
}
