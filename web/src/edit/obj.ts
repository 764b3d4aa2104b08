// A Wavefront OBJ reader for the scene editor's "Import OBJ mesh": vertices (`v`) and faces (`f`),
// polygons fan-triangulated, negative (relative) indices, the `v`, `v/vt`, `v//vn` and `v/vt/vn`
// forms. Everything else (vt, vn, g, o, s, usemtl, mtllib, l, p) is ignored. Malformed input gives
// errors with their line numbers; nothing is thrown.
import type { Vec3 } from "../core/types";

export interface ObjProblem {
  line: number;
  message: string;
}

export interface ObjMesh {
  positions: Vec3[];
  triangles: [number, number, number][];
  errors: ObjProblem[];
  warnings: ObjProblem[];
}

const IGNORED = new Set(["vt", "vn", "vp", "g", "o", "s", "usemtl", "mtllib", "l", "p", "cstype", "deg"]);

export function parseObj(text: string): ObjMesh {
  const positions: Vec3[] = [];
  const triangles: [number, number, number][] = [];
  const errors: ObjProblem[] = [];
  const warnings: ObjProblem[] = [];
  const faces: { line: number; refs: string[] }[] = [];
  // Join backslash-continued lines, keeping the first line's number.
  const raw = text.split(/\r\n|\r|\n/);
  const lines: { no: number; text: string }[] = [];
  for (let i = 0; i < raw.length; i++) {
    let s = raw[i] ?? "";
    const no = i + 1;
    while (s.endsWith("\\") && i + 1 < raw.length) s = `${s.slice(0, -1)} ${raw[++i] ?? ""}`;
    lines.push({ no, text: s });
  }
  const unknown = new Set<string>();
  for (const { no, text: l } of lines) {
    const s = l.replace(/#.*$/, "").trim();
    if (!s) continue;
    const [key, ...rest] = s.split(/\s+/);
    if (key === "v") {
      const nums = rest.map(Number);
      if (
        nums.length < 3 ||
        nums.slice(0, 3).some((x) => !Number.isFinite(x)) ||
        rest.slice(0, 3).some((t) => t === "")
      ) {
        errors.push({ line: no, message: `a vertex needs three numbers x y z, found "${rest.join(" ")}"` });
        positions.push([Number.NaN, Number.NaN, Number.NaN]);
        continue;
      }
      positions.push([nums[0] as number, nums[1] as number, nums[2] as number]);
    } else if (key === "f") {
      faces.push({ line: no, refs: rest });
    } else if (key && !IGNORED.has(key)) {
      unknown.add(key);
    }
  }
  if (unknown.size) warnings.push({ line: 0, message: `ignored statements: ${[...unknown].join(", ")}` });
  // A relative (negative) index refers to the vertices read before the face's line.
  let count = 0;
  const countAt = new Map<number, number>();
  for (const { no, text: l } of lines) {
    if (/^v\s/.test(l.replace(/#.*$/, "").trim())) count++;
    countAt.set(no, count);
  }
  for (const f of faces) {
    const n = countAt.get(f.line) ?? positions.length;
    if (f.refs.length < 3) {
      errors.push({ line: f.line, message: `a face needs at least 3 vertices, found ${f.refs.length}` });
      continue;
    }
    const idx: number[] = [];
    let bad = false;
    for (const ref of f.refs) {
      const m = /^([+-]?\d+)(?:\/(\d*)(?:\/([+-]?\d*))?)?$/.exec(ref);
      const vStr = m?.[1];
      if (!m || vStr === undefined) {
        errors.push({
          line: f.line,
          message: `"${ref}" is not a vertex reference (v, v/vt, v//vn or v/vt/vn)`,
        });
        bad = true;
        break;
      }
      const v = Number(vStr);
      if (v === 0) {
        errors.push({ line: f.line, message: "vertex index 0: OBJ indices start at 1 (or are negative)" });
        bad = true;
        break;
      }
      const k = v > 0 ? v - 1 : n + v;
      if (k < 0 || k >= n) {
        errors.push({
          line: f.line,
          message: `vertex index ${v} is out of range (${n} vertex${n === 1 ? "" : "es"} defined so far)`,
        });
        bad = true;
        break;
      }
      idx.push(k);
    }
    if (bad) continue;
    for (let i = 1; i + 1 < idx.length; i++)
      triangles.push([idx[0] as number, idx[i] as number, idx[i + 1] as number]);
  }
  if (positions.length === 0 && errors.length === 0)
    errors.push({ line: 0, message: "no vertices (v lines) found" });
  else if (faces.length === 0 && errors.length === 0)
    errors.push({ line: 0, message: "no faces (f lines) found" });
  return { positions, triangles, errors, warnings };
}

export function objProblemText(p: ObjProblem): string {
  return p.line > 0 ? `OBJ line ${p.line}: ${p.message}` : `OBJ: ${p.message}`;
}
