//! The wasm API.

use super::ts_print::doc_lines;
use super::WIDTH;

/// The JSON a wasm call's string carries: (function, parameter name or `return`, TypeScript type).
/// `scene` parameters are scene files (docs/scene-format.md), which have no generated type.
pub(super) const WASM_JSON: &[(&str, &str, &str)] = &[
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
pub(super) struct WasmFn {
    pub(super) name: String,
    pub(super) docs: Vec<String>,
    pub(super) constructor: bool,
    pub(super) method: bool,
    pub(super) params: Vec<(String, String)>,
    pub(super) ret: String,
}

/// The `#[wasm_bindgen]` functions and `Tracer` methods of `wasm/src/lib.rs` (rustfmt-formatted).
pub(super) fn read_wasm_api(src: &str) -> Vec<WasmFn> {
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

pub(super) fn parse_sig(sig: &str, docs: &[String], attrs: &[String], method: bool) -> WasmFn {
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
pub(super) fn wasm_ts(rust: &str) -> String {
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
pub(super) fn unwrap_result(ret: &str) -> (&str, bool) {
    match ret
        .strip_prefix("Result<")
        .and_then(|r| r.strip_suffix(", JsValue>"))
    {
        Some(t) => (t, true),
        None => (ret, false),
    }
}

pub(super) fn json_of(f: &str, slot: &str) -> Option<&'static str> {
    WASM_JSON
        .iter()
        .find(|(g, s, _)| *g == f && *s == slot)
        .map(|(_, _, t)| *t)
}

pub(super) fn wasm_doc(f: &WasmFn) -> Option<String> {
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

pub(super) fn wasm_api(src: &str) -> String {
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
