//! The TypeScript types of everything the core hands the web app, generated from the Rust types
//! (ts-rs, a test-only dependency) into `web/src/core/generated/core-types.ts`, which is committed.
//! `generated_types_are_current` fails when that file is stale;
//! `RAYTREE_BLESS=1 cargo test --release --lib core_types` rewrites it.
//!
//! ts-rs prints each declaration on one line; `print` lays it out as the web's formatter (biome)
//! does, so the file passes `biome check` as written. The wasm API at the end is read from
//! `wasm/src/lib.rs` and annotated with the JSON each string carries (`WASM_JSON`), which a test
//! holds to that file.

use crate::camera::CameraSpec;
use crate::diagnostics::{CoreError, Diagnostic, Report};
use crate::options::{OffsetMethod, TermSwitches, TracerOptions};
use crate::recorder::{PruneReason, RayKind};
use crate::scene::ObjectType;
use crate::session::{CameraInfo, LightInfo, SceneInfo, SceneObject};
use crate::tree::{CandidateNode, HitNode, Node, RefractionNode, Rejected, Settings, TermsNode};
use std::collections::BTreeSet;
use std::path::PathBuf;
use ts_rs::{Config, TS};

/// `[x, y, z]`: a point, a direction or an RGB colour.
#[derive(TS)]
#[allow(dead_code)]
pub struct Vec3([f64; 3]);

pub const REGENERATE: &str =
    "cd wasm-core && RAYTREE_BLESS=1 cargo test --release --lib core_types";
const WIDTH: usize = 110;

/// The generated file, from the repository root.
const OUT: &str = "web/src/core/generated/core-types.ts";

fn out_path() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("..")
        .join(OUT)
}

fn wasm_src_path() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("wasm/src/lib.rs")
}

/// One declaration: its doc comment (ts-rs gives it as a `/** */` block) and ts-rs's text.
type Decl = (Option<String>, String);

fn decl<T: TS>(cfg: &Config) -> Decl {
    let doc = T::docs().map(|d| match tokens(&d).as_slice() {
        [Tok::Doc(text)] => text.clone(),
        _ => panic!("unexpected docs {d:?}"),
    });
    (doc, T::decl(cfg))
}

/// The declarations, in the file's order.
fn declarations() -> Vec<(&'static str, Vec<Decl>)> {
    let c = &Config::new();
    vec![
        ("Numbers", vec![decl::<Vec3>(c)]),
        (
            "Diagnostics (src/diagnostics.rs)",
            vec![
                decl::<Diagnostic>(c),
                decl::<Report>(c),
                decl::<CoreError>(c),
            ],
        ),
        (
            "Options (src/options.rs) and camera (src/camera.rs)",
            vec![
                decl::<OffsetMethod>(c),
                decl::<TermSwitches>(c),
                decl::<TracerOptions>(c),
                decl::<Settings>(c),
                decl::<CameraSpec>(c),
            ],
        ),
        (
            "scene_info() (src/session.rs)",
            vec![
                decl::<CameraInfo>(c),
                decl::<ObjectType>(c),
                decl::<SceneObject>(c),
                decl::<LightInfo>(c),
                decl::<SceneInfo>(c),
            ],
        ),
        (
            "The ray tree (src/tree.rs, docs/ray-tree.md)",
            vec![
                decl::<RayKind>(c),
                decl::<PruneReason>(c),
                decl::<RefractionNode>(c),
                decl::<HitNode>(c),
                decl::<Rejected>(c),
                decl::<CandidateNode>(c),
                decl::<TermsNode>(c),
                decl::<Node>(c),
            ],
        ),
    ]
}

/// Declarations written here rather than derived, in terms of the derived ones (so `tsc` checks
/// the names they pick).
const RAY_TREE: &str =
    "/** What `trace_pixel` returns: the primary ray's node, with the root-only fields present. */
export type RayTree = RayNode & Required<Pick<RayNode, \"pixel\" | \"rgb8\" | \"settings\">>;
";

// ---------------------------------------------------------------------------------------------
// Reading ts-rs's declarations.

#[derive(Debug, Clone, PartialEq)]
enum Ty {
    /// An identifier or keyword type (`number`, `Vec3`, `null`).
    Name(String),
    /// A string literal, with its quotes.
    Str(String),
    Obj(Vec<Member>),
    Tuple(Vec<Ty>),
    Generic(String, Vec<Ty>),
    Union(Vec<Ty>),
    Inter(Vec<Ty>),
}

#[derive(Debug, Clone, PartialEq)]
struct Member {
    doc: Option<String>,
    key: String,
    optional: bool,
    ty: Ty,
}

#[derive(Debug, Clone, PartialEq)]
enum Tok {
    Ident(String),
    Str(String),
    Doc(String),
    Punct(char),
}

fn tokens(s: &str) -> Vec<Tok> {
    let b: Vec<char> = s.chars().collect();
    let mut out = vec![];
    let mut i = 0;
    while i < b.len() {
        let c = b[i];
        if c.is_whitespace() {
            i += 1;
        } else if c == '/' && b.get(i + 1) == Some(&'*') {
            let end = (i + 2..b.len() - 1)
                .find(|&j| b[j] == '*' && b[j + 1] == '/')
                .expect("an unterminated comment in ts-rs output");
            let body: String = b[i + 2..end].iter().collect();
            let lines: Vec<String> = body
                .trim_start_matches('*')
                .lines()
                .map(|l| l.trim().trim_start_matches('*').trim().to_string())
                .filter(|l| !l.is_empty())
                .collect();
            out.push(Tok::Doc(lines.join("\n")));
            i = end + 2;
        } else if c == '"' {
            let mut j = i + 1;
            while b[j] != '"' {
                j += if b[j] == '\\' { 2 } else { 1 };
            }
            out.push(Tok::Str(b[i..=j].iter().collect()));
            i = j + 1;
        } else if c.is_alphanumeric() || c == '_' || c == '$' {
            let mut j = i;
            while j < b.len() && (b[j].is_alphanumeric() || b[j] == '_' || b[j] == '$') {
                j += 1;
            }
            out.push(Tok::Ident(b[i..j].iter().collect()));
            i = j;
        } else {
            out.push(Tok::Punct(c));
            i += 1;
        }
    }
    out
}

struct Parser {
    toks: Vec<Tok>,
    at: usize,
}

impl Parser {
    fn peek(&self) -> Option<&Tok> {
        self.toks.get(self.at)
    }

    fn next(&mut self) -> Tok {
        let t = self.toks.get(self.at).cloned();
        self.at += 1;
        t.unwrap_or_else(|| panic!("ts-rs output ended early: {:?}", self.toks))
    }

    fn eat(&mut self, c: char) -> bool {
        if self.peek() == Some(&Tok::Punct(c)) {
            self.at += 1;
            true
        } else {
            false
        }
    }

    fn expect(&mut self, c: char) {
        let t = self.next();
        assert_eq!(t, Tok::Punct(c), "in {:?}", self.toks);
    }

    fn ident(&mut self) -> String {
        match self.next() {
            Tok::Ident(s) => s,
            t => panic!("expected a name, found {t:?} in {:?}", self.toks),
        }
    }

    fn ty(&mut self) -> Ty {
        let mut parts = vec![self.inter()];
        while self.eat('|') {
            parts.push(self.inter());
        }
        if parts.len() == 1 {
            parts.pop().unwrap()
        } else {
            Ty::Union(parts)
        }
    }

    fn inter(&mut self) -> Ty {
        let mut parts = vec![self.primary()];
        while self.eat('&') {
            parts.push(self.primary());
        }
        if parts.len() == 1 {
            parts.pop().unwrap()
        } else {
            Ty::Inter(parts)
        }
    }

    fn list(&mut self, close: char) -> Vec<Ty> {
        let mut items = vec![];
        while !self.eat(close) {
            items.push(self.ty());
            if !self.eat(',') {
                self.expect(close);
                break;
            }
        }
        items
    }

    fn primary(&mut self) -> Ty {
        match self.next() {
            Tok::Punct('{') => Ty::Obj(self.members()),
            Tok::Punct('[') => Ty::Tuple(self.list(']')),
            Tok::Punct('(') => {
                let t = self.ty();
                self.expect(')');
                t
            }
            Tok::Str(s) => Ty::Str(s),
            Tok::Ident(name) => {
                if self.eat('<') {
                    Ty::Generic(name, self.list('>'))
                } else {
                    Ty::Name(name)
                }
            }
            t => panic!("unexpected {t:?} in {:?}", self.toks),
        }
    }

    fn members(&mut self) -> Vec<Member> {
        let mut out = vec![];
        loop {
            let doc = match self.peek() {
                Some(Tok::Doc(d)) => {
                    let d = d.clone();
                    self.at += 1;
                    Some(d)
                }
                _ => None,
            };
            if self.eat('}') {
                assert!(doc.is_none(), "a comment at the end of an object");
                return out;
            }
            let key = match self.next() {
                Tok::Ident(k) => k,
                Tok::Str(k) => {
                    let bare = k.trim_matches('"');
                    let ident = bare.chars().all(|c| c.is_alphanumeric() || c == '_')
                        && !bare.starts_with(|c: char| c.is_ascii_digit());
                    if ident {
                        bare.to_string()
                    } else {
                        k
                    }
                }
                t => panic!("expected a field name, found {t:?}"),
            };
            let optional = self.eat('?');
            self.expect(':');
            let ty = self.ty();
            out.push(Member {
                doc,
                key,
                optional,
                ty,
            });
            if !self.eat(',') && !self.eat(';') {
                self.expect('}');
                return out;
            }
        }
    }
}

/// `type Name = T;` → (Name, T).
fn parse_decl(text: &str) -> (String, Ty) {
    let mut p = Parser {
        toks: tokens(text),
        at: 0,
    };
    assert_eq!(p.next(), Tok::Ident("type".into()), "{text}");
    let name = p.ident();
    p.expect('=');
    let ty = p.ty();
    p.expect(';');
    assert!(p.peek().is_none(), "trailing text in {text}");
    (name, ty)
}

// ---------------------------------------------------------------------------------------------
// Printing as biome formats it (2-space indent, lines up to 110, `;` after members).

fn inline(t: &Ty) -> String {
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

fn member_inline(m: &Member) -> String {
    assert!(m.doc.is_none());
    format!(
        "{}{}: {}",
        m.key,
        if m.optional { "?" } else { "" },
        inline(&m.ty)
    )
}

fn doc_lines(doc: &str, indent: &str, out: &mut String) {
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
fn members_block(ms: &[Member], indent: &str, out: &mut String) {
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

fn print(doc: Option<&str>, name: &str, ty: &Ty, out: &mut String) {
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

// ---------------------------------------------------------------------------------------------
// The wasm API.

/// The JSON a wasm call's string carries: (function, parameter name or `return`, TypeScript type).
/// `scene` parameters are scene files (docs/scene-format.md), which have no generated type.
const WASM_JSON: &[(&str, &str, &str)] = &[
    (
        "validate",
        "scene_json",
        "a scene file (docs/scene-format.md)",
    ),
    ("validate", "return", "ValidationResult"),
    ("new", "scene_json", "a scene file (docs/scene-format.md)"),
    ("warnings", "return", "Diagnostic[]"),
    ("set_options", "options_json", "TracerOptions"),
    ("set_camera", "camera_json", "CameraSpec"),
    ("trace_pixel", "return", "RayTree"),
    ("scene_info", "return", "SceneInfo"),
];

#[derive(Debug)]
struct WasmFn {
    name: String,
    docs: Vec<String>,
    constructor: bool,
    method: bool,
    params: Vec<(String, String)>,
    ret: String,
}

/// The `#[wasm_bindgen]` functions and `Tracer` methods of `wasm/src/lib.rs` (rustfmt-formatted).
fn read_wasm_api(src: &str) -> Vec<WasmFn> {
    let lines: Vec<&str> = src.lines().collect();
    let mut out = vec![];
    let mut in_impl = false;
    let mut docs: Vec<String> = vec![];
    let mut attrs: Vec<String> = vec![];
    let mut i = 0;
    while i < lines.len() {
        let l = lines[i].trim();
        if lines[i].starts_with("impl ") {
            in_impl = true;
        } else if lines[i] == "}" {
            in_impl = false;
        }
        if let Some(d) = l.strip_prefix("///") {
            docs.push(d.trim().to_string());
        } else if l.starts_with("#[") {
            attrs.push(l.to_string());
        } else if l.starts_with("pub fn ") {
            let mut sig = String::new();
            while !sig.trim_end().ends_with('{') {
                sig.push_str(lines[i].trim());
                sig.push(' ');
                i += 1;
            }
            let exported = in_impl || attrs.iter().any(|a| a.starts_with("#[wasm_bindgen"));
            if exported {
                out.push(parse_sig(&sig, &docs, &attrs, in_impl));
            }
            docs.clear();
            attrs.clear();
            continue;
        } else {
            docs.clear();
            attrs.clear();
        }
        i += 1;
    }
    out
}

fn parse_sig(sig: &str, docs: &[String], attrs: &[String], method: bool) -> WasmFn {
    let sig = sig
        .trim()
        .trim_start_matches("pub fn ")
        .trim_end_matches('{')
        .trim();
    let open = sig.find('(').unwrap();
    let mut depth = 0;
    let close = (open..sig.len())
        .find(|&i| {
            match sig.as_bytes()[i] {
                b'(' => depth += 1,
                b')' => depth -= 1,
                _ => {}
            }
            depth == 0
        })
        .expect("a closed parameter list");
    let name = sig[..open].trim().to_string();
    let params = sig[open + 1..close]
        .split(',')
        .map(str::trim)
        .filter(|p| !p.is_empty() && !p.ends_with("self"))
        .map(|p| {
            let (n, t) = p.split_once(':').expect("a typed parameter");
            (n.trim().to_string(), t.trim().to_string())
        })
        .collect();
    let ret = sig[close + 1..]
        .trim()
        .trim_start_matches("->")
        .trim()
        .to_string();
    WasmFn {
        name,
        docs: docs.to_vec(),
        constructor: attrs.iter().any(|a| a.contains("constructor")),
        method,
        params,
        ret,
    }
}

/// A Rust type of the wasm surface as wasm-bindgen declares it in TypeScript.
fn wasm_ts(rust: &str) -> String {
    match rust {
        "&str" | "String" => "string".into(),
        "u32" | "f64" => "number".into(),
        "bool" => "boolean".into(),
        "()" | "" => "void".into(),
        "Vec<u8>" => "Uint8Array".into(),
        "Vec<u32>" => "Uint32Array".into(),
        other => panic!("the wasm API uses `{other}`: teach core_types::wasm_ts its TypeScript"),
    }
}

/// `Result<T, JsValue>` → (T, throws).
fn unwrap_result(ret: &str) -> (&str, bool) {
    match ret
        .strip_prefix("Result<")
        .and_then(|r| r.strip_suffix(", JsValue>"))
    {
        Some(t) => (t, true),
        None => (ret, false),
    }
}

fn json_of(f: &str, slot: &str) -> Option<&'static str> {
    WASM_JSON
        .iter()
        .find(|(g, s, _)| *g == f && *s == slot)
        .map(|(_, _, t)| *t)
}

fn wasm_doc(f: &WasmFn) -> Option<String> {
    let mut lines: Vec<String> = f.docs.clone();
    for (p, _) in &f.params {
        if let Some(t) = json_of(&f.name, p) {
            let t = if t.contains(' ') {
                t.to_string()
            } else {
                format!("`{t}`")
            };
            lines.push(format!("`{p}`: the JSON of {t}."));
        }
    }
    if let Some(t) = json_of(&f.name, "return") {
        lines.push(format!("Returns the JSON of `{t}`."));
    }
    if unwrap_result(&f.ret).1 {
        lines.push("Throws the JSON of a `CoreError` (a string).".into());
    }
    (!lines.is_empty()).then(|| lines.join("\n"))
}

fn wasm_api(src: &str) -> String {
    let fns = read_wasm_api(src);
    // The module's functions, the class (its constructor) and an instance's methods.
    let (mut module, mut class, mut tracer) = (String::new(), String::new(), String::new());
    for f in &fns {
        let params: Vec<String> = f
            .params
            .iter()
            .map(|(n, t)| format!("{n}: {}", wasm_ts(t)))
            .collect();
        let params = params.join(", ");
        let out = match (f.method, f.constructor) {
            (false, _) => &mut module,
            (true, true) => &mut class,
            (true, false) => &mut tracer,
        };
        if let Some(d) = wasm_doc(f) {
            doc_lines(&d, "  ", out);
        }
        if f.constructor {
            out.push_str(&format!("  new ({params}): WasmTracer;\n"));
        } else {
            let ret = wasm_ts(unwrap_result(&f.ret).0);
            out.push_str(&format!("  {}({params}): {ret};\n", f.name));
        }
    }
    let mut out = String::new();
    doc_lines(
        "The wasm module (wasm-core/wasm/src/lib.rs) as wasm-bindgen declares it, with the JSON each\n\
         string carries. Assigning the generated bindings to it (`const m: WasmModule = wasm`) makes\n\
         `tsc` check that the two agree.",
        "",
        &mut out,
    );
    out.push_str(&format!(
        "export interface WasmModule {{\n{module}  Tracer: WasmTracerClass;\n}}\n\n"
    ));
    out.push_str(&format!(
        "export interface WasmTracerClass {{\n{class}}}\n\n"
    ));
    out.push_str(
        "/** A `Tracer`: a loaded scene with its options and camera (one per web worker). */\n",
    );
    out.push_str(&format!("export interface WasmTracer {{\n{tracer}}}\n\n"));
    let throws: Vec<String> = fns
        .iter()
        .filter(|f| unwrap_result(&f.ret).1)
        .map(|f| {
            let n = if f.constructor { "Tracer" } else { &f.name };
            format!("\"{n}\"")
        })
        .collect();
    out.push_str("/** The calls that throw; each throws a string, the JSON of a `CoreError`. */\n");
    let one = format!("export type WasmThrowing = {};", throws.join(" | "));
    assert!(one.len() <= WIDTH, "{one}");
    out.push_str(&one);
    out.push('\n');
    out
}

// ---------------------------------------------------------------------------------------------

/// The whole file.
pub fn generate() -> String {
    let mut out = format!(
        "// Generated from the Rust types of wasm-core by src/core_types.rs: do not edit.\n\
         // Regenerate: {REGENERATE}\n"
    );
    let mut declared = BTreeSet::new();
    let mut used = BTreeSet::new();
    for (title, decls) in declarations() {
        out.push_str(&format!("\n// {title}\n"));
        for (doc, text) in decls {
            let (name, ty) = parse_decl(&text);
            collect_names(&ty, &mut used);
            assert!(declared.insert(name.clone()), "{name} declared twice");
            out.push('\n');
            print(doc.as_deref(), &name, &ty, &mut out);
        }
    }
    out.push('\n');
    out.push_str(RAY_TREE);
    declared.insert("RayTree".into());
    for builtin in ["number", "string", "boolean", "null", "Array", "Partial"] {
        used.remove(builtin);
    }
    let missing: Vec<_> = used.difference(&declared).collect();
    assert!(
        missing.is_empty(),
        "the generated types use {missing:?} but do not declare them: add them to declarations()"
    );
    out.push_str("\n// The wasm API (wasm/src/lib.rs, docs/wasm-api.md)\n\n");
    let src = std::fs::read_to_string(wasm_src_path()).expect("wasm/src/lib.rs");
    out.push_str(&wasm_api(&src));
    out
}

fn collect_names(t: &Ty, out: &mut BTreeSet<String>) {
    match t {
        Ty::Name(n) => {
            out.insert(n.clone());
        }
        Ty::Str(_) => {}
        Ty::Obj(ms) => ms.iter().for_each(|m| collect_names(&m.ty, out)),
        Ty::Generic(g, items) => {
            out.insert(g.clone());
            items.iter().for_each(|i| collect_names(i, out));
        }
        Ty::Tuple(items) | Ty::Union(items) | Ty::Inter(items) => {
            items.iter().for_each(|i| collect_names(i, out))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn generated_types_are_current() {
        let path = out_path();
        let want = generate();
        if std::env::var("RAYTREE_BLESS").is_ok_and(|v| v == "1") {
            std::fs::create_dir_all(path.parent().unwrap()).unwrap();
            std::fs::write(&path, &want).unwrap();
            return;
        }
        let have = std::fs::read_to_string(&path).unwrap_or_default();
        if have != want {
            let line = have
                .lines()
                .zip(want.lines())
                .position(|(a, b)| a != b)
                .unwrap_or(have.lines().count().min(want.lines().count()));
            panic!(
                "{} is stale: the Rust types or the wasm API (wasm/src/lib.rs) it is generated \
                 from changed (first difference at line {}: {:?} should be {:?}).\n\
                 Regenerate it with:\n    {REGENERATE}\n",
                OUT,
                line + 1,
                have.lines().nth(line).unwrap_or(""),
                want.lines().nth(line).unwrap_or(""),
            );
        }
    }

    /// The set of string literals of a union declaration.
    fn literals<T: TS>() -> BTreeSet<String> {
        let (_, ty) = parse_decl(&T::decl(&Config::new()));
        let parts = match ty {
            Ty::Union(parts) => parts,
            one => vec![one],
        };
        parts
            .into_iter()
            .map(|p| match p {
                Ty::Str(s) => s.trim_matches('"').to_string(),
                other => panic!("not a string literal: {other:?}"),
            })
            .collect()
    }

    fn names(v: impl IntoIterator<Item = &'static str>) -> BTreeSet<String> {
        v.into_iter().map(String::from).collect()
    }

    /// The kind fields are `&'static str` in the tree; their TypeScript unions come from the enums
    /// whose `name()` writes them. (Each `match` stops compiling when a variant is added.)
    #[test]
    fn string_unions_are_the_names_the_core_writes() {
        use PruneReason::*;
        use RayKind::*;
        let kinds = [Primary, Reflected, Transmitted, Shadow];
        for k in kinds {
            match k {
                Primary | Reflected | Transmitted | Shadow => {}
            }
        }
        assert_eq!(literals::<RayKind>(), names(kinds.map(RayKind::name)));
        let reasons = [
            MaxDepth,
            MinContribution,
            TotalInternalReflection,
            LightBehindSurface,
            RayBudget,
        ];
        for r in reasons {
            match r {
                MaxDepth
                | MinContribution
                | TotalInternalReflection
                | LightBehindSurface
                | RayBudget => {}
            }
        }
        assert_eq!(
            literals::<PruneReason>(),
            names(reasons.map(PruneReason::name))
        );
        let rejected = [
            Rejected::BehindOrigin,
            Rejected::Farther,
            Rejected::BeyondLight,
            Rejected::TooClose,
        ];
        for r in rejected {
            match r {
                Rejected::BehindOrigin
                | Rejected::Farther
                | Rejected::BeyondLight
                | Rejected::TooClose => {}
            }
        }
        assert_eq!(literals::<Rejected>(), names(rejected.map(Rejected::name)));
        use ObjectType as O;
        let types = [O::Sphere, O::Plane, O::Triangle, O::Mesh, O::Box];
        for t in types {
            match t {
                O::Sphere | O::Plane | O::Triangle | O::Mesh | O::Box => {}
            }
            assert_eq!(serde_json::to_value(t).unwrap(), t.name());
        }
        assert_eq!(literals::<ObjectType>(), names(types.map(O::name)));
        let methods = [
            OffsetMethod::Robust,
            OffsetMethod::Fixed,
            OffsetMethod::None,
        ];
        assert_eq!(
            literals::<OffsetMethod>(),
            names(methods.map(OffsetMethod::name))
        );
    }

    /// Every string the wasm API passes is annotated in `WASM_JSON`, and every annotation names a
    /// parameter or return value that exists.
    #[test]
    fn wasm_json_table_matches_the_wasm_api() {
        let src = std::fs::read_to_string(wasm_src_path()).unwrap();
        let fns = read_wasm_api(&src);
        let names: Vec<&str> = fns.iter().map(|f| f.name.as_str()).collect();
        for want in [
            "validate",
            "new",
            "set_options",
            "trace_pixel",
            "scene_info",
        ] {
            assert!(
                names.contains(&want),
                "{want} not read from lib.rs: {names:?}"
            );
        }
        let mut slots = BTreeSet::new();
        for f in &fns {
            for (p, t) in &f.params {
                if t == "&str" {
                    assert!(
                        json_of(&f.name, p).is_some(),
                        "{}({p}) takes a string: say in WASM_JSON what it carries",
                        f.name
                    );
                }
                slots.insert((f.name.clone(), p.clone()));
            }
            if unwrap_result(&f.ret).0 == "String" {
                assert!(
                    json_of(&f.name, "return").is_some(),
                    "{} returns a string: say in WASM_JSON what it carries",
                    f.name
                );
                slots.insert((f.name.clone(), "return".into()));
            }
        }
        for (f, slot, _) in WASM_JSON {
            assert!(
                slots.contains(&(f.to_string(), slot.to_string())),
                "WASM_JSON names {f}.{slot}, which the wasm API does not have"
            );
        }
    }

    #[test]
    fn reads_declarations_back() {
        let (name, ty) = parse_decl(
            "type A = { \"type\": \"x\", b?: Array<Vec3>, \n/**\n * doc\n */\nc: [number, number] | null, };",
        );
        assert_eq!(name, "A");
        let mut out = String::new();
        print(None, &name, &ty, &mut out);
        assert_eq!(
            out,
            "export interface A {\n  type: \"x\";\n  b?: Vec3[];\n  /** doc */\n  c: [number, number] | null;\n}\n"
        );
    }
}
