// The completion's field names are the scene format's: each is documented in docs/scene-format.md
// and accepted by the core (its own field lists), and no documented field is missing.
import { readdirSync, readFileSync } from "node:fs";
import { join } from "node:path";
import { describe, expect, it } from "vitest";
import {
  CAMERA_FIELDS,
  type FieldDoc,
  LIGHT_FIELDS,
  MATERIAL_FIELDS,
  OBJECT_FIELDS,
  OBJECT_TYPES,
  RENDER_FIELDS,
  TERM_FIELDS,
  TOP_FIELDS,
} from "./sceneFields";

const repo = join(__dirname, "..", "..", "..");
const doc = readFileSync(join(repo, "docs", "scene-format.md"), "utf8");
const parseRs = readFileSync(join(repo, "wasm-core", "src", "scene", "parse.rs"), "utf8");
const optionsRs = readFileSync(join(repo, "wasm-core", "src", "options.rs"), "utf8");

/** The names in a Rust `const NAME: &[&str] = &[...]`. */
function rustList(src: string, name: string): string[] {
  const m = new RegExp(`const ${name}: &\\[&str\\] = &\\[([^\\]]*)\\]`).exec(src);
  if (!m?.[1]) throw new Error(`no ${name} in the core`);
  return [...m[1].matchAll(/"([^"]+)"/g)].map((x) => x[1] ?? "");
}

/** The doc's section under `## heading` (up to the next `## `). */
function section(heading: string): string {
  const start = doc.indexOf(`\n## ${heading}\n`);
  if (start < 0) throw new Error(`no section ${heading} in docs/scene-format.md`);
  const end = doc.indexOf("\n## ", start + 4);
  return doc.slice(start, end < 0 ? undefined : end);
}

/** The field names of a section's table's first column (`` | `name` | ``, also `` `a`, `b` ``). */
function tableFields(text: string): string[] {
  const out: string[] = [];
  for (const line of text.split("\n")) {
    const m = /^\|([^|]*)\|/.exec(line);
    if (!m?.[1]) continue;
    for (const f of m[1].matchAll(/`([a-z_]+)`/g)) out.push(f[1] ?? "");
  }
  return out;
}

const names = (f: FieldDoc[]) => f.map((x) => x.name).sort();

describe("the scene format's field names", () => {
  it("match the core's field lists", () => {
    expect(names(TOP_FIELDS)).toEqual(rustList(parseRs, "TOP_FIELDS").sort());
    expect(names(CAMERA_FIELDS)).toEqual(rustList(parseRs, "CAMERA_FIELDS").sort());
    expect(names(LIGHT_FIELDS)).toEqual(rustList(parseRs, "LIGHT_FIELDS").sort());
    expect(names(MATERIAL_FIELDS)).toEqual(rustList(parseRs, "MATERIAL_FIELDS").sort());
    expect(names(RENDER_FIELDS)).toEqual(rustList(optionsRs, "RENDER_FIELDS").sort());
    expect(names(TERM_FIELDS)).toEqual(rustList(optionsRs, "TERM_FIELDS").sort());
    const objDir = join(repo, "wasm-core", "src", "scene", "objects");
    const kinds = readdirSync(objDir)
      .filter((f) => f.endsWith(".rs"))
      .map((f) => ({ kind: f.replace(/\.rs$/, ""), src: readFileSync(join(objDir, f), "utf8") }))
      .filter((k) => /pub const FIELDS/.test(k.src));
    expect(kinds.map((k) => k.kind).sort()).toEqual([...OBJECT_TYPES].sort());
    for (const k of kinds)
      expect(names(OBJECT_FIELDS[k.kind as keyof typeof OBJECT_FIELDS])).toEqual(
        rustList(k.src, "FIELDS").sort(),
      );
  });

  it("are each documented in docs/scene-format.md, in their section", () => {
    const inTable = (heading: string, fields: FieldDoc[]) => {
      const documented = tableFields(section(heading));
      for (const f of fields) expect(documented, `${heading}: ${f.name}`).toContain(f.name);
    };
    inTable("Top level", TOP_FIELDS);
    inTable("`camera`", CAMERA_FIELDS);
    inTable("`materials`", MATERIAL_FIELDS);
    inTable("`render`", RENDER_FIELDS);
    const lights = section("`lights`");
    for (const f of LIGHT_FIELDS) expect(lights).toContain(`"${f.name}"`);
    const render = section("`render`");
    for (const f of TERM_FIELDS) expect(render).toContain(`\`${f.name}\``);
    const objects = section("`objects`");
    for (const t of OBJECT_TYPES) {
      const row = objects.split("\n").find((l) => l.startsWith(`| \`${t}\` |`));
      expect(row, `objects: ${t}`).toBeDefined();
      for (const f of OBJECT_FIELDS[t])
        if (f.name === "type" || f.name === "material") expect(objects).toContain(`"${f.name}"`);
        else expect(row, `objects.${t}: ${f.name}`).toContain(`\`${f.name}\``);
    }
  });

  it("leave no documented field out", () => {
    expect(names(TOP_FIELDS)).toEqual(tableFields(section("Top level")).sort());
    expect(names(MATERIAL_FIELDS)).toEqual(tableFields(section("`materials`")).sort());
    expect(names(RENDER_FIELDS)).toEqual(tableFields(section("`render`")).sort());
    expect(names(CAMERA_FIELDS)).toEqual(tableFields(section("`camera`")).sort());
  });
});
