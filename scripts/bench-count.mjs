#!/usr/bin/env node
// `npm run bench:count`: instructions per frame, counted by valgrind's callgrind, for the native CLI
// and both wasm builds (plain and +simd128, run by Node's V8 with TurboFan only). A count does not
// depend on the machine's load, so on this shared 2-core VM it compares two versions of the code
// where a timing cannot (the speed itself is measured by `npm run bench:perf` / `bench:cpu`).
//
// - native: `raytree render SCENE --width S --height S --threads 1` minus the same at 1×1 (what
//   loading the scene and starting the process cost);
// - wasm: a Node child (this script with --child) loads the build, makes a `Tracer` and renders
//   the frame in 64×64 tiles as a worker does, F+1 times and once; the difference over F is one
//   frame. `--no-liftoff --no-wasm-tier-up --single-threaded`: V8 compiles the whole module with
//   TurboFan before it runs, on the main thread, so no tier-up or background compiler lands
//   inside the counted frames. The native counts repeat exactly; the wasm counts to within
//   ≈ 1–3 % run to run (V8's garbage collector and JIT heuristics still vary: one SIMD build's
//   classroom gave 131.4 and 135.4 M in two runs on 2026-12-18), so a wasm difference under
//   ≈ 3 % is not a finding.
// With --base DIR (another checkout with its CLI and wasm built, e.g. `git worktree add /tmp/base
// HEAD~1`, then `scripts/build-wasm.sh` and `cargo build --release --bin raytree` there) the same
// is counted there, side by side, with this checkout's ratio to it.
// Needs valgrind (Debian's `valgrind`: installed with apt-get when missing — this benchmark's own
// set-up, never `npm test`'s). Scenes are read from target/bench-scenes/ (written by
// `npm run bench:perf`) or given as paths. Counting is slow (valgrind runs code ≈ 50× slower, and
// each wasm count starts Node and compiles the module under it): ≈ 1.5 minutes per scene and
// checkout at 128² (the torus ≈ 5, its 5 MB of JSON parsed in every run).
// Usage: node scripts/bench-count.mjs [--scenes a,b|path.json] [--size S (128)] [--frames F (4)]
//                                     [--builds native,wasm,wasm-simd] [--base DIR] [--json]
import { execFileSync, spawnSync } from "node:child_process";
import { existsSync, mkdtempSync, readFileSync, rmSync, writeFileSync } from "node:fs";
import os from "node:os";
import path from "node:path";
import { fileURLToPath, pathToFileURL } from "node:url";

const self = fileURLToPath(import.meta.url);
const root = path.resolve(path.dirname(self), "..");
const args = process.argv.slice(2);

if (args[0] === "--child") {
  // node bench-count.mjs --child PKGDIR SCENE FRAMES: render FRAMES frames of SCENE and exit.
  const [, dir, scene, frames] = args;
  const mod = await import(pathToFileURL(path.join(dir, "raytree_wasm.js")).href);
  mod.initSync({ module: readFileSync(path.join(dir, "raytree_wasm_bg.wasm")) });
  const t = new mod.Tracer(readFileSync(scene, "utf8"));
  for (let f = 0; f < Number(frames); f++) {
    const [w, h] = [t.width(), t.height()];
    for (let y = 0; y < h; y += 64) for (let x = 0; x < w; x += 64) t.render_tile(x, y, Math.min(64, w - x), Math.min(64, h - y));
  }
  t.free();
  process.exit(0);
}

const flag = (name, fallback) => {
  const i = args.indexOf(name);
  return i < 0 ? fallback : args[i + 1];
};
const SIZE = Number(flag("--size", "128"));
const FRAMES = Math.max(1, Number(flag("--frames", "4")));
const builds = flag("--builds", "native,wasm,wasm-simd").split(",");
const baseDir = flag("--base", "");
const asJson = args.includes("--json");
const pkgOf = { wasm: "wasm-pkg", "wasm-simd": "wasm-pkg-simd" };
for (const b of builds) if (b !== "native" && !pkgOf[b]) throw new Error(`--builds: unknown build "${b}"`);
if (!Number.isInteger(SIZE) || SIZE < 1 || SIZE > 4096) throw new Error("--size: an integer from 1 to 4096");

if (spawnSync("valgrind", ["--version"]).status !== 0) {
  console.error("[count] valgrind is missing: installing Debian's valgrind (apt-get install -y valgrind)");
  const apt = ["apt-get", "install", "-y", "valgrind"];
  const [cmd, ...argv] = process.getuid?.() === 0 ? apt : ["sudo", ...apt];
  if (spawnSync(cmd, argv, { stdio: "inherit" }).status !== 0) throw new Error("could not install valgrind");
}

const checkouts = [{ name: "this", dir: root }, ...(baseDir ? [{ name: "base", dir: path.resolve(baseDir) }] : [])];
for (const c of checkouts) {
  c.cli = path.join(c.dir, "wasm-core", "target", "release", "raytree");
  if (builds.includes("native") && !existsSync(c.cli)) throw new Error(`${c.cli} is missing: build the CLI there first`);
  for (const b of builds.filter((b) => b !== "native")) {
    const js = path.join(c.dir, "web", "src", pkgOf[b], "raytree_wasm.js");
    if (!existsSync(js)) throw new Error(`${js} is missing: run scripts/build-wasm.sh there first`);
  }
}

/** Instructions callgrind counted for one command (all its threads). */
const count = (cmd, argv) => {
  const r = spawnSync("valgrind", ["--tool=callgrind", "--callgrind-out-file=/dev/null", cmd, ...argv], {
    encoding: "utf8",
    maxBuffer: 1 << 26,
  });
  const m = /refs:\s+([\d,]+)/.exec(r.stderr ?? "");
  if (r.status !== 0 || !m) throw new Error(`${cmd} ${argv.join(" ")} failed under valgrind:\n${(r.stderr ?? "").slice(-2000)}`);
  return Number(m[1].replaceAll(",", ""));
};

const sceneFile = (s) => (s.endsWith(".json") ? path.resolve(s) : path.join(root, "target", "bench-scenes", `${s}.json`));
const scenes = flag("--scenes", "classroom,spheres,bunny,torus").split(",");
const rays = (cli, file) => {
  const out = execFileSync(cli, ["render", file, "--width", `${SIZE}`, "--height", `${SIZE}`, "--threads", "1", "-o", "/dev/null", "--stats"], {
    encoding: "utf8",
  });
  return JSON.parse(out.trim().split("\n").pop()).rays.total;
};

const perFrame = (c, build, file) => {
  if (build === "native") {
    const at = (w) => count(c.cli, ["render", file, "--width", `${w}`, "--height", `${w}`, "--threads", "1", "-o", "/dev/null"]);
    return at(SIZE) - at(1);
  }
  const dir = path.join(c.dir, "web", "src", pkgOf[build]);
  const at = (frames) =>
    count(process.execPath, ["--no-liftoff", "--no-wasm-tier-up", "--single-threaded", self, "--child", dir, file, `${frames}`]);
  return (at(FRAMES + 1) - at(1)) / FRAMES;
};

const results = [];
const tmp = mkdtempSync(path.join(os.tmpdir(), "bench-count-"));
process.on("exit", () => rmSync(tmp, { recursive: true, force: true }));
const M = (n) => `${(n / 1e6).toFixed(1)} M`;
if (!asJson) console.log(`instructions per ${SIZE}×${SIZE} frame (callgrind), one thread, ${new Date().toISOString().slice(0, 16)} UTC`);
for (const s of scenes) {
  const file = sceneFile(s);
  if (!existsSync(file)) throw new Error(`${file} is missing: run npm run bench:perf once to write the scenes`);
  // The Tracer renders at the scene's own size: the child gets a copy at SIZE×SIZE.
  const sized = JSON.parse(readFileSync(file, "utf8"));
  sized.camera.width = SIZE;
  sized.camera.height = SIZE;
  const sizedFile = path.join(tmp, path.basename(file));
  writeFileSync(sizedFile, JSON.stringify(sized));
  const n = rays(checkouts[0].cli, file);
  const row = { scene: s, size: SIZE, rays: n, counts: {} };
  for (const c of checkouts) {
    for (const b of builds) row.counts[`${c.name} ${b}`] = perFrame(c, b, b === "native" ? file : sizedFile);
  }
  results.push(row);
  if (asJson) continue;
  const parts = builds.map((b) => {
    const a = row.counts[`this ${b}`];
    let t = `${b} ${M(a)} (${Math.round(a / n)}/ray)`;
    if (baseDir) {
      const z = row.counts[`base ${b}`];
      t += ` vs base ${M(z)}: ${a <= z ? "−" : "+"}${Math.abs((100 * (a - z)) / z).toFixed(1)} %`;
    }
    return t;
  });
  console.log(`${s} (${n} rays): ${parts.join(" | ")}`);
}
if (asJson) console.log(JSON.stringify(results, null, 2));
