#!/usr/bin/env node
// `node scripts/bench-optimizations.mjs`: the figures the optimizations lesson quotes
// (lessons/optimizations/lesson.md), reproduced.
//  1. Rays by kind for each row of the lesson's table (as given, max_depth 1, shadows off), from
//     `raytree render --stats`, checked against the table: these are exact, on any machine.
//  2. The frame time the page shows, in headless Chromium on the built site with 2 workers, for
//     each row: the first frame after the page opens, then --frames frames rendered again with
//     the same settings ("Time again") once the page is quiet; best and median of the wall-clock
//     time and of the workers' own tracing time, and the rays per second of the best frame.
//  3. Why single frames compared the wrong way round (shadows off slower than shadows on): the
//     student's procedure, a setting toggled back and forth and one frame read each time, replayed
//     --toggles times, right after the page opens and again once it is warm; the first frame and
//     the coarse preview are reported apart.
//  4. The native CLI's time for the same rows, best of --runs.
// Timings depend on the machine and on what else runs on it: the 1-minute load average is printed
// with each figure, and the script waits (at most --max-wait s) for it to drop below the number
// of cores before each timed part.
// Usage: node scripts/bench-optimizations.mjs [--frames N (7)] [--toggles N (3)] [--runs N (5)]
//                                            [--no-build] [--max-wait S (60)] [--json FILE]
//                                            [--js-flags "…" (V8 flags for Chromium, e.g. --no-liftoff:
//                                             the tracer compiled optimized before it runs, no warm-up)]
import { execFileSync, spawn } from "node:child_process";
import { mkdirSync, readFileSync, writeFileSync } from "node:fs";
import os from "node:os";
import path from "node:path";
import { fileURLToPath } from "node:url";
import { chromium } from "@playwright/test";
import { launchBenchBrowser } from "./bench-util.mjs";

const root = path.resolve(path.dirname(fileURLToPath(import.meta.url)), "..");
const args = process.argv.slice(2);
const has = (name) => args.includes(name);
const flag = (name, fallback) => {
  const i = args.indexOf(name);
  return i < 0 ? fallback : args[i + 1];
};
const FRAMES = Math.max(1, Number(flag("--frames", "7")));
const TOGGLES = Math.max(1, Number(flag("--toggles", "3")));
const RUNS = Math.max(1, Number(flag("--runs", "5")));
const MAX_WAIT = Number(flag("--max-wait", "60"));
const jsonOut = flag("--json", "");
const jsFlags = flag("--js-flags", "");
// --only toggles: just part 3 (quick, for trying V8 flags); the ray counts are always checked.
const onlyToggles = flag("--only", "") === "toggles";
const distDir = path.join(root, "target", "bench-optimizations-dist");
const workDir = path.join(root, "target", "bench-optimizations");
const cli = path.join(root, "wasm-core", "target", "release", "raytree");
const CHROMIUM = process.env.CHROMIUM_PATH ?? "/usr/bin/chromium";
const PORT = 4331;
const cores = os.cpus().length;

const log = (...a) => console.error("[bench:optimizations]", ...a);
const load1 = () => Number(os.loadavg()[0].toFixed(2));
const median = (xs) => {
  const s = [...xs].sort((a, b) => a - b);
  const m = s.length >> 1;
  return s.length % 2 ? s[m] : (s[m - 1] + s[m]) / 2;
};
const ms = (x) => `${x.toFixed(0)} ms`;
async function quiet() {
  const t0 = Date.now();
  while (load1() >= cores && Date.now() - t0 < MAX_WAIT * 1000) {
    log(`load ${load1()} ≥ ${cores} cores: waiting for the machine to quieten`);
    await new Promise((r) => setTimeout(r, 5000));
  }
}

// The lesson's table rows: the URL of each setting in the page, and the CLI's flags and scene.
const lessonScene = path.join(root, "lessons", "optimizations", "scene.json");
mkdirSync(workDir, { recursive: true });
const noShadows = path.join(workDir, "scene-no-shadows.json");
{
  const s = JSON.parse(readFileSync(lessonScene, "utf8"));
  s.render = { ...(s.render ?? {}), terms: { ...(s.render?.terms ?? {}), shadows: false } };
  writeFileSync(noShadows, `${JSON.stringify(s, null, 2)}\n`);
}
const rows = [
  { id: "as-given", label: "as given (`max_depth` 5)", query: "", scene: lessonScene, flags: [] },
  { id: "max-depth-1", label: "`max_depth` 1", query: "&max_depth=1", scene: lessonScene, flags: ["--max-depth", "1"] },
  { id: "shadows-off", label: "`shadows` off", query: "&shadows=off", scene: noShadows, flags: [] },
];

// ------------------------------------------------------------------------------------------ build
if (!has("--no-build")) {
  execFileSync("cargo", ["build", "--release", "--bin", "raytree"], {
    cwd: path.join(root, "wasm-core"),
    stdio: ["ignore", "inherit", "inherit"],
  });
  execFileSync("npx", ["vite", "build", "--outDir", distDir, "--emptyOutDir"], {
    cwd: root,
    stdio: ["ignore", "inherit", "inherit"],
  });
}

// ------------------------------------------------------------------------------------------ 1, 4: the CLI
const cliStats = (row) =>
  JSON.parse(
    execFileSync(cli, ["render", row.scene, "-o", path.join(workDir, `${row.id}.png`), "--stats", ...row.flags], {
      encoding: "utf8",
    })
      .trim()
      .split("\n")
      .pop(),
  );

// The lesson's table, read back: the rows' counts as the lesson prints them.
const lessonMd = readFileSync(path.join(root, "lessons", "optimizations", "lesson.md"), "utf8");
const tableCounts = (label) => {
  const line = lessonMd.split("\n").find((l) => l.startsWith(`| ${label}`));
  if (!line) return null;
  const cells = line.split("|").slice(2, 7).map((c) => Number(c.replace(/\s/g, "")));
  return cells.every((x) => Number.isFinite(x)) ? cells : null;
};

const results = { machine: { cores, cpu: os.cpus()[0]?.model ?? "", chromium: CHROMIUM }, rows: [] };
let mismatch = false;
for (const row of rows) {
  const s = cliStats(row);
  const counts = [s.rays.primary, s.rays.reflected, s.rays.transmitted, s.rays.shadow, s.rays.total];
  const inLesson = tableCounts(row.label);
  const ok = inLesson !== null && inLesson.every((x, i) => x === counts[i]);
  if (!ok) mismatch = true;
  results.rows.push({ id: row.id, label: row.label, counts, lessonTable: inLesson, tableAgrees: ok });
}
await quiet();
for (const [i, row] of rows.entries()) {
  if (onlyToggles) break;
  const secs = [];
  for (let k = 0; k < RUNS; k++) secs.push(cliStats(row).seconds * 1000);
  results.rows[i].native = { bestMs: Math.min(...secs), medianMs: median(secs), load: load1() };
}

// ------------------------------------------------------------------------------------------ 2, 3: the page
const server = spawn(process.execPath, [path.join(root, "e2e", "serve.mjs"), distDir, String(PORT)], {
  stdio: ["ignore", "ignore", "inherit"],
});
await new Promise((r) => setTimeout(r, 800));
const base = `http://127.0.0.1:${PORT}/lab/?lesson=optimizations&workers=2`;
const browser = await launchBenchBrowser(
  chromium,
  CHROMIUM,
  [
    "--no-sandbox",
    "--disable-gpu",
    "--disable-background-networking",
    "--no-first-run",
    ...(jsFlags ? [`--js-flags=${jsFlags}`] : []),
  ],
  server,
);

/** The page's figures of its last full frame. */
const frame = (page) =>
  page.evaluate(() => {
    const s = document.querySelector("[data-testid=render-stats]");
    const c = document.querySelector("[data-testid=image]");
    return {
      wall: Number(s?.dataset.ms),
      trace: Number(s?.dataset.traceMs),
      rays: Number(s?.dataset.rays),
      counts: (s?.dataset.counts ?? "").split(",").map(Number),
      warmup: s?.dataset.warmup === "true",
      coarse: c?.dataset.coarse ?? "",
      coarseMs: Number(s?.dataset.coarseMs ?? Number.NaN),
    };
  });
const mainDone = (page) =>
  page.waitForFunction(() => document.querySelector("[data-testid=image]")?.dataset.renderState === "done", null, {
    timeout: 120_000,
  });
const allDone = async (page) => {
  await mainDone(page);
  await page.waitForFunction(
    () => document.getElementById("inspect-stack")?.dataset.renderState === "done",
    null,
    { timeout: 120_000 },
  );
};
/** Renders the same frame again and waits for it (the inspection view stays as it is). */
async function again(page) {
  const before = await page.evaluate(() => document.querySelector("[data-testid=render-stats]")?.dataset.frames ?? "0");
  await page.getByTestId("time-again").click();
  await page.waitForFunction(
    (b) => {
      const s = document.querySelector("[data-testid=render-stats]");
      const c = document.querySelector("[data-testid=image]");
      return c?.dataset.renderState === "done" && (s?.dataset.frames ?? "0") !== b;
    },
    before,
    { timeout: 120_000 },
  );
}

try {
  for (const [i, row] of rows.entries()) {
    if (onlyToggles) break;
    await quiet();
    const page = await browser.newPage({ viewport: { width: 1440, height: 1000 } });
    await page.goto(base + row.query);
    await allDone(page);
    const first = await frame(page);
    const warm = [];
    for (let k = 0; k < FRAMES; k++) {
      await page.waitForTimeout(200);
      await again(page);
      warm.push(await frame(page));
    }
    await page.close();
    const best = warm.reduce((a, b) => (b.wall < a.wall ? b : a));
    results.rows[i].page = {
      countsAgree: first.counts.join() === results.rows[i].counts.slice(0, 4).join(),
      first: { wallMs: first.wall, traceMs: first.trace, coarse: first.coarse, coarseMs: first.coarseMs },
      warm: {
        frames: warm.length,
        bestWallMs: best.wall,
        medianWallMs: median(warm.map((f) => f.wall)),
        bestTraceMs: Math.min(...warm.map((f) => f.trace)),
        medianTraceMs: median(warm.map((f) => f.trace)),
        mraysPerS: best.rays / best.wall / 1000,
      },
      load: load1(),
    };
  }

  // The student's procedure: shadows toggled off and on, one frame read each time, TOGGLES times,
  // first right after the page opens, then once it has rendered a few frames (warm).
  const toggled = {};
  for (const phase of ["cold", "warm"]) {
    await quiet();
    const page = await browser.newPage({ viewport: { width: 1440, height: 1000 } });
    await page.goto(base);
    await allDone(page);
    if (phase === "warm") for (let k = 0; k < 4; k++) await again(page);
    const seen = { off: [], on: [] };
    for (let k = 0; k < 2 * TOGGLES; k++) {
      await page.getByTestId("term-shadows").click();
      // read as soon as the image is done, as a student reads the figure
      await mainDone(page);
      const f = await frame(page);
      seen[k % 2 === 0 ? "off" : "on"].push({ wallMs: f.wall, traceMs: f.trace, coarse: f.coarse, coarseMs: f.coarseMs });
      await page.waitForTimeout(150);
    }
    await page.close();
    toggled[phase] = seen;
  }
  results.toggled = toggled;
} finally {
  await browser.close();
  server.kill();
}

// ------------------------------------------------------------------------------------------ report
const out = [];
out.push(`Optimizations lesson, ${cores} cores (${results.machine.cpu}), load ${load1()}`);
out.push("");
out.push("rays by kind (raytree render --stats), against the lesson's table:");
for (const r of results.rows)
  out.push(`  ${r.label.padEnd(28)} ${r.counts.map((c) => String(c).padStart(8)).join(" ")}  ${r.tableAgrees ? "= the lesson's table" : `≠ the lesson's table ${JSON.stringify(r.lessonTable)}`}${r.page?.countsAgree === false ? "  (the page counted other numbers)" : ""}`);
out.push("");
out.push(`frame times in the page (2 workers), first frame, then best / median of ${FRAMES} warm frames:`);
for (const r of results.rows) {
  const p = r.page;
  if (!p) continue;
  out.push(
    `  ${r.label.padEnd(28)} first ${ms(p.first.wallMs)} (tracing ${ms(p.first.traceMs)}${p.first.coarse === "done" ? `, after a ${ms(p.first.coarseMs)} preview` : ""}) · warm ${ms(p.warm.bestWallMs)} / ${ms(p.warm.medianWallMs)} on the clock, tracing ${ms(p.warm.bestTraceMs)} / ${ms(p.warm.medianTraceMs)} · ${p.warm.mraysPerS.toFixed(1)} M rays/s · load ${p.load}`,
  );
}
out.push("");
out.push("native CLI (every core), best / median of " + RUNS + ":");
for (const r of results.rows)
  if (r.native) out.push(`  ${r.label.padEnd(28)} ${ms(r.native.bestMs)} / ${ms(r.native.medianMs)}`);
out.push("");
out.push(
  `shadows toggled off/on, one frame read each time (${TOGGLES}× each), ms on the clock/of tracing [preview before it]:`,
);
for (const phase of ["cold", "warm"]) {
  const t = results.toggled[phase];
  const fmt = (xs) =>
    xs.map((f) => `${f.wallMs.toFixed(0)}/${f.traceMs.toFixed(0)}${f.coarse === "done" ? `[${f.coarseMs.toFixed(0)}]` : ""}`).join(", ");
  out.push(`  ${phase === "cold" ? "right after opening" : "after 4 warm frames "}  off: ${fmt(t.off)}   on: ${fmt(t.on)}`);
}
console.log(out.join("\n"));
if (jsonOut) writeFileSync(path.resolve(root, jsonOut), `${JSON.stringify(results, null, 2)}\n`);
if (mismatch) {
  console.error("the lesson's ray counts differ from the CLI's: update lessons/optimizations/lesson.md");
  process.exitCode = 1;
}
