#!/usr/bin/env node
// `npm run bench:embree` (and the Embree part of `npm run bench:perf`): this tracer's closest-hit
// search against Intel Embree 3 on the same rays, one thread each, side by side.
//  1. installs Debian's libembree-dev with apt-get when its header is missing (this benchmark's
//     own set-up; `npm test` never needs it) and builds bench/embree-bench.c with the system cc;
//  2. writes mesh-only scenes into target/bench-embree/ (the bunny, the 100k-triangle torus and
//     the icosphere of `raytree generate`, every non-mesh object removed and the camera framed on
//     the mesh) at --size² pixels (default 1024);
//  3. for each scene, --pairs times (default 5) in alternation, both pinned to one core with
//     taskset: `raytree export-rays --bounce` (writes the rays and this tracer's hits, and times
//     its single-ray closest-hit over them, and its packet path on 2×2 pixel blocks / 4
//     consecutive bounce rays, after checking that it gives every ray the single path's hit)
//     then `embree-bench` on that file (rtcIntersect1,
//     rtcIntersect4 on 2×2 pixel blocks, rtcIntersect16 on 4×4 blocks; it checks that Embree's
//     hit is this tracer's on every ray);
//  4. prints the medians and their ratios and writes docs/performance-embree.md.
// Usage: node scripts/bench-embree.mjs [--size N] [--pairs N] [--rounds N] [--scenes a,b] [--no-build] [--out FILE]
import { execFileSync, spawnSync } from "node:child_process";
import { existsSync, mkdirSync, readFileSync, writeFileSync } from "node:fs";
import os from "node:os";
import path from "node:path";
import { fileURLToPath } from "node:url";
import { bunnyScene } from "./bunny-scene.mjs";

const root = path.resolve(path.dirname(fileURLToPath(import.meta.url)), "..");
const dir = path.join(root, "target", "bench-embree");
const args = process.argv.slice(2);
const flag = (name, fallback) => {
  const i = args.indexOf(name);
  return i < 0 ? fallback : args[i + 1];
};
const SIZE = Number(flag("--size", "1024"));
const PAIRS = Math.max(1, Number(flag("--pairs", "5")));
const ROUNDS = Math.max(1, Number(flag("--rounds", "3")));
const only = flag("--scenes", "");
const outDoc = path.resolve(root, flag("--out", "docs/performance-embree.md"));
const noBuild = args.includes("--no-build");
const cli = path.join(root, "wasm-core", "target", "release", "raytree");

const run = (cmd, argv, opts = {}) => execFileSync(cmd, argv, { encoding: "utf8", maxBuffer: 1 << 26, ...opts });
const header = "/usr/include/embree3/rtcore.h";

// 1. Embree and the contender program.
if (!existsSync(header)) {
  console.log("[embree] installing Debian's libembree-dev (apt-get)…");
  const apt = ["apt-get", "install", "-y", "libembree-dev"];
  const [cmd, ...argv] = process.getuid?.() === 0 ? apt : ["sudo", ...apt];
  const env = { ...process.env, DEBIAN_FRONTEND: "noninteractive" };
  const r = spawnSync(cmd, argv, { stdio: "inherit", env });
  if (r.status !== 0 || !existsSync(header)) {
    console.error("[embree] libembree-dev could not be installed; the Embree comparison is skipped.");
    process.exit(3);
  }
}
mkdirSync(dir, { recursive: true });
const bin = path.join(dir, "embree-bench");
run("cc", ["-O2", "-Wall", "-o", bin, path.join(root, "bench", "embree-bench.c"), "-lembree3", "-lm"]);
if (!noBuild) run("cargo", ["build", "--release", "--bin", "raytree"], { cwd: path.join(root, "wasm-core"), stdio: "inherit" });

// 2. Mesh-only scenes, the camera framed on the mesh.
function meshOnly(scene, name) {
  scene.objects = scene.objects.filter((o) => o.type === "mesh");
  const lo = [Infinity, Infinity, Infinity];
  const hi = [-Infinity, -Infinity, -Infinity];
  for (const o of scene.objects)
    for (const p of o.positions)
      for (let i = 0; i < 3; i++) {
        lo[i] = Math.min(lo[i], p[i]);
        hi[i] = Math.max(hi[i], p[i]);
      }
  const c = lo.map((l, i) => (l + hi[i]) / 2);
  const r = Math.hypot(...hi.map((h, i) => (h - lo[i]) / 2));
  const fov = 45;
  // The bounding sphere just inside the view, seen from the front and a little above.
  const d = r / Math.sin(((fov / 2) * Math.PI) / 180);
  const dirv = [0, 0.35, 1];
  const n = Math.hypot(...dirv);
  scene.camera = {
    eye: c.map((x, i) => x + (d * dirv[i]) / n),
    target: c,
    up: [0, 1, 0],
    fov_y_deg: fov,
    width: SIZE,
    height: SIZE,
  };
  const used = new Set(scene.objects.map((o) => o.material));
  scene.materials = Object.fromEntries(Object.entries(scene.materials).filter(([k]) => used.has(k)));
  const file = path.join(dir, `${name}.json`);
  writeFileSync(file, JSON.stringify(scene));
  return file;
}
const generated = (kind, size) => {
  const file = path.join(dir, `${kind}-full.json`);
  run(cli, ["generate", kind, "--size", String(size), "-o", file]);
  return JSON.parse(readFileSync(file, "utf8"));
};
const scenes = [
  { id: "bunny", make: () => bunnyScene() },
  { id: "torus", make: () => generated("torus", 400) },
  { id: "icosphere", make: () => generated("icosphere", 6) },
].filter((s) => !only || only.split(",").includes(s.id));

// 3. Alternating pairs, pinned to one core.
const pin = spawnSync("taskset", ["-c", "0", "true"]).status === 0 ? ["taskset", "-c", "0"] : [];
const pinned = (cmd, argv) => (pin.length ? run(pin[0], [...pin.slice(1), cmd, ...argv]) : run(cmd, argv));
const median = (xs) => {
  const s = [...xs].sort((a, b) => a - b);
  return s.length % 2 ? s[(s.length - 1) / 2] : (s[s.length / 2 - 1] + s[s.length / 2]) / 2;
};
const loadavg = () => os.loadavg()[0].toFixed(1);

const results = [];
for (const s of scenes) {
  const file = meshOnly(s.make(), s.id);
  const rays = path.join(dir, `${s.id}.rays.bin`);
  const ours = { primary: [], bounce: [] };
  const oursPacket = { primary: [], bounce: [] };
  const emb = { primary: { single: [], packet4: [], packet16: [] }, bounce: { single: [], packet4: [] } };
  let last = null;
  let info = null;
  const loads = [loadavg()];
  for (let k = 0; k < PAIRS; k++) {
    const o = JSON.parse(pinned(cli, ["export-rays", file, "-o", rays, "--bounce", "--rounds", String(ROUNDS)]));
    const e = JSON.parse(pinned(bin, [rays, String(ROUNDS)]));
    info = o;
    last = e;
    for (const set of ["primary", "bounce"]) {
      ours[set].push(o[set].mrays_per_s);
      oursPacket[set].push(o[set].packet.mrays_per_s);
      for (const c of Object.keys(emb[set])) emb[set][c].push(e[set][c].mrays_per_s);
    }
    process.stdout.write(`[embree] ${s.id} pair ${k + 1}/${PAIRS}\r`);
  }
  loads.push(loadavg());
  const row = {
    id: s.id,
    triangles: info.triangles,
    size: SIZE,
    embree: last.embree,
    embree_build_ms: last.build_ms,
    loads,
    sets: {},
  };
  for (const set of ["primary", "bounce"]) {
    const r = {
      rays: info[set].rays,
      ours: median(ours[set]),
      oursPacket: median(oursPacket[set]),
      embree: {},
      agreement: {},
    };
    for (const c of Object.keys(emb[set])) {
      r.embree[c] = median(emb[set][c]);
      const g = last[set][c];
      r.agreement[c] = { same: g.same, edge: g.edge, grazing: g.grazing, differ: g.differ };
    }
    row.sets[set] = r;
  }
  results.push(row);
  console.log(
    `[embree] ${s.id} (${info.triangles} triangles, ${SIZE}²): ours ${row.sets.primary.ours.toFixed(2)} Mrays/s, ours packet ${row.sets.primary.oursPacket.toFixed(2)}; Embree rtcIntersect1 ${row.sets.primary.embree.single.toFixed(2)}, rtcIntersect4 ${row.sets.primary.embree.packet4.toFixed(2)}, rtcIntersect16 ${row.sets.primary.embree.packet16.toFixed(2)} → ours/Embree1 ${(row.sets.primary.ours / row.sets.primary.embree.single).toFixed(2)}, ours packet/Embree4 ${(row.sets.primary.oursPacket / row.sets.primary.embree.packet4).toFixed(2)}`,
  );
}
const differ = results.some((r) =>
  Object.values(r.sets).some((set) => Object.values(set.agreement).some((a) => a.differ > 0)),
);

// 4. The report.
const f2 = (x) => x.toFixed(2);
const L = [];
L.push("# Closest-hit speed against Intel Embree");
L.push("");
L.push(
  `Generated by \`npm run bench:embree\` (scripts/bench-embree.mjs) on ${new Date().toISOString().slice(0, 10)}, ${os.cpus()[0]?.model ?? "?"}, ${os.cpus().length} cores; load average ${results.map((r) => r.loads.join("→")).join(", ")} over the runs. Do not edit by hand.`,
);
L.push("");
L.push(
  "**What is compared.** The same rays through the same triangles, one thread each, both processes pinned to one core and run in alternation, " +
    `${PAIRS} pairs, median of each; every figure is the best of ${ROUNDS} timed passes over the rays. The rays are this tracer's own ` +
    "(`raytree export-rays`): the primary ray of every pixel, and one mirror bounce of every primary ray that hits (from the robust-offset origin), " +
    "in the tracer's single-precision, eye-centred coordinates. **Ours** is `Scene::closest_hit` (the BVH's closest-hit traversal and the " +
    "watertight triangle test, the hit finished with its error bound: what `get_color` calls), one ray at a time. **Ours packet** is `Scene::closest_hit4`: four rays (2×2 pixel blocks; 4 consecutive rays " +
    "for bounces) walk the BVH together, each node's four boxes tested against every ray of the packet that reached it, each ray with its " +
    "own nearest hit; a ray whose order of children differs from the packet's finishes alone, so every ray gets the single path's hit bit for " +
    "bit (`raytree export-rays` checks it on every ray before timing). " +
    "**Embree** is Embree's `rtcIntersect1` (one ray), `rtcIntersect4` (2×2 pixel blocks; 4 consecutive rays for bounces) and `rtcIntersect16` " +
    "(4×4 blocks), on a scene built with `RTC_SCENE_FLAG_ROBUST` (watertight, like ours) at the default build quality. Scenes: the mesh alone, " +
    "the camera framed on it.",
);
L.push("");
L.push(
  "**What a ratio means.** ours ÷ Embree in rays per second: 1 is Embree's speed, 0.5 half of it. Issue 15's goals: single-ray at least **0.8×** " +
    "`rtcIntersect1`; the packet path at least **0.5×** `rtcIntersect4` (primary rays).",
);
L.push("");
L.push(
  "| scene | triangles | rays | ours Mrays/s | ours packet | Embree 1 | Embree 4 | Embree 16 | ours ÷ Embree 1 | ours ÷ Embree 4 | ours packet ÷ rtcIntersect4 | hits: same / other triangle at equal t / grazing an edge / different |",
);
L.push("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|");
for (const r of results)
  for (const [set, v] of Object.entries(r.sets)) {
    const a = v.agreement.single;
    L.push(
      `| ${r.id} ${set === "primary" ? `primary ${r.size}²` : "one mirror bounce"} | ${r.triangles.toLocaleString("en-US")} | ${v.rays.toLocaleString("en-US")} | ${f2(v.ours)} | ${f2(v.oursPacket)} | ${f2(v.embree.single)} | ${f2(v.embree.packet4)} | ${v.embree.packet16 === undefined ? "—" : f2(v.embree.packet16)} | **${f2(v.ours / v.embree.single)}** | ${f2(v.ours / v.embree.packet4)} | **${f2(v.oursPacket / v.embree.packet4)}** | ${a.same.toLocaleString("en-US")} / ${a.edge} / ${a.grazing} / ${a.differ} |`,
    );
  }
L.push("");
L.push(
  "**Agreement.** For every ray, Embree's closest hit is compared with the tracer's: the same triangle; another triangle at the same t " +
    "(within 10⁻⁵ relative: a ray through a shared edge or vertex, where either triangle is the closest hit); a **grazing** ray, one that passes " +
    "within rounding of an edge of the triangle either found (the distance between the ray's line and the edge's, computed in double precision on " +
    "the f32 inputs, under 4 ulps of the vertices' distance from the ray's origin): at a silhouette edge the two triangles that share it face opposite ways along the ray, so the watertight test's f32 sign " +
    "decides between hitting both and missing both, and Embree and this tracer may round differently (checked in exact rational arithmetic on " +
    "the first such rays: on the bunny, Embree hit a triangle the ray exactly misses; on the bunny and the icosphere, this tracer missed a " +
    "triangle the ray exactly hits at 5·10⁻⁹ of its edge, and on the icosphere found the silhouette's next triangle 0.008 farther); or a " +
    `different hit, which the run reports as a failure. This run: ${differ ? "**some rays differ** (see the table)" : "no ray differs"}.`,
);
L.push("");
L.push(`Embree ${results[0]?.embree ?? "?"}; its build times (one thread): ${results.map((r) => `${r.id} ${Math.round(r.embree_build_ms)} ms`).join(", ")}.`);
writeFileSync(outDoc, `${L.join("\n")}\n`);
writeFileSync(path.join(dir, "results.json"), `${JSON.stringify(results, null, 2)}\n`);
console.log(`[embree] wrote ${path.relative(root, outDoc)}`);
if (differ) {
  console.error("[embree] Embree and the tracer disagree on some rays (see the report)");
  process.exit(1);
}
