#!/usr/bin/env node
// `npm run bench:aov`: what the per-pixel statistics cost (issue 14). For every lesson scene, the
// native CLI renders the image plainly (`raytree render --stats`, the NoRecorder render) and as a
// statistics render (`--aov-json`: the same pixels and rays with PixelStatsRecorder), on one thread
// so the machine's other jobs disturb it least. Each contender renders --frames times per round,
// interleaved, and counts its fastest (the `seconds` of --stats, the render alone: the JSON is
// written after it); the figure is the median over --runs rounds. Prints one line per scene and the
// ratio over all scenes (total statistics time / total plain time). The goal: at most ~1.5×.
// Usage: node scripts/bench-aov.mjs [--runs N (3)] [--frames N (3)] [--size W,H (400,300)] [--json]
import { execFileSync } from "node:child_process";
import { existsSync, mkdirSync, readdirSync } from "node:fs";
import path from "node:path";
import { fileURLToPath } from "node:url";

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

if (!existsSync(cli)) {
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
for (const id of lessons) {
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
const ratio = statsTotal / plainTotal;
if (json) console.log(JSON.stringify({ width, height, runs, frames, rows, ratio }));
else
  console.log(
    `all ${rows.length} lessons at ${width}×${height}, 1 thread: statistics render / plain render = ×${ratio.toFixed(2)} (goal: at most ~1.5)`,
  );
