// Drawing a ray tree (and, for the inspection view, the camera and lights) onto a 2D canvas,
// projected through a view's camera. All geometry comes from the core's tree JSON.

import type { CameraInfo, RayKind, RayNode, RenderSettings, SceneInfo, Vec3 } from "../core/types";
import { length, madd, normalize, sub } from "../lib/vec";
import { clipNear, imagePlaneCorners, type Point2, project, projectSegment } from "./camera";
import { type Box, type LabelRequest, placeLabels } from "./labelLayout";
import { type FlatNode, num, prunedLabel } from "./treeText";

export const KIND_COLOURS: Record<RayKind, string> = {
  primary: "#ffd54a",
  reflected: "#4fc3f7",
  transmitted: "#e879f9",
  shadow: "#ffa552",
};
export const BLOCKED_COLOUR = "#ff5d5d";
export const PRUNED_COLOUR = "#c7c7c7";

/** A drawn piece of a node's ray, in canvas (CSS) pixels, for hover hit-testing. */
export interface DrawnSegment {
  id: string;
  a: Point2;
  b: Point2;
}

export interface DrawOptions {
  /** Canvas (CSS) pixels per image pixel of `cam`. */
  pixelScale: number;
  /** The node under the pointer or focus, drawn emphasised. */
  highlight: string | null;
  settings: RenderSettings | null;
  /** World length used to run a miss out of the view. */
  farDistance: number;
  /** Draw text labels (stubs, epsilon lengths). */
  labels: boolean;
  /** Line width multiplier (presenter mode, small canvases). */
  lineScale: number;
  /** Nodes not yet computed at the stepper's step, drawn faint (issue 5); absent = none. */
  pending?: ReadonlySet<string> | null;
  /** The selected node (focus mode's): no label covers its hit point; absent = the primary ray. */
  selected?: string | null;
  /** Boxes (canvas CSS pixels) labels must not cover, e.g. the schematic's labels. */
  avoid?: readonly Box[];
}

/** What a drawing leaves for hit-testing and for the page's tests. */
export interface DrawResult {
  segments: DrawnSegment[];
  /** The drawn labels' boxes, canvas CSS pixels. */
  labels: Box[];
  /** The selected ray's hit point (its marker's box), canvas CSS pixels; null when it hits nothing. */
  hitBox: Box | null;
  /** Labels that fit nowhere (shown when their ray is hovered or focused). */
  dropped: number;
}

interface Ctx {
  g: CanvasRenderingContext2D;
  cam: CameraInfo;
  o: DrawOptions;
  drawn: DrawnSegment[];
  /** Labels asked for while drawing; placed and drawn last, over every ray (labelLayout.ts). */
  labels: (LabelRequest & { colour: string })[];
}

function toCanvas(c: Ctx, p: Point2): Point2 {
  return { x: p.x * c.o.pixelScale, y: p.y * c.o.pixelScale };
}

/** Projects a world segment to canvas pixels, clipped to the view (null when invisible). */
function seg(c: Ctx, a: Vec3, b: Vec3): [Point2, Point2] | null {
  const s = projectSegment(c.cam, a, b, 4);
  if (!s) return null;
  return [toCanvas(c, s[0]), toCanvas(c, s[1])];
}

function pt(c: Ctx, p: Vec3): Point2 | null {
  const q = project(c.cam, p);
  if (!(q.depth > 1e-6)) return null;
  return toCanvas(c, q);
}

/** Screen direction (unit, canvas pixels) of a world direction d leaving point p. */
function screenDir(c: Ctx, p: Vec3, d: Vec3): Point2 | null {
  const a = pt(c, p);
  const step = 1e-3 * c.o.farDistance;
  const clipped = clipNear(c.cam, p, madd(p, d, step), 1e-6);
  if (!a || !clipped) return null;
  const b = pt(c, clipped[1]);
  if (!b) return null;
  const dx = b.x - a.x;
  const dy = b.y - a.y;
  const l = Math.hypot(dx, dy);
  return l > 1e-9 ? { x: dx / l, y: dy / l } : null;
}

function line(c: Ctx, a: Point2, b: Point2, colour: string, width: number, dash: number[] = []): void {
  const g = c.g;
  g.save();
  g.strokeStyle = colour;
  g.lineWidth = width;
  g.setLineDash(dash);
  g.lineCap = "round";
  g.beginPath();
  g.moveTo(a.x, a.y);
  g.lineTo(b.x, b.y);
  g.stroke();
  g.restore();
}

function arrowHead(c: Ctx, a: Point2, b: Point2, colour: string, size: number): void {
  const dx = b.x - a.x;
  const dy = b.y - a.y;
  const l = Math.hypot(dx, dy);
  if (l < size * 2) return;
  const ux = dx / l;
  const uy = dy / l;
  // at 60% of the way
  const m = { x: a.x + dx * 0.6, y: a.y + dy * 0.6 };
  const g = c.g;
  g.save();
  g.fillStyle = colour;
  g.beginPath();
  g.moveTo(m.x + ux * size, m.y + uy * size);
  g.lineTo(m.x - ux * size - uy * size * 0.6, m.y - uy * size + ux * size * 0.6);
  g.lineTo(m.x - ux * size + uy * size * 0.6, m.y - uy * size - ux * size * 0.6);
  g.closePath();
  g.fill();
  g.restore();
}

/** The label font size, CSS pixels: larger in presenter mode. */
const labelSize = (c: Ctx) => Math.round(12 * Math.max(1, c.o.lineScale * 0.9));

/**
 * Asks for a label naming point `at`; `priority` orders the placement (lower first: the
 * highlighted ray's labels, then shallower rays). It is drawn by `drawLabels` if it fits.
 */
function label(
  c: Ctx,
  text: string,
  at: Point2,
  colour: string,
  align: "left" | "right" = "left",
  priority = 0,
): void {
  if (!c.o.labels) return;
  const size = labelSize(c);
  c.g.save();
  c.g.font = `600 ${size}px system-ui, sans-serif`;
  const w = Math.ceil(c.g.measureText(text).width + 8);
  c.g.restore();
  c.labels.push({ text, at, side: align, priority, w, h: size + 6, colour });
}

/** Places the asked-for labels without overlaps (labelLayout.ts) and draws them; returns the boxes. */
function drawLabels(c: Ctx, obstacles: readonly Box[]): { boxes: Box[]; dropped: number } {
  const g = c.g;
  const dpr = window.devicePixelRatio || 1;
  const bounds = { w: g.canvas.width / dpr, h: g.canvas.height / dpr };
  const { placed, dropped } = placeLabels(c.labels, bounds, [...obstacles, ...(c.o.avoid ?? [])]);
  const size = labelSize(c);
  for (const p of placed) {
    const { box } = p;
    const colour = (p.request as LabelRequest & { colour: string }).colour;
    g.save();
    if (p.leader) {
      // a thin line from the named point to its label's nearest edge
      const tx = Math.max(box.x, Math.min(box.x + box.w, p.request.at.x));
      const ty = Math.max(box.y, Math.min(box.y + box.h, p.request.at.y));
      line(c, p.request.at, { x: tx, y: ty }, "rgba(10,12,20,0.8)", 3);
      line(c, p.request.at, { x: tx, y: ty }, colour, 1.2);
    }
    g.font = `600 ${size}px system-ui, sans-serif`;
    g.fillStyle = "rgba(12, 14, 22, 0.86)";
    g.strokeStyle = colour;
    g.lineWidth = 1;
    g.beginPath();
    g.roundRect(box.x, box.y, box.w, box.h, 4);
    g.fill();
    g.stroke();
    g.fillStyle = "#f4f6fb";
    g.textBaseline = "middle";
    g.fillText(p.request.text, box.x + 4, box.y + box.h / 2 + 0.5);
    g.restore();
  }
  return { boxes: placed.map((p) => p.box), dropped };
}

function dot(c: Ctx, p: Point2, r: number, fill: string | null, stroke: string, width = 1.5): void {
  const g = c.g;
  g.save();
  g.beginPath();
  g.arc(p.x, p.y, r, 0, Math.PI * 2);
  if (fill) {
    g.fillStyle = fill;
    g.fill();
  }
  g.strokeStyle = stroke;
  g.lineWidth = width;
  g.stroke();
  g.restore();
}

function cross(c: Ctx, p: Point2, r: number, colour: string, width: number): void {
  line(c, { x: p.x - r, y: p.y - r }, { x: p.x + r, y: p.y + r }, colour, width);
  line(c, { x: p.x - r, y: p.y + r }, { x: p.x + r, y: p.y - r }, colour, width);
}

/** Entering: a filled disc; leaving: a ring with a dot (drawn at every hit). */
function hitMarker(c: Ctx, p: Point2, entering: boolean, colour: string): void {
  const r = 4.5 * c.o.lineScale;
  if (entering) dot(c, p, r, colour, "#10131c", 1.5);
  else {
    dot(c, p, r, "#10131c", colour, 2);
    dot(c, p, 1.2, colour, colour, 1);
  }
}

/** Where a node's drawn ray ends (world), and why. */
function rayEnd(node: RayNode, far: number): { end: Vec3; why: "hit" | "blocked" | "light" | "miss" } | null {
  if (!node.direction) return null;
  if (node.kind === "shadow") {
    if (node.blocked && node.hit) return { end: node.hit.point, why: "blocked" };
    if (node.light_position) return { end: node.light_position, why: "light" };
  }
  if (node.hit) return { end: node.hit.point, why: "hit" };
  return { end: madd(node.origin, node.direction, far), why: "miss" };
}

/** The magnified epsilon offset: surface point P, offset origin O, and |O − P|. */
function drawOffset(
  c: Ctx,
  node: RayNode,
  colour: string,
  seen: Set<string>,
  showLabel: boolean,
  priority: number,
): void {
  if (!node.surface_point || !node.offset) return;
  const p = pt(c, node.surface_point);
  if (!p) return;
  const key = `${node.surface_point.join(",")}|${node.offset.join(",")}`;
  const first = !seen.has(key);
  seen.add(key);
  const len = length(node.offset);
  const mag = 14 * c.o.lineScale;
  if (len > 0) {
    const d = screenDir(c, node.surface_point, normalize(node.offset));
    if (d) {
      const q = { x: p.x + d.x * mag, y: p.y + d.y * mag };
      if (first) {
        line(c, p, q, "#ffffff", 1.5 * c.o.lineScale, [2, 2]);
        dot(c, q, 2.5 * c.o.lineScale, "#ffffff", colour, 1.2);
        if (showLabel)
          label(c, `ε ${num(node.offset_length ?? len, 2)}`, q, colour, d.x < 0 ? "right" : "left", priority);
      }
    }
  } else if (first && showLabel) {
    label(c, "ε 0 (no offset)", p, colour, "left", priority);
  }
  if (first) dot(c, p, 2.2 * c.o.lineScale, "#10131c", "#ffffff", 1.2);
}

/**
 * Draws the tree (the nodes given: the overlay's filter has chosen them), then its labels placed
 * without overlaps; returns the drawn segments for hover hit-testing and the labels' boxes.
 */
export function drawTree(
  g: CanvasRenderingContext2D,
  cam: CameraInfo,
  flat: readonly FlatNode[],
  o: DrawOptions,
  opts: { primaryAsPoint: boolean },
): DrawResult {
  const c: Ctx = { g, cam, o, drawn: [], labels: [] };
  const hl = o.highlight;
  const order = [...flat].sort((a, b) => Number(a.id === hl) - Number(b.id === hl));
  const ls = o.lineScale;
  const offsetsSeen = new Set<string>();
  const markers: (() => void)[] = [];
  for (const f of order) {
    const n = f.node;
    const isHl = f.id === hl;
    const dim = hl !== null && !isHl;
    const pend = !isHl && (o.pending?.has(f.id) ?? false);
    const addMarker = (m: () => void) =>
      markers.push(
        pend
          ? () => {
              g.save();
              g.globalAlpha = 0.16;
              m();
              g.restore();
            }
          : m,
      );
    const colour = n.pruned ? PRUNED_COLOUR : KIND_COLOURS[n.kind];
    g.save();
    g.globalAlpha = pend ? 0.16 : dim ? 0.55 : 1;
    const width = (isHl ? 4 : 2.2) * ls;
    if (isHl) {
      g.shadowColor = colour;
      g.shadowBlur = 10;
    }
    if (n.pruned) {
      const o2 = pt(c, n.origin);
      if (o2) {
        const d = n.direction ? screenDir(c, n.origin, n.direction) : null;
        const stub = 26 * ls;
        const end = d
          ? { x: o2.x + d.x * stub, y: o2.y + d.y * stub }
          : { x: o2.x + stub * 0.7, y: o2.y - stub * 0.7 };
        line(c, o2, end, colour, width * 0.8, [4, 3]);
        cross(c, end, 3.5 * ls, colour, 1.5 * ls);
        c.drawn.push({ id: f.id, a: o2, b: end });
        const text = prunedLabel(n, o.settings);
        // Shadow rays toward a light behind the surface are common; label them only on demand.
        if (n.pruned !== "light_behind_surface" || isHl)
          label(c, text, end, colour, d && d.x < 0 ? "right" : "left", isHl ? 0 : 10 + n.depth);
      }
    } else {
      const e = rayEnd(n, o.farDistance);
      if (e) {
        const s = seg(c, n.origin, e.end);
        const short = s ? Math.hypot(s[1].x - s[0].x, s[1].y - s[0].y) < 3 : true;
        if (n.kind === "primary" && (opts.primaryAsPoint || short)) {
          // Seen from its own eye the primary ray is a point: ring the pixel.
          const hp = n.hit ? pt(c, n.hit.point) : pt(c, madd(n.origin, n.direction ?? [0, 0, -1], 1));
          if (hp) {
            dot(c, hp, 9 * ls, null, "#10131c", width + 2);
            dot(c, hp, 9 * ls, null, colour, width);
            c.drawn.push({ id: f.id, a: hp, b: hp });
          }
        } else if (s) {
          const dash = n.kind === "shadow" ? [6, 4] : [];
          line(c, s[0], s[1], "rgba(10,12,20,0.7)", width + 2.5, dash);
          line(c, s[0], s[1], colour, width, dash);
          arrowHead(c, s[0], s[1], colour, 4.5 * ls);
          c.drawn.push({ id: f.id, a: s[0], b: s[1] });
        }
        const endPt = pt(c, e.end);
        if (e.why === "blocked" && endPt) {
          addMarker(() => {
            cross(c, endPt, 6 * ls, "#10131c", 4.5 * ls);
            cross(c, endPt, 6 * ls, BLOCKED_COLOUR, 2.5 * ls);
          });
        }
        if (e.why === "hit" && n.hit && endPt) {
          const entering = n.hit.entering;
          addMarker(() => hitMarker(c, endPt, entering, colour));
        }
      }
    }
    g.restore();
    // Offset lengths are labelled for the highlighted ray (or the first hit's rays when none is),
    // so a deep tree stays readable; the glyph is drawn for every secondary ray.
    const showEps = hl !== null ? isHl : n.depth <= 1 && f.parentId === "0";
    if (n.kind !== "primary" && !pend)
      drawOffset(c, n, colour, offsetsSeen, showEps, isHl ? 0 : 20 + n.depth);
  }
  for (const m of markers) m();
  const hitBox = selectedHitBox(c, flat, opts.primaryAsPoint);
  const { boxes, dropped } = drawLabels(c, hitBox ? [hitBox] : []);
  return { segments: c.drawn, labels: boxes, hitBox, dropped };
}

/** The box of the selected node's hit-point marker (the primary ray's ring when seen from its eye). */
function selectedHitBox(c: Ctx, flat: readonly FlatNode[], primaryAsPoint: boolean): Box | null {
  const id = c.o.selected ?? flat[0]?.id ?? null;
  const f = flat.find((x) => x.id === id) ?? flat[0];
  const hit = f?.node.hit;
  if (!f || !hit) return null;
  const p = pt(c, hit.point);
  if (!p) return null;
  const ls = c.o.lineScale;
  // the ring's radius plus its stroke (drawTree), or the hit marker's radius plus its stroke
  const r = f.node.kind === "primary" && primaryAsPoint ? 9 * ls + 4 * ls : 4.5 * ls + 2;
  return { x: p.x - r, y: p.y - r, w: 2 * r, h: 2 * r };
}

/** The inspection view's schematic: the main camera's eye, image plane and frustum, and the lights. */
export function drawSceneSchematic(
  g: CanvasRenderingContext2D,
  cam: CameraInfo,
  scene: SceneInfo,
  o: DrawOptions,
  selected: [number, number] | null,
): Box[] {
  const c: Ctx = { g, cam, o, drawn: [], labels: [] };
  const main = scene.camera;
  const dist = 0.22 * Math.max(1e-3, length(sub(main.target, main.eye)));
  const corners = imagePlaneCorners(main, dist);
  const eye = pt(c, main.eye);
  // frustum edges
  for (const k of corners) {
    const s = seg(c, main.eye, k);
    if (s) line(c, s[0], s[1], "rgba(255,255,255,0.45)", 1);
  }
  for (let i = 0; i < 4; i++) {
    const a = corners[i];
    const b = corners[(i + 1) % 4];
    if (!a || !b) continue;
    const s = seg(c, a, b);
    if (s) line(c, s[0], s[1], "rgba(255,255,255,0.85)", 1.6);
  }
  if (selected) {
    // the selected pixel on the image plane
    const tl = corners[0];
    const tr = corners[1];
    const bl = corners[3];
    if (tl && tr && bl) {
      const u = (selected[0] + 0.5) / main.width;
      const v = (selected[1] + 0.5) / main.height;
      const p = madd(madd(tl, sub(tr, tl), u), sub(bl, tl), v);
      const q = pt(c, p);
      if (q) dot(c, q, 3, KIND_COLOURS.primary, "#10131c", 1);
    }
  }
  if (eye) {
    dot(c, eye, 5, "#ffffff", "#10131c", 2);
    label(c, "eye", eye, "#ffffff");
  }
  scene.lights.forEach((l, i) => {
    const p = pt(c, l.position);
    if (!p) return;
    const g2 = c.g;
    g2.save();
    g2.strokeStyle = "#ffe27a";
    g2.lineWidth = 1.5;
    for (let k = 0; k < 8; k++) {
      const a = (k * Math.PI) / 4;
      g2.beginPath();
      g2.moveTo(p.x + Math.cos(a) * 7, p.y + Math.sin(a) * 7);
      g2.lineTo(p.x + Math.cos(a) * 11, p.y + Math.sin(a) * 11);
      g2.stroke();
    }
    g2.restore();
    dot(c, p, 5, "#ffe27a", "#10131c", 1.5);
    label(c, `light ${i}`, p, "#ffe27a");
  });
  return drawLabels(c, []).boxes;
}

/** The nearest drawn segment to p within `tolerance` canvas pixels. */
export function pick(drawn: DrawnSegment[], p: Point2, tolerance = 7): string | null {
  let best: string | null = null;
  let bestD = tolerance;
  for (const s of drawn) {
    const dx = s.b.x - s.a.x;
    const dy = s.b.y - s.a.y;
    const l2 = dx * dx + dy * dy;
    const t = l2 > 0 ? Math.max(0, Math.min(1, ((p.x - s.a.x) * dx + (p.y - s.a.y) * dy) / l2)) : 0;
    const d = Math.hypot(p.x - (s.a.x + t * dx), p.y - (s.a.y + t * dy));
    if (d <= bestD) {
      bestD = d;
      best = s.id;
    }
  }
  return best;
}

/** A distance that runs any ray well out of the scene. */
export function farDistanceFor(scene: SceneInfo): number {
  const diag = length(sub(scene.bounds_max, scene.bounds_min));
  const eyeDist = length(scene.camera.eye);
  const s = Number.isFinite(diag) && diag > 0 ? diag : 10;
  return Math.min(1e6, 50 * (s + (Number.isFinite(eyeDist) ? eyeDist : 0)));
}
