#!/usr/bin/env node
// `npm run bench:perf`: the performance bench of issue 6, in one go.
//  1. builds the native CLI, both wasm builds (plain and +simd128) and the site with its bench page
//     (into target/bench-dist/, so the e2e tests' dist/ is left alone);
//  2. writes the benchmark scenes into target/bench-scenes/ (git-ignored): the default lesson,
//     1,000 spheres, the Stanford bunny (scripts/bunny-scene.mjs) and a 100k+ triangle torus;
//  3. times the native CLI with 1 thread and with every thread (`raytree render --stats`);
//  4. times the wasm builds in headless Chromium (Debian's /usr/bin/chromium) on web/bench.html
//     with 1 and 2 workers, plain and SIMD, through the app's own worker pool and tile plan, and
//     the first frame after a page load (a new browser context per scene, build and round);
//  5. times POV-Ray 3.7 on the same scenes (`raytree export-pov`; its own "Trace Time"),
//     installing Debian's povray with apt-get when it is missing;
//  6. compares the images (native, wasm, wasm SIMD) and profiles the native CLI with perf;
//  7. runs the Embree comparison on the mesh scenes (scripts/bench-embree.mjs) unless --no-embree;
//  8. writes target/bench-scenes/results.json and docs/performance.md (scripts/bench-perf-report.mjs,
//     which links the Embree and lesson reports and ends with docs/performance-notes.md).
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
import {
  buildBench,
  cliArgs,
  freshPageFrame,
  launchBenchBrowser,
  loadAverage,
  logger,
  median,
  runner,
  spread,
} from "./bench-util.mjs";
import { bunnyScene } from "./bunny-scene.mjs";
import { performanceReport } from "./bench-perf-report.mjs";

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
const browser = await launchBenchBrowser(
  chromium,
  CHROMIUM,
  [
    "--no-sandbox",
    "--disable-gpu",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--no-first-run",
  ],
  server,
);
let userAgent = "";
const benchUrl = `http://127.0.0.1:${PORT}/lab/bench.html`;
try {
  const page = await browser.newPage();
  page.on("pageerror", (e) => log(`bench page error: ${e.message}`));
  await page.goto(benchUrl);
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
        // The first frame after a page load (bench-util.mjs); `firstMs` below is fresh workers' in this page.
        const fresh = await freshPageFrame(browser, benchUrl, texts[s.id], simd, (m) => log(`bench page error: ${m}`));
        add(s.id, `${simd}-fresh-page`, fresh);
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
  for (const simd of ["plain", "simd"]) {
    const xs = sm[`${simd}-fresh-page`];
    if (!xs) continue;
    wasm[s.id][`${simd}-2`].freshPage = {
      firstMs: median(xs.map((x) => x.ms)),
      loadMs: median(xs.map((x) => x.loadMs)),
      all_ms: xs.map((x) => Math.round(x.ms * 10) / 10),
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
// Embree as a contender on the mesh scenes: its own script, its own report (docs/performance-embree.md).
if (!reportOnly && !noEmbree) {
  const r = spawnSync(process.execPath, [path.join(root, "scripts", "bench-embree.mjs"), "--no-build"], {
    stdio: ["ignore", "inherit", "inherit"],
  });
  if (r.status !== 0) log(`the Embree comparison failed (exit ${r.status}); see its output above`);
}
writeFileSync(outDoc, performanceReport(results, path.join(root, "docs")));
log(`wrote ${path.relative(root, outDoc)} and ${path.relative(root, path.join(sceneDir, "results.json"))}`);
