//! The structure-aware generator: scenes of the format in docs/scene-format.md (camera,
//! materials, lights, every kind of object, render settings), mostly valid, then broken on
//! purpose by tree mutations (wrong types, missing, unknown and duplicated fields, extreme
//! numbers, out-of-range indices, huge arrays, deep nesting) and text mutations (truncation,
//! stray characters). Proptest shrinks a failing case through all of these layers.

use super::json::{f, int, obj, s, v3, J};
use proptest::collection::vec;
use proptest::prelude::*;
use proptest::sample::{select, Index};

/// One generated input: the document, the mutations applied to it, the text edits and the layout.
#[derive(Clone, Debug)]
pub struct Case {
    pub doc: J,
    pub mutations: Vec<Mutation>,
    pub text_edits: Vec<TextEdit>,
    pub pretty: bool,
    /// `Session::set_options` and `Session::set_camera` arguments, tried on a scene that loads.
    pub options: Option<(J, Vec<Mutation>)>,
    pub camera: Option<(J, Vec<Mutation>)>,
}

/// A case made concrete: the text, and (when no text edit touched it) the line of every path.
pub struct Input {
    pub text: String,
    pub lines: Option<std::collections::HashMap<String, usize>>,
    pub duplicated: Vec<String>,
    pub opaque: Vec<String>,
    pub options: Option<String>,
    pub camera: Option<String>,
}

impl Case {
    pub fn input(&self) -> Input {
        let mut doc = self.doc.clone();
        for m in &self.mutations {
            m.apply(&mut doc);
        }
        let w = doc.write(self.pretty);
        let mut text = w.text;
        for e in &self.text_edits {
            e.apply(&mut text);
        }
        Input {
            text,
            lines: self.text_edits.is_empty().then_some(w.lines),
            duplicated: w.duplicated,
            opaque: w.opaque,
            options: self.options.as_ref().map(mutated),
            camera: self.camera.as_ref().map(mutated),
        }
    }
}

fn mutated((doc, mutations): &(J, Vec<Mutation>)) -> String {
    let mut doc = doc.clone();
    for m in mutations {
        m.apply(&mut doc);
    }
    doc.write(false).text
}

// ---------------------------------------------------------------------------------------------
// Scenes

/// Where a scene lives: its scale and how far it sits from the origin (the tracer must not care).
#[derive(Clone, Copy, Debug)]
struct Frame {
    scale: f64,
    shift: [f64; 3],
}

impl Frame {
    fn p(&self, a: [f64; 3]) -> [f64; 3] {
        [0, 1, 2].map(|k| a[k] * self.scale + self.shift[k])
    }
}

fn frame() -> impl Strategy<Value = Frame> {
    let scale = prop_oneof![
        6 => Just(1.0),
        1 => Just(1e-4),
        1 => Just(1e4),
        1 => Just(1e-12),
        1 => Just(1e12),
    ];
    let shift = prop_oneof![
        6 => Just([0.0; 3]),
        1 => Just([1e6, 0.0, -1e6]),
        1 => Just([3e9, 3e9, 3e9]),
    ];
    (scale, shift).prop_map(|(scale, shift)| Frame { scale, shift })
}

fn unit() -> impl Strategy<Value = f64> {
    prop_oneof![8 => -5.0..5.0f64, 1 => Just(0.0), 1 => Just(1.0)]
}

fn raw3() -> impl Strategy<Value = [f64; 3]> {
    [unit(), unit(), unit()]
}

fn point(fr: Frame) -> BoxedStrategy<J> {
    raw3().prop_map(move |a| v3(fr.p(a))).boxed()
}

fn direction() -> BoxedStrategy<J> {
    prop_oneof![
        3 => Just(v3([0.0, 1.0, 0.0])),
        1 => Just(v3([0.0, 0.0, -1.0])),
        4 => raw3().prop_map(v3),
    ]
    .boxed()
}

fn length(fr: Frame) -> BoxedStrategy<J> {
    prop_oneof![8 => 0.01..3.0f64, 1 => Just(1e-6), 1 => Just(1.0)]
        .prop_map(move |r| f(r * fr.scale))
        .boxed()
}

fn colour() -> BoxedStrategy<J> {
    prop_oneof![
        3 => (0.0..1.2f64).prop_map(f),
        3 => [0.0..1.0f64, 0.0..1.0f64, 0.0..1.0f64].prop_map(v3),
        1 => Just(int(0)),
        1 => Just(int(1)),
        1 => Just(f(2.0)),
    ]
    .boxed()
}

fn material() -> BoxedStrategy<J> {
    let field = |p: f64, s: BoxedStrategy<J>| proptest::option::weighted(p, s);
    (
        field(0.15, colour()),
        field(0.5, colour()),
        field(0.6, colour()),
        field(0.5, colour()),
        field(0.3, colour()),
        field(
            0.4,
            prop_oneof![
                (0.0..1000.0f64).prop_map(f),
                Just(int(100_000)),
                Just(int(0))
            ]
            .boxed(),
        ),
        field(
            0.3,
            prop_oneof![Just(f(1.5)), Just(int(1)), (0.01..100.0f64).prop_map(f)].boxed(),
        ),
    )
        .prop_map(|(e, a, d, sp, t, sh, ior)| {
            let keys = [
                "emission",
                "ambient",
                "diffuse",
                "specular",
                "transmission",
                "shininess",
                "ior",
            ];
            J::Obj(
                keys.iter()
                    .zip([e, a, d, sp, t, sh, ior])
                    .filter_map(|(k, v)| v.map(|v| (k.to_string(), v)))
                    .collect(),
            )
        })
        .boxed()
}

/// Material names: ordinary ones, and ones that stress paths (`.`, `[`, quotes, escapes, empty).
fn material_name() -> BoxedStrategy<String> {
    prop_oneof![
        12 => select(vec!["glass", "mirror", "matte", "floor", "red", "m0", "m1", "m2"]),
        1 => select(vec!["", "a.b", "x[0]", "\"q\"", "ünï", "tab\there", "\u{1}", "objects[0]", "materials"]),
    ]
    .prop_map(str::to_string)
    .boxed()
}

fn material_ref(names: Vec<String>) -> BoxedStrategy<J> {
    if names.is_empty() {
        return Just(s("none")).boxed();
    }
    prop_oneof![
        12 => select(names).prop_map(J::Str),
        1 => Just(s("glas")),
        1 => Just(int(3)),
    ]
    .boxed()
}

fn light(fr: Frame) -> BoxedStrategy<J> {
    (point(fr), colour())
        .prop_map(|(p, c)| obj(vec![("position", p), ("color", c)]))
        .boxed()
}

fn camera(fr: Frame) -> BoxedStrategy<J> {
    let side = || {
        prop_oneof![
            8 => (1u64..=64).prop_map(int),
            1 => Just(int(4096)),
            1 => Just(int(1)),
        ]
    };
    (
        raw3(),
        raw3(),
        direction(),
        prop_oneof![8 => 5.0..120.0f64, 1 => Just(0.01), 1 => Just(179.0)],
        side(),
        side(),
    )
        .prop_map(move |(eye, look, up, fov, w, h)| {
            let eye = [eye[0], eye[1], eye[2] + 8.0];
            obj(vec![
                ("eye", v3(fr.p(eye))),
                ("target", v3(fr.p(look))),
                ("up", up),
                ("fov_y_deg", f(fov)),
                ("width", w),
                ("height", h),
            ])
        })
        .boxed()
}

fn render_settings(deep: bool) -> BoxedStrategy<J> {
    let depth = if deep {
        prop_oneof![3 => 6u64..=16, 1 => Just(64u64), 1 => 17u64..=64].boxed()
    } else {
        prop_oneof![8 => 0u64..=8, 1 => 9u64..=16, 1 => Just(64u64)].boxed()
    };
    let terms = vec(
        (
            select(vec![
                "emission",
                "ambient",
                "diffuse",
                "specular",
                "shadows",
                "reflection",
                "transmission",
            ]),
            any::<bool>(),
        ),
        0..3,
    );
    (
        proptest::option::weighted(0.9, depth.prop_map(int)),
        proptest::option::weighted(
            0.6,
            prop_oneof![Just(f(0.0)), Just(f(0.004)), (0.0..0.2f64).prop_map(f)],
        ),
        proptest::option::weighted(
            0.3,
            prop_oneof![
                Just(f(1e-4)),
                Just(f(0.0)),
                Just(f(1e6)),
                (0.0..1.0f64).prop_map(f)
            ],
        ),
        proptest::option::weighted(0.3, select(vec!["robust", "fixed", "none"]).prop_map(s)),
        proptest::option::weighted(0.2, terms),
        proptest::option::weighted(
            0.15,
            prop_oneof![
                Just(int(1)),
                Just(int(0)),
                Just(f(-1.0)),
                Just(f(2.5)),
                Just(f(1e12)),
                (1..20_000u64).prop_map(int)
            ],
        ),
        proptest::option::weighted(
            0.1,
            prop_oneof![
                Just(int(1)),
                Just(int(0)),
                Just(f(1e30)),
                (1..10_000_000u64).prop_map(int)
            ],
        ),
    )
        .prop_map(|(d, mc, eps, off, terms, per_pixel, per_frame)| {
            let mut m = Vec::new();
            let mut put = |k: &str, v: Option<J>| {
                if let Some(v) = v {
                    m.push((k.to_string(), v));
                }
            };
            put("max_depth", d);
            put("min_contribution", mc);
            put("epsilon", eps);
            put("offset", off);
            put("max_rays_per_pixel", per_pixel);
            put("max_rays_per_frame", per_frame);
            put(
                "terms",
                terms.map(|t| {
                    J::Obj(
                        t.into_iter()
                            .map(|(k, b)| (k.to_string(), J::Bool(b)))
                            .collect(),
                    )
                }),
            );
            J::Obj(m)
        })
        .boxed()
}

/// A closed octahedron (outward, counter-clockwise), a tetrahedron, or loose random triangles.
fn mesh_data(fr: Frame) -> BoxedStrategy<(J, J)> {
    let closed =
        (raw3(), 0.1..2.0f64, any::<bool>(), 0usize..4).prop_map(move |(c, r, octa, edit)| {
            let (mut pos, mut tris): (Vec<[f64; 3]>, Vec<[usize; 3]>) = if octa {
                let pos = vec![
                    [r, 0.0, 0.0],
                    [-r, 0.0, 0.0],
                    [0.0, r, 0.0],
                    [0.0, -r, 0.0],
                    [0.0, 0.0, r],
                    [0.0, 0.0, -r],
                ];
                let mut tris = Vec::new();
                for sx in 0..2 {
                    for sy in 0..2 {
                        for sz in 0..2 {
                            let (x, y, z) = (sx, 2 + sy, 4 + sz);
                            // Counter-clockwise from outside when an even number of signs is negative.
                            tris.push(if (sx + sy + sz) % 2 == 0 {
                                [x, y, z]
                            } else {
                                [x, z, y]
                            });
                        }
                    }
                }
                (pos, tris)
            } else {
                let pos = vec![[0.0, 0.0, 0.0], [r, 0.0, 0.0], [0.0, r, 0.0], [0.0, 0.0, r]];
                (pos, vec![[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]])
            };
            match edit {
                1 => tris[0].swap(0, 1), // one flipped triangle: inconsistent winding
                2 => {
                    tris.pop(); // open
                }
                3 => tris.push([0, 0, 1]), // a degenerate triangle, skipped with a warning
                _ => {}
            }
            for p in &mut pos {
                *p = fr.p([p[0] + c[0], p[1] + c[1], p[2] + c[2]]);
            }
            (
                J::Arr(pos.into_iter().map(v3).collect()),
                J::Arr(
                    tris.into_iter()
                        .map(|t| J::Arr(t.iter().map(|&i| int(i as u64)).collect()))
                        .collect(),
                ),
            )
        });
    let loose = (3usize..12).prop_flat_map(move |n| {
        (
            vec(point(fr), n),
            vec([0..n as u64, 0..n as u64, 0..n as u64], 1..16),
        )
            .prop_map(|(p, t)| {
                (
                    J::Arr(p),
                    J::Arr(
                        t.into_iter()
                            .map(|t| J::Arr(t.iter().map(|&i| int(i)).collect()))
                            .collect(),
                    ),
                )
            })
    });
    // A k×k grid of quads: thousands of triangles for the BVH, built here, not shrunk element-wise.
    let grid = (2usize..120, raw3()).prop_map(move |(k, c)| {
        let mut pos = Vec::with_capacity((k + 1) * (k + 1));
        for j in 0..=k {
            for i in 0..=k {
                let (x, z) = (i as f64 / k as f64, j as f64 / k as f64);
                pos.push(v3(fr.p([
                    c[0] + 4.0 * x,
                    c[1] + (7.0 * x).sin() * 0.2,
                    c[2] - 4.0 * z,
                ])));
            }
        }
        let mut tris = Vec::with_capacity(2 * k * k);
        let at = |i: usize, j: usize| int((j * (k + 1) + i) as u64);
        for j in 0..k {
            for i in 0..k {
                tris.push(J::Arr(vec![at(i, j), at(i + 1, j), at(i + 1, j + 1)]));
                tris.push(J::Arr(vec![at(i, j), at(i + 1, j + 1), at(i, j + 1)]));
            }
        }
        (J::Arr(pos), J::Arr(tris))
    });
    prop_oneof![4 => closed, 3 => loose, 1 => grid].boxed()
}

fn object(fr: Frame, names: Vec<String>) -> BoxedStrategy<J> {
    let m = move || material_ref(names.clone());
    let sphere = (point(fr), length(fr), m()).prop_map(|(c, r, m)| {
        obj(vec![
            ("type", s("sphere")),
            ("center", c),
            ("radius", r),
            ("material", m),
        ])
    });
    let plane = (point(fr), direction(), m()).prop_map(|(p, n, m)| {
        obj(vec![
            ("type", s("plane")),
            ("point", p),
            ("normal", n),
            ("material", m),
        ])
    });
    let triangle = ([point(fr), point(fr), point(fr)], m()).prop_map(|(v, m)| {
        obj(vec![
            ("type", s("triangle")),
            ("vertices", J::Arr(v.to_vec())),
            ("material", m),
        ])
    });
    let mesh = (mesh_data(fr), m()).prop_map(|((p, t), m)| {
        obj(vec![
            ("type", s("mesh")),
            ("positions", p),
            ("triangles", t),
            ("material", m),
        ])
    });
    let boxed =
        (raw3(), [0.01..3.0f64, 0.01..3.0f64, 0.01..3.0f64], m()).prop_map(move |(lo, size, m)| {
            let hi = [lo[0] + size[0], lo[1] + size[1], lo[2] + size[2]];
            obj(vec![
                ("type", s("box")),
                ("min", v3(fr.p(lo))),
                ("max", v3(fr.p(hi))),
                ("material", m),
            ])
        });
    prop_oneof![3 => sphere, 2 => plane, 2 => triangle, 2 => mesh, 2 => boxed].boxed()
}

/// An ordinary scene: a few materials, lights and objects of every kind.
fn ordinary_scene() -> BoxedStrategy<J> {
    frame()
        .prop_flat_map(|fr| {
            vec((material_name(), material()), 0..5).prop_flat_map(move |mats| {
                let names: Vec<String> = mats.iter().map(|(n, _)| n.clone()).collect();
                (
                    camera(fr),
                    proptest::option::weighted(0.5, colour()),
                    proptest::option::weighted(0.6, colour()),
                    proptest::option::weighted(0.9, vec(light(fr), 0..4)),
                    Just(mats),
                    vec(object(fr, names), 0..8),
                    proptest::option::weighted(0.8, render_settings(false)),
                )
            })
        })
        .prop_map(|(cam, bg, amb, lights, mats, objects, render)| {
            let mut m = vec![("camera".to_string(), cam)];
            if let Some(bg) = bg {
                m.push(("background".into(), bg));
            }
            if let Some(a) = amb {
                m.push(("ambient".into(), a));
            }
            if let Some(l) = lights {
                m.push(("lights".into(), J::Arr(l)));
            }
            m.push(("materials".into(), J::Obj(mats)));
            m.push(("objects".into(), J::Arr(objects)));
            if let Some(r) = render {
                m.push(("render".into(), r));
            }
            J::Obj(m)
        })
        .boxed()
}

/// A costly but valid scene: the camera inside a room of mirrors (six planes, or a box seen from
/// inside) with glass spheres whose weights never decay (`specular` and `transmission` 1,
/// `min_contribution` 0) and several lights, at a high `max_depth`: up to 2^depth rays a pixel.
fn mirror_room() -> BoxedStrategy<J> {
    (
        1usize..8,
        vec((raw3(), 0.2..4.0f64), 1..4),
        render_settings(true),
        any::<bool>(),
        prop_oneof![Just(1.0), Just(0.99), Just(2.0)],
    )
        .prop_map(|(lights, spheres, render, planes, k)| {
            // The walls only reflect, so no ray leaves the room; every hit on a glass sphere
            // splits a ray in two that both stay inside.
            let mirror = obj(vec![("specular", f(k)), ("diffuse", f(0.2))]);
            let glass = obj(vec![
                ("specular", int(1)),
                ("transmission", int(1)),
                ("ior", f(1.5)),
            ]);
            let mut objects = Vec::new();
            if planes {
                for axis in 0..3 {
                    for sign in [-1.0, 1.0] {
                        let mut p = [0.0; 3];
                        p[axis] = 6.0 * sign;
                        let mut n = [0.0; 3];
                        n[axis] = -sign;
                        objects.push(obj(vec![
                            ("type", s("plane")),
                            ("point", v3(p)),
                            ("normal", v3(n)),
                            ("material", s("mirror")),
                        ]));
                    }
                }
            } else {
                objects.push(obj(vec![
                    ("type", s("box")),
                    ("min", v3([-6.0; 3])),
                    ("max", v3([6.0; 3])),
                    ("material", s("mirror")),
                ]));
            }
            for (c, r) in spheres {
                objects.push(obj(vec![
                    ("type", s("sphere")),
                    ("center", v3(c)),
                    ("radius", f(r)),
                    ("material", s("glass")),
                ]));
            }
            let lights = (0..lights)
                .map(|i| {
                    let a = i as f64;
                    obj(vec![
                        ("position", v3([a.sin() * 4.0, 4.0, a.cos() * 4.0])),
                        ("color", f(0.3)),
                    ])
                })
                .collect();
            let mut render = render;
            if let J::Obj(m) = &mut render {
                m.retain(|(k, _)| k != "min_contribution");
                m.push(("min_contribution".into(), int(0)));
            }
            obj(vec![
                (
                    "camera",
                    obj(vec![
                        ("eye", v3([0.5, 0.3, 5.0])),
                        ("target", v3([0.0, 0.0, 0.0])),
                        ("up", v3([0.0, 1.0, 0.0])),
                        ("fov_y_deg", int(60)),
                        ("width", int(8)),
                        ("height", int(6)),
                    ]),
                ),
                ("ambient", f(0.1)),
                ("lights", J::Arr(lights)),
                ("materials", obj(vec![("mirror", mirror), ("glass", glass)])),
                ("objects", J::Arr(objects)),
                ("render", render),
            ])
        })
        .boxed()
}

/// The lesson and test scenes, as written by people.
fn seed_scenes() -> Vec<J> {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut files = Vec::new();
    for dir in [root.join("../lessons"), root.join("tests/scenes")] {
        let Ok(entries) = std::fs::read_dir(&dir) else {
            continue;
        };
        for e in entries.flatten() {
            let p = e.path();
            if p.is_dir() {
                files.push(p.join("scene.json"));
                files.push(p.join("scene-broken.json"));
            } else if p.extension().is_some_and(|x| x == "json") && !p.ends_with("index.json") {
                files.push(p);
            }
        }
    }
    files.sort();
    files
        .iter()
        .filter_map(|p| std::fs::read_to_string(p).ok())
        .filter_map(|t| serde_json::from_str::<serde_json::Value>(&t).ok())
        .map(|v| J::from(&v))
        .collect()
}

/// Any JSON at all (the root need not be an object).
fn any_json() -> BoxedStrategy<J> {
    let leaf = prop_oneof![
        Just(J::Null),
        any::<bool>().prop_map(J::Bool),
        (-1e3..1e3f64).prop_map(f),
        "[a-z_]{0,8}".prop_map(J::Str),
    ];
    leaf.prop_recursive(4, 32, 6, |inner| {
        prop_oneof![
            vec(inner.clone(), 0..6).prop_map(J::Arr),
            vec(("[a-z_]{1,8}", inner), 0..6).prop_map(J::Obj),
        ]
    })
    .boxed()
}

pub fn scene() -> BoxedStrategy<J> {
    let seeds = seed_scenes();
    assert!(seeds.len() >= 5, "the lesson scenes seed the fuzzer");
    prop_oneof![
        10 => ordinary_scene(),
        2 => mirror_room(),
        3 => select(seeds),
        1 => any_json(),
    ]
    .boxed()
}

// ---------------------------------------------------------------------------------------------
// Mutations of the tree

#[derive(Clone, Debug)]
pub enum Mutation {
    /// The node becomes an odd value.
    Replace(Index, J),
    /// A member or element of the node is removed (a missing field, a short vec3).
    Remove(Index, Index),
    /// A member (object) or an element (array) is added.
    Add(Index, String, J),
    /// A member or element is repeated `n` times (duplicate keys and names, long arrays).
    Dup(Index, Index, usize),
    /// A number moves: negated, off by one, scaled to 1e±30, zero, past every limit.
    Tweak(Index, Tweak),
    /// The node is wrapped in an array or an object.
    Wrap(Index, bool),
}

#[derive(Clone, Copy, Debug)]
pub enum Tweak {
    Negate,
    PlusOne,
    MinusOne,
    Times(f64),
    Zero,
    Fraction,
    Huge,
}

fn odd_number() -> BoxedStrategy<J> {
    let tokens = vec![
        "0",
        "-0",
        "-1",
        "1",
        "0.5",
        "1e30",
        "-1e30",
        "1e-30",
        "1e-300",
        "1e-400",
        "1e38",
        "3.4e38",
        "3.5e38",
        "1e39",
        "1e308",
        "-1e308",
        "4096",
        "4097",
        "64",
        "65",
        "4294967296",
        "18446744073709551615",
        "18446744073709551616",
        "123456789012345678901234567890",
        "1.0000001",
        "0.1e1",
        // Not JSON: the parser must refuse these with a line and column.
        "NaN",
        "Infinity",
        "-Infinity",
        "1e999",
        "01",
        ".5",
        "+1",
        "0x10",
        "1.",
        "-",
    ];
    prop_oneof![
        3 => select(tokens).prop_map(|t| J::Num(t.to_string())),
        1 => (proptest::num::f64::NORMAL | proptest::num::f64::SUBNORMAL | proptest::num::f64::ZERO)
            .prop_map(f),
    ]
    .boxed()
}

fn odd_value() -> BoxedStrategy<J> {
    let strings = vec![
        "", "1", "NaN", "Infinity", "1e30", "sphere", "glass", "robust", "true", "null", "\u{0}",
    ];
    let rep_item = prop_oneof![
        Just(int(0)),
        Just(v3([0.0, 0.0, 0.0])),
        Just(v3([0.0, 1.0, 2.0])),
        Just(J::Arr(vec![int(0), int(1), int(2)])),
        Just(obj(vec![])),
        Just(s("x")),
    ];
    prop_oneof![
        2 => Just(J::Null),
        1 => any::<bool>().prop_map(J::Bool),
        3 => select(strings).prop_map(s),
        6 => odd_number(),
        1 => Just(J::Arr(vec![])),
        1 => Just(J::Obj(vec![])),
        1 => Just(J::Arr(vec![int(1), int(2)])),
        1 => Just(J::Arr(vec![int(1), int(2), int(3), int(4)])),
        1 => Just(J::Arr(vec![s("a"), int(1), J::Null])),
        2 => (rep_item, select(vec![0usize, 1, 3, 5, 1000, 20_000, 60_000]))
            .prop_map(|(x, n)| J::Rep(Box::new(x), n)),
        1 => select(vec![2usize, 20, 127, 128, 129, 1000, 100_000]).prop_map(J::Deep),
        1 => any_json(),
    ]
    .boxed()
}

fn key() -> BoxedStrategy<String> {
    select(vec![
        "raduis",
        "centre",
        "colour",
        "diffuse_color",
        "fog",
        "lightz",
        "type",
        "material",
        "radius",
        "center",
        "positions",
        "triangles",
        "vertices",
        "min",
        "max",
        "point",
        "normal",
        "eye",
        "width",
        "max_depth",
        "max_rays_per_pixel",
        "max_rays_per_frame",
        "terms",
        "shadows",
        "camera",
        "objects",
        "lights",
        "materials",
        "render",
        "",
        "__proto__",
        "ünï",
        "a.b",
        "x[1]",
        "\"",
    ])
    .prop_map(str::to_string)
    .boxed()
}

pub fn mutation() -> BoxedStrategy<Mutation> {
    let tweak = prop_oneof![
        Just(Tweak::Negate),
        Just(Tweak::PlusOne),
        Just(Tweak::MinusOne),
        Just(Tweak::Times(1e30)),
        Just(Tweak::Times(1e-30)),
        Just(Tweak::Times(1e300)),
        Just(Tweak::Zero),
        Just(Tweak::Fraction),
        Just(Tweak::Huge),
    ];
    prop_oneof![
        4 => (any::<Index>(), odd_value()).prop_map(|(i, v)| Mutation::Replace(i, v)),
        3 => (any::<Index>(), any::<Index>()).prop_map(|(i, k)| Mutation::Remove(i, k)),
        2 => (any::<Index>(), key(), odd_value()).prop_map(|(i, k, v)| Mutation::Add(i, k, v)),
        2 => (any::<Index>(), any::<Index>(), select(vec![1usize, 1, 1, 2, 7, 64, 1000]))
            .prop_map(|(i, k, n)| Mutation::Dup(i, k, n)),
        4 => (any::<Index>(), tweak).prop_map(|(i, t)| Mutation::Tweak(i, t)),
        1 => (any::<Index>(), any::<bool>()).prop_map(|(i, b)| Mutation::Wrap(i, b)),
    ]
    .boxed()
}

/// The index'th node of a kind the mutation can act on, if any.
fn pick(doc: &J, i: &Index, fits: impl Fn(&J) -> bool) -> Option<Vec<usize>> {
    let nodes: Vec<Vec<usize>> = doc
        .node_paths()
        .into_iter()
        .filter(|p| fits(doc_at(doc, p)))
        .collect();
    (!nodes.is_empty()).then(|| nodes[i.index(nodes.len())].clone())
}

fn doc_at<'a>(doc: &'a J, path: &[usize]) -> &'a J {
    let mut j = doc;
    for &i in path {
        j = match j {
            J::Arr(a) => &a[i],
            J::Obj(m) => &m[i].1,
            _ => unreachable!(),
        };
    }
    j
}

fn is_container(j: &J) -> bool {
    matches!(j, J::Arr(a) if !a.is_empty()) || matches!(j, J::Obj(m) if !m.is_empty())
}

/// How much text one `Dup` may add: inputs stay a few megabytes, so the per-input bounds hold
/// for what the generator makes (the format itself allows far larger files).
const MAX_GROWTH: usize = 1 << 20;

impl Mutation {
    pub fn apply(&self, doc: &mut J) {
        match self {
            Mutation::Replace(i, v) => {
                if let Some(p) = pick(doc, i, |_| true) {
                    *doc.at_mut(&p) = v.clone();
                }
            }
            Mutation::Remove(i, k) => {
                if let Some(p) = pick(doc, i, is_container) {
                    match doc.at_mut(&p) {
                        J::Arr(a) => {
                            let at = k.index(a.len());
                            a.remove(at);
                        }
                        J::Obj(m) => {
                            let at = k.index(m.len());
                            m.remove(at);
                        }
                        _ => {}
                    }
                }
            }
            Mutation::Add(i, key, v) => {
                let fits = |j: &J| matches!(j, J::Arr(_) | J::Obj(_));
                if let Some(p) = pick(doc, i, fits) {
                    match doc.at_mut(&p) {
                        J::Arr(a) => a.push(v.clone()),
                        J::Obj(m) => m.push((key.clone(), v.clone())),
                        _ => {}
                    }
                }
            }
            Mutation::Dup(i, k, n) => {
                if let Some(p) = pick(doc, i, is_container) {
                    match doc.at_mut(&p) {
                        J::Arr(a) => {
                            let x = a[k.index(a.len())].clone();
                            // Copies of a big element (a mesh) stop at about MAX_GROWTH bytes.
                            let size = x.write(false).text.len().max(1);
                            let n = (*n).min(MAX_GROWTH / size).max(1);
                            a.extend(std::iter::repeat_n(x, n));
                        }
                        J::Obj(m) => {
                            let x = m[k.index(m.len())].clone();
                            m.extend(std::iter::repeat_n(x, (*n).min(7)));
                        }
                        _ => {}
                    }
                }
            }
            Mutation::Tweak(i, t) => {
                let fits = |j: &J| matches!(j, J::Num(t) if t.parse::<f64>().is_ok());
                if let Some(p) = pick(doc, i, fits) {
                    let node = doc.at_mut(&p);
                    let J::Num(tok) = &*node else { return };
                    let x: f64 = tok.parse().unwrap();
                    *node = match t {
                        Tweak::Negate => J::Num(format!("-{tok}").replace("--", "")),
                        Tweak::PlusOne => f(x + 1.0),
                        Tweak::MinusOne => f(x - 1.0),
                        Tweak::Times(k) if (x * k).is_finite() => f(x * k),
                        Tweak::Times(_) => J::Num("1e400".into()),
                        Tweak::Zero => int(0),
                        Tweak::Fraction => f(x + 0.5),
                        Tweak::Huge => int(u64::MAX),
                    };
                }
            }
            Mutation::Wrap(i, as_array) => {
                if let Some(p) = pick(doc, i, |_| true) {
                    let node = doc.at_mut(&p);
                    let inner = std::mem::replace(node, J::Null);
                    *node = if *as_array {
                        J::Arr(vec![inner])
                    } else {
                        J::Obj(vec![("value".into(), inner)])
                    };
                }
            }
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Edits of the text

#[derive(Clone, Debug)]
pub enum TextEdit {
    /// The text is cut at a character.
    Truncate(Index),
    /// A character is replaced by one that matters to JSON.
    Replace(Index, char),
    /// A snippet is inserted.
    Insert(Index, &'static str),
}

pub fn text_edit() -> BoxedStrategy<TextEdit> {
    let chars = vec![
        '0', '9', '-', '.', 'e', ',', ':', '[', ']', '{', '}', '"', ' ', 'n', 't', 'f', '\\', '\n',
    ];
    let snippets = vec![
        ",", "}", "]", "//", "/*", "\u{feff}", "\u{0}", "NaN", "\"", "\\u", ",,",
    ];
    prop_oneof![
        2 => any::<Index>().prop_map(TextEdit::Truncate),
        3 => (any::<Index>(), select(chars)).prop_map(|(i, c)| TextEdit::Replace(i, c)),
        1 => (any::<Index>(), select(snippets)).prop_map(|(i, x)| TextEdit::Insert(i, x)),
    ]
    .boxed()
}

impl TextEdit {
    pub fn apply(&self, text: &mut String) {
        let bounds: Vec<usize> = text.char_indices().map(|(i, _)| i).collect();
        if bounds.is_empty() {
            return;
        }
        match self {
            TextEdit::Truncate(i) => text.truncate(bounds[i.index(bounds.len())]),
            TextEdit::Replace(i, c) => {
                let at = bounds[i.index(bounds.len())];
                let len = text[at..].chars().next().map_or(0, char::len_utf8);
                text.replace_range(at..at + len, c.encode_utf8(&mut [0; 4]));
            }
            TextEdit::Insert(i, x) => text.insert_str(bounds[i.index(bounds.len())], x),
        }
    }
}

fn mutations() -> BoxedStrategy<Vec<Mutation>> {
    prop_oneof![2 => Just(vec![]), 3 => vec(mutation(), 1..=3)].boxed()
}

pub fn case() -> BoxedStrategy<Case> {
    (
        scene(),
        mutations(),
        prop_oneof![5 => Just(vec![]), 1 => vec(text_edit(), 1..=2)],
        any::<bool>(),
        proptest::option::weighted(0.3, (render_settings(false), mutations())),
        proptest::option::weighted(0.2, (frame().prop_flat_map(camera), mutations())),
    )
        .prop_map(
            |(doc, mutations, text_edits, pretty, options, camera)| Case {
                doc,
                mutations,
                text_edits,
                pretty,
                options,
                camera,
            },
        )
        .boxed()
}
