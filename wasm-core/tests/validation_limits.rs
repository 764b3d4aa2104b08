//! Validation at scale and at the edges of what the tracer represents (issue 11, items 2, 3, 4
//! and 6): linear-time material lookup and short, capped reports; error positions found without
//! mapping the whole file, and over-limit meshes refused before they are parsed; a BVH that keeps
//! every primitive whatever the count and the boxes; coordinates and sizes outside the accepted
//! range refused with the field's path (docs/scene-format.md, Scale).
//!
//! Memory is measured with a counting allocator and time as the thread's CPU time, so a loaded
//! machine does not make the bounds flaky; the tests take a lock so they run one at a time.

use raytree::geometry::{Prim, Ray, Shape};
use raytree::real::{Real, V3};
use raytree::scene::limits::{MAX_DISTANCE, MAX_POSITION_RATIO, MIN_SIZE};
use raytree::scene::load;
use raytree::validate;
use serde_json::{json, Value};
use std::sync::Mutex;
use std::time::Duration;

mod heap_common;
use heap_common::measure;

#[global_allocator]
static ALLOC: heap_common::Counting = heap_common::Counting;

static SERIAL: Mutex<()> = Mutex::new(());

fn serial() -> std::sync::MutexGuard<'static, ()> {
    SERIAL.lock().unwrap_or_else(|e| e.into_inner())
}

const MIB: usize = 1 << 20;

fn camera() -> Value {
    json!({"eye": [0, 0, -30], "target": [0, 0, 0], "up": [0, 1, 0], "fov_y_deg": 60, "width": 32, "height": 24})
}

/// `n` small spheres on a grid in front of the camera, sphere `i` of material `material(i)`.
fn spheres(n: usize, material: impl Fn(usize) -> String) -> Vec<Value> {
    let side = (n as f64).sqrt().ceil() as usize;
    let step = 30.0 / side as f64;
    (0..n)
        .map(|i| {
            json!({"type": "sphere",
                   "center": [(i % side) as f64 * step - 15.0, (i / side) as f64 * step - 15.0, 0.0],
                   "radius": 0.4 * step, "material": material(i)})
        })
        .collect()
}

fn materials(n: usize) -> Value {
    let m: serde_json::Map<String, Value> = (0..n)
        .map(|i| (format!("m{i}"), json!({"diffuse": 0.5})))
        .collect();
    Value::Object(m)
}

// ------------------------------------------------------------------------- item 2: linear time

/// 100,000 objects, each with its own material: validation took 9 to 24 s (a linear search of
/// the materials per object); it must be linear. Bound: 5 s of CPU, ~8× today's time.
#[test]
fn a_hundred_thousand_objects_with_their_own_materials_validate_in_linear_time() {
    let _s = serial();
    let n = 100_000;
    let src = json!({"camera": camera(), "lights": [{"position": [0, 10, -10], "color": 1}],
                     "materials": materials(n), "objects": spheres(n, |i| format!("m{i}"))})
    .to_string();
    let (report, peak, cpu) = measure(|| validate(&src));
    println!(
        "{n} objects, {n} materials ({} MB of text): {cpu:?} of CPU, peak heap {} MiB",
        src.len() / 1_000_000,
        peak / MIB
    );
    assert!(report.ok, "{:?}", report.errors.first());
    assert!(report.warnings.is_empty(), "{:?}", report.warnings.first());
    assert!(cpu < Duration::from_secs(5), "{cpu:?}");
}

/// N objects naming a missing material among N defined: every error listed all N names (10,000
/// objects made 1.5 GB of text). Now: the first `MAX_LISTED` errors, each naming the nearest
/// material and at most 8 others, then one that counts the rest.
#[test]
fn unknown_materials_among_thousands_make_a_short_capped_report() {
    let _s = serial();
    let n = 2_000;
    let src = serde_json::to_string_pretty(&json!({"camera": camera(), "materials": materials(n),
        "objects": spheres(n, |i| format!("x{i}"))}))
    .unwrap();
    let (report, peak, _) = measure(|| validate(&src));
    assert!(!report.ok);
    let listed = raytree::json_reader::MAX_LISTED;
    assert_eq!(
        report.errors.len(),
        listed + 1,
        "{:?}",
        report.errors.last()
    );
    let text: usize = report.errors.iter().map(|d| d.to_string().len()).sum();
    println!(
        "{n} unknown materials: {} errors listed, {text} bytes of text, peak heap {} KiB",
        report.errors.len(),
        peak >> 10
    );
    assert!(text < 200 * listed, "{text} bytes");
    assert_eq!(
        report.errors[7].message,
        format!("no material named \"x7\"; did you mean \"m7\"? ({n} defined: m0, m1, m10, m100, m1000, m1001, m1002, m1003, …)")
    );
    // The last one counts the rest, at the first left out (its path and line).
    let last = report.errors.last().unwrap();
    assert_eq!(last.path, format!("objects[{listed}].material"));
    assert_eq!(
        last.message,
        format!(
            "and {} more errors, the first of them here (a report lists only the first {listed})",
            n - listed
        )
    );
    let line = src
        .lines()
        .position(|l| l.contains(&format!("\"x{listed}\"")))
        .unwrap()
        + 1;
    assert_eq!(last.line, Some(line));
}

#[test]
fn an_unknown_material_names_the_nearest_one_when_there_is_one() {
    let _s = serial();
    let scene = |name: &str| {
        json!({"camera": camera(), "materials": {"glass": {}, "mirror": {}, "red clay": {}},
               "objects": [{"type": "sphere", "center": [0, 0, 0], "radius": 1, "material": name}]})
        .to_string()
    };
    for (name, want) in [
        ("Glass", "no material named \"Glass\"; did you mean \"glass\"? (defined: glass, mirror, red clay)"),
        ("miror", "no material named \"miror\"; did you mean \"mirror\"? (defined: glass, mirror, red clay)"),
        ("red_clay", "no material named \"red_clay\"; did you mean \"red clay\"? (defined: glass, mirror, red clay)"),
        ("steel", "no material named \"steel\" (defined: glass, mirror, red clay)"),
    ] {
        let r = validate(&scene(name));
        assert_eq!(r.errors[0].message, want);
    }
    // A name of a megabyte is cut in the message (and not matched).
    let long = "g".repeat(1 << 20);
    let r = validate(&scene(&long));
    assert!(
        r.errors[0].message.len() < 200,
        "{}",
        r.errors[0].message.len()
    );
}

/// Warnings are capped like errors: 500 unused materials make 100 warnings and a count.
#[test]
fn warnings_are_capped_too() {
    let _s = serial();
    let src = json!({"camera": camera(), "materials": materials(501),
                     "objects": spheres(1, |_| "m0".to_string())})
    .to_string();
    let r = validate(&src);
    assert!(r.ok);
    assert_eq!(r.warnings.len(), 101);
    assert!(r.warnings[100]
        .message
        .starts_with("and 400 more warnings, the first of them here"));
}

// ---------------------------------------------------------------------- item 3: error positions

/// A flat mesh of about `n` triangles as scene text, with `extra` materials no object uses.
fn mesh_scene(n: usize, extra: usize) -> String {
    let k = ((n / 2) as f64).sqrt().ceil() as usize;
    let mut pos = String::with_capacity(n * 12);
    for j in 0..=k {
        for i in 0..=k {
            pos.push_str(&format!(
                "[{},{},0],",
                i as f64 / k as f64 * 10.0 - 5.0,
                j as f64 / k as f64 * 10.0 - 5.0
            ));
        }
    }
    pos.pop();
    let mut tris = String::with_capacity(n * 24);
    let mut count = 0;
    'grid: for j in 0..k {
        for i in 0..k {
            let a = j * (k + 1) + i;
            let (b, c, d) = (a + 1, a + k + 1, a + k + 2);
            for t in [[a, b, d], [a, d, c]] {
                if count == n {
                    break 'grid;
                }
                tris.push_str(&format!("[{},{},{}],", t[0], t[1], t[2]));
                count += 1;
            }
        }
    }
    tris.pop();
    let mut mats = String::from(r#""m": {"diffuse": 0.5}"#);
    for e in 0..extra {
        mats.push_str(&format!(r#", "unused{e}": {{"diffuse": 0.1}}"#));
    }
    format!(
        r#"{{"camera": {}, "lights": [{{"position": [0, 10, -10], "color": 1}}],
 "materials": {{{mats}}},
 "objects": [{{"type": "mesh", "material": "m",
   "positions": [{pos}],
   "triangles": [{tris}]}}]}}"#,
        camera()
    )
}

/// One warning on a 300,000-triangle mesh made validation map every path of the file to its line:
/// +70 % of memory (1M triangles: 0.6 → 1.05 GB, 1.5 → 7.2 s). Now only the reported paths are
/// looked for: the warning costs (almost) nothing.
#[test]
fn a_warning_on_a_large_mesh_costs_no_more_memory() {
    let _s = serial();
    let clean = mesh_scene(300_000, 0);
    let warned = mesh_scene(300_000, 1);
    let (r, peak_clean, cpu_clean) = measure(|| validate(&clean));
    assert!(r.ok && r.warnings.is_empty(), "{:?}", r.warnings);
    let (r, peak_warned, cpu_warned) = measure(|| validate(&warned));
    assert!(r.ok);
    let w = &r.warnings[0];
    assert_eq!(
        w.to_string(),
        "materials.unused0: not used by any object (line 2)"
    );
    println!(
        "300k-triangle mesh ({} MB): clean {} MiB {cpu_clean:?}, one warning {} MiB {cpu_warned:?}",
        clean.len() / 1_000_000,
        peak_clean / MIB,
        peak_warned / MIB
    );
    assert!(
        peak_warned <= peak_clean + peak_clean / 20,
        "{} MiB with a warning, {} MiB without",
        peak_warned / MIB,
        peak_clean / MIB
    );
}

/// The error of the last triangle of a large mesh is still placed on its line and column.
#[test]
fn an_error_deep_in_a_large_mesh_is_placed_at_its_line() {
    let _s = serial();
    let src = mesh_scene(100_000, 0);
    let last = src.rfind("],[").unwrap();
    let bad = format!("{}],[0,1,99999999]]}}]}}", &src[..last]);
    let r = validate(&bad);
    let d = &r.errors[0];
    assert!(
        d.message.starts_with("index 99999999 is out of range"),
        "{d}"
    );
    assert_eq!(d.line, Some(bad.lines().count()));
    let col = bad.lines().last().unwrap().rfind("99999999").unwrap() + 1;
    assert_eq!(d.column, Some(col), "{d}");
}

/// A mesh over the 4,000,000-triangle limit was parsed whole before it was refused (25 s and
/// 3.6 GB); now its triangles are counted on the text first: refused with the limit's message,
/// at its line, using no memory beyond the text.
#[test]
fn an_over_limit_mesh_is_refused_before_it_is_parsed() {
    let _s = serial();
    let n = raytree::scene::MAX_MESH_ELEMENTS + 1;
    let mut src = String::with_capacity(n * 8 + 1000);
    src.push_str(&format!(
        "{{\"camera\": {},\n \"materials\": {{\"m\": {{}}}},\n \"objects\": [{{\"type\": \"mesh\", \"material\": \"m\", \"positions\": [[0,0,0],[1,0,0],[0,1,0]],\n  \"triangles\": [",
        camera()
    ));
    for _ in 0..n {
        src.push_str("[0,1,2],");
    }
    src.pop();
    src.push_str("]}]}");
    let (r, peak, cpu) = measure(|| validate(&src));
    println!(
        "{n} triangles ({} MB): refused in {cpu:?}, peak heap {} KiB",
        src.len() / 1_000_000,
        peak >> 10
    );
    assert_eq!(
        r.errors.iter().map(|d| d.to_string()).collect::<Vec<_>>(),
        [format!(
            "objects[0].triangles: must have from 1 to 4000000 triangles, found {n} (line 4)"
        )]
    );
    assert_eq!(r.errors[0].column, Some(3));
    assert!(peak < 4 * MIB, "{} KiB", peak >> 10);
}

// --------------------------------------------------------------------------- item 4: the BVH

/// More than 65,535 primitives and one whose box area overflows f32: the builder gave up
/// splitting and stored one leaf whose count was truncated to 16 bits, so all but 70,001 mod
/// 65,536 primitives vanished. Every primitive must stay reachable: a ray aimed at each sphere
/// from just in front of it hits that sphere through the BVH, and random rays agree with brute
/// force. (Such a box is refused by validation now, so the primitive is added by hand.)
#[test]
fn every_primitive_stays_reachable_with_an_overflowing_box_among_70000() {
    let _s = serial();
    let n = 70_000;
    let src = json!({"camera": camera(), "materials": {"m": {"diffuse": 0.5}},
                     "objects": spheres(n, |_| "m".to_string())})
    .to_string();
    let mut scene = load(&src).expect("valid").scene;
    let big: Real = 1e20;
    scene.prims.push(Prim {
        shape: Shape::Triangle {
            p: [
                V3::new(-big, -big, 1e5),
                V3::new(big, -big, 1e5),
                V3::new(0.0, big, 1e5),
            ],
            normal: V3::new(0.0, 0.0, -1.0),
        },
        object: 0,
        triangle: 0,
    });
    scene.build_accel();
    assert_eq!(scene.accel_info().0, "bvh");
    assert!(
        scene.accel_info().1 > 1000,
        "{} nodes",
        scene.accel_info().1
    );
    let mut lost = 0;
    for (i, p) in scene.prims.iter().enumerate().take(n) {
        let Shape::Sphere { center, radius } = p.shape else {
            unreachable!()
        };
        let ray = Ray {
            origin: center - V3::new(0.0, 0.0, 2.0 * radius),
            dir: V3::Z,
        };
        if scene.closest_hit(&ray, Real::INFINITY).map(|h| h.1) != Some(i as u32) {
            lost += 1;
        }
    }
    assert_eq!(lost, 0, "{lost} of {n} spheres unreachable through the BVH");
    let mut brute = scene.clone();
    brute.bvh = None;
    brute.loose = (0..brute.prims.len() as u32).collect();
    let mut seed = 0x2545F4914F6CDD1Du64;
    let mut rnd = move || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        (seed >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    };
    let mut hits = 0;
    for _ in 0..1000 {
        // In the local frame (centred on the eye): the spheres lie on the plane z = 30.
        let o = V3::new(rnd() as Real * 20.0, rnd() as Real * 20.0, 0.0);
        let t = V3::new(rnd() as Real * 16.0, rnd() as Real * 16.0, 30.0);
        let ray = Ray {
            origin: o,
            dir: raytree::real::unit(t - o),
        };
        let a = brute
            .closest_hit(&ray, Real::INFINITY)
            .map(|h| (h.1, h.0.t));
        let b = scene
            .closest_hit(&ray, Real::INFINITY)
            .map(|h| (h.1, h.0.t));
        assert_eq!(a, b, "{ray:?}");
        assert_eq!(
            brute.any_hit(&ray, 30.0),
            scene.any_hit(&ray, 30.0),
            "{ray:?}"
        );
        hits += a.is_some_and(|h| (h.0 as usize) < n) as usize;
    }
    assert!(hits > 300, "{hits} sphere hits");
}

// ------------------------------------------------------------------------------ item 6: scale

fn errors(src: &str) -> Vec<String> {
    match load(src) {
        Ok(_) => panic!("accepted:\n{}", &src[..src.len().min(2000)]),
        Err(r) => r.errors.iter().map(|d| d.to_string()).collect(),
    }
}

fn has(errors: &[String], prefix: &str) -> bool {
    errors.iter().any(|e| e.starts_with(prefix))
}

/// A triangle `size` across, straight in front of a camera `size` × 3 away, and whether the
/// centre pixel sees it.
fn big_triangle(size: f64) -> (String, Option<bool>) {
    let src = json!({
        "camera": {"eye": [0, 0, -3.0 * size], "target": [0, 0, 0], "up": [0, 1, 0], "fov_y_deg": 40, "width": 9, "height": 9},
        "lights": [{"position": [0, 0, -3.0 * size], "color": 1}],
        "materials": {"m": {"diffuse": 1}},
        "objects": [{"type": "triangle", "material": "m",
                     "vertices": [[-size, -size, 0], [size, -size, 0], [0, size, 0]]}]
    })
    .to_string();
    let seen = load(&src).ok().map(|l| {
        let s = l.scene;
        let (rgba, _) = raytree::render::render_image(&s, &s.render, &s.camera, 1);
        rgba[(4 * 9 + 4) * 4] > 0
    });
    (src, seen)
}

/// A triangle of size 10^13 was accepted and invisible (a term of the triangle test grows as
/// size³ and overflowed f32): now it is refused, naming the vertex; the largest accepted one is
/// drawn.
#[test]
fn a_triangle_too_large_for_f32_is_refused_and_the_largest_accepted_is_drawn() {
    let _s = serial();
    let (src, seen) = big_triangle(1e13);
    assert_eq!(seen, None, "accepted");
    let e = errors(&src);
    assert!(
        has(&e, "objects[0].vertices[0]: the point lies 3e13 from camera.eye: geometry must lie within 1e10 of the eye"),
        "{e:?}"
    );
    let largest = MAX_DISTANCE / 3.0;
    assert_eq!(big_triangle(largest).1, Some(true));
    assert_eq!(big_triangle(1.0).1, Some(true));
}

/// Every kind of object out of reach of the eye, too small, or too far from the world origin for
/// its size, is refused at the field that says so.
#[test]
fn geometry_outside_the_accepted_range_is_refused_at_its_field() {
    let _s = serial();
    let with = |object: Value| {
        json!({"camera": camera(), "materials": {"m": {}}, "objects": [object]}).to_string()
    };
    let far = 2.0 * MAX_DISTANCE;
    let cases: Vec<(Value, &str)> = vec![
        (
            json!({"type": "sphere", "center": [0, 0, far], "radius": 1, "material": "m"}),
            "objects[0].center: the sphere reaches 2.0000000031e10 from camera.eye",
        ),
        (
            json!({"type": "sphere", "center": [0, 0, 0], "radius": 1e-11, "material": "m"}),
            "objects[0].radius: the radius (1e-11) is below 1e-10, the smallest size",
        ),
        (
            json!({"type": "plane", "point": [far, 0, 0], "normal": [0, 1, 0], "material": "m"}),
            "objects[0].point: the point lies 2e10 from camera.eye",
        ),
        (
            json!({"type": "box", "min": [0, 0, 0], "max": [1, 1, far], "material": "m"}),
            "objects[0].max: the point lies 2.000000003e10 from camera.eye",
        ),
        (
            json!({"type": "box", "min": [0, 0, 0], "max": [5e-11, 5e-11, 5e-11], "material": "m"}),
            "objects[0].max: the box's longest side (5e-11) is below 1e-10",
        ),
        (
            json!({"type": "triangle", "vertices": [[0, 0, 0], [5e-11, 0, 0], [0, 5e-11, 0]], "material": "m"}),
            "objects[0].vertices: the triangle's longest edge (7.071067811865475e-11) is below 1e-10",
        ),
        (
            json!({"type": "mesh", "positions": [[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, far]],
                   "triangles": [[0, 1, 2]], "material": "m"}),
            "objects[0].positions[3]: the point lies 2.000000003e10 from camera.eye",
        ),
        (
            json!({"type": "mesh", "positions": [[0, 0, 0], [1e-11, 0, 0], [0, 1e-11, 0]],
                   "triangles": [[0, 1, 2]], "material": "m"}),
            "objects[0].triangles: every triangle is smaller than 1e-10, the smallest size",
        ),
    ];
    for (object, want) in cases {
        let e = errors(&with(object));
        assert!(has(&e, want), "expected `{want}…` in {e:?}");
    }
    // Far from the world origin for its size (the camera beside it: no distance is too large).
    let at = 1e13;
    let src = json!({"camera": {"eye": [at, 0, -5], "target": [at, 0, 0], "up": [0, 1, 0], "fov_y_deg": 40, "width": 4, "height": 4},
                     "materials": {"m": {}},
                     "objects": [{"type": "sphere", "center": [at, 0, 0], "radius": 1, "material": "m"}]})
    .to_string();
    let e = errors(&src);
    assert!(
        has(&e, "objects[0].center: lies 1.0000000000001e13 from the world origin, more than 2^40 times its size (1e0)"),
        "{e:?}"
    );
    let ok = src.replace(
        "\"radius\":1",
        &format!("\"radius\":{}", 1.01e13 / MAX_POSITION_RATIO),
    );
    assert!(load(&ok).is_ok(), "{:?}", load(&ok).err().map(|r| r.errors));
    // The smallest accepted sphere loads.
    let src =
        with(json!({"type": "sphere", "center": [0, 0, 0], "radius": MIN_SIZE, "material": "m"}));
    assert!(load(&src).is_ok());
}

/// A mesh scaled by 10^-12 was refused as "every triangle is degenerate" (an f32 length that
/// underflowed): the message now says what is wrong, and a mesh at the smallest accepted size
/// loads with every triangle.
#[test]
fn a_mesh_below_the_smallest_size_is_refused_as_too_small_not_degenerate() {
    let _s = serial();
    let (pos, tris) = raytree::meshgen::icosphere(2, [0.0; 3], 1.0);
    let scene = |s: f64| {
        let p: Vec<[f64; 3]> = pos.iter().map(|q| q.map(|x| x * s)).collect();
        json!({"camera": {"eye": [0, 0, 4.0 * s], "target": [0, 0, 0], "up": [0, 1, 0], "fov_y_deg": 40, "width": 8, "height": 8},
               "materials": {"m": {}},
               "objects": [{"type": "mesh", "positions": p, "triangles": tris, "material": "m"}]})
        .to_string()
    };
    let e = errors(&scene(1e-12));
    assert!(
        has(
            &e,
            "objects[0].triangles: every triangle is smaller than 1e-10"
        ),
        "{e:?}"
    );
    // The longest edges of its triangles at scale 1.
    let edges: Vec<f64> = tris
        .iter()
        .map(|t| {
            let p = t.map(|i| glam::DVec3::from(pos[i]));
            (p[0] - p[1])
                .length()
                .max((p[1] - p[2]).length())
                .max((p[2] - p[0]).length())
        })
        .collect();
    let (lo, hi) = edges
        .iter()
        .fold((f64::INFINITY, 0.0f64), |(a, b), &e| (a.min(e), b.max(e)));
    assert!(lo < 0.99 * hi, "{lo} {hi}");
    // Scaled so that its smallest triangle is just the smallest size: every triangle is kept.
    let l = load(&scene(MIN_SIZE / lo * 1.0001)).expect("loads");
    assert_eq!(l.scene.prims.len(), tris.len());
    assert!(l.warnings.is_empty(), "{:?}", l.warnings);
    // Scaled so that the size falls among its triangles: the smaller ones are skipped, with a
    // warning that says why.
    let l = load(&scene(MIN_SIZE / (0.5 * (lo + hi)))).expect("loads");
    assert!(l.scene.prims.len() < tris.len());
    assert!(
        l.warnings
            .iter()
            .any(|w| w.message.contains("triangle(s) smaller than 1e-10")),
        "{:?}",
        l.warnings
    );
}
