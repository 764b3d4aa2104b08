// The A/B difference of two images of the same size: the pixels whose 8-bit values differ by more
// than one level in some channel (a difference of one level is rounding), their count and share,
// the largest difference, and the difference view (those pixels highlighted over a dimmed A).
// Pure (abDiff.test.ts).

export interface AbDifference {
  /** Pixels differing by more than one level in any channel. */
  count: number;
  pixels: number;
  /** The largest difference in any channel, in 8-bit levels. */
  largest: number;
}

/** Compares two RGBA8 images of `pixels` pixels (alpha ignored). */
export function compareImages(a: ArrayLike<number>, b: ArrayLike<number>, pixels: number): AbDifference {
  let count = 0;
  let largest = 0;
  for (let i = 0; i < pixels; i++) {
    let d = 0;
    for (let k = 0; k < 3; k++) d = Math.max(d, Math.abs((a[i * 4 + k] ?? 0) - (b[i * 4 + k] ?? 0)));
    if (d > 1) count++;
    if (d > largest) largest = d;
  }
  return { count, pixels, largest };
}

/** Magenta, the difference view's highlight (the epsilon lab's self-hit colour is the same hue). */
export const DIFF_RGB: readonly [number, number, number] = [255, 0, 255];

/** The difference view: differing pixels in DIFF_RGB, the others A's colour at a quarter. */
export function differenceRgba(
  a: ArrayLike<number>,
  b: ArrayLike<number>,
  pixels: number,
): Uint8ClampedArray<ArrayBuffer> {
  const out = new Uint8ClampedArray(pixels * 4);
  for (let i = 0; i < pixels; i++) {
    let d = 0;
    for (let k = 0; k < 3; k++) d = Math.max(d, Math.abs((a[i * 4 + k] ?? 0) - (b[i * 4 + k] ?? 0)));
    if (d > 1) out.set([DIFF_RGB[0], DIFF_RGB[1], DIFF_RGB[2], 255], i * 4);
    else
      out.set(
        [
          Math.round((a[i * 4] ?? 0) / 4),
          Math.round((a[i * 4 + 1] ?? 0) / 4),
          Math.round((a[i * 4 + 2] ?? 0) / 4),
          255,
        ],
        i * 4,
      );
  }
  return out;
}

/** "1,234 pixels (1.61 %)". */
export function diffCountText(d: AbDifference): string {
  const pct = d.pixels ? (100 * d.count) / d.pixels : 0;
  const p = d.count === 0 ? "0" : pct < 0.01 ? "< 0.01" : pct.toFixed(2);
  return `${d.count.toLocaleString("en")} pixels (${p} %)`;
}
