#!/usr/bin/env node
// `npm run bench:aov`: what the per-pixel statistics cost (issue 14). For every lesson scene, the
// native CLI renders the image plainly (`raytree render --stats`, the NoRecorder render) and as a
// statistics render (`--aov-json`: the same pixels and rays with PixelStatsRecorder), on one thread
// so the machine's other jobs disturb it least. Each contender renders --frames times per round,
// interleaved, and counts its fastest (the `seconds` of --stats, the render alone: the JSON is
// written after it); the figure is the median over --runs rounds. Prints one line per scene and the
// ratio over all scenes (total statistics time / total plain time). The goal: at most ~1.5×.
// Then the same in wasm, both builds (plain and +simd128, web/src/wasm-pkg*/, as built by
// scripts/build-wasm.sh), in Node (V8, the engine of Chromium's workers): one Tracer per scene does
// what a worker does for a frame, tile by tile (64×64 tiles): `render_tile` for the plain image,
// `stats_tile` for the views' statistics render. The two alternate tile by tile (which goes first
// alternates too), so a busy machine slows both alike; a frame's time is the sum of its tiles'.
// Each round counts each one's fastest of --frames, the figure is the median over --runs rounds;
// the rays each cast are checked equal. `--no-native` / `--no-wasm` skip a part.
// Usage: node scripts/bench-aov.mjs [--runs N (3)] [--frames N (3)] [--size W,H (400,300)] [--json]
//                                   [--no-native] [--no-wasm]
import { execFileSync } from "node:child_process";
import { existsSync, mkdirSync, readdirSync, readFileSync } from "node:fs";
import os from "node:os";
import path from "node:path";
import { fileURLToPath, pathToFileURL } from "node:url";

const root = path.resolve(path.dirname(fileURLToPath(import.meta.url)), "..");
const cli = path.join(root, "wasm-core", "target", "release", "raytree");
const args = process.argv.slice(2);
const opt = (name, dflt) => {
  const i = args.indexOf(`--${name}`);
  return i >= 0 && args[i + 1] ? args[i + 1] : dflt;
};
const runs = Number(opt("runs", "3"));
const frames = Number(opt("frames", "3"));
const [width, height] = opt("size", "400,300").split(",");
const json = args.includes("--json");
const native = !args.includes("--no-native");
const wasm = !args.includes("--no-wasm");

if (native && !existsSync(cli)) {
  execFileSync(
    "cargo",
    ["build", "--release", "--manifest-path", path.join(root, "wasm-core", "Cargo.toml"), "--bin", "raytree"],
    { stdio: "inherit" },
  );
}
const out = path.join(root, "target", "bench-aov");
mkdirSync(out, { recursive: true });

/** The render time (s) of one `raytree render`, from its --stats line. */
function seconds(scene, extra) {
  const stdout = execFileSync(
    cli,
    [
      "render",
      scene,
      "-o",
      path.join(out, "out.png"),
      "--stats",
      "--threads",
      "1",
      "--width",
      width,
      "--height",
      height,
      ...extra,
    ],
    { encoding: "utf8", stdio: ["ignore", "pipe", "ignore"] },
  );
  return JSON.parse(stdout).seconds;
}

const median = (v) => {
  const s = [...v].sort((a, b) => a - b);
  return s[Math.floor(s.length / 2)];
};

const lessons = readdirSync(path.join(root, "lessons"), { withFileTypes: true })
  .filter((d) => d.isDirectory() && existsSync(path.join(root, "lessons", d.name, "scene.json")))
  .map((d) => d.name)
  .sort();
const rows = [];
let plainTotal = 0;
let statsTotal = 0;
for (const id of native ? lessons : []) {
  const scene = path.join(root, "lessons", id, "scene.json");
  const plain = [];
  const stats = [];
  for (let r = 0; r < runs; r++) {
    let p = Number.POSITIVE_INFINITY;
    let s = Number.POSITIVE_INFINITY;
    for (let f = 0; f < frames; f++) {
      p = Math.min(p, seconds(scene, []));
      s = Math.min(s, seconds(scene, ["--aov-json", path.join(out, "stats.json")]));
    }
    plain.push(p);
    stats.push(s);
  }
  const row = { scene: id, plain_ms: median(plain) * 1e3, stats_ms: median(stats) * 1e3 };
  row.ratio = row.stats_ms / row.plain_ms;
  plainTotal += row.plain_ms;
  statsTotal += row.stats_ms;
  rows.push(row);
  if (!json)
    console.log(
      `${id.padEnd(28)} plain ${row.plain_ms.toFixed(1).padStart(7)} ms   statistics ${row.stats_ms.toFixed(1).padStart(7)} ms   ×${row.ratio.toFixed(2)}`,
    );
}
const ratio = native ? statsTotal / plainTotal : null;
if (native && !json)
  console.log(
    `all ${rows.length} lessons at ${width}×${height}, 1 thread: statistics render / plain render = ×${ratio.toFixed(2)} (goal: at most ~1.5)`,
  );

// ------------------------------------------------------------------------------------------ wasm
const TILE = 64;

/**
 * One frame of each, tile by tile as a worker renders them, the plain tile and the statistics tile
 * of the same 64×64 block one after the other (in alternating order): each one's ms (the sum of its
 * tiles') and rays cast.
 */
function framePair(tracer, w, h) {
  const t = { plain: 0, stats: 0, plainRays: 0, statsRays: 0 };
  let n = 0;
  const plain = (x, y, tw, th) => {
    const s = performance.now();
    tracer.render_tile(x, y, tw, th);
    t.plain += performance.now() - s;
    for (const c of tracer.last_counts()) t.plainRays += c;
  };
  const stats = (x, y, tw, th) => {
    const s = performance.now();
    tracer.stats_tile(x, y, tw, th);
    t.stats += performance.now() - s;
    for (const c of tracer.last_counts()) t.statsRays += c;
  };
  for (let y = 0; y < h; y += TILE)
    for (let x = 0; x < w; x += TILE) {
      const args = [x, y, Math.min(TILE, w - x), Math.min(TILE, h - y)];
      if (n++ % 2 === 0) {
        plain(...args);
        stats(...args);
      } else {
        stats(...args);
        plain(...args);
      }
    }
  return t;
}

const wasmResults = [];
for (const build of wasm ? ["wasm-pkg", "wasm-pkg-simd"] : []) {
  const dir = path.join(root, "web", "src", build);
  const bin = path.join(dir, "raytree_wasm_bg.wasm");
  if (!existsSync(bin)) {
    console.log(`${build}: not built (bash scripts/build-wasm.sh); skipped`);
    continue;
  }
  const api = await import(pathToFileURL(path.join(dir, "raytree_wasm.js")).href);
  await api.default({ module_or_path: readFileSync(bin) });
  const label = build === "wasm-pkg" ? "wasm" : "wasm simd128";
  const wrows = [];
  let wPlain = 0;
  let wStats = 0;
  for (const id of lessons) {
    const tracer = new api.Tracer(readFileSync(path.join(root, "lessons", id, "scene.json"), "utf8"));
    const cam = JSON.parse(tracer.scene_info()).scene_camera;
    tracer.set_camera(JSON.stringify({ ...cam, width: Number(width), height: Number(height) }));
    const w = tracer.width();
    const h = tracer.height();
    // One untimed frame of each first: V8 compiles the module's hot functions on first use.
    framePair(tracer, w, h);
    const plain = [];
    const stats = [];
    for (let r = 0; r < runs; r++) {
      let p = Number.POSITIVE_INFINITY;
      let s = Number.POSITIVE_INFINITY;
      for (let f = 0; f < frames; f++) {
        const f = framePair(tracer, w, h);
        if (f.plainRays !== f.statsRays)
          throw new Error(`${label} ${id}: ${f.plainRays} rays plain, ${f.statsRays} in the statistics render`);
        p = Math.min(p, f.plain);
        s = Math.min(s, f.stats);
      }
      plain.push(p);
      stats.push(s);
    }
    tracer.free();
    const row = { scene: id, plain_ms: median(plain), stats_ms: median(stats) };
    row.ratio = row.stats_ms / row.plain_ms;
    wPlain += row.plain_ms;
    wStats += row.stats_ms;
    wrows.push(row);
    if (!json)
      console.log(
        `${label.padEnd(13)} ${id.padEnd(28)} plain ${row.plain_ms.toFixed(1).padStart(7)} ms   statistics ${row.stats_ms.toFixed(1).padStart(7)} ms   ×${row.ratio.toFixed(2)}`,
      );
  }
  const wr = wStats / wPlain;
  wasmResults.push({ build: label, rows: wrows, ratio: wr });
  if (!json)
    console.log(
      `${label}: all ${wrows.length} lessons at ${width}×${height}, ${TILE}×${TILE} tiles, one tracer (Node ${process.versions.node}, V8 ${process.versions.v8}; load average ${os.loadavg()[0].toFixed(2)} on ${os.cpus().length} cores): stats_tile / render_tile = ×${wr.toFixed(2)} (goal: at most ~1.5)`,
    );
}
if (json) console.log(JSON.stringify({ width, height, runs, frames, rows, ratio, wasm: wasmResults }));
