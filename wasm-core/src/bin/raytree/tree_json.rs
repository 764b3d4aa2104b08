//! `raytree tree`'s JSON layout: serde_json's pretty printing, streamed to the writer, with two
//! bounds for deep trees: an array of numbers (a vector, a colour) stays on one line, and the
//! indentation stops growing past `MAX_INDENT` levels (a tree deeper than 10 rays), so a 64-deep
//! tree of `MAX_TREE_NODES` nodes prints a few tens of MB, not gigabytes of spaces.

use serde::Serialize;
use serde_json::ser::{CompactFormatter, Formatter};
use std::io::{self, Write};

/// Levels of indentation (two spaces each) past which lines are not indented further.
pub const MAX_INDENT: usize = 24;

/// Writes `value` to `out` in this layout.
pub fn write<W: Write, T: Serialize>(out: &mut W, value: &T) -> serde_json::Result<()> {
    let mut ser = serde_json::Serializer::with_formatter(out, TreeFormatter::default());
    value.serialize(&mut ser)
}

#[derive(Default)]
struct TreeFormatter {
    /// One entry per open array or object: whether it has an element yet, and for an array
    /// whether its elements are written on one line (decided by its first element).
    open: Vec<Open>,
    /// An array element has begun (`Some(first)`) but its layout waits for its first token.
    pending: Option<bool>,
}

#[derive(Clone, Copy)]
struct Open {
    nonempty: bool,
    inline: bool,
}

impl TreeFormatter {
    fn indent<W: ?Sized + Write>(&self, w: &mut W) -> io::Result<()> {
        for _ in 0..self.open.len().min(MAX_INDENT) {
            w.write_all(b"  ")?;
        }
        Ok(())
    }

    /// Before a value's first token: lays out the array element it starts, if any (a number,
    /// string, boolean or null on the array's line; an object or array on a line of its own).
    fn element<W: ?Sized + Write>(&mut self, w: &mut W, scalar: bool) -> io::Result<()> {
        let Some(first) = self.pending.take() else {
            return Ok(());
        };
        let Some(top) = self.open.last_mut() else {
            return Ok(());
        };
        if first {
            top.inline = scalar;
        }
        top.nonempty = true;
        if top.inline {
            if !first {
                w.write_all(b", ")?;
            }
            Ok(())
        } else {
            w.write_all(if first { b"\n" } else { b",\n" })?;
            self.indent(w)
        }
    }

    fn close<W: ?Sized + Write>(&mut self, w: &mut W, bracket: &[u8]) -> io::Result<()> {
        let top = self.open.pop().unwrap_or(Open {
            nonempty: false,
            inline: true,
        });
        if top.nonempty && !top.inline {
            w.write_all(b"\n")?;
            self.indent(w)?;
        }
        w.write_all(bracket)
    }
}

macro_rules! scalar {
    ($($name:ident: $t:ty),* $(,)?) => {
        $(
            fn $name<W: ?Sized + Write>(&mut self, w: &mut W, v: $t) -> io::Result<()> {
                self.element(w, true)?;
                CompactFormatter.$name(w, v)
            }
        )*
    };
}

impl Formatter for TreeFormatter {
    scalar!(
        write_bool: bool, write_i8: i8, write_i16: i16, write_i32: i32, write_i64: i64,
        write_i128: i128, write_u8: u8, write_u16: u16, write_u32: u32, write_u64: u64,
        write_u128: u128, write_f32: f32, write_f64: f64, write_number_str: &str,
    );

    fn write_null<W: ?Sized + Write>(&mut self, w: &mut W) -> io::Result<()> {
        self.element(w, true)?;
        w.write_all(b"null")
    }

    fn begin_string<W: ?Sized + Write>(&mut self, w: &mut W) -> io::Result<()> {
        self.element(w, true)?;
        w.write_all(b"\"")
    }

    fn begin_array<W: ?Sized + Write>(&mut self, w: &mut W) -> io::Result<()> {
        self.element(w, false)?;
        self.open.push(Open {
            nonempty: false,
            inline: true,
        });
        w.write_all(b"[")
    }

    fn end_array<W: ?Sized + Write>(&mut self, w: &mut W) -> io::Result<()> {
        self.close(w, b"]")
    }

    fn begin_array_value<W: ?Sized + Write>(&mut self, _: &mut W, first: bool) -> io::Result<()> {
        self.pending = Some(first);
        Ok(())
    }

    fn end_array_value<W: ?Sized + Write>(&mut self, _: &mut W) -> io::Result<()> {
        Ok(())
    }

    fn begin_object<W: ?Sized + Write>(&mut self, w: &mut W) -> io::Result<()> {
        self.element(w, false)?;
        self.open.push(Open {
            nonempty: false,
            inline: false,
        });
        w.write_all(b"{")
    }

    fn end_object<W: ?Sized + Write>(&mut self, w: &mut W) -> io::Result<()> {
        self.close(w, b"}")
    }

    fn begin_object_key<W: ?Sized + Write>(&mut self, w: &mut W, first: bool) -> io::Result<()> {
        if let Some(top) = self.open.last_mut() {
            top.nonempty = true;
        }
        w.write_all(if first { b"\n" } else { b",\n" })?;
        self.indent(w)
    }

    fn begin_object_value<W: ?Sized + Write>(&mut self, w: &mut W) -> io::Result<()> {
        w.write_all(b": ")
    }

    fn end_object_value<W: ?Sized + Write>(&mut self, _: &mut W) -> io::Result<()> {
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    fn text(v: &serde_json::Value) -> String {
        let mut out = Vec::new();
        write(&mut out, v).unwrap();
        String::from_utf8(out).unwrap()
    }

    #[test]
    fn numbers_inline_objects_indented() {
        let v = json!({"a": [1.5, 2, null], "b": [], "c": {}, "d": [{"e": "x"}, {"f": [true]}]});
        assert_eq!(
            text(&v),
            "{\n  \"a\": [1.5, 2, null],\n  \"b\": [],\n  \"c\": {},\n  \"d\": [\n    {\n      \
             \"e\": \"x\"\n    },\n    {\n      \"f\": [true]\n    }\n  ]\n}"
        );
        let back: serde_json::Value = serde_json::from_str(&text(&v)).unwrap();
        assert_eq!(back, v);
    }

    #[test]
    fn indentation_stops_growing() {
        let mut v = json!(1);
        for _ in 0..100 {
            v = json!({ "k": v });
        }
        let t = text(&v);
        let widest = t.lines().map(|l| l.len() - l.trim_start().len()).max();
        assert_eq!(widest, Some(2 * MAX_INDENT));
        let back: serde_json::Value = serde_json::from_str(&t).unwrap();
        assert_eq!(back, v);
    }
}
