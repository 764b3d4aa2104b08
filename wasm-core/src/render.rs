//! Rendering pixels: the primary ray's colour, clamped to [0, 1] and rounded to 8 bits (no gamma,
//! no tone mapping), and tracing one pixel's tree through the same function.

use crate::camera::Camera;
use crate::options::RenderOptions;
use crate::real::V3;
use crate::recorder::NoRecorder;
use crate::scene::Scene;
use crate::self_hit::SelfHitRecorder;
use crate::stats::RayCounts;
use crate::tracer::Tracer;
use crate::tree::{Node, Settings, TreeRecorder, MAX_TREE_NODES};

/// The 8-bit value of a colour channel: clamp to [0, 1], scale by 255, round to nearest.
/// NaN (which the tracer should never produce) maps to 0 rather than poisoning the image.
/// `floor(v + 0.5)` (the cast truncates a non-negative value) is `round(v)` here: `v` is an f32
/// colour times 255, at most 32 significant bits, so `v + 0.5` is exact in f64; and it avoids
/// `round`, a libm call in wasm (1 % of a frame).
#[inline]
pub fn to_u8(c: f64) -> u8 {
    if c.is_nan() {
        return 0;
    }
    (c.clamp(0.0, 1.0) * 255.0 + 0.5) as u8
}

#[inline]
pub fn rgb8(c: V3) -> [u8; 3] {
    [to_u8(c.x as f64), to_u8(c.y as f64), to_u8(c.z as f64)]
}

/// Renders the tile `[x0, x0+w) × [y0, y0+h)` into `out` (RGBA8, row-major, `w*h*4` bytes).
/// Preconditions: the tile lies inside the camera's image and `out` has the right length.
pub fn render_tile(
    scene: &Scene,
    opts: &RenderOptions,
    camera: &Camera,
    (x0, y0, w, h): (u32, u32, u32, u32),
    out: &mut [u8],
) -> RayCounts {
    let tracer = Tracer::new(scene, opts);
    let mut counts = RayCounts::default();
    let mut rec = NoRecorder;
    for j in 0..h {
        for i in 0..w {
            let c = tracer.pixel(camera, x0 + i, y0 + j, &mut rec, &mut counts);
            let k = ((j * w + i) * 4) as usize;
            let [r, g, b] = rgb8(c);
            out[k] = r;
            out[k + 1] = g;
            out[k + 2] = b;
            out[k + 3] = 255;
        }
    }
    counts
}

/// Renders the whole image of `camera` on `threads` threads (rows interleaved so the threads
/// share the expensive parts of the image evenly). Returns RGBA8 and the rays cast.
pub fn render_image(
    scene: &Scene,
    opts: &RenderOptions,
    camera: &Camera,
    threads: usize,
) -> (Vec<u8>, RayCounts) {
    let (w, h) = (camera.spec.width, camera.spec.height);
    let mut pixels = vec![0u8; (w * h * 4) as usize];
    let row_bytes = (w * 4) as usize;
    let threads = threads.clamp(1, h as usize);
    if threads == 1 {
        let counts = render_tile(scene, opts, camera, (0, 0, w, h), &mut pixels);
        return (pixels, counts);
    }
    let total = rows_on_threads(pixels.chunks_mut(row_bytes), threads, |y, row| {
        render_tile(scene, opts, camera, (0, y, w, 1), row)
    });
    (pixels, total)
}

/// Runs `row(y, item)` for each of `rows` (item k is row y = k) on `threads` threads, the rows
/// interleaved (row k on thread k mod threads) so the threads share the expensive parts of an
/// image evenly; the rays each row cast, summed. What `render_image` and the statistics render
/// (`pixel_stats::stats_image`) both run on.
pub fn rows_on_threads<T: Send>(
    rows: impl Iterator<Item = T>,
    threads: usize,
    row: impl Fn(u32, T) -> RayCounts + Sync,
) -> RayCounts {
    let threads = threads.max(1);
    let mut buckets: Vec<Vec<(u32, T)>> = (0..threads).map(|_| Vec::new()).collect();
    for (k, item) in rows.enumerate() {
        buckets[k % threads].push((k as u32, item));
    }
    let row = &row;
    let mut total = RayCounts::default();
    std::thread::scope(|s| {
        let handles: Vec<_> = buckets
            .into_iter()
            .map(|bucket| {
                s.spawn(move || {
                    let mut counts = RayCounts::default();
                    for (y, item) in bucket {
                        counts.add(&row(y, item));
                    }
                    counts
                })
            })
            .collect();
        for hd in handles {
            total.add(&hd.join().expect("render thread panicked"));
        }
    });
    total
}

/// The ray tree of pixel (x, y), recorded from the same `get_color` the render uses, of at most
/// `MAX_TREE_NODES` nodes. The root carries the pixel's 8-bit value as the render computes it.
pub fn trace_tree(scene: &Scene, opts: &RenderOptions, camera: &Camera, x: u32, y: u32) -> Node {
    trace_tree_capped(scene, opts, camera, (x, y), MAX_TREE_NODES)
}

/// The most bytes of JSON in a tree the page is given (it refuses more than 8 MiB).
pub const MAX_TREE_JSON_BYTES: usize = 8_000_000;

/// The tree of pixel (x, y) as the page is given it, and its JSON: at most `MAX_TREE_NODES`
/// nodes and `MAX_TREE_JSON_BYTES` of JSON. A tree past either is recorded again with room for
/// fewer nodes (each try traces the pixel in full, so the colour never changes), so it is cut
/// where the page can still draw it and its root says `truncated`.
pub fn page_tree(
    scene: &Scene,
    opts: &RenderOptions,
    camera: &Camera,
    (x, y): (u32, u32),
) -> (Node, String) {
    let mut max_nodes = MAX_TREE_NODES;
    loop {
        let tree = trace_tree_capped(scene, opts, camera, (x, y), max_nodes);
        // Serialising numbers, strings and vectors of them cannot fail.
        let json = serde_json::to_string(&tree).unwrap_or_default();
        if json.len() <= MAX_TREE_JSON_BYTES || max_nodes == 1 {
            return (tree, json);
        }
        let nodes = tree.walk().len();
        let fit = nodes as f64 * MAX_TREE_JSON_BYTES as f64 / json.len() as f64;
        max_nodes = ((fit * 0.95) as usize).clamp(1, max_nodes - 1);
    }
}

/// `trace_tree` recording at most `max_nodes` nodes (the pixel is traced in full regardless).
pub fn trace_tree_capped(
    scene: &Scene,
    opts: &RenderOptions,
    camera: &Camera,
    (x, y): (u32, u32),
    max_nodes: usize,
) -> Node {
    let tracer = Tracer::new(scene, opts);
    let mut counts = RayCounts::default();
    let mut rec = TreeRecorder::with_max_nodes(scene, max_nodes);
    let c = tracer.pixel(camera, x, y, &mut rec, &mut counts);
    let mut root = rec.into_root();
    root.pixel = Some([x, y]);
    root.rgb8 = Some(rgb8(c));
    root.settings = Some(Settings::from(opts));
    root.rays_cast = Some(counts.total());
    let pixels = camera.spec.width as u64 * camera.spec.height as u64;
    root.ray_budget = Some(opts.pixel_budget(pixels));
    root.budget_spent = Some(counts.budget_pixels > 0);
    root
}

/// For each pixel of the tile, 1 when some ray of its tree self-intersected, else 0 (`out` has
/// `w*h` bytes). Traced with the same `get_color`, so it marks exactly the pixels that go wrong.
pub fn self_hit_mask(
    scene: &Scene,
    opts: &RenderOptions,
    camera: &Camera,
    (x0, y0, w, h): (u32, u32, u32, u32),
    out: &mut [u8],
) {
    let tracer = Tracer::new(scene, opts);
    let mut counts = RayCounts::default();
    for j in 0..h {
        for i in 0..w {
            let mut rec = SelfHitRecorder::new(scene);
            tracer.pixel(camera, x0 + i, y0 + j, &mut rec, &mut counts);
            out[(j * w + i) as usize] = rec.found as u8;
        }
    }
}
