#!/usr/bin/env node
// `npm run bench:cpu`: the wasm builds against the native CLI on one thread, by CPU time, in Node.
// A quick, less load-sensitive companion of `npm run bench:perf` (which times the real app in
// Chromium against POV-Ray): every frame is rendered in 64×64 tiles as the app's workers do, the
// contenders take turns frame by frame, and each reports the fastest of --frames frames (CPU time
// of this process for wasm, the CLI's own render time for native). With --base DIR (another
// checkout with its CLI and wasm built, e.g. `git worktree add /tmp/base HEAD~3`) the same is
// measured for that checkout, side by side, with the speed-up of this one over it.
// Node's V8 is older than Chromium's, so the wasm figures are indicative, not the app's.
// Usage: node scripts/bench-cpu.mjs [--scenes a,b] [--frames N] [--base DIR]
// Scenes are read from target/bench-scenes/ (written by `npm run bench:perf`).
import { execFileSync } from "node:child_process";
import { existsSync, readFileSync } from "node:fs";
import path from "node:path";
import { fileURLToPath, pathToFileURL } from "node:url";

const root = path.resolve(path.dirname(fileURLToPath(import.meta.url)), "..");
const args = process.argv.slice(2);
const flag = (name, fallback) => {
  const i = args.indexOf(name);
  return i < 0 ? fallback : args[i + 1];
};
const scenes = flag("--scenes", "classroom,spheres,bunny,torus").split(",");
const FRAMES = Math.max(1, Number(flag("--frames", "5")));
const baseDir = flag("--base", "");
const checkouts = [{ name: "this", dir: root }, ...(baseDir ? [{ name: "base", dir: path.resolve(baseDir) }] : [])];
const builds = ["wasm-pkg", "wasm-pkg-simd"];

for (const c of checkouts) {
  c.cli = path.join(c.dir, "wasm-core", "target", "release", "raytree");
  if (!existsSync(c.cli)) throw new Error(`${c.cli} is missing: build the CLI there first`);
  c.mods = {};
  for (const b of builds) {
    const dir = path.join(c.dir, "web", "src", b);
    const mod = await import(pathToFileURL(path.join(dir, "raytree_wasm.js")).href);
    mod.initSync({ module: readFileSync(path.join(dir, "raytree_wasm_bg.wasm")) });
    c.mods[b] = mod;
  }
}

const frame = (t) => {
  const w = t.width();
  const h = t.height();
  for (let y = 0; y < h; y += 64) for (let x = 0; x < w; x += 64) t.render_tile(x, y, Math.min(64, w - x), Math.min(64, h - y));
};
const cpuSeconds = (f) => {
  const c0 = process.cpuUsage();
  f();
  const c = process.cpuUsage(c0);
  return (c.user + c.system) / 1e6;
};
const nativeSeconds = (cli, file) => {
  const out = execFileSync(cli, ["render", file, "-o", "/dev/null", "--threads", "1", "--stats"], { encoding: "utf8" });
  return JSON.parse(out.trim().split("\n").pop()).seconds;
};

const fmt = (s) => `${(s * 1000).toFixed(0)} ms`;
console.log(`fastest of ${FRAMES} frames, 1 thread, ${new Date().toISOString().slice(0, 16)} UTC`);
for (const s of scenes) {
  const file = path.join(root, "target", "bench-scenes", `${s}.json`);
  if (!existsSync(file)) throw new Error(`${file} is missing: run npm run bench:perf once to write the scenes`);
  const json = readFileSync(file, "utf8");
  const best = {};
  const tracers = {};
  for (const c of checkouts) {
    best[`${c.name} native`] = Infinity;
    for (const b of builds) {
      const t = new c.mods[b].Tracer(json);
      // Two untimed frames: V8 optimises the hot wasm functions while they run.
      frame(t);
      frame(t);
      tracers[`${c.name} ${b}`] = t;
      best[`${c.name} ${b}`] = Infinity;
    }
  }
  for (let i = 0; i < FRAMES; i++) {
    for (const c of checkouts) {
      best[`${c.name} native`] = Math.min(best[`${c.name} native`], nativeSeconds(c.cli, file));
      for (const b of builds) {
        const k = `${c.name} ${b}`;
        best[k] = Math.min(best[k], cpuSeconds(() => frame(tracers[k])));
      }
    }
  }
  for (const t of Object.values(tracers)) t.free();
  const parts = [];
  for (const c of checkouts) {
    const n = best[`${c.name} native`];
    const w = builds.map((b) => `${b.replace("wasm-pkg", "wasm")} ${fmt(best[`${c.name} ${b}`])} (${Math.round((100 * n) / best[`${c.name} ${b}`])} % of native)`);
    parts.push(`${c.name}: native ${fmt(n)}, ${w.join(", ")}`);
  }
  if (baseDir) {
    const up = ["native", ...builds].map((k) => `${k.replace("wasm-pkg", "wasm")} ×${(best[`base ${k}`] / best[`this ${k}`]).toFixed(2)}`);
    parts.push(`speed-up over base: ${up.join(", ")}`);
  }
  console.log(`${s}: ${parts.join(" | ")}`);
}
