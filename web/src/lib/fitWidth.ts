// Type that shrinks to fit: a formula too wide for its box (a long vector, a row of terms) is set
// smaller until it fits, so a projector shows all of it without a scroll bar that no clicker can
// move. It never goes below `minScale` of the box's own size; past that the box scrolls.

/**
 * Sets `box`'s font size so its content's width fits its own (`scrollWidth ≤ clientWidth`), at
 * least `minScale` × its stylesheet size. Call after the content changed, and when the box's
 * width did. Precondition: `box` is laid out (a hidden box, width 0, is left alone).
 */
export function fitWidth(box: HTMLElement, minScale = 0.7): void {
  box.style.fontSize = "";
  const avail = box.clientWidth;
  if (avail === 0 || box.scrollWidth <= avail + 1) return;
  const size = Number.parseFloat(getComputedStyle(box).fontSize);
  // The content's width is proportional to its type size (KaTeX sizes in em), so one step fits,
  // but for the rounding of glyph widths: then a second, a little smaller.
  let px = Math.max(size * minScale, (size * avail) / box.scrollWidth);
  box.style.fontSize = `${px}px`;
  if (box.scrollWidth > avail + 1 && px > size * minScale) {
    px = Math.max(size * minScale, (px * avail) / box.scrollWidth - 0.5);
    box.style.fontSize = `${px}px`;
  }
}
