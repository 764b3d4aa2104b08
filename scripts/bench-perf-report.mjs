// The report of `npm run bench:perf` (scripts/bench-perf.mjs): docs/performance.md as text, made
// from the results it measured (target/bench-scenes/results.json), so `--report-only` can redo it
// without measuring. It links the Embree and lesson reports when they exist and ends with the
// hand-written analysis, docs/performance-notes.md.
import { existsSync, readFileSync } from "node:fs";
import path from "node:path";
import { median } from "./bench-util.mjs";

/** docs/performance.md for `results` (the shape bench-perf.mjs writes); `docsDir` holds the other reports. */
export function performanceReport(results, docsDir) {
  const { native, wasm, pov, images, profile, loads, povVersion, povNote } = results;
  const scenes = results.scenes;
  const RUNS_ = results.runs;
  const cores_ = results.cores;
  /** The median over rounds of a[i] / b[i] (both timed in the same round, seconds apart). */
  const paired = (a, b) => median(a.map((x, i) => x / b[i]).filter((x) => Number.isFinite(x)));


  const f0 = (x) => (Number.isFinite(x) ? x.toFixed(0) : "—");
  const f1 = (x) => (Number.isFinite(x) ? x.toFixed(1) : "—");
  const f2 = (x) => (Number.isFinite(x) ? x.toFixed(2) : "—");
  const pct = (x) => `${(x * 100).toFixed(0)} %`;
  const mrays = (rays, ms) => rays / (ms / 1000) / 1e6;
  const ok = (v, goal) => (v >= goal ? "**met**" : `short by ${((1 - v / goal) * 100).toFixed(0)} %`);
  const date = results.date.slice(0, 16).replace("T", " ");
  const L = [];
  L.push("# Performance");
  L.push("");
  L.push(
    `Measured by \`npm run bench:perf\` (scripts/bench-perf.mjs) on ${date} UTC, on a machine with **${cores_} cores** (${results.cpu}), median of ${RUNS_} rounds, each the fastest of ${results.frames ?? 1} frames in a row per contender; 512×512, no anti-aliasing, every scene with reflection and refraction on. Chromium: ${(wasm.userAgent ?? "").replace(/.*(Chrome\/[\d.]+).*/, "$1")} headless (Debian's), the app's own worker pool and tile plan (web/bench.html), after ${results.warmup ?? 1} warm-up frame(s) (V8 compiles wasm with its baseline compiler first and optimises hot functions while they run). POV-Ray: ${povVersion || "not available"}, \`+Q9 -A +WT2\`, its own reported trace time, \`max_trace_level\` = max_depth + 1 and \`adc_bailout\` = min_contribution (\`raytree export-pov\`).${povNote ? ` ${povNote}` : ""}`,
  );
  L.push("");
  L.push(
    "The machine is shared with other builds: the 1-minute load average before/after each group is in `target/bench-scenes/results.json`, and the spread (max−min)/median of the runs is quoted below. Figures from a loaded machine are pessimistic for every contender alike, but POV-Ray's wall-clock trace time suffers least when it gets its CPU time in bursts, so re-run when `uptime` is low.",
  );
  L.push("");
  const main = scenes.find((s) => s.id === "classroom");
  const mesh = scenes.find((s) => s.id === "torus");
  const w = (id, key) => wasm[id]?.[key];
  L.push("## The ratios and their goals");
  L.push("");
  L.push(
    "Goals of issue 15 (this step): the classroom at least **4×** POV-Ray in Chromium on 2 workers (8× the aim beyond it, issue 6's), the torus frame under **400 ms** there (and at least issue 6's 3× POV-Ray), the SIMD build at least **85 %** of native on every scene (the plain build, the fallback without wasm SIMD, has none; issue 6 asked 80 %), 2 workers at least **95 %** of the native CLI's own 2-thread scaling in the same rounds.",
  );
  L.push("");
  L.push(
    `| ratio | scene | median of the ${RUNS_} per-round ratios | from the medians | from the best runs | goal | |`,
  );
  L.push("|---|---|---:|---:|---:|---:|---|");
  for (const s of [main, mesh].filter(Boolean)) {
    const chrome2 = w(s.id, "simd-2")?.medianMs;
    const goal = s.id === "classroom" ? 4 : 3;
    if (pov[s.id] && chrome2) {
      const r = pov[s.id].ms / chrome2;
      const rb = pov[s.id].best_ms / w(s.id, "simd-2").best_ms;
      const rp = paired(pov[s.id].all_ms, w(s.id, "simd-2").all_ms);
      L.push(
        `| POV-Ray (2 threads) ms / Chromium (2 workers, SIMD) ms | ${s.title} | **${f2(rp)}×** | ${f2(r)}× (${f0(pov[s.id].ms)} / ${f0(chrome2)} ms) | ${f2(rb)}× | ≥ ${goal}× | ${ok(rp, goal)} |`,
      );
    }
    if (s.id === "torus" && chrome2) {
      const best = w(s.id, "simd-2").best_ms;
      const met = chrome2 < 400 ? "**met**" : `${f0(chrome2 - 400)} ms over`;
      L.push(`| Chromium (2 workers, SIMD) ms per frame | ${s.title} | — | ${f0(chrome2)} ms | ${f0(best)} ms | < 400 ms | ${met} |`);
    }
  }
  for (const s of scenes) {
    for (const simd of ["simd", "plain"]) {
      const one = w(s.id, `${simd}-1`);
      if (!one) continue;
      const wr = mrays(one.runs[0].rays, one.medianMs);
      const nr = native[s.id][1].mrays_per_s;
      const rb = native[s.id][1].best_ms / one.best_ms;
      const rp = paired(native[s.id][1].all_ms, one.all_ms);
      L.push(
        `| wasm${simd === "simd" ? " SIMD" : ""} / native rays/s, 1 thread | ${s.title} | **${pct(rp)}** | ${pct(wr / nr)} (${f2(wr)} / ${f2(nr)} Mrays/s) | ${pct(rb)} | ${simd === "simd" ? `≥ 85 % | ${ok(rp, 0.85)}` : "— |"} |`,
      );
    }
  }
  for (const s of scenes) {
    const one = w(s.id, "simd-1");
    const two = w(s.id, "simd-2");
    if (!one || !two) continue;
    const r = one.medianMs / two.medianMs;
    const rb = one.best_ms / two.best_ms;
    const rp = paired(one.all_ms, two.all_ms);
    // Against the native CLI's own 2-thread scaling in the same rounds (the machine's ceiling).
    const n1 = native[s.id]?.[1];
    const n2 = native[s.id]?.[2];
    const ns = n1 && n2 ? paired(n1.all_ms, n2.all_ms) : null;
    const goal = ns === null ? "—" : `≥ 95 % of native's ${f2(ns)}×`;
    const verdict = ns === null ? "" : `${pct(rp / ns)} of it: ${ok(rp / ns, 0.95)}`;
    L.push(
      `| 2 workers / 1 worker throughput (SIMD) | ${s.title} | **${f2(rp)}×** | ${f2(r)}× | ${f2(rb)}× | ${goal} | ${verdict} |`,
    );
  }
  // The same machine's ceiling for two threads, measured without a browser: the native CLI.
  for (const s of scenes) {
    const one = native[s.id]?.[1];
    const all = native[s.id]?.[cores_];
    if (!one || !all || cores_ < 2) continue;
    L.push(
      `| for comparison: native ${cores_} threads / 1 thread (no goal) | ${s.title} | ${f2(paired(one.all_ms, all.all_ms))}× | ${f2(one.ms / all.ms)}× | ${f2(one.best_ms / all.best_ms)}× | — | |`,
    );
  }
  L.push("");
  L.push(
    "Load average (1, 5, 15 min) before → after each round: " +
      loads.map((l) => `round ${l.round}: ${l.before.join("/")} → ${l.after.join("/")}${l.waited_s ? ` (waited ${l.waited_s} s)` : ""}`).join("; ") +
      ".",
  );
  L.push("");
  L.push("## Milliseconds per frame (median of the rounds)");
  L.push("");
  L.push(
    `| scene | primitives | accel. (nodes, build ms) | native 1 thr | native ${cores_} thr | wasm 1 w | wasm 2 w | SIMD 1 w | SIMD 2 w | POV-Ray 2 thr (CPU ms) |`,
  );
  L.push("|---|---:|---|---:|---:|---:|---:|---:|---:|---:|");
  for (const s of scenes) {
    const n = native[s.id];
    const a = n[1].acceleration;
    L.push(
      `| ${s.title} | ${a.primitives} | ${a.kind}${a.kind === "bvh" ? ` (${a.nodes}, ${f1(a.build_ms)} ms)` : ""} | ${f0(n[1].ms)} | ${f0(n[cores_].ms)} | ${f0(w(s.id, "plain-1")?.medianMs)} | ${f0(w(s.id, "plain-2")?.medianMs)} | ${f0(w(s.id, "simd-1")?.medianMs)} | ${f0(w(s.id, "simd-2")?.medianMs)} | ${pov[s.id] ? `${f0(pov[s.id].ms)} (${f0(pov[s.id].cpu_ms)})` : "—"} |`,
    );
  }
  L.push("");
  L.push(
    "Spread of the runs (max−min)/median: " +
      scenes
        .map(
          (s) =>
            `${s.id}: native ${pct(native[s.id][1].spread)}/${pct(native[s.id][cores_].spread)}, wasm SIMD ${pct(w(s.id, "simd-1")?.spread ?? 0)}/${pct(w(s.id, "simd-2")?.spread ?? 0)}${pov[s.id] ? `, POV-Ray ${pct(pov[s.id].spread)}` : ""}`,
        )
        .join("; ") +
      ".",
  );
  L.push("");
  // How much of each frame the workers spent in render_tile (their own clocks): the rest is messages,
  // waiting for the next tile and the end of the frame. A 2-worker frame slower than half the
  // 1-worker frame with the workers still busy throughout means the tiles themselves ran slower.
  const busyShare = (run) =>
    run?.busyMs?.length ? run.busyMs.reduce((a, b) => a + b, 0) / (run.busyMs.length * run.ms) : Number.NaN;
  const busyOf = (id, key) => median((w(id, key)?.runs ?? []).map(busyShare).filter((x) => Number.isFinite(x)));
  const tracingMs = (id, key) =>
    median((w(id, key)?.runs ?? []).filter((x) => x.busyMs?.length).map((x) => Math.max(...x.busyMs)));
  if (scenes.some((s) => Number.isFinite(busyOf(s.id, "simd-2")))) {
    L.push(
      "Workers' time in `render_tile` (SIMD build, median of the rounds): share of the frame each worker was tracing, and the busiest worker's tracing ms.",
    );
    L.push("");
    L.push("| scene | 1 worker: busy | tracing ms | 2 workers: busy | busiest worker's tracing ms | tracing ms, 1 worker / 2 workers |");
    L.push("|---|---:|---:|---:|---:|---:|");
    for (const s of scenes) {
      const t1 = tracingMs(s.id, "simd-1");
      const t2 = tracingMs(s.id, "simd-2");
      L.push(
        `| ${s.title} | ${pct(busyOf(s.id, "simd-1"))} | ${f0(t1)} | ${pct(busyOf(s.id, "simd-2"))} | ${f0(t2)} | ${(t1 / t2).toFixed(2)}× |`,
      );
    }
    L.push("");
  }
  L.push("## Rays per second by kind (native, 1 thread; the wasm builds cast the same rays)");
  L.push("");
  L.push("| scene | primary | reflected | transmitted | shadow | total | Mrays/s native 1 thr | Mrays/s wasm SIMD 1 w | Mrays/s wasm SIMD 2 w |");
  L.push("|---|---:|---:|---:|---:|---:|---:|---:|---:|");
  for (const s of scenes) {
    const n = native[s.id][1];
    const r = n.rays;
    const sec = n.ms / 1000;
    const k = (x) => `${(x / 1e3).toFixed(0)}k (${f2(x / sec / 1e6)} M/s)`;
    const one = w(s.id, "simd-1");
    const two = w(s.id, "simd-2");
    L.push(
      `| ${s.title} | ${k(r.primary)} | ${k(r.reflected)} | ${k(r.transmitted)} | ${k(r.shadow)} | ${(r.total / 1e6).toFixed(2)} M | ${f2(n.mrays_per_s)} | ${one ? f2(mrays(one.runs[0].rays, one.medianMs)) : "—"} | ${two ? f2(mrays(two.runs[0].rays, two.medianMs)) : "—"} |`,
    );
  }
  L.push("");
  L.push(
    "(Rays by kind are counted once per frame; \"M/s\" per kind is that kind's count over the whole frame time, so the kinds add up to the total.)",
  );
  L.push("");
  L.push("## The first frame after a page load");
  L.push("");
  L.push(
    "The first full frame on a freshly loaded page (a new browser context: nothing compiled, optimised or cached; the page loaded, the scene loaded on 2 workers, then one frame; V8 runs the wasm on its baseline tier, Liftoff, and optimises hot functions while the frame runs) against a warm frame, 2 workers, median of the rounds. Goal (issue 15): no worse than **1.5×** a warm frame. Beside it, the first frame of fresh workers in a page that has rendered before (the other measurements' workers): V8 keeps optimised code within the page's process, so those start faster, and before the ninth pass (docs/performance-notes.md) this table gave only them.",
  );
  L.push("");
  L.push("| scene | build | scene load ms (fresh page) | first frame ms (fresh page) | warm frame ms | first ÷ warm | goal ≤ 1.5× | fresh workers, used page: first ms (÷ warm) |");
  L.push("|---|---|---:|---:|---:|---:|---|---:|");
  for (const s of scenes)
    for (const simd of ["plain", "simd"]) {
      const w = wasm[s.id]?.[`${simd}-2`];
      if (!w || (w.firstMs === undefined && w.freshPage === undefined)) continue;
      const used = w.firstMs === undefined ? "—" : `${f1(w.firstMs)} (${f2(w.firstMs / w.ms)})`;
      const fresh = w.freshPage;
      const r = fresh ? fresh.firstMs / w.ms : undefined;
      const verdict = r === undefined ? "not measured" : r <= 1.5 ? "**met**" : `over by ${((r / 1.5 - 1) * 100).toFixed(0)} %`;
      L.push(
        `| ${s.id} | ${simd} | ${fresh ? f1(fresh.loadMs) : "—"} | ${fresh ? f1(fresh.firstMs) : "—"} | ${f1(w.ms)} | ${r === undefined ? "—" : f2(r)} | ${verdict} | ${used} |`,
      );
    }
  L.push("");
  L.push("## Image identity (512×512, per channel, 8-bit)");
  L.push("");
  L.push("| scene | native vs wasm | native vs wasm SIMD | wasm vs wasm SIMD |");
  L.push("|---|---|---|---|");
  const cell = (c) => {
    const n = (f) => Math.round(f * 512 * 512);
    return `max ${c.max} · ${n(c.over1)} px > 1 level (${(c.over1 * 100).toFixed(4)} %) · ${n(c.over0)} px differ at all`;
  };
  for (const s of scenes) {
    const im = images[s.id];
    L.push(`| ${s.title} | ${cell(im["native vs wasm"])} | ${cell(im["native vs wasm SIMD"])} | ${cell(im["wasm vs wasm SIMD"])} |`);
  }
  L.push("");
  if (profile) {
    L.push("## Profile (native CLI, 1 thread, `perf record -F 999 -g`, self time by symbol)");
    L.push("");
    for (const [id, lines] of Object.entries(profile)) {
      L.push(`${id}:`);
      L.push("");
      L.push("```");
      L.push(...(Array.isArray(lines) ? lines : [lines]));
      L.push("```");
      L.push("");
    }
  }
  if (existsSync(path.join(docsDir, "performance-embree.md"))) {
    L.push("## Against Embree (meshes, closest hit, one thread)");
    L.push("");
    L.push(
      "The mesh scenes' primary rays and one mirror bounce through this tracer's closest-hit search and through Intel Embree's " +
        "`rtcIntersect1`/`4`/`16`, with the hits checked ray by ray: [docs/performance-embree.md](performance-embree.md) " +
        "(`npm run bench:embree`, also run by this benchmark unless `--no-embree`).",
    );
    L.push("");
  }
  if (existsSync(path.join(docsDir, "performance-lessons.md"))) {
    L.push("## Every lesson's full frame (the felt goal: under 50 ms on 2 workers)");
    L.push("");
    L.push(
      "Each lesson's own scene at its own size, Chromium on 2 workers (SIMD and plain, warm and first frame) and the native CLI: " +
        "[docs/performance-lessons.md](performance-lessons.md) (`npm run bench:lessons`).",
    );
    L.push("");
  }
  const notes = path.join(docsDir, "performance-notes.md");
  if (existsSync(notes)) {
    L.push(readFileSync(notes, "utf8").trim());
    L.push("");
  }
  return `${L.join("\n")}\n`;
}
