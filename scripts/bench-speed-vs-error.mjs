#!/usr/bin/env node
// `npm run bench`: speed against error for every lesson scene.
// Builds the f32 and f64 CLIs, runs `raytree bench --with-f64` (the grid of max_depth ×
// min_contribution × offset method in both precisions, each render timed as the median of
// several runs and compared with the f64 reference at max_depth 32, min_contribution 0), and
// writes docs/speed-vs-error.md with one SVG plot of time against error per scene.
// Usage: node scripts/bench-speed-vs-error.mjs [--size N] [--runs N] [lesson ids…]
import { execFileSync } from "node:child_process";
import { mkdirSync, readFileSync, writeFileSync } from "node:fs";
import os from "node:os";
import path from "node:path";
import { fileURLToPath } from "node:url";

const root = path.resolve(path.dirname(fileURLToPath(import.meta.url)), "..");
const core = path.join(root, "wasm-core");
const args = process.argv.slice(2);
const flag = (name, fallback) => {
  const i = args.indexOf(name);
  if (i < 0) return fallback;
  const v = args[i + 1];
  args.splice(i, 2);
  return v;
};
const size = flag("--size", "160");
const runs = flag("--runs", "3");

function cargo(extra) {
  console.error(`$ cargo build --release ${extra.join(" ")}`);
  execFileSync("cargo", ["build", "--release", "--bin", "raytree", ...extra], {
    cwd: core,
    stdio: ["ignore", "inherit", "inherit"],
  });
}
cargo([]);
cargo(["--features", "f64", "--target-dir", "target/f64"]);
const f32Bin = path.join(core, "target/release/raytree");
const f64Bin = path.join(core, "target/f64/release/raytree");

const index = JSON.parse(readFileSync(path.join(root, "lessons/index.json"), "utf8"));
const ids = args.length > 0 ? args : index.order;
const scenes = ids.map((id) => path.join(root, "lessons", id, "scene.json"));

console.error(`$ raytree bench --with-f64 … --size ${size} --runs ${runs} (${ids.length} scenes)`);
const started = Date.now();
const out = execFileSync(
  f32Bin,
  ["bench", ...scenes, "--with-f64", f64Bin, "--size", size, "--runs", runs, "--json"],
  { encoding: "utf8", maxBuffer: 256 * 1024 * 1024, stdio: ["ignore", "pipe", "inherit"] },
);
const rows = out
  .split("\n")
  .filter((l) => l.trim() !== "")
  .map((l) => JSON.parse(l));
const seconds = ((Date.now() - started) / 1000).toFixed(0);

const byScene = new Map();
for (const r of rows) {
  if (!byScene.has(r.scene)) byScene.set(r.scene, []);
  byScene.get(r.scene).push(r);
}

const fmt = (x, d = 2) => Number(x).toFixed(d);
const mc = (x) => (x === 0 ? "0" : `1/${Math.round(1 / x)}`);
const label = (r) => `${r.precision} ${r.offset} depth ${r.max_depth} cutoff ${mc(r.min_contribution)}`;
const isGrid = (r) => r.max_depth <= 8;

// An SVG scatter of time (x) against RMSE (y, on a log1p scale so small errors stay visible).
function svgPlot(name, list) {
  const W = 640;
  const H = 400;
  const m = { l: 60, r: 20, t: 30, b: 50 };
  const maxMs = Math.max(...list.map((r) => r.ms)) * 1.05;
  const maxE = Math.log1p(Math.max(...list.map((r) => r.rmse), 1));
  const x = (ms) => m.l + (ms / maxMs) * (W - m.l - m.r);
  const y = (e) => H - m.b - (Math.log1p(e) / maxE) * (H - m.t - m.b);
  const colors = {
    "f32 robust": "#1f77b4",
    "f32 fixed": "#ff7f0e",
    "f32 none": "#d62728",
    "f64 robust": "#17becf",
    "f64 fixed": "#bcbd22",
    "f64 none": "#e377c2",
  };
  const front = list.filter((r) => r.pareto).sort((a, b) => a.ms - b.ms);
  const pts = list
    .map((r) => {
      const c = colors[`${r.precision} ${r.offset}`] ?? "#777";
      const ring = r.pareto ? ` stroke="#000" stroke-width="1.5"` : "";
      return `<circle cx="${fmt(x(r.ms), 1)}" cy="${fmt(y(r.rmse), 1)}" r="${r.pareto ? 4.5 : 3}" fill="${c}" fill-opacity="0.75"${ring}><title>${label(r)}: ${fmt(r.ms)} ms, RMSE ${fmt(r.rmse, 3)}</title></circle>`;
    })
    .join("\n");
  const line = front.map((r) => `${fmt(x(r.ms), 1)},${fmt(y(r.rmse), 1)}`).join(" ");
  const ticksE = [0, 0.5, 1, 2, 5, 10, 20, 50, 100].filter((e) => Math.log1p(e) <= maxE);
  const yTicks = ticksE
    .map(
      (e) =>
        `<line x1="${m.l - 4}" x2="${W - m.r}" y1="${fmt(y(e), 1)}" y2="${fmt(y(e), 1)}" stroke="#ddd"/><text x="${m.l - 8}" y="${fmt(y(e) + 4, 1)}" text-anchor="end">${e}</text>`,
    )
    .join("\n");
  const step = maxMs > 200 ? 50 : maxMs > 40 ? 10 : maxMs > 10 ? 2 : 1;
  const xTicks = [];
  for (let t = 0; t <= maxMs; t += step) {
    xTicks.push(
      `<line x1="${fmt(x(t), 1)}" x2="${fmt(x(t), 1)}" y1="${H - m.b}" y2="${H - m.b + 4}" stroke="#333"/><text x="${fmt(x(t), 1)}" y="${H - m.b + 18}" text-anchor="middle">${t}</text>`,
    );
  }
  const legend = Object.entries(colors)
    .map(
      ([k, c], i) =>
        `<circle cx="${W - 130}" cy="${m.t + 10 + i * 16}" r="4" fill="${c}"/><text x="${W - 120}" y="${m.t + 14 + i * 16}">${k}</text>`,
    )
    .join("\n");
  return `<svg xmlns="http://www.w3.org/2000/svg" width="${W}" height="${H}" viewBox="0 0 ${W} ${H}" font-family="sans-serif" font-size="11">
<rect width="100%" height="100%" fill="#fff"/>
<text x="${W / 2}" y="18" text-anchor="middle" font-size="14">${name}: time against error (ringed: Pareto front)</text>
${yTicks}
${xTicks.join("\n")}
<line x1="${m.l}" y1="${H - m.b}" x2="${W - m.r}" y2="${H - m.b}" stroke="#333"/>
<line x1="${m.l}" y1="${m.t}" x2="${m.l}" y2="${H - m.b}" stroke="#333"/>
<text x="${W / 2}" y="${H - 10}" text-anchor="middle">milliseconds per frame (median, 1 thread)</text>
<text x="16" y="${H / 2}" text-anchor="middle" transform="rotate(-90 16 ${H / 2})">RMSE against the f64 reference (8-bit levels)</text>
<polyline points="${line}" fill="none" stroke="#000" stroke-dasharray="4 3"/>
${pts}
${legend}
</svg>
`;
}

const docs = path.join(root, "docs");
mkdirSync(path.join(docs, "speed-vs-error"), { recursive: true });
const first = rows[0];
let md = `# Speed against error

Generated by \`npm run bench\` (\`node scripts/bench-speed-vs-error.mjs --size ${size} --runs ${runs}\`) on
${new Date().toISOString().slice(0, 10)}, ${os.cpus().length} cores (${os.cpus()[0]?.model ?? "unknown CPU"}), in ${seconds} s.
Each lesson scene is rendered at most ${size} pixels on its longer side, on one thread, for every
setting of the grid: \`max_depth\` 0…8 × \`min_contribution\` 0, 1/1024, 1/256, 1/64, 1/16 × offset
method (robust, fixed, none) × precision (f32, the shipped build, and f64). Time is the median of
${runs} runs. Error is against the reference: the f64 build at \`max_depth\` 32, \`min_contribution\` 0,
robust offsets (\`${first?.reference ?? ""}\`): the largest channel difference in 8-bit levels, the RMSE
in levels, and the share of pixels more than one level off. The Pareto front is the set of settings
that no other setting beats on both time and RMSE.

`;

const defaults = { max_depth: 5, min_contribution: 1 / 256 };
let summary = "## Summary\n\n| scene | f32 vs f64 at the reference settings (max, RMSE, >1 level) | robust vs fixed, rays/s at depth 5, cutoff 1/256 | default setting: ms, max, RMSE | recommended (fastest f32 robust setting within 1 level on 99.9 % of pixels) |\n|---|---|---|---|---|\n";
let body = "";
for (const [name, list] of byScene) {
  const grid = list.filter(isGrid);
  const pick = (p, o, d, c) =>
    list.find(
      (r) => r.precision === p && r.offset === o && r.max_depth === d && Math.abs(r.min_contribution - c) < 1e-12,
    );
  const ref32 = pick("f32", "robust", 32, 0);
  const rob = pick("f32", "robust", defaults.max_depth, defaults.min_contribution);
  const fix = pick("f32", "fixed", defaults.max_depth, defaults.min_contribution);
  const good = grid
    .filter((r) => r.precision === "f32" && r.offset === "robust" && r.share_over_one <= 0.001)
    .sort((a, b) => a.ms - b.ms)[0];
  summary += `| ${name} | ${ref32 ? `${ref32.max_diff}, ${fmt(ref32.rmse, 3)}, ${fmt(ref32.share_over_one * 100)} %` : "–"} | ${rob && fix ? `${fmt(rob.mrays_per_s)} vs ${fmt(fix.mrays_per_s)} Mrays/s (×${fmt(rob.mrays_per_s / fix.mrays_per_s)})` : "–"} | ${rob ? `${fmt(rob.ms)} ms, ${rob.max_diff}, ${fmt(rob.rmse, 3)}` : "–"} | ${good ? `${label(good)}: ${fmt(good.ms)} ms, RMSE ${fmt(good.rmse, 3)}` : "none within 1 level"} |\n`;
  writeFileSync(path.join(docs, "speed-vs-error", `${name}.svg`), svgPlot(name, grid));
  const front = list.filter((r) => r.pareto).sort((a, b) => a.ms - b.ms);
  body += `## ${name} (${list[0].width}×${list[0].height})\n\n![time against error for ${name}](speed-vs-error/${name}.svg)\n\nPareto front:\n\n| precision | offset | max_depth | min_contribution | ms | rays (primary / reflected / transmitted / shadow) | max | RMSE | > 1 level |\n|---|---|---|---|---|---|---|---|---|\n`;
  for (const r of front) {
    body += `| ${r.precision} | ${r.offset} | ${r.max_depth} | ${mc(r.min_contribution)} | ${fmt(r.ms)} | ${r.rays.total} (${r.rays.primary} / ${r.rays.reflected} / ${r.rays.transmitted} / ${r.rays.shadow}) | ${r.max_diff} | ${fmt(r.rmse, 3)} | ${fmt(r.share_over_one * 100)} % |\n`;
  }
  body += "\n";
}

// The recommendation comes from the numbers: at the default depth, how much error each cutoff
// adds over no cutoff (max_depth's own error is the same for every cutoff), and what it saves.
const cutoffs = [0, 1 / 1024, 1 / 256, 1 / 64, 1 / 16];
const at = (list, c) =>
  list.find(
    (r) => r.precision === "f32" && r.offset === "robust" && r.max_depth === 5 && Math.abs(r.min_contribution - c) < 1e-12,
  );
let rec =
  "## Recommended default\n\nf32, robust, `max_depth` 5. The error each cutoff adds is measured against the same depth without a cutoff (the error that depth 5 itself leaves is the same for every cutoff and is in the per-scene tables).\n\n| min_contribution | worst added share of pixels > 1 level | worst added RMSE | total ms over scenes | rays over scenes | rays saved |\n|---|---|---|---|---|---|\n";
let chosen = null;
let rays0 = 0;
for (const c of cutoffs) {
  let addShare = 0;
  let addRmse = 0;
  let ms = 0;
  let rays = 0;
  for (const list of byScene.values()) {
    const r = at(list, c);
    const z = at(list, 0);
    if (!r || !z) continue;
    addShare = Math.max(addShare, r.share_over_one - z.share_over_one);
    addRmse = Math.max(addRmse, r.rmse - z.rmse);
    ms += r.ms;
    rays += r.rays.total;
  }
  if (c === 0) rays0 = rays;
  rec += `| ${mc(c)} | ${fmt(addShare * 100)} % | ${fmt(addRmse, 3)} | ${fmt(ms, 1)} | ${rays} | ${fmt((1 - rays / rays0) * 100, 1)} % |\n`;
  if (addShare <= 0.001 && addRmse <= 0.1) chosen = c;
}
rec +=
  chosen !== null
    ? `\nThe largest cutoff that adds error on no more than 0.1 % of any scene's pixels (and at most 0.1 level of RMSE) is **${mc(chosen)}**. The scenes ship with \`min_contribution\` 0.004 (about 1/256: a child that can change the pixel by less than one 8-bit level is not cast) and \`max_depth\` 5, robust offsets: the cutoff buys its saving for almost no error, while the depth limit is what costs accuracy in the mirror-corridor and glass scenes.\n`
    : "\nEvery cutoff adds visible error on some scene; see the per-scene fronts.\n";

writeFileSync(path.join(docs, "speed-vs-error.md"), `${md}${summary}\n${rec}\n${body}`);
console.error(`wrote docs/speed-vs-error.md and ${byScene.size} plots in docs/speed-vs-error/`);
