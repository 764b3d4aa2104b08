import { describe, expect, it } from "vitest";
import { readCapped } from "./readCapped";

/** A stream of `n` chunks of `size` bytes that records whether it was cancelled and how far it got. */
function source(n: number, size: number) {
  const seen = { pulled: 0, cancelled: false };
  const stream = new ReadableStream<Uint8Array>({
    pull(c) {
      if (seen.pulled === n) return c.close();
      seen.pulled++;
      c.enqueue(new Uint8Array(size).fill(seen.pulled));
    },
    cancel() {
      seen.cancelled = true;
    },
  });
  return { stream, seen };
}

describe("readCapped", () => {
  it("joins the chunks of a stream within its cap", async () => {
    const { stream } = source(3, 4);
    const out = await readCapped(stream, 12);
    expect(out).toEqual(new Uint8Array([1, 1, 1, 1, 2, 2, 2, 2, 3, 3, 3, 3]));
  });

  it("stops at the first chunk past the cap and cancels the stream, reading no further", async () => {
    const { stream, seen } = source(1000, 4);
    expect(await readCapped(stream, 10)).toBe("too-large");
    expect(seen.cancelled).toBe(true);
    expect(seen.pulled).toBeLessThan(10);
  });

  it("counts each chunk once, and cancels when the counter throws", async () => {
    const { stream, seen } = source(5, 2);
    let taken = 0;
    const onChunk = (n: number) => {
      taken += n;
      if (taken > 6) throw new Error("budget spent");
    };
    await expect(readCapped(stream, 100, { onChunk })).rejects.toThrow("budget spent");
    expect(taken).toBe(8);
    expect(seen.cancelled).toBe(true);
  });
});
