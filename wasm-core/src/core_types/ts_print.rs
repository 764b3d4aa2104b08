//! Printing as biome formats it (2-space indent, lines up to 110, `;` after members).

use super::ts_read::{Member, Ty};
use super::WIDTH;

pub(super) fn inline(t: &Ty) -> String {
    match t {
        Ty::Name(n) | Ty::Str(n) => n.clone(),
        Ty::Obj(ms) if ms.is_empty() => "{}".into(),
        Ty::Obj(ms) => format!(
            "{{ {} }}",
            ms.iter().map(member_inline).collect::<Vec<_>>().join("; ")
        ),
        Ty::Tuple(items) => format!(
            "[{}]",
            items.iter().map(inline).collect::<Vec<_>>().join(", ")
        ),
        Ty::Generic(g, args) if g == "Array" && args.len() == 1 => match &args[0] {
            a @ (Ty::Name(_) | Ty::Str(_) | Ty::Tuple(_) | Ty::Obj(_) | Ty::Generic(..)) => {
                format!("{}[]", inline(a))
            }
            a => format!("Array<{}>", inline(a)),
        },
        Ty::Generic(g, args) => format!(
            "{g}<{}>",
            args.iter().map(inline).collect::<Vec<_>>().join(", ")
        ),
        Ty::Union(parts) => parts.iter().map(inline).collect::<Vec<_>>().join(" | "),
        Ty::Inter(parts) => parts
            .iter()
            .map(|p| match p {
                Ty::Union(_) => format!("({})", inline(p)),
                _ => inline(p),
            })
            .collect::<Vec<_>>()
            .join(" & "),
    }
}

pub(super) fn member_inline(m: &Member) -> String {
    assert!(m.doc.is_none());
    format!(
        "{}{}: {}",
        m.key,
        if m.optional { "?" } else { "" },
        inline(&m.ty)
    )
}

pub(super) fn doc_lines(doc: &str, indent: &str, out: &mut String) {
    let lines: Vec<&str> = doc.lines().collect();
    let one = format!("{indent}/** {} */", lines.join(" "));
    if lines.len() == 1 && one.len() <= WIDTH {
        out.push_str(&one);
        out.push('\n');
    } else {
        out.push_str(&format!("{indent}/**\n"));
        for l in lines {
            out.push_str(&format!("{indent} * {l}\n"));
        }
        out.push_str(&format!("{indent} */\n"));
    }
}

/// Object members one per line at `indent`.
pub(super) fn members_block(ms: &[Member], indent: &str, out: &mut String) {
    for m in ms {
        if let Some(d) = &m.doc {
            doc_lines(d, indent, out);
        }
        let line = format!(
            "{indent}{}{}: {};",
            m.key,
            if m.optional { "?" } else { "" },
            inline(&m.ty)
        );
        assert!(
            line.len() <= WIDTH,
            "`{line}` is longer than {WIDTH}: teach core_types::print to break it"
        );
        out.push_str(&line);
        out.push('\n');
    }
}

pub(super) fn print(doc: Option<&str>, name: &str, ty: &Ty, out: &mut String) {
    if let Some(d) = doc {
        doc_lines(d, "", out);
    }
    match ty {
        Ty::Obj(ms) => {
            out.push_str(&format!("export interface {name} {{\n"));
            members_block(ms, "  ", out);
            out.push_str("}\n");
        }
        _ => {
            let one = format!("export type {name} = {};", inline(ty));
            let has_docs = |t: &Ty| matches!(t, Ty::Obj(ms) if ms.iter().any(|m| m.doc.is_some()));
            let indented = format!("  {};", inline(ty));
            match ty {
                Ty::Union(parts) if one.len() > WIDTH && indented.len() <= WIDTH => {
                    out.push_str(&format!("export type {name} =\n{indented}\n"));
                }
                Ty::Union(parts) if one.len() > WIDTH || parts.iter().any(has_docs) => {
                    out.push_str(&format!("export type {name} =\n"));
                    for (i, p) in parts.iter().enumerate() {
                        let end = if i + 1 == parts.len() { ";" } else { "" };
                        let line = format!("  | {}{end}", inline(p));
                        match p {
                            Ty::Obj(ms) if line.len() > WIDTH || has_docs(p) => {
                                out.push_str("  | {\n");
                                members_block(ms, "      ", out);
                                out.push_str(&format!("    }}{end}\n"));
                            }
                            _ => {
                                assert!(line.len() <= WIDTH, "`{line}` is too long to print");
                                out.push_str(&line);
                                out.push('\n');
                            }
                        }
                    }
                }
                _ => {
                    assert!(one.len() <= WIDTH, "`{one}` is too long to print");
                    out.push_str(&one);
                    out.push('\n');
                }
            }
        }
    }
}
