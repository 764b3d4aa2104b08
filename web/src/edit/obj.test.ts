import { describe, expect, it } from "vitest";
import { parseObj } from "./obj";

describe("parseObj", () => {
  it("reads vertices and triangles (1-based → 0-based)", () => {
    const r = parseObj("# a triangle\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
    expect(r.errors).toEqual([]);
    expect(r.positions).toEqual([
      [0, 0, 0],
      [1, 0, 0],
      [0, 1, 0],
    ]);
    expect(r.triangles).toEqual([[0, 1, 2]]);
  });

  it("fan-triangulates polygons and accepts v/vt, v//vn, v/vt/vn", () => {
    const r = parseObj(
      "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\nvt 0 0\nvn 0 0 1\nf 1/1 2/1/1 3//1 4\nf 1 2 3 4 5",
    );
    expect(r.errors).toEqual([]);
    expect(r.triangles).toEqual([
      [0, 1, 2],
      [0, 2, 3],
      [0, 1, 2],
      [0, 2, 3],
      [0, 3, 4],
    ]);
  });

  it("negative indices are relative to the vertices read so far", () => {
    const r = parseObj("v 0 0 0\nv 1 0 0\nv 0 1 0\nf -3 -2 -1\nv 5 5 5\nf -4 -1 -2");
    expect(r.errors).toEqual([]);
    expect(r.triangles).toEqual([
      [0, 1, 2],
      [0, 3, 2],
    ]);
  });

  it("ignores comments, groups, materials, CRLF and continuation lines", () => {
    const r = parseObj(
      "mtllib x.mtl\r\no cube\r\nv 0 0 0 # origin\r\nv 1 0 0\r\nv 0 \\\r\n 1 0\r\ng g1\r\nusemtl m\r\ns off\r\nf 1 2 3\r\n",
    );
    expect(r.errors).toEqual([]);
    expect(r.positions[2]).toEqual([0, 1, 0]);
    expect(r.triangles).toHaveLength(1);
  });

  it("reports malformed input with line numbers", () => {
    const r = parseObj("v 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 2\nf 2 3 9\nf 0 2 3\nf a b c\nf -9 2 3");
    expect(r.errors.map((e) => e.line)).toEqual([1, 5, 6, 7, 8, 9]);
    expect(r.errors[0]?.message).toContain("three numbers");
    expect(r.errors[2]?.message).toContain("out of range");
    expect(r.errors[3]?.message).toContain("start at 1");
  });

  it("empty or face-less files are errors", () => {
    expect(parseObj("").errors[0]?.message).toContain("no vertices");
    expect(parseObj("v 0 0 0\nv 1 0 0\nv 0 1 0").errors[0]?.message).toContain("no faces");
    expect(parseObj("hello world").warnings[0]?.message).toContain("hello");
  });
});
