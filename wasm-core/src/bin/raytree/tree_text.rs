//! `raytree tree --format text`: a pixel's ray tree (the JSON of docs/ray-tree.md) as an indented
//! listing for a terminal, one line per node in the tree's depth-first order, numbers to 4
//! significant digits. Printing only: it reads the tree's JSON value and computes nothing.

use serde_json::Value;
use std::fmt::Write as _;
use std::io::{self, Write};

/// Writes the listing to `out`, one `\n`-terminated line per node, as it goes.
pub fn write(out: &mut impl Write, tree: &Value) -> io::Result<()> {
    node(out, tree, "", "")
}

/// Writes `n`'s line (after `lead`, the guides of its ancestors and its own `├─`/`└─`) and then
/// its children's, whose guides continue `indent`.
fn node(out: &mut impl Write, n: &Value, lead: &str, indent: &str) -> io::Result<()> {
    writeln!(out, "{lead}{}", line(n))?;
    let children = n["children"].as_array().map_or(&[][..], Vec::as_slice);
    for (i, c) in children.iter().enumerate() {
        let last = i + 1 == children.len();
        let (branch, cont) = if last {
            ("└─ ", "   ")
        } else {
            ("├─ ", "│  ")
        };
        node(
            out,
            c,
            &format!("{indent}{branch}"),
            &format!("{indent}{cont}"),
        )?;
    }
    Ok(())
}

/// One node: `kind depth N: what happened, …` (see the README's CLI reference for an example).
fn line(n: &Value) -> String {
    let kind = n["kind"].as_str().unwrap_or("?");
    let mut parts: Vec<String> = Vec::new();
    let shadow = kind == "shadow";
    if shadow {
        parts.push(format!("light {}", int(&n["light"])));
    }
    let hit = &n["hit"];
    if let Some(reason) = n["pruned"].as_str() {
        parts.push(format!("pruned: {}", reason.replace('_', " ")));
    } else if shadow {
        if n["blocked"].as_bool() == Some(true) {
            parts.push(format!("blocked by {}", object(hit)));
            parts.push(format!("t {}", num(&hit["t"])));
            if hit["self_hit"].as_bool() == Some(true) {
                parts.push("self-intersection".into());
            }
        } else {
            parts.push("visible".into());
        }
        parts.push(format!("distance {}", num(&n["light_distance"])));
    } else if hit.is_object() {
        parts.push(format!("hit {}", object(hit)));
        parts.push(format!("t {}", num(&hit["t"])));
        let entering = hit["entering"].as_bool() == Some(true);
        parts.push(if entering { "entering" } else { "leaving" }.into());
        if hit["self_hit"].as_bool() == Some(true) {
            parts.push("self-intersection".into());
        }
        let r = &hit["refraction"];
        if r.is_object() {
            let out_angle = if r["tir"].as_bool() == Some(true) {
                "TIR".to_string()
            } else {
                format!("{}°", num(&r["theta_out_deg"]))
            };
            parts.push(format!(
                "n {} → {}, θ {}° → {out_angle}",
                num(&hit["n_in"]),
                num(&hit["n_out"]),
                num(&r["theta_in_deg"])
            ));
        }
    } else {
        parts.push("miss (background)".into());
    }
    if n["pruned"].is_null() {
        parts.push(format!("colour {}", rgb(&n["color"])));
    }
    if !shadow {
        parts.push(format!("weight {}", rgb(&n["weight"])));
    }
    if let Some(p) = n["pixel"].as_array() {
        let p: Vec<String> = p.iter().map(int).collect();
        parts.push(format!("pixel {} → rgb8 {}", p.join(","), ints(&n["rgb8"])));
    }
    let s = &n["settings"];
    if s.is_object() {
        parts.push(format!(
            "max_depth {}, min_contribution {}, epsilon {}, offset {}",
            int(&s["max_depth"]),
            num(&s["min_contribution"]),
            num(&s["epsilon"]),
            s["offset"].as_str().unwrap_or("?")
        ));
    }
    // The other surfaces the ray crosses ahead of its origin (the JSON also lists those behind).
    if let Some(c) = n["candidates"].as_array() {
        let ahead: Vec<String> = c
            .iter()
            .filter(|c| c["rejected"] != "behind_origin")
            .map(|c| {
                format!(
                    "#{} t {} ({})",
                    int(&c["object"]),
                    num(&c["t"]),
                    c["rejected"].as_str().unwrap_or("?").replace('_', " ")
                )
            })
            .collect();
        if !ahead.is_empty() {
            parts.push(format!("also crosses {}", ahead.join(", ")));
        }
    }
    if let (Some(cast), Some(budget)) = (n["rays_cast"].as_u64(), n["ray_budget"].as_u64()) {
        parts.push(format!("{cast} rays cast of a budget of {budget}"));
    }
    if n["truncated"].as_bool() == Some(true) {
        match n["omitted"].as_u64() {
            Some(k) => parts.push(format!("tree truncated ({k} nodes not recorded)")),
            None => parts.push("children not recorded (tree truncated)".into()),
        }
    }
    format!("{kind} depth {}: {}", int(&n["depth"]), parts.join(", "))
}

/// `#2 sphere "glass"`, `#3 mesh triangle 17 "clay"`.
fn object(hit: &Value) -> String {
    let mut s = format!(
        "#{} {}",
        int(&hit["object"]),
        hit["object_type"].as_str().unwrap_or("?")
    );
    if !hit["triangle"].is_null() {
        let _ = write!(s, " triangle {}", int(&hit["triangle"]));
    }
    // Quoted as JSON, so an odd material name cannot break the one-line-per-node layout.
    let _ = write!(s, " {}", hit["material"]);
    s
}

fn int(v: &Value) -> String {
    v.as_u64().map_or("?".into(), |x| x.to_string())
}

fn ints(v: &Value) -> String {
    let a: Vec<String> = v
        .as_array()
        .map(|a| a.iter().map(int).collect())
        .unwrap_or_default();
    format!("({})", a.join(", "))
}

fn rgb(v: &Value) -> String {
    let a: Vec<String> = v
        .as_array()
        .map(|a| a.iter().map(num).collect())
        .unwrap_or_default();
    format!("({})", a.join(", "))
}

fn num(v: &Value) -> String {
    v.as_f64().map_or("?".into(), sig4)
}

/// `x` to 4 significant digits, trailing zeros dropped: 5.215, 0.004, 1, 3.065e-6, 1.2e+7.
pub fn sig4(x: f64) -> String {
    if x == 0.0 {
        return "0".into();
    }
    if !x.is_finite() {
        return x.to_string();
    }
    let sci = format!("{x:.3e}"); // d.ddde±x, already rounded to 4 digits
    let (mantissa, exp) = sci.split_once('e').unwrap_or((&sci, "0"));
    let exp: i32 = exp.parse().unwrap_or(0);
    let trim = |s: &str| -> String {
        if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            s.to_string()
        }
    };
    if (-4..4).contains(&exp) {
        let decimals = (3 - exp).max(0) as usize;
        trim(&format!("{x:.decimals$}"))
    } else {
        let sign = if exp < 0 { "-" } else { "+" };
        format!("{}e{sign}{}", trim(mantissa), exp.abs())
    }
}

#[cfg(test)]
mod tests {
    use super::sig4;

    #[test]
    fn four_significant_digits() {
        for (x, s) in [
            (5.21534, "5.215"),
            (0.004000000189989805, "0.004"),
            (1.0, "1"),
            (-0.2455, "-0.2455"),
            (3.0651e-6, "3.065e-6"),
            (9.99996, "10"),
            (38.4512, "38.45"),
            (123456.0, "1.235e+5"),
            (0.0001, "0.0001"),
            (-0.0, "0"),
        ] {
            assert_eq!(sig4(x), s, "{x}");
        }
    }
}
