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

mod ts_print;
mod ts_read;
mod wasm_api;
use ts_print::*;
use ts_read::*;
use wasm_api::*;

/// `[x, y, z]`: a point, a direction or an RGB colour.
#[derive(TS)]
#[allow(dead_code)]
pub struct Vec3([f64; 3]);

pub const REGENERATE: &str =
    "cd wasm-core && RAYTREE_BLESS=1 cargo test --release --lib core_types";
/// The longest line biome lets stand (biome.json, formatter.lineWidth).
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

/// The whole file.
pub fn generate() -> String {
    let mut out = format!(
        "// Generated from the Rust types of wasm-core by src/core_types/: do not edit.\n\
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
