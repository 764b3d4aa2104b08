#!/usr/bin/env node
// npm run lesson:check DIR [DIR …] — checks a folder of lessons (a lesson pack, or the repository's
// lessons/) from the command line, with the rules the page applies to a pack (web/src/teach/
// lessonCheck.ts, loaded through Vite's module runner so there is one copy of them) and the real
// core for everything about scenes and trees: the native CLI `raytree` (`validate` for every scene,
// `tree SCENE --pixel X,Y` with the lesson's settings for the pixel's tree). It checks:
//   - index.json: valid, an "order" of lesson folders that exist; folders it does not list;
//   - each lesson: the pack's size limits (web/src/teach/pack.ts PACK_LIMITS), scene.json valid
//     (the core's errors, by field and line), lesson.json's fields, the pixel inside the image, every
//     `expect` promise held by the pixel's tree, the question's answer agreeing with the tree where
//     `question.from_tree` says where it is, the answer of a question answered from a view
//     (`question.from_view`: an A/B figure) agreeing with the two images the CLI renders (A with
//     the lesson's settings, B with from_view.ab; compared by the app's own rule, views/abDiff.ts),
//     lesson.json "scenes" present and valid, and the lesson text's images and links (what the page
//     would not show: remote images, javascript: links).
// Every problem is one line naming the lesson folder, the file and the field. Exit status: 0 when
// there is no error (warnings allowed), 1 when there is one, 2 on a usage error.
// Options: --cli PATH (default wasm-core/target/release/raytree, or $RAYTREE), --quiet (errors and
// warnings only).
import { spawnSync } from "node:child_process";
import { existsSync, mkdtempSync, readdirSync, readFileSync, rmSync, statSync, writeFileSync } from "node:fs";
import { tmpdir } from "node:os";
import { basename, dirname, join, resolve } from "node:path";
import { fileURLToPath } from "node:url";
import { PNG } from "pngjs";

const repo = resolve(dirname(fileURLToPath(import.meta.url)), "..");

function usage(msg) {
  if (msg) console.error(`lesson:check: ${msg}`);
  console.error("usage: npm run lesson:check -- DIR [DIR …] [--cli PATH] [--quiet]");
  process.exit(2);
}

const args = process.argv.slice(2);
let cli = process.env.RAYTREE ?? join(repo, "wasm-core/target/release/raytree");
let quiet = false;
const dirs = [];
for (let i = 0; i < args.length; i++) {
  const a = args[i];
  if (a === "--cli") cli = args[++i] ?? usage("--cli needs a path");
  else if (a === "--quiet") quiet = true;
  else if (a === "-h" || a === "--help") usage();
  else if (a.startsWith("-")) usage(`unknown option ${a}`);
  else dirs.push(a);
}
if (dirs.length === 0) usage("name a folder of lessons (with an index.json) or one lesson folder");
if (!existsSync(cli))
  usage(
    `the core's CLI is not at ${cli}: build it with cargo build --release --manifest-path wasm-core/Cargo.toml --bin raytree (or pass --cli PATH)`,
  );

// the page's own rules, from the TypeScript sources (one copy of them)
const { runnerImport } = await import("vite");
const load = async (file) =>
  (await runnerImport(join(repo, file), { configFile: false, root: repo, logLevel: "error" })).module;
const { checkMeta, checkTree, checkViewAnswer, problemText } = await load("web/src/teach/lessonCheck.ts");
const { compareImages } = await load("web/src/views/abDiff.ts");
const { PACK_LIMITS, LESSON_FOLDER, imageSourcesOf } = await load("web/src/teach/pack.ts");
const { markdownParts, protectMath } = await load("web/src/teach/markdown.ts");
const { typeset } = await load("web/src/teach/typeset.ts");

let errors = 0;
let warnings = 0;
const say = (line, warning = false) => {
  if (warning) warnings++;
  else errors++;
  console.log(warning && !line.startsWith("warning: ") ? `warning: ${line}` : line);
};
const info = (line) => {
  if (!quiet) console.log(line);
};

/** The core's CLI; returns {ok, out, err}. */
function raytree(...a) {
  const r = spawnSync(cli, a, { encoding: "utf8", maxBuffer: 256 * 1024 * 1024 });
  return { ok: r.status === 0, out: r.stdout ?? "", err: (r.stderr ?? "").trim() };
}

/** The core's errors and warnings of a scene file, each prefixed with where it is. */
function validateScene(where, file) {
  const r = raytree("validate", file);
  const lines = r.err
    .split("\n")
    .map((l) => l.trim())
    .filter((l) => l && !/invalid scene:$/.test(l));
  let ok = r.ok;
  for (const l of lines) {
    if (l.startsWith("warning: ")) say(`warning: ${where}: ${l.slice(9)}`, true);
    else {
      say(`${where}: ${l.replace(/^raytree: /, "")}`);
      ok = false;
    }
  }
  if (!r.ok && lines.length === 0) say(`${where}: the core refused it (exit ${r.status})`);
  return ok;
}

function size(file, max, where, what) {
  const n = statSync(file).size;
  if (n > max) {
    say(`${where}: ${n} bytes is more than the pack limit for ${what} (${max} bytes): a page opening the pack refuses it`);
    return false;
  }
  return true;
}

/** The CLI flags for a lesson's settings (what the page applies when the lesson opens). */
function settingsFlags(where, settings) {
  const f = [];
  if (!settings || typeof settings !== "object") return f;
  if (typeof settings.max_depth === "number") f.push("--max-depth", String(settings.max_depth));
  if (typeof settings.min_contribution === "number") f.push("--min-contribution", String(settings.min_contribution));
  if (typeof settings.epsilon === "number") f.push("--epsilon", String(settings.epsilon));
  if (typeof settings.offset === "string") f.push("--offset", settings.offset);
  if (settings.terms && Object.values(settings.terms).some((v) => v === false))
    say(
      `${where}/lesson.json: settings.terms: the CLI traces with every term on, so the tree checks below ignore the switches`,
      true,
    );
  return f;
}

function checkLesson(dir, folder, label) {
  const where = label;
  const file = (f) => join(dir, f);
  if (!existsSync(file("scene.json"))) {
    say(`${where}/scene.json: missing (every lesson has one)`);
    return;
  }
  const before = errors;
  size(file("scene.json"), PACK_LIMITS.sceneBytes, `${where}/scene.json`, "a scene");
  const sceneOk = validateScene(`${where}/scene.json`, file("scene.json"));
  if (!existsSync(file("lesson.json"))) {
    say(`${where}/lesson.json: missing (a pack's lesson needs one: title, pixel, question, expect)`);
    return;
  }
  size(file("lesson.json"), PACK_LIMITS.metaBytes, `${where}/lesson.json`, "lesson.json");
  let meta;
  try {
    meta = JSON.parse(readFileSync(file("lesson.json"), "utf8"));
  } catch (e) {
    say(`${where}/lesson.json: not valid JSON: ${e.message}`);
    return;
  }
  const { checked, problems } = checkMeta(meta);
  for (const p of problems) say(problemText(where, p), !!p.warning);

  // the other scenes lesson.json names
  const scenes = meta && typeof meta.scenes === "object" && meta.scenes ? Object.keys(meta.scenes) : [];
  if (scenes.length > PACK_LIMITS.scenesPerLesson)
    say(`${where}/lesson.json: scenes: ${scenes.length} scenes; a pack loads at most ${PACK_LIMITS.scenesPerLesson}`);
  for (const s of scenes) {
    if (!existsSync(file(s))) say(`${where}/lesson.json: scenes.${s}: the file ${s} is not in the folder`);
    else {
      size(file(s), PACK_LIMITS.sceneBytes, `${where}/${s}`, "a scene");
      validateScene(`${where}/${s}`, file(s));
    }
  }
  for (const f of readdirSync(dir))
    if (/^scene-.+\.json$/.test(f) && !scenes.includes(f))
      say(`${where}/${f}: not named in lesson.json "scenes", so a lesson pack does not load it (the built-in lessons list it anyway)`, true);

  // the text: size, images (only the pack's own files are shown), links
  if (existsSync(file("lesson.md"))) {
    size(file("lesson.md"), PACK_LIMITS.textBytes, `${where}/lesson.md`, "a lesson text");
    const md = readFileSync(file("lesson.md"), "utf8");
    // parsed and typeset as the page does a pack's text, within the same deadline and limits (pack.ts)
    const t0 = performance.now();
    let parts = { html: "", math: [] };
    let typesetChars = 0;
    try {
      parts = markdownParts(md);
      if (parts.math.length <= PACK_LIMITS.formulasPerLesson)
        for (const m of parts.math) typesetChars += typeset(m).length;
    } catch (e) {
      say(`${where}/lesson.md: its Markdown could not be parsed: ${e.message}`);
    }
    const ms = performance.now() - t0;
    if (ms > PACK_LIMITS.markdownMs)
      say(`${where}/lesson.md: its Markdown took ${(ms / 1000).toFixed(1)} s to parse and typeset; the page withholds a lesson whose text takes over ${PACK_LIMITS.markdownMs / 1000} s`);
    if (parts.math.length > PACK_LIMITS.formulasPerLesson)
      say(`${where}/lesson.md: ${parts.math.length} formulas; a pack's lesson may have at most ${PACK_LIMITS.formulasPerLesson}`);
    const chars = parts.html.length + typesetChars;
    if (chars > PACK_LIMITS.htmlChars)
      say(`${where}/lesson.md: its HTML, with the formulas typeset, is ${chars} characters; a pack's lesson may have at most ${PACK_LIMITS.htmlChars}`);
    // a $ the page leaves as text: inline math may not start or end with a space ($x = $ is text)
    const left = protectMath(md).text.replace(/^(```|~~~)[\s\S]*?^\1/gm, "").replace(/`+[^`]*`+/g, "").replace(/\\\$/g, "");
    const stray = left.indexOf("$");
    if (stray >= 0) {
      const near = left.slice(Math.max(0, stray - 30), stray + 30).replace(/KATEXMATH[A-Z]*P\d+X/g, "…").replace(/\s+/g, " ").trim();
      say(`${where}/lesson.md: a $ is shown as text, near "${near}" — inline math may not start or end with a space ($x = $ is not a formula)`, true);
    }
    const srcs = imageSourcesOf(parts.html);
    if (srcs.length > PACK_LIMITS.imagesPerLesson)
      say(`${where}/lesson.md: ${srcs.length} images; a pack shows at most ${PACK_LIMITS.imagesPerLesson} per lesson`, true);
    for (const src of srcs) {
      if (/^[a-z][a-z0-9+.-]*:/i.test(src) || src.startsWith("//"))
        say(`${where}/lesson.md: the image ${src} is not a file of the pack: the page replaces it with a note`, true);
      else if (src.includes("?") || !existsSync(resolve(dir, src)))
        say(`${where}/lesson.md: the image ${src} is not in the pack`);
      else if (!resolve(dir, src).startsWith(resolve(dir, "..")))
        say(`${where}/lesson.md: the image ${src} is outside the pack`);
      else {
        size(resolve(dir, src), PACK_LIMITS.imageBytes, `${where}/lesson.md: ${src}`, "an image");
        const b = readFileSync(resolve(dir, src)).subarray(0, 16);
        const png = b[0] === 0x89 && b[1] === 0x50;
        const jpeg = b[0] === 0xff && b[1] === 0xd8;
        const gif = b[0] === 0x47 && b[1] === 0x49;
        const webp = b[0] === 0x52 && b[8] === 0x57;
        if (!(png || jpeg || gif || webp)) say(`${where}/lesson.md: ${src} is not a PNG, JPEG, GIF or WebP image`);
      }
    }
    for (const m of md.matchAll(/\]\(\s*<?((?:javascript|vbscript|data):[^)\s>]*)/gi))
      say(`${where}/lesson.md: the link ${m[1].slice(0, 60)} is removed by the page (only http(s), mailto and # links are kept)`, true);
    if (/<script\b|\son[a-z]+\s*=/i.test(md))
      say(`${where}/lesson.md: script and event handlers are removed by the page`, true);
  } else say(`${where}/lesson.md: absent (the lesson shows no text)`, true);

  // the pixel's tree, traced by the core with the lesson's settings
  if (!sceneOk || !checked.pixel) return;
  const flags = settingsFlags(where, meta.settings);
  const r = raytree("tree", file("scene.json"), "--pixel", checked.pixel.join(","), ...flags);
  if (!r.ok) {
    const msg = r.err.replace(/^raytree: /, "");
    say(`${where}/lesson.json: ${/--pixel/.test(msg) ? `pixel: ${msg.replace(/^--pixel: /, "")}` : `the tree of pixel ${checked.pixel.join(",")}: ${msg}`}`);
    return;
  }
  let tree;
  try {
    tree = JSON.parse(r.out);
  } catch (e) {
    say(`${where}: the CLI's tree is not JSON: ${e.message}`);
    return;
  }
  for (const p of checkTree(checked, tree)) say(problemText(where, p));
  if (checked.fromView) checkFromView(where, file("scene.json"), meta.settings, checked);
  if (errors === before) info(`ok: ${where} (pixel ${checked.pixel.join(",")}${checked.expect ? ", expect holds" : ""}${checked.fromTree ? ", answer agrees with the tree" : ""}${checked.fromView ? ", answer agrees with the A/B view" : ""})`);
}

/**
 * A question answered from a view: the CLI renders A (the lesson's settings) and B (the same with
 * from_view.ab; a term switch goes into a copy of the scene's render.terms, the CLI's only way to
 * switch a term), the app's rule compares them, and the answer must match the figure.
 */
function checkFromView(where, scenePath, settings, checked) {
  const ab = checked.fromView.ab;
  const tmp = mkdtempSync(join(tmpdir(), "lesson-check-"));
  try {
    const png = (name, scene, flags) => {
      const out = join(tmp, `${name}.png`);
      const r = raytree("render", scene, "-o", out, ...flags);
      if (!r.ok) {
        say(`${where}/lesson.json: question.from_view: the CLI could not render ${name}: ${r.err.replace(/^raytree: /, "")}`);
        return null;
      }
      return PNG.sync.read(readFileSync(out));
    };
    const a = png("A", scenePath, settingsFlags(where, settings));
    let sceneB = scenePath;
    let settingsB = { ...(settings ?? {}) };
    if (typeof ab.value === "boolean") {
      const scene = JSON.parse(readFileSync(scenePath, "utf8"));
      scene.render = { ...(scene.render ?? {}), terms: { ...(scene.render?.terms ?? {}), [ab.option]: ab.value } };
      sceneB = join(tmp, "scene-b.json");
      writeFileSync(sceneB, JSON.stringify(scene));
    } else settingsB = { ...settingsB, [ab.option]: ab.value };
    const b = png("B", sceneB, settingsFlags(where, settingsB));
    if (!a || !b) return;
    for (const p of checkViewAnswer(checked, compareImages(a.data, b.data, a.width * a.height)))
      say(problemText(where, p));
  } finally {
    rmSync(tmp, { recursive: true, force: true });
  }
}

function checkFolder(arg) {
  const dir = resolve(arg);
  if (!existsSync(dir) || !statSync(dir).isDirectory()) {
    say(`${arg}: not a folder`);
    return;
  }
  const label = (f) => `${arg.replace(/\/+$/, "")}/${f}`;
  if (!existsSync(join(dir, "index.json"))) {
    if (existsSync(join(dir, "scene.json"))) {
      checkLesson(dir, basename(dir), arg.replace(/\/+$/, ""));
      return;
    }
    say(`${arg}/index.json: missing (a pack lists its lesson folders there: {"title": …, "order": [ … ]})`);
    return;
  }
  size(join(dir, "index.json"), PACK_LIMITS.indexBytes, `${arg}/index.json`, "index.json");
  let index;
  try {
    index = JSON.parse(readFileSync(join(dir, "index.json"), "utf8"));
  } catch (e) {
    say(`${arg}/index.json: not valid JSON: ${e.message}`);
    return;
  }
  if (!index || typeof index !== "object" || !Array.isArray(index.order)) {
    say(`${arg}/index.json: order: required, the list of the lesson folders in their order`);
    return;
  }
  const order = [];
  index.order.forEach((f, i) => {
    if (typeof f !== "string" || !LESSON_FOLDER.test(f))
      say(`${arg}/index.json: order[${i}]: ${JSON.stringify(f)} is not a lesson folder name (letters, digits, - and _)`);
    else if (order.includes(f)) say(`${arg}/index.json: order[${i}]: "${f}" is listed twice`);
    else if (!existsSync(join(dir, f, "scene.json")))
      say(`${arg}/index.json: order[${i}]: "${f}" has no ${f}/scene.json`);
    else order.push(f);
  });
  if (index.order.length > PACK_LIMITS.lessons)
    say(`${arg}/index.json: order: ${index.order.length} lessons; a pack shows at most ${PACK_LIMITS.lessons}`);
  if (index.default !== undefined && !order.includes(index.default))
    say(`${arg}/index.json: default: ${JSON.stringify(index.default)} is not one of the lessons in "order"`);
  if (index.title !== undefined && typeof index.title !== "string") say(`${arg}/index.json: title: must be a string`);
  for (const k of Object.keys(index))
    if (!["title", "order", "default"].includes(k)) say(`${arg}/index.json: ${k}: unknown field (index.json has title, order, default)`, true);
  for (const d of readdirSync(dir, { withFileTypes: true }))
    if (d.isDirectory() && existsSync(join(dir, d.name, "scene.json")) && !order.includes(d.name))
      say(`${arg}/${d.name}: not listed in index.json "order", so a pack does not show it`, true);
  for (const f of order) checkLesson(join(dir, f), f, label(f));
  return order.length;
}

let lessons = 0;
for (const d of dirs) lessons += checkFolder(d) ?? 1;
console.log(
  `lesson:check: ${lessons} lesson${lessons === 1 ? "" : "s"} in ${dirs.join(", ")}: ${errors} error${errors === 1 ? "" : "s"}, ${warnings} warning${warnings === 1 ? "" : "s"}`,
);
process.exit(errors ? 1 : 0);
