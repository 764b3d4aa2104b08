import { describe, expect, it } from "vitest";
import {
  countObjTriangles,
  MAX_OBJ_FILE_BYTES,
  MAX_OBJ_TRIANGLES,
  MAX_SCENE_FILE_BYTES,
  objFileProblem,
  sceneFileProblem,
} from "./fileLimits";

/** A stream of `text` in chunks of `size` bytes (so lines are cut across chunks). */
function chunked(text: string, size: number): ReadableStream<Uint8Array> {
  const bytes = new TextEncoder().encode(text);
  let at = 0;
  return new ReadableStream({
    pull(c) {
      if (at >= bytes.length) c.close();
      else {
        c.enqueue(bytes.slice(at, at + size));
        at += size;
      }
    },
  });
}

describe("file limits", () => {
  it("counts an OBJ's triangles across chunks: a triangle 1, a quad 2, a pentagon 3", async () => {
    const obj =
      "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 2 2 0\n# f 1 2 3\nf 1 2 3\nf 1/1 2/1 3/1 4/1\r\nf\t1 2 3 4 5 # five\nfo 1 2\n";
    for (const size of [1, 3, 7, 1000]) expect(await countObjTriangles(chunked(obj, size), 100)).toBe(6);
  });

  it("stops reading once the count passes the limit", async () => {
    let pulls = 0;
    const line = "f 1 2 3\n";
    const stream = new ReadableStream<Uint8Array>({
      pull(c) {
        pulls++;
        c.enqueue(new TextEncoder().encode(line.repeat(100)));
      },
    });
    expect(await countObjTriangles(stream, 250)).toBe(251);
    expect(pulls).toBeLessThan(10);
  });

  it("says why a file is too large, before reading it", async () => {
    expect(sceneFileProblem("a.json", MAX_SCENE_FILE_BYTES)).toBeNull();
    expect(sceneFileProblem("a.json", MAX_SCENE_FILE_BYTES + 1)).toBe(
      "a.json is 8 MB; scene files of up to 8 MB can be opened.",
    );
    const big = {
      size: MAX_OBJ_FILE_BYTES + 1,
      stream: () => {
        throw new Error("read");
      },
    } as unknown as Blob;
    expect(await objFileProblem(big, "m.obj")).toBe(
      "m.obj is 16 MB; OBJ files of up to 16 MB can be imported.",
    );
    const many = new Blob(["f 1 2 3 4\n".repeat(MAX_OBJ_TRIANGLES / 2 + 1)]);
    expect(await objFileProblem(many, "m.obj")).toBe(
      "m.obj has more than 100,000 triangles; meshes of up to that many can be imported.",
    );
    expect(await objFileProblem(new Blob(["v 0 0 0\nf 1 1 1\n"]), "m.obj")).toBeNull();
  });
});
