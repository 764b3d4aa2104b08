#!/usr/bin/env node
// `npm run bench:lessons`: every lesson's full-resolution frame, the felt goal of issue 15 ("every
// lesson's full-resolution frame under 50 ms on 2 workers": a dragged slider redraws the whole
// image, not only the coarse frame). For each lesson in lessons/index.json, in rounds:
//  - headless Chromium (Debian's /usr/bin/chromium) on web/bench.html, the app's own worker pool
//    and tile plan, 2 workers, the SIMD and the plain wasm build: the fastest of --frames frames
//    after --warmup untimed ones, the first frame of the fresh workers, and (SIMD) the first
//    frame on a freshly loaded page (bench-util.mjs freshPageFrame);
//  - the native CLI on every core (`raytree render --stats`), fastest of --frames, for comparison.
// Every figure is the median of --runs rounds (default 3). Writes docs/performance-lessons.md and
// target/bench-scenes/lessons.json. Builds the CLI, both wasm builds and the bench site first
// (into target/bench-dist/, as bench:perf does) unless --no-build.
// Usage: node scripts/bench-lessons.mjs [--runs N] [--frames N] [--warmup N] [--lessons a,b]
//                                       [--no-build] [--report-only] [--out FILE]
import { execFileSync, spawn } from "node:child_process";
import { existsSync, mkdirSync, readFileSync, writeFileSync } from "node:fs";
import os from "node:os";
import path from "node:path";
import { fileURLToPath } from "node:url";
import { buildBench, cliArgs, freshPageFrame, launchBenchBrowser, loadAverage, logger, median, runner } from "./bench-util.mjs";

const root = path.resolve(path.dirname(fileURLToPath(import.meta.url)), "..");
const core = path.join(root, "wasm-core");
const distDir = path.join(root, "target", "bench-dist");
const outDir = path.join(root, "target", "bench-scenes");
const { has, flag } = cliArgs();
const RUNS = Math.max(1, Number(flag("--runs", "3")));
const FRAMES = Math.max(1, Number(flag("--frames", "3")));
const WARMUP = Math.max(0, Number(flag("--warmup", "3")));
const only = flag("--lessons", "");
const outDoc = path.resolve(root, flag("--out", "docs/performance-lessons.md"));
const GOAL_MS = 50;
const cli = path.join(core, "target", "release", "raytree");
const CHROMIUM = process.env.CHROMIUM_PATH ?? "/usr/bin/chromium";
const PORT = 4329;
const cores = os.cpus().length;
const resultsFile = path.join(outDir, "lessons.json");
const noBuild = has("--no-build");
const reportOnly = has("--report-only");

const log = logger("bench:lessons");
const run = runner(log);
const load = loadAverage;

const index = JSON.parse(readFileSync(path.join(root, "lessons", "index.json"), "utf8"));
const lessons = index.order
  .filter((id) => !only || only.split(",").includes(id))
  .map((id) => {
    const file = path.join(root, "lessons", id, "scene.json");
    const text = readFileSync(file, "utf8");
    const cam = JSON.parse(text).camera;
    return { id, file, text, width: cam.width, height: cam.height };
  });
if (lessons.length === 0) throw new Error(`--lessons ${only}: no such lesson in lessons/index.json`);

async function measure() {
  if (!noBuild) {
    buildBench(run, root, distDir);
  }
  if (!existsSync(path.join(distDir, "bench.html"))) throw new Error(`${distDir}/bench.html is missing: run without --no-build`);
  const samples = Object.fromEntries(lessons.map((l) => [l.id, { simd: [], plain: [], native: [] }]));
  const rounds = [];
  const { chromium } = await import("playwright-core");
  const server = spawn(process.execPath, [path.join(root, "e2e", "serve.mjs"), distDir, String(PORT)], {
    stdio: ["ignore", "pipe", "inherit"],
  });
  await new Promise((resolve) => server.stdout.once("data", resolve));
  const browser = await launchBenchBrowser(chromium, CHROMIUM, ["--no-sandbox", "--disable-gpu"], server);
  let userAgent = "";
  const benchUrl = `http://127.0.0.1:${PORT}/lab/bench.html`;
  try {
    const page = await browser.newPage();
    const errors = [];
    page.on("pageerror", (e) => errors.push(e.message));
    page.on("console", (m) => m.type() === "error" && errors.push(m.text()));
    await page.goto(benchUrl);
    await page.waitForFunction(() => window.rayTreeBench?.ready === true);
    userAgent = await page.evaluate(() => navigator.userAgent);
    for (let round = 1; round <= RUNS; round++) {
      const before = load();
      for (const l of lessons) {
        for (const simd of ["simd", "plain"]) {
          const r = await page.evaluate((req) => window.rayTreeBench.run(req), {
            sceneJson: l.text,
            workers: 2,
            runs: FRAMES,
            warmup: WARMUP,
            simd,
          });
          if (r.build !== simd) throw new Error(`asked for the ${simd} build, the workers ran ${r.build}`);
          const best = r.runs.reduce((a, x) => (x.ms < a.ms ? x : a));
          // The first frame on a freshly loaded page (what a student's click on a lesson link
          // gets); `firstMs` is fresh workers' in this page, which V8 has warmed.
          const fresh = simd === "simd" ? await freshPageFrame(browser, benchUrl, l.text, simd, (m) => errors.push(m)) : null;
          samples[l.id][simd].push({
            ms: best.ms,
            firstMs: r.warmup[0]?.ms,
            pageFirstMs: fresh?.ms,
            rays: best.rays,
            loadMs: r.loadMs,
          });
        }
        const nat = Array.from({ length: FRAMES }, () => {
          const out = execFileSync(cli, ["render", l.file, "-o", "/dev/null", "--threads", String(cores), "--stats"], {
            encoding: "utf8",
          });
          return JSON.parse(out.trim().split("\n").pop());
        });
        const fast = nat.reduce((a, x) => (x.seconds < a.seconds ? x : a));
        samples[l.id].native.push({ ms: fast.seconds * 1000, rays: fast.rays.total });
        const s = samples[l.id];
        log(`round ${round} ${l.id}: simd ${s.simd.at(-1).ms.toFixed(1)} ms, plain ${s.plain.at(-1).ms.toFixed(1)} ms, native ${s.native.at(-1).ms.toFixed(1)} ms`);
      }
      rounds.push({ round, before, after: load() });
    }
    if (errors.length) throw new Error(`the bench page reported errors:\n${errors.join("\n")}`);
  } finally {
    await browser.close();
    server.kill();
  }
  return {
    date: new Date().toISOString().slice(0, 16).replace("T", " "),
    cpu: os.cpus()[0]?.model ?? "",
    cores,
    runs: RUNS,
    frames: FRAMES,
    warmup: WARMUP,
    userAgent,
    rounds,
    lessons: lessons.map((l) => ({ id: l.id, width: l.width, height: l.height, ...samples[l.id] })),
  };
}

const results = reportOnly ? JSON.parse(readFileSync(resultsFile, "utf8")) : await measure();
if (!reportOnly) {
  mkdirSync(outDir, { recursive: true });
  writeFileSync(resultsFile, `${JSON.stringify(results, null, 1)}\n`);
}

// ------------------------------------------------------------------------------------------ report
const f1 = (x) => (x === undefined ? "—" : x.toFixed(1));
const med = (xs, k) => median(xs.map((x) => x[k]).filter((v) => Number.isFinite(v)));
const chrome = (results.userAgent ?? "").replace(/.*(Chrome\/[\d.]+).*/, "$1");
const L = [];
L.push("# Every lesson's full frame");
L.push("");
L.push(
  `Measured by \`npm run bench:lessons\` (scripts/bench-lessons.mjs) on ${results.date} UTC, on a machine with **${results.cores} cores** (${results.cpu}), median of ${results.runs} rounds. Chromium: ${chrome} headless (Debian's), web/bench.html with the app's own worker pool and tile plan, **2 workers**, the fastest of ${results.frames} frames after ${results.warmup} warm-up frames; "first frame, fresh page" is the SIMD build's first frame on a freshly loaded page (a new browser context: nothing compiled, optimised or cached; V8's baseline tier still running part of the code), and in brackets the first frame of fresh workers in the bench page that has rendered before, which V8 has warmed. Native: \`raytree render --threads ${results.cores}\`, fastest of ${results.frames}. Every lesson's own scene file at its own size and settings.`,
);
L.push("");
L.push(
  `Goal (issue 15, the felt goal): every lesson's full-resolution frame under **${GOAL_MS} ms** on 2 workers, so a dragged slider redraws the whole image, not only the coarse frame. The machine is a shared VM whose speed drifts by tens of percent from minute to minute (docs/performance-notes.md); the load average around each round is in \`target/bench-scenes/lessons.json\`.`,
);
L.push("");
L.push(`| lesson | size | rays per frame | SIMD 2 workers ms | first frame ms, fresh page (fresh workers) | plain 2 workers ms | native ${results.cores} threads ms | goal < ${GOAL_MS} ms (SIMD) |`);
L.push("|---|---|---:|---:|---:|---:|---:|---|");
let met = 0;
for (const l of results.lessons) {
  const simd = med(l.simd, "ms");
  const ok = simd < GOAL_MS;
  if (ok) met++;
  const rays = l.native[0]?.rays;
  L.push(
    `| ${l.id} | ${l.width}×${l.height} | ${rays === undefined ? "—" : `${(rays / 1e3).toFixed(0)}k`} | ${f1(simd)} | ${f1(med(l.simd, "pageFirstMs"))} (${f1(med(l.simd, "firstMs"))}) | ${f1(med(l.plain, "ms"))} | ${f1(med(l.native, "ms"))} | ${ok ? "**met**" : `${(simd / GOAL_MS).toFixed(1)}× the goal`} |`,
  );
}
L.push("");
L.push(`${met} of ${results.lessons.length} lessons meet the goal.`);
L.push("");
L.push(
  `Load average (1, 5, 15 min) before → after each round: ${results.rounds.map((r) => `round ${r.round}: ${r.before.join("/")} → ${r.after.join("/")}`).join("; ")}.`,
);
writeFileSync(outDoc, `${L.join("\n")}\n`);
log(`wrote ${path.relative(root, outDoc)}`);
