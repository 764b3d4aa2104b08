import { describe, expect, it } from "vitest";
import {
  addObjMesh,
  compactJson,
  lineCount,
  loadEdit,
  MAX_STORED_EDIT_CHARS,
  NUMBER_ARRAYS_PER_LINE,
  saveEdit,
} from "./editor";
import { MAX_OBJ_TRIANGLES } from "./fileLimits";

/** localStorage's interface on a Map. */
function memoryStorage(): Storage {
  const m = new Map<string, string>();
  return {
    get length() {
      return m.size;
    },
    clear: () => m.clear(),
    getItem: (k) => m.get(k) ?? null,
    key: (i) => [...m.keys()][i] ?? null,
    removeItem: (k) => {
      m.delete(k);
    },
    setItem: (k, v) => {
      m.set(k, v);
    },
  };
}

describe("the editor's text", () => {
  it("compactJson puts a mesh's rows many to a line and stays the same JSON", () => {
    const positions = Array.from({ length: 40 }, (_, i) => [i, i + 0.5, 2 * i]);
    const v = {
      camera: { eye: [0, 0, 5] },
      objects: [{ type: "mesh", positions, triangles: [[0, 1, 2]], material: "m" }],
    };
    const text = compactJson(v);
    expect(JSON.parse(text)).toEqual(v);
    expect(text).toContain('"eye": [0, 0, 5]');
    const rows = text.split("\n").filter((l) => l.trimStart().startsWith("[0, 0.5, 0]"));
    expect(rows[0]?.split("], [").length).toBe(NUMBER_ARRAYS_PER_LINE);
    expect(lineCount(text)).toBeLessThan(40 / NUMBER_ARRAYS_PER_LINE + 20);
    expect(lineCount("a\nb\n")).toBe(3);
  });

  it("an OBJ over the triangle limit is not added", () => {
    const faces = Array.from({ length: MAX_OBJ_TRIANGLES / 2 + 1 }, () => "f 1 2 3 4").join("\n");
    const r = addObjMesh('{"objects": []}', `v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n${faces}\n`, "m");
    expect(r).toEqual({
      errors: ["the mesh has 100,002 triangles; meshes of up to 100,000 can be imported"],
    });
  });

  it("an edit too large for localStorage is not kept, and an older one is forgotten", () => {
    const storage = memoryStorage();
    expect(saveEdit(storage, "l", { text: "a", good: "a" })).toBeNull();
    expect(loadEdit(storage, "l")).toEqual({ text: "a", good: "a" });
    const big = "x".repeat(MAX_STORED_EDIT_CHARS);
    expect(saveEdit(storage, "l", { text: big, good: "b" })).toBe("too large to keep in this browser");
    expect(loadEdit(storage, "l")).toBeNull();
  });

  it("a full storage is said, and the lesson's older edit is forgotten (it was swallowed, and came back)", () => {
    const storage = memoryStorage();
    expect(saveEdit(storage, "l", { text: "old", good: "old" })).toBeNull();
    const full = {
      ...storage,
      getItem: (k: string) => storage.getItem(k),
      removeItem: (k: string) => storage.removeItem(k),
      setItem: () => {
        throw new DOMException("quota", "QuotaExceededError");
      },
    } as Storage;
    expect(saveEdit(full, "l", { text: "new", good: "new" })).toMatch(/storage for the site is full/);
    expect(loadEdit(storage, "l")).toBeNull();
  });
});
