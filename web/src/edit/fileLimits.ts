// Limits on the files the scene editor opens, checked before a file is read whole: a scene file by
// its size, an OBJ file by its size and then its triangle count, counted as the file streams past
// (nothing but the count is kept). Past them the page would spend seconds, and hundreds of MB in
// every tracer worker, on a scene it cannot show at an interactive rate (docs/reliability.md).

/** The largest scene file the editor opens, bytes. */
export const MAX_SCENE_FILE_BYTES = 8 * 1024 * 1024;
/** The largest OBJ file the editor imports, bytes. */
export const MAX_OBJ_FILE_BYTES = 16 * 1024 * 1024;
/** The most triangles an imported OBJ mesh may have (after fan-triangulating its polygons). */
export const MAX_OBJ_TRIANGLES = 100_000;

const mib = (bytes: number) => `${Math.round((bytes / (1024 * 1024)) * 10) / 10} MB`;

/** Why a scene file of `size` bytes is not opened, or null when it may be. */
export function sceneFileProblem(name: string, size: number): string | null {
  if (size <= MAX_SCENE_FILE_BYTES) return null;
  return `${name} is ${mib(size)}; scene files of up to ${mib(MAX_SCENE_FILE_BYTES)} can be opened.`;
}

/** Why an OBJ file is not imported (its size, then its triangle count), or null when it may be. */
export async function objFileProblem(file: Blob, name: string): Promise<string | null> {
  if (file.size > MAX_OBJ_FILE_BYTES)
    return `${name} is ${mib(file.size)}; OBJ files of up to ${mib(MAX_OBJ_FILE_BYTES)} can be imported.`;
  const n = await countObjTriangles(file.stream(), MAX_OBJ_TRIANGLES);
  if (n <= MAX_OBJ_TRIANGLES) return null;
  return `${name} has more than ${MAX_OBJ_TRIANGLES.toLocaleString("en")} triangles; meshes of up to that many can be imported.`;
}

/**
 * The triangles an OBJ text's faces make (a face of n vertices gives n − 2), read from a stream
 * chunk by chunk; stops reading (and returns limit + 1) as soon as the count passes `limit`.
 */
export async function countObjTriangles(stream: ReadableStream<Uint8Array>, limit: number): Promise<number> {
  const reader = stream.getReader();
  const decoder = new TextDecoder();
  let count = 0;
  let rest = "";
  const countLine = (line: string) => {
    const s = line.replace(/#.*$/, "").trim();
    if (!(s.startsWith("f ") || s.startsWith("f\t"))) return;
    const refs = s.split(/\s+/).length - 1;
    if (refs >= 3) count += refs - 2;
  };
  try {
    for (;;) {
      const { done, value } = await reader.read();
      const chunk = done ? decoder.decode() : decoder.decode(value, { stream: true });
      const lines = (rest + chunk).split(/\r\n|\r|\n/);
      rest = done ? "" : (lines.pop() ?? "");
      for (const line of lines) countLine(line);
      if (count > limit) return limit + 1;
      if (done) return count;
    }
  } finally {
    // Stops the file's reading when the count passed the limit (a no-op once it is done).
    reader.cancel().catch(() => {});
  }
}
