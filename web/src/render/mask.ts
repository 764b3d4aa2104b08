// The self-intersection highlight: the core's self_hit_mask (1 byte a pixel, 1 where the pixel's
// tree has a self-intersection) turned into a translucent magenta RGBA layer. Pure; used in the
// workers (worker.ts) so the page only paints the tiles.

/** Magenta, about 55 % opaque. */
export const MASK_RGBA: readonly [number, number, number, number] = [255, 0, 255, 140];

/** RGBA8 of a w×h mask: MASK_RGBA where the mask is non-zero, transparent elsewhere. */
export function maskToRgba(
  mask: ArrayLike<number>,
  colour: readonly [number, number, number, number] = MASK_RGBA,
): Uint8ClampedArray<ArrayBuffer> {
  const out = new Uint8ClampedArray(mask.length * 4);
  for (let i = 0; i < mask.length; i++) {
    if (!mask[i]) continue;
    out[i * 4] = colour[0];
    out[i * 4 + 1] = colour[1];
    out[i * 4 + 2] = colour[2];
    out[i * 4 + 3] = colour[3];
  }
  return out;
}

/** How many pixels of the mask are set. */
export function countMask(mask: ArrayLike<number>): number {
  let n = 0;
  for (let i = 0; i < mask.length; i++) if (mask[i]) n++;
  return n;
}

/** "1 234 of 76 800 pixels (1.61 %)". */
export function maskCountText(count: number, total: number): string {
  const pct = total > 0 ? (100 * count) / total : 0;
  const p = count === 0 ? "0" : pct < 0.01 ? "< 0.01" : pct.toFixed(2);
  return `${count.toLocaleString("en")} of ${total.toLocaleString("en")} pixels (${p} %)`;
}
