#!/usr/bin/env node
// `npm run bench:perf`: the performance bench of issue 6, in one go.
//  1. builds the native CLI, both wasm builds (plain and +simd128) and the site with its bench page
//     (into target/bench-dist/, so the e2e tests' dist/ is left alone);
//  2. writes the benchmark scenes into target/bench-scenes/ (git-ignored): the default lesson,
//     1,000 spheres, the Stanford bunny (scripts/bunny-scene.mjs) and a 100k+ triangle torus;
//  3. times the native CLI with 1 thread and with every thread (`raytree render --stats`);
//  4. times the wasm builds in headless Chromium (Debian's /usr/bin/chromium) on web/bench.html
//     with 1 and 2 workers, plain and SIMD, through the app's own worker pool and tile plan;
//  5. times POV-Ray 3.7 on the same scenes (`raytree export-pov`; its own "Trace Time"),
//     installing Debian's povray with apt-get when it is missing;
//  6. compares the images (native, wasm, wasm SIMD) and profiles the native CLI with perf;
//  7. writes docs/performance.md (and target/bench-scenes/results.json);
//  8. runs the Embree comparison on the mesh scenes (scripts/bench-embree.mjs) unless --no-embree.
// Every figure is the median of --runs rounds (default 3); in a round every contender renders
// --frames frames in a row (default 3; after --warmup untimed frames in Chromium, default 3) and
// counts its fastest, the usual defence of a timing against a noisy machine, applied to all alike.
// The load average is recorded around each round so noise from other jobs on the machine shows.
// Usage: node scripts/bench-perf.mjs [--runs N] [--frames N] [--warmup N] [--scenes a,b] [--no-build] [--no-profile] [--out FILE]
//                                    [--wait-load L (default: cores; 0: never wait)] [--max-wait S] [--report-only] [--no-embree]
import { execFileSync, spawn, spawnSync } from "node:child_process";
import { copyFileSync, existsSync, mkdirSync, readFileSync, writeFileSync } from "node:fs";
import os from "node:os";
import path from "node:path";
import { fileURLToPath } from "node:url";
import { PNG } from "pngjs";
import { buildBench, cliArgs, loadAverage, logger, median, runner, spread } from "./bench-util.mjs";
import { bunnyScene } from "./bunny-scene.mjs";

const root = path.resolve(path.dirname(fileURLToPath(import.meta.url)), "..");
const core = path.join(root, "wasm-core");
const sceneDir = path.join(root, "target", "bench-scenes");
const distDir = path.join(root, "target", "bench-dist");
const { has, flag } = cliArgs();
const RUNS = Math.max(1, Number(flag("--runs", "3")));
const FRAMES = Math.max(1, Number(flag("--frames", "3")));
const WARMUP = Math.max(0, Number(flag("--warmup", "3")));
const only = flag("--scenes", "");
const outDoc = path.resolve(root, flag("--out", "docs/performance.md"));
const noBuild = has("--no-build");
const noProfile = has("--no-profile");
const noEmbree = has("--no-embree");
// Rewrites docs/performance.md from target/bench-scenes/results.json without measuring again.
const reportOnly = has("--report-only");
// Before each round, wait (at most MAX_WAIT s) for the 1-minute load average to drop below this.
const WAIT_LOAD = Number(flag("--wait-load", String(os.cpus().length)));
const MAX_WAIT = Number(flag("--max-wait", "120"));
const cli = path.join(core, "target", "release", "raytree");
const cores = os.cpus().length;
const PORT = 4327;
const CHROMIUM = process.env.CHROMIUM_PATH ?? "/usr/bin/chromium";

const log = logger("bench:perf");
const run = runner(log);
const load = loadAverage;

const resultsFile = path.join(sceneDir, "results.json");
const results = reportOnly
  ? JSON.parse(readFileSync(resultsFile, "utf8"))
  : await (async () => {
// ------------------------------------------------------------------------------------------ 1. build
if (!noBuild) {
  buildBench(run, root, distDir);
}

// ------------------------------------------------------------------------------------------ 2. scenes
mkdirSync(sceneDir, { recursive: true });
const scenes = [
  { id: "classroom", title: "default lesson (classroom)", file: "classroom.json" },
  { id: "spheres", title: "1,000 spheres", file: "spheres.json" },
  { id: "bunny", title: "Stanford bunny", file: "bunny.json" },
  { id: "torus", title: "100k-triangle glass torus", file: "torus.json" },
].filter((s) => !only || only.split(",").includes(s.id));
for (const s of scenes) {
  s.path = path.join(sceneDir, s.file);
  if (s.id === "classroom") copyFileSync(path.join(root, "lessons", "classroom", "scene.json"), s.path);
  else if (s.id === "bunny") writeFileSync(s.path, `${JSON.stringify(bunnyScene())}\n`);
  else if (s.id === "spheres") run(cli, ["generate", "spheres", "--size", "1000", "-o", s.path]);
  else if (s.id === "torus") run(cli, ["generate", "torus", "--size", "400", "-o", s.path]);
  const scene = JSON.parse(readFileSync(s.path, "utf8"));
  s.maxDepth = scene.render?.max_depth ?? 5;
  s.minContribution = scene.render?.min_contribution ?? 0.004;
  s.width = scene.camera.width;
  s.height = scene.camera.height;
}

// ------------------------------------------------------------------------------------------ 3–5. timing
// Rounds: in each, every scene is timed once by every contender (native 1 thread and all threads,
// POV-Ray, Chromium plain/SIMD × 1/2 workers), so load from other jobs drifts over all of them alike.
let povray = "/usr/bin/povray";
let povNote = "";
if (!existsSync(povray)) {
  log("POV-Ray is missing: installing Debian's povray (apt-get install -y povray)");
  povNote = "POV-Ray was missing and was installed by this script with `apt-get install -y povray`.";
  let r = spawnSync("apt-get", ["install", "-y", "povray"], { stdio: "inherit" });
  if (r.status !== 0) {
    spawnSync("apt-get", ["update"], { stdio: "inherit" });
    r = spawnSync("apt-get", ["install", "-y", "povray"], { stdio: "inherit" });
  }
  if (!existsSync(povray)) povray = "";
}
let povVersion = "";
if (povray) {
  const v = spawnSync(povray, ["--version"], { encoding: "utf8" });
  povVersion = /POV-Ray [\w.]+/.exec(`${v.stdout}\n${v.stderr}`)?.[0] ?? "POV-Ray";
  for (const s of scenes) run(cli, ["export-pov", s.path, "-o", path.join(sceneDir, `${s.id}.pov`)]);
}

function nativeRun(s, threads) {
  const png = path.join(sceneDir, `${s.id}.native.png`);
  const text = execFileSync(cli, ["render", s.path, "-o", png, "--threads", String(threads), "--stats"], {
    encoding: "utf8",
  });
  return JSON.parse(text.trim().split("\n").pop());
}

function povRun(s) {
  const r = spawnSync(
    povray,
    [
      `+I${path.join(sceneDir, `${s.id}.pov`)}`,
      `+O${path.join(sceneDir, `${s.id}.pov.png`)}`,
      `+W${s.width}`,
      `+H${s.height}`,
      "+Q9",
      "-A",
      "+WT2",
      "-D",
      "-V",
    ],
    { encoding: "utf8", cwd: sceneDir },
  );
  const text = `${r.stdout}\n${r.stderr}`;
  const m = /Trace Time:.*\(([\d.]+) seconds\)\s*\n\s*using (\d+) thread\(s\) with ([\d.]+) CPU-seconds/.exec(text);
  if (!m) throw new Error(`povray printed no trace time for ${s.id}:\n${text.slice(-2000)}`);
  return { ms: Number(m[1]) * 1000, threads: Number(m[2]), cpu_ms: Number(m[3]) * 1000 };
}

/** The element of `xs` with the smallest `key`. */
function fastest(xs, key) {
  return xs.reduce((a, b) => (key(b) < key(a) ? b : a));
}

/** Waits (at most maxWait s) until the 1-minute load average is below `below`; returns the wait. */
async function waitForQuiet(below, maxWait) {
  const t0 = Date.now();
  while (below > 0 && os.loadavg()[0] >= below && Date.now() - t0 < maxWait * 1000) {
    log(`load ${os.loadavg()[0].toFixed(2)} ≥ ${below}: waiting for the machine to quieten`);
    await new Promise((r) => setTimeout(r, 10_000));
  }
  return (Date.now() - t0) / 1000;
}

const samples = {}; // samples[scene][contender] = [{ms, ...}]
const add = (id, key, v) => {
  samples[id] ??= {};
  samples[id][key] ??= [];
  samples[id][key].push(v);
};
const loads = [];
const { chromium } = await import("playwright-core");
const server = spawn(process.execPath, [path.join(root, "e2e", "serve.mjs"), distDir, String(PORT)], {
  stdio: ["ignore", "pipe", "inherit"],
});
await new Promise((resolve) => server.stdout.once("data", resolve));
const browser = await chromium.launch({
  executablePath: CHROMIUM,
  args: [
    "--no-sandbox",
    "--disable-gpu",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--no-first-run",
  ],
});
let userAgent = "";
try {
  const page = await browser.newPage();
  page.on("pageerror", (e) => log(`bench page error: ${e.message}`));
  await page.goto(`http://127.0.0.1:${PORT}/lab/bench.html`);
  await page.waitForFunction(() => window.rayTreeBench?.ready === true);
  userAgent = await page.evaluate(() => navigator.userAgent);
  const texts = Object.fromEntries(scenes.map((s) => [s.id, readFileSync(s.path, "utf8")]));
  for (let round = 1; round <= RUNS; round++) {
    const waited = await waitForQuiet(WAIT_LOAD, MAX_WAIT);
    const before = load();
    for (const s of scenes) {
      for (const threads of [1, cores]) {
        const st = fastest(Array.from({ length: FRAMES }, () => nativeRun(s, threads)), (x) => x.seconds);
        add(s.id, `native-${threads}`, { ms: st.seconds * 1000, rays: st.rays, acceleration: st.acceleration });
      }
      if (povray) add(s.id, "pov", fastest(Array.from({ length: FRAMES }, () => povRun(s)), (x) => x.ms));
      for (const simd of ["plain", "simd"]) {
        for (const workers of [1, 2]) {
          const r = await page.evaluate((req) => window.rayTreeBench.run(req), {
            sceneJson: texts[s.id],
            workers,
            runs: FRAMES,
            warmup: WARMUP,
            simd,
            image: workers === 2 && round === RUNS,
          });
          if (r.build !== simd) throw new Error(`asked for the ${simd} build, the workers ran ${r.build}`);
          if (r.image) {
            const b64 = r.image.slice(r.image.indexOf(",") + 1);
            writeFileSync(path.join(sceneDir, `${s.id}.wasm-${simd}.png`), Buffer.from(b64, "base64"));
          }
          const one = fastest(r.runs, (x) => x.ms);
          add(s.id, `${simd}-${workers}`, {
            ms: one.ms,
            busyMs: one.busyMs,
            rays: one.rays,
            counts: one.counts,
            tiles: one.tiles,
            loadMs: r.loadMs,
            // The first frame of fresh workers (their wasm just compiled by V8's baseline tier,
            // Liftoff, before hot functions are optimised): what a page load feels.
            firstMs: r.warmup[0]?.ms,
          });
        }
      }
      const line = Object.entries(samples[s.id])
        .map(([k, v]) => `${k} ${v[v.length - 1].ms.toFixed(0)}`)
        .join(", ");
      log(`round ${round} ${s.id}: ${line} ms`);
    }
    loads.push({ round, waited_s: Math.round(waited), before, after: load() });
  }
} finally {
  await browser.close();
  server.kill();
}

// Summaries: median and best of the rounds, spread (max−min)/median.
const summary = (xs) => ({
  ms: median(xs.map((x) => x.ms)),
  best_ms: Math.min(...xs.map((x) => x.ms)),
  all_ms: xs.map((x) => Math.round(x.ms * 10) / 10),
  spread: spread(xs.map((x) => x.ms)),
});
const native = {};
const wasm = { userAgent };
const pov = {};
for (const s of scenes) {
  const sm = samples[s.id];
  native[s.id] = {};
  for (const threads of [1, cores]) {
    const xs = sm[`native-${threads}`];
    const sum = summary(xs);
    native[s.id][threads] = { ...sum, rays: xs[0].rays, mrays_per_s: xs[0].rays.total / (sum.ms / 1000) / 1e6, acceleration: xs[0].acceleration };
  }
  wasm[s.id] = {};
  for (const key of ["plain-1", "plain-2", "simd-1", "simd-2"]) {
    const xs = sm[key];
    const firsts = xs.map((x) => x.firstMs).filter((x) => Number.isFinite(x));
    wasm[s.id][key] = {
      ...summary(xs),
      medianMs: summary(xs).ms,
      runs: xs,
      loadMs: median(xs.map((x) => x.loadMs)),
      firstMs: firsts.length ? median(firsts) : undefined,
    };
  }
  if (sm.pov) {
    pov[s.id] = { ...summary(sm.pov), cpu_ms: median(sm.pov.map((x) => x.cpu_ms)), threads: sm.pov[0].threads };
  }
}

// ------------------------------------------------------------------------------------------ 6a. images
function readPng(file) {
  return PNG.sync.read(readFileSync(file));
}
function compare(a, b) {
  if (a.width !== b.width || a.height !== b.height) return { max: Infinity, over1: 1, over0: 1 };
  let max = 0;
  let over1 = 0;
  let over0 = 0;
  const n = a.width * a.height;
  for (let i = 0; i < n; i++) {
    let d = 0;
    for (let c = 0; c < 3; c++) d = Math.max(d, Math.abs(a.data[i * 4 + c] - b.data[i * 4 + c]));
    max = Math.max(max, d);
    if (d > 1) over1++;
    if (d > 0) over0++;
  }
  return { max, over1: over1 / n, over0: over0 / n };
}
const images = {};
for (const s of scenes) {
  const nat = readPng(path.join(sceneDir, `${s.id}.native.png`));
  const plain = readPng(path.join(sceneDir, `${s.id}.wasm-plain.png`));
  const simd = readPng(path.join(sceneDir, `${s.id}.wasm-simd.png`));
  images[s.id] = {
    "native vs wasm": compare(nat, plain),
    "native vs wasm SIMD": compare(nat, simd),
    "wasm vs wasm SIMD": compare(plain, simd),
  };
}

// ------------------------------------------------------------------------------------------ 6b. profile
let profile = null;
if (!noProfile && spawnSync("perf", ["--version"]).status === 0) {
  profile = {};
  for (const s of scenes.filter((x) => x.id === "classroom" || x.id === "torus")) {
    const data = path.join(sceneDir, `${s.id}.perf.data`);
    const r = spawnSync(
      "perf",
      [
        "record",
        "-F",
        "999",
        "-g",
        "-o",
        data,
        "--",
        cli,
        "render",
        s.path,
        "-o",
        path.join(sceneDir, `${s.id}.perf.png`),
        "--threads",
        "1",
      ],
      { encoding: "utf8" },
    );
    if (r.status !== 0) {
      profile[s.id] = `perf record failed: ${(r.stderr || "").slice(-400)}`;
      continue;
    }
    const rep = spawnSync(
      "perf",
      ["report", "-i", data, "--stdio", "--no-children", "--sort", "symbol", "--percent-limit", "1.5", "-g", "none"],
      { encoding: "utf8", maxBuffer: 64 * 1024 * 1024 },
    );
    profile[s.id] = rep.stdout
      .split("\n")
      .filter((l) => /^\s+[\d.]+%/.test(l))
      .slice(0, 14)
      .map((l) => l.replace(/\s+/g, " ").trim());
  }
}

  return {
  date: new Date().toISOString(),
  cores,
  cpu: os.cpus()[0]?.model ?? "?",
  runs: RUNS,
  frames: FRAMES,
  warmup: WARMUP,
  scenes: scenes.map(({ id, title, width, height, maxDepth, minContribution }) => ({
    id,
    title,
    width,
    height,
    maxDepth,
    minContribution,
  })),
  loads,
  native,
  wasm,
  pov,
  povVersion,
  povNote,
  images,
  profile,
};
})();
if (!reportOnly) writeFileSync(resultsFile, `${JSON.stringify(results, null, 2)}\n`);

// ------------------------------------------------------------------------------------------ 7. report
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
  "The first full frame of freshly started workers (V8 compiles the wasm with its baseline tier, Liftoff, and optimises hot functions while the frame runs) against a warm frame, 2 workers, median of the rounds. Goal (issue 15): no worse than **1.5×** a warm frame.",
);
L.push("");
L.push("| scene | build | first frame ms | warm frame ms | first ÷ warm | goal ≤ 1.5× |");
L.push("|---|---|---:|---:|---:|---|");
for (const s of scenes)
  for (const simd of ["plain", "simd"]) {
    const w = wasm[s.id]?.[`${simd}-2`];
    if (!w || w.firstMs === undefined) continue;
    const r = w.firstMs / w.ms;
    L.push(`| ${s.id} | ${simd} | ${f1(w.firstMs)} | ${f1(w.ms)} | ${f2(r)} | ${r <= 1.5 ? "**met**" : `over by ${((r / 1.5 - 1) * 100).toFixed(0)} %`} |`);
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
// Embree as a contender on the mesh scenes: its own script, its own report (docs/performance-embree.md).
if (!reportOnly && !noEmbree) {
  const r = spawnSync(process.execPath, [path.join(root, "scripts", "bench-embree.mjs"), "--no-build"], {
    stdio: ["ignore", "inherit", "inherit"],
  });
  if (r.status !== 0) log(`the Embree comparison failed (exit ${r.status}); see its output above`);
}
if (existsSync(path.join(root, "docs", "performance-embree.md"))) {
  L.push("## Against Embree (meshes, closest hit, one thread)");
  L.push("");
  L.push(
    "The mesh scenes' primary rays and one mirror bounce through this tracer's closest-hit search and through Intel Embree's " +
      "`rtcIntersect1`/`4`/`16`, with the hits checked ray by ray: [docs/performance-embree.md](performance-embree.md) " +
      "(`npm run bench:embree`, also run by this benchmark unless `--no-embree`).",
  );
  L.push("");
}
if (existsSync(path.join(root, "docs", "performance-lessons.md"))) {
  L.push("## Every lesson's full frame (the felt goal: under 50 ms on 2 workers)");
  L.push("");
  L.push(
    "Each lesson's own scene at its own size, Chromium on 2 workers (SIMD and plain, warm and first frame) and the native CLI: " +
      "[docs/performance-lessons.md](performance-lessons.md) (`npm run bench:lessons`).",
  );
  L.push("");
}
const notes = path.join(root, "docs", "performance-notes.md");
if (existsSync(notes)) {
  L.push(readFileSync(notes, "utf8").trim());
  L.push("");
}
writeFileSync(outDoc, `${L.join("\n")}\n`);
log(`wrote ${path.relative(root, outDoc)} and ${path.relative(root, path.join(sceneDir, "results.json"))}`);
