// Reading a byte stream whole under a cap: what every untrusted download or inflation on the page
// does (a `?scene=` file, a `#scene=` fragment's inflated text, a lesson pack's files), so that
// none of them can hold more than its cap in memory.

export type ReadCappedOptions = {
  /** Sees each chunk's length as it arrives (a pack's shared byte budget; it may throw). */
  onChunk?: (bytes: number) => void;
  /** Wraps each read (a deadline racing it; a rejection propagates). */
  race?: <T>(read: Promise<T>) => Promise<T>;
};

/**
 * The whole of `stream`, or "too-large" as soon as more than `cap` bytes have come (the rest is
 * never read: an inflating stream stops producing). The stream is cancelled on every way out, a
 * throw from `onChunk` or `race` included.
 */
export async function readCapped(
  stream: ReadableStream<Uint8Array>,
  cap: number,
  opts: ReadCappedOptions = {},
): Promise<Uint8Array | "too-large"> {
  const reader = stream.getReader();
  const chunks: Uint8Array[] = [];
  let total = 0;
  try {
    for (;;) {
      const { done, value } = await (opts.race ? opts.race(reader.read()) : reader.read());
      if (done) break;
      total += value.length;
      if (total > cap) return "too-large";
      opts.onChunk?.(value.length);
      chunks.push(value);
    }
  } finally {
    reader.cancel().catch(() => {});
  }
  const out = new Uint8Array(total);
  let at = 0;
  for (const c of chunks) {
    out.set(c, at);
    at += c.length;
  }
  return out;
}
