// The overlay's label layout: a greedy, collision-avoiding placement of text boxes next to the
// points they name (a pruned stub's end, an ε offset's tip). Labels are placed in priority order;
// each tries a ring of positions around its anchor, nearest first, and takes the first one that
// stays inside the canvas and overlaps neither a label placed before it nor an obstacle (the
// selected ray's hit point). A label that fits nowhere is not drawn: it appears when its ray is
// hovered or focused, since that ray's labels are placed first. Pure: no canvas, so it is tested
// on its own (labelLayout.test.ts). All lengths are CSS pixels of the overlay.

export interface Box {
  x: number;
  y: number;
  w: number;
  h: number;
}

export interface LabelRequest {
  text: string;
  /** The point the label names. */
  at: { x: number; y: number };
  /** The side tried first (the ray runs toward the other one). */
  side: "left" | "right";
  /** Lower is placed first. */
  priority: number;
  /** The box's size (measured text plus padding). */
  w: number;
  h: number;
}

export interface PlacedLabel {
  request: LabelRequest;
  box: Box;
  /** The box is away from its anchor: draw a leader line to it. */
  leader: boolean;
}

/** Space kept between two labels and between a label and an obstacle. */
export const LABEL_GAP = 2;

export function overlaps(a: Box, b: Box, gap = 0): boolean {
  return a.x < b.x + b.w + gap && a.x + a.w + gap > b.x && a.y < b.y + b.h + gap && a.y + a.h + gap > b.y;
}

/** The candidate boxes around the anchor, nearest first: beside it, then above/below, then farther out. */
function candidates(r: LabelRequest): Box[] {
  const { w, h } = r;
  const { x, y } = r.at;
  const out: Box[] = [];
  const first = r.side === "left" ? -1 : 1;
  for (const d of [6, 16, 30, 48, 70]) {
    const right = { x: x + d, y: y - h / 2, w, h };
    const left = { x: x - d - w, y: y - h / 2, w, h };
    const [a, b] = first > 0 ? [right, left] : [left, right];
    out.push(a, b);
    // above and below the anchor, centred and shifted toward the preferred side
    for (const top of [y - d - h, y + d]) {
      out.push({ x: x - w / 2, y: top, w, h });
      out.push({ x: first > 0 ? x + d / 2 : x - d / 2 - w, y: top, w, h });
    }
  }
  return out;
}

/**
 * Places the labels inside `bounds` (the overlay's box), avoiding each other and `obstacles`.
 * Returns the placed ones (in placement order) and how many did not fit.
 */
export function placeLabels(
  requests: readonly LabelRequest[],
  bounds: { w: number; h: number },
  obstacles: readonly Box[] = [],
): { placed: PlacedLabel[]; dropped: number } {
  const order = [...requests].sort((a, b) => a.priority - b.priority);
  const placed: PlacedLabel[] = [];
  let dropped = 0;
  const inside = (b: Box) => b.x >= 1 && b.y >= 1 && b.x + b.w <= bounds.w - 1 && b.y + b.h <= bounds.h - 1;
  const free = (b: Box) =>
    !placed.some((p) => overlaps(b, p.box, LABEL_GAP)) && !obstacles.some((o) => overlaps(b, o, LABEL_GAP));
  for (const r of order) {
    let chosen: Box | null = null;
    let leader = false;
    const cands = candidates(r);
    for (let i = 0; i < cands.length; i++) {
      const c = cands[i] as Box;
      if (inside(c) && free(c)) {
        chosen = c;
        leader = i >= 2;
        break;
      }
    }
    if (!chosen) {
      dropped++;
      continue;
    }
    placed.push({ request: r, box: chosen, leader });
  }
  return { placed, dropped };
}
