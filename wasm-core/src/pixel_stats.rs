//! Per-pixel statistics of the recursion: what `get_color` did at every pixel, recorded by a
//! recorder of its own on the same computation as the image (the image itself keeps
//! `NoRecorder`, so the plain render pays nothing for them). The whole-image views of the app
//! (rays, depth, nodes, stop reason, shadows, self-hits) and the CLI's `--aov` / `--aov-json`
//! are drawn from these figures, and each equals what that pixel's ray tree shows
//! (`docs/aov.md`).

use crate::camera::Camera;
use crate::options::RenderOptions;
use crate::real::V3;
use crate::recorder::{
    HitEvent, PruneReason, PrunedEvent, RayEvent, Recorder, ShadowEvent, Spawn, Terms,
};
use crate::render::rgb8;
use crate::scene::Scene;
use crate::self_hit::is_self_hit;
use crate::stats::RayCounts;
use crate::tracer::Tracer;
use serde::Serialize;

/// Every pruned reason, in the order of their bits in `PixelStats::stop`.
pub const STOP_REASONS: [PruneReason; 5] = [
    PruneReason::MaxDepth,
    PruneReason::MinContribution,
    PruneReason::TotalInternalReflection,
    PruneReason::LightBehindSurface,
    PruneReason::RayBudget,
];

/// The bit of `reason` in `PixelStats::stop`: its index in `STOP_REASONS`.
pub fn stop_bit(reason: PruneReason) -> u32 {
    1 << (STOP_REASONS.iter().position(|r| *r == reason).unwrap_or(0) as u32)
}

/// The names of the reasons set in a `stop` bit set, in `STOP_REASONS` order.
pub fn stop_names(stop: u32) -> Vec<&'static str> {
    STOP_REASONS
        .iter()
        .enumerate()
        .filter(|(i, _)| stop & (1 << i) != 0)
        .map(|(_, r)| r.name())
        .collect()
}

/// What one pixel's tree did. Every figure equals a count over that pixel's ray tree
/// (`raytree tree`): `rays_cast` by kind, the deepest cast ray, all nodes, the pruned stubs'
/// reasons, the shadow rays with `blocked`, the hits with `self_hit`.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct PixelStats {
    /// Rays cast, by kind (pruned rays are not cast).
    pub primary: u32,
    pub reflected: u32,
    pub transmitted: u32,
    pub shadow: u32,
    /// The deepest depth of a cast ray (primary = 0; a shadow ray has its hit's depth).
    pub depth: u32,
    /// The tree's nodes: cast rays and pruned stubs (of a tree of any size: the page's tree
    /// stops recording at 20,000 nodes, these figures do not).
    pub nodes: u32,
    /// The pruned reasons that occurred, one bit each in `STOP_REASONS` order.
    pub stop: u32,
    /// Shadow rays cast that found a blocker.
    pub shadow_blocked: u32,
    /// Rays (cast rays' hits and shadow rays' blockers) that found the surface they left.
    pub self_hits: u32,
}

/// `u32` words per pixel in a statistics tile (`PixelStats::to_words`).
pub const STATS_WORDS: usize = 9;

impl PixelStats {
    /// Rays cast, every kind.
    pub fn rays(&self) -> u32 {
        self.primary + self.reflected + self.transmitted + self.shadow
    }

    /// The tile layout the wasm layer returns: primary, reflected, transmitted, shadow, depth,
    /// nodes, stop bits, blocked shadow rays, self-hits.
    pub fn to_words(&self) -> [u32; STATS_WORDS] {
        [
            self.primary,
            self.reflected,
            self.transmitted,
            self.shadow,
            self.depth,
            self.nodes,
            self.stop,
            self.shadow_blocked,
            self.self_hits,
        ]
    }
}

/// The recorder behind `PixelStats`: counts the tree's nodes and notes its deepest ray, its
/// pruned reasons, its blocked shadow rays and self-intersections without building the tree.
/// Rays cast come from the tracer's own `RayCounts`, so they are the render's figures.
pub struct PixelStatsRecorder<'a> {
    scene: &'a Scene,
    /// Where each open ray started (to recognise a self-intersection at its hit).
    spawns: Vec<Option<Spawn>>,
    pub stats: PixelStats,
}

impl<'a> PixelStatsRecorder<'a> {
    pub fn new(scene: &'a Scene) -> Self {
        PixelStatsRecorder {
            scene,
            spawns: Vec::with_capacity(16),
            stats: PixelStats::default(),
        }
    }

    /// Ready for the next pixel.
    fn reset(&mut self) {
        self.spawns.clear();
        self.stats = PixelStats::default();
    }
}

impl Recorder for PixelStatsRecorder<'_> {
    const ENABLED: bool = true;
    #[inline]
    fn begin(&mut self, e: &RayEvent) {
        self.spawns.push(e.spawn);
        self.stats.nodes += 1;
        self.stats.depth = self.stats.depth.max(e.depth);
    }
    #[inline]
    fn hit(&mut self, e: &HitEvent) {
        if let Some(Some(s)) = self.spawns.last() {
            self.stats.self_hits += is_self_hit(self.scene, s, e.prim, e.hit.t) as u32;
        }
    }
    #[inline]
    fn shadow(&mut self, e: &ShadowEvent) {
        self.stats.nodes += 1;
        if let Some(r) = e.pruned {
            self.stats.stop |= stop_bit(r);
        } else {
            self.stats.depth = self.stats.depth.max(e.depth);
        }
        if let Some((h, prim)) = &e.blocker {
            self.stats.shadow_blocked += 1;
            self.stats.self_hits += is_self_hit(self.scene, &e.spawn, *prim, h.t) as u32;
        }
    }
    #[inline]
    fn pruned(&mut self, e: &PrunedEvent) {
        self.stats.nodes += 1;
        self.stats.stop |= stop_bit(e.reason);
    }
    #[inline]
    fn end(&mut self, _: V3, _: Option<&Terms>) {
        self.spawns.pop();
    }
}

/// One pixel: its colour (unclamped) and its statistics; `counts` gets its rays.
pub fn trace_pixel_stats(
    tracer: &Tracer,
    camera: &Camera,
    (x, y): (u32, u32),
    rec: &mut PixelStatsRecorder,
    counts: &mut RayCounts,
) -> (V3, PixelStats) {
    rec.reset();
    let before = *counts;
    let c = tracer.pixel(camera, x, y, rec, counts);
    let mut s = rec.stats;
    // The tracer's own counts of this pixel (cast rays only).
    s.primary = (counts.primary - before.primary) as u32;
    s.reflected = (counts.reflected - before.reflected) as u32;
    s.transmitted = (counts.transmitted - before.transmitted) as u32;
    s.shadow = (counts.shadow - before.shadow) as u32;
    (c, s)
}

/// The statistics render of the tile `[x0, x0+w) × [y0, y0+h)`: each pixel's statistics into
/// `stats` (`w*h` entries) and, when given, its RGBA8 into `rgba` (`w*h*4` bytes), the same
/// pixels `render_tile` writes. Preconditions: the tile lies inside the image; the buffers have
/// those lengths. Returns the rays cast.
pub fn stats_tile(
    scene: &Scene,
    opts: &RenderOptions,
    camera: &Camera,
    (x0, y0, w, h): (u32, u32, u32, u32),
    stats: &mut [PixelStats],
    mut rgba: Option<&mut [u8]>,
) -> RayCounts {
    let tracer = Tracer::new(scene, opts);
    let mut counts = RayCounts::default();
    let mut rec = PixelStatsRecorder::new(scene);
    for j in 0..h {
        for i in 0..w {
            let (c, s) =
                trace_pixel_stats(&tracer, camera, (x0 + i, y0 + j), &mut rec, &mut counts);
            let k = (j * w + i) as usize;
            stats[k] = s;
            if let Some(out) = rgba.as_deref_mut() {
                let [r, g, b] = rgb8(c);
                out[k * 4..k * 4 + 4].copy_from_slice(&[r, g, b, 255]);
            }
        }
    }
    counts
}

/// The statistics render of the whole image on `threads` threads (rows interleaved, as
/// `render_image`): RGBA8, every pixel's statistics (row-major) and the rays cast.
pub fn stats_image(
    scene: &Scene,
    opts: &RenderOptions,
    camera: &Camera,
    threads: usize,
) -> (Vec<u8>, Vec<PixelStats>, RayCounts) {
    let (w, h) = (camera.spec.width, camera.spec.height);
    let mut rgba = vec![0u8; (w * h * 4) as usize];
    let mut stats = vec![PixelStats::default(); (w * h) as usize];
    let threads = threads.clamp(1, h as usize);
    let rows = rgba
        .chunks_mut((w * 4) as usize)
        .zip(stats.chunks_mut(w as usize));
    let total = crate::render::rows_on_threads(rows, threads, |y, (px, st)| {
        stats_tile(scene, opts, camera, (0, y, w, 1), st, Some(px))
    });
    (rgba, stats, total)
}

/// The maps a statistics render can be shown as (`--aov`, the app's view names).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum AovMap {
    /// Rays cast, every kind.
    Rays,
    /// The deepest depth of a cast ray.
    Depth,
    /// The tree's nodes, pruned stubs included.
    Nodes,
    /// The pruned reason that stopped the recursion (categorical).
    Stop,
    /// Shadow rays that found a blocker.
    Shadow,
    /// Self-intersections.
    Selfhit,
}

impl AovMap {
    pub const ALL: [AovMap; 6] = [
        AovMap::Rays,
        AovMap::Depth,
        AovMap::Nodes,
        AovMap::Stop,
        AovMap::Shadow,
        AovMap::Selfhit,
    ];

    pub fn name(self) -> &'static str {
        match self {
            AovMap::Rays => "rays",
            AovMap::Depth => "depth",
            AovMap::Nodes => "nodes",
            AovMap::Stop => "stop",
            AovMap::Shadow => "shadow",
            AovMap::Selfhit => "selfhit",
        }
    }

    pub fn from_name(s: &str) -> Option<AovMap> {
        AovMap::ALL.into_iter().find(|m| m.name() == s)
    }

    /// The pixel's figure this map shows: a count, or for `Stop` the number of different
    /// recursion-stopping reasons that occurred (`stop_class` gives its colour).
    pub fn value(self, s: &PixelStats) -> u32 {
        match self {
            AovMap::Rays => s.rays(),
            AovMap::Depth => s.depth,
            AovMap::Nodes => s.nodes,
            AovMap::Stop => (s.stop & RECURSION_STOPS).count_ones(),
            AovMap::Shadow => s.shadow_blocked,
            AovMap::Selfhit => s.self_hits,
        }
    }
}

/// The reasons that stop the recursion (a shadow ray toward a light behind the surface is not a
/// stop of the recursion, so the stop map leaves it out; the JSON lists it).
pub const RECURSION_STOPS: u32 = 0b1_0111;

/// The stop map's classes, in the order of priority a pixel with several is coloured by: the
/// budget cut the tree, then TIR, then the depth cutoff, then the contribution cutoff, else none.
pub const STOP_CLASSES: [&str; 5] = [
    "none",
    "min_contribution",
    "max_depth",
    "total_internal_reflection",
    "ray_budget",
];

/// The index in `STOP_CLASSES` of a pixel's stop bits.
pub fn stop_class(stop: u32) -> usize {
    if stop & stop_bit(PruneReason::RayBudget) != 0 {
        4
    } else if stop & stop_bit(PruneReason::TotalInternalReflection) != 0 {
        3
    } else if stop & stop_bit(PruneReason::MaxDepth) != 0 {
        2
    } else if stop & stop_bit(PruneReason::MinContribution) != 0 {
        1
    } else {
        0
    }
}

/// The stop classes' colours: the Okabe–Ito palette (distinguishable with every common colour
/// vision deficiency), a dark grey for none. `web/src/views/colourScale.ts` holds the same.
pub const STOP_COLOURS: [[u8; 3]; 5] = [
    [64, 64, 64],
    [86, 180, 233],
    [230, 159, 0],
    [204, 121, 167],
    [213, 94, 0],
];

/// Viridis at `t` in [0, 1] as 8-bit RGB: Matt Zucker's 6th-degree polynomial fit of matplotlib's
/// viridis (perceptually uniform, readable with colour-vision deficiencies and in grey).
/// `web/src/views/colourScale.ts` computes the same polynomial.
pub fn viridis(t: f64) -> [u8; 3] {
    const C: [[f64; 3]; 7] = [
        [0.277_727_3, 0.005_407_344_5, 0.334_099_8],
        [0.105_093_04, 1.404_613_5, 1.384_590_2],
        [-0.330_861_83, 0.214_847_56, 0.095_095_16],
        [-4.634_230_5, -5.799_101, -19.332_441],
        [6.228_27, 14.179_934, 56.690_55],
        [4.776_385, -13.745_146, -65.353_03],
        [-5.435_456, 4.645_852_6, 26.312_435],
    ];
    let t = if t.is_nan() { 0.0 } else { t.clamp(0.0, 1.0) };
    let mut out = [0u8; 3];
    for (ch, o) in out.iter_mut().enumerate() {
        let mut v = C[6][ch];
        for k in (0..6).rev() {
            v = v * t + C[k][ch];
        }
        *o = crate::render::to_u8(v);
    }
    out
}

/// The smallest and largest figure of `map` over `stats` (0, 0 for none).
pub fn range(map: AovMap, stats: &[PixelStats]) -> (u32, u32) {
    let mut it = stats.iter().map(|s| map.value(s));
    let Some(first) = it.next() else {
        return (0, 0);
    };
    it.fold((first, first), |(lo, hi), v| (lo.min(v), hi.max(v)))
}

/// The colour of one figure `v` of a sequential map whose image range is `[lo, hi]` (a map of one
/// value is drawn at the scale's low end).
pub fn sequential_colour(v: u32, (lo, hi): (u32, u32)) -> [u8; 3] {
    let t = if hi > lo {
        (v.saturating_sub(lo)) as f64 / (hi - lo) as f64
    } else {
        0.0
    };
    viridis(t)
}

/// `map` as RGBA8, row-major: viridis over the image's range of the figure, or the stop
/// classes' colours.
pub fn map_rgba(map: AovMap, stats: &[PixelStats]) -> Vec<u8> {
    let r = range(map, stats);
    let mut out = Vec::with_capacity(stats.len() * 4);
    for s in stats {
        let [a, b, c] = match map {
            AovMap::Stop => STOP_COLOURS[stop_class(s.stop)],
            _ => sequential_colour(map.value(s), r),
        };
        out.extend_from_slice(&[a, b, c, 255]);
    }
    out
}

/// The most bins a histogram of a count has (a count of at most this many values gets one bin
/// per value).
pub const HISTOGRAM_BINS: u32 = 32;

/// One bin of a histogram: the pixels whose figure lies in `[from, to]` (whole numbers).
#[derive(Debug, Clone, Serialize, PartialEq, Eq)]
pub struct Bin {
    pub from: u32,
    pub to: u32,
    pub count: u64,
}

/// A histogram of a count over the image: its range and at most `HISTOGRAM_BINS` bins of equal
/// width `ceil((max - min + 1) / HISTOGRAM_BINS)`, the first starting at `min`.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct Histogram {
    pub min: u32,
    pub max: u32,
    pub mean: f64,
    pub bins: Vec<Bin>,
}

/// The histogram of `map`'s figure over `stats` (see `Histogram`).
pub fn histogram(map: AovMap, stats: &[PixelStats]) -> Histogram {
    let (min, max) = range(map, stats);
    let span = (max - min) as u64 + 1;
    let width = span.div_ceil(HISTOGRAM_BINS as u64).max(1);
    let n = span.div_ceil(width) as usize;
    let mut bins: Vec<Bin> = (0..n)
        .map(|k| {
            let from = min as u64 + k as u64 * width;
            Bin {
                from: from as u32,
                to: (from + width - 1).min(max as u64) as u32,
                count: 0,
            }
        })
        .collect();
    let mut sum = 0u64;
    for s in stats {
        let v = map.value(s);
        sum += v as u64;
        bins[((v - min) as u64 / width) as usize].count += 1;
    }
    Histogram {
        min,
        max,
        mean: if stats.is_empty() {
            0.0
        } else {
            sum as f64 / stats.len() as f64
        },
        bins,
    }
}

/// Rays cast over the image, by kind (`--stats`' `rays`).
#[derive(Debug, Clone, Serialize, PartialEq, Eq)]
pub struct Totals {
    pub primary: u64,
    pub reflected: u64,
    pub transmitted: u64,
    pub shadow: u64,
    pub total: u64,
}

impl From<&RayCounts> for Totals {
    fn from(c: &RayCounts) -> Totals {
        Totals {
            primary: c.primary,
            reflected: c.reflected,
            transmitted: c.transmitted,
            shadow: c.shadow,
            total: c.total(),
        }
    }
}

/// The `--aov-json` report (docs/aov.md): every pixel's figures, row-major, the image's totals,
/// each map's histogram, and the pixels each pruned reason occurred in.
#[derive(Debug, Clone, Serialize)]
pub struct AovReport {
    pub width: u32,
    pub height: u32,
    /// Rays cast, every kind.
    pub rays: Vec<u32>,
    /// The deepest depth of a cast ray.
    pub depth: Vec<u32>,
    /// Tree nodes, pruned stubs included.
    pub nodes: Vec<u32>,
    /// The pruned reasons that occurred, by name.
    pub stop: Vec<Vec<&'static str>>,
    /// Shadow rays cast that were blocked.
    pub shadow: Vec<u32>,
    /// Self-intersections.
    pub selfhit: Vec<u32>,
    /// Rays cast by kind over the image.
    pub totals: Totals,
    /// Per map (rays, depth, nodes, stop, shadow, selfhit): its range and bins.
    pub histogram: std::collections::BTreeMap<&'static str, Histogram>,
    /// Per pruned reason: the pixels it occurred in.
    pub stop_pixels: std::collections::BTreeMap<&'static str, u64>,
    /// Per stop class (`STOP_CLASSES`): the pixels the stop map colours with it.
    pub stop_classes: std::collections::BTreeMap<&'static str, u64>,
}

impl AovReport {
    pub fn new(width: u32, height: u32, stats: &[PixelStats], counts: &RayCounts) -> AovReport {
        let mut hist = std::collections::BTreeMap::new();
        for m in AovMap::ALL {
            hist.insert(m.name(), histogram(m, stats));
        }
        let mut stop_pixels = std::collections::BTreeMap::new();
        for (i, r) in STOP_REASONS.iter().enumerate() {
            let n = stats.iter().filter(|s| s.stop & (1 << i) != 0).count();
            stop_pixels.insert(r.name(), n as u64);
        }
        let mut stop_classes = std::collections::BTreeMap::new();
        for (k, name) in STOP_CLASSES.iter().enumerate() {
            let n = stats.iter().filter(|s| stop_class(s.stop) == k).count();
            stop_classes.insert(*name, n as u64);
        }
        AovReport {
            width,
            height,
            rays: stats.iter().map(|s| s.rays()).collect(),
            depth: stats.iter().map(|s| s.depth).collect(),
            nodes: stats.iter().map(|s| s.nodes).collect(),
            stop: stats.iter().map(|s| stop_names(s.stop)).collect(),
            shadow: stats.iter().map(|s| s.shadow_blocked).collect(),
            selfhit: stats.iter().map(|s| s.self_hits).collect(),
            totals: Totals::from(counts),
            histogram: hist,
            stop_pixels,
            stop_classes,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn s(depth: u32) -> PixelStats {
        PixelStats {
            depth,
            ..PixelStats::default()
        }
    }

    #[test]
    fn histogram_has_one_bin_per_value_for_small_ranges() {
        let stats: Vec<_> = [0, 1, 1, 3].into_iter().map(s).collect();
        let h = histogram(AovMap::Depth, &stats);
        assert_eq!((h.min, h.max), (0, 3));
        let counts: Vec<u64> = h.bins.iter().map(|b| b.count).collect();
        assert_eq!(counts, vec![1, 2, 0, 1]);
        assert_eq!(h.mean, 1.25);
    }

    #[test]
    fn histogram_caps_its_bins_and_covers_the_range() {
        let stats: Vec<_> = (0..1000).map(s).collect();
        let h = histogram(AovMap::Depth, &stats);
        assert!(h.bins.len() <= HISTOGRAM_BINS as usize);
        assert_eq!(h.bins.first().map(|b| b.from), Some(0));
        assert_eq!(h.bins.last().map(|b| b.to), Some(999));
        assert_eq!(h.bins.iter().map(|b| b.count).sum::<u64>(), 1000);
    }

    #[test]
    fn stop_bits_round_trip_to_names() {
        let bits = stop_bit(PruneReason::MaxDepth) | stop_bit(PruneReason::RayBudget);
        assert_eq!(stop_names(bits), vec!["max_depth", "ray_budget"]);
        assert_eq!(stop_class(bits), 4);
        assert_eq!(stop_class(stop_bit(PruneReason::LightBehindSurface)), 0);
        assert_eq!(
            RECURSION_STOPS & stop_bit(PruneReason::LightBehindSurface),
            0
        );
    }

    #[test]
    fn viridis_runs_from_dark_purple_to_yellow() {
        let lo = viridis(0.0);
        let hi = viridis(1.0);
        assert!(lo[2] > lo[1] && lo[0] < 100, "{lo:?}");
        assert!(hi[0] > 200 && hi[1] > 200 && hi[2] < 80, "{hi:?}");
    }
}
