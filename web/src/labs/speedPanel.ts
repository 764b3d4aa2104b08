// The "speed vs error" panel: runs the `raytree bench` grid for the current scene in lab workers,
// plots time against error (SVG scatter, Pareto front joined), quotes the numbers behind "the
// cutoff buys most of the speed for almost none of the error", and applies a clicked setting.

import { el } from "../lib/dom";
import type { LabHost } from "./labHost";
import type { LabState } from "./labState";
import {
  cutoffLabel,
  FULL_GRID,
  type GridSpec,
  SMALL_GRID,
  type SweepRow,
  type SweepSummary,
  sameSetting,
  settingLabel,
  summarize,
  sweepGrid,
} from "./sweep";
import { type SweepOutcome, SweepRun } from "./sweepRunner";
import "./labs.css";

const SVG = "http://www.w3.org/2000/svg";
const COLOURS: Record<string, string> = { robust: "#4fc3f7", fixed: "#ffa552", none: "#ff5d5d" };

function svg<K extends keyof SVGElementTagNameMap>(tag: K, attrs: Record<string, string | number> = {}) {
  const e = document.createElementNS(SVG, tag);
  for (const [k, v] of Object.entries(attrs)) e.setAttribute(k, String(v));
  return e;
}
const f = (x: number, d = 2) => x.toFixed(d);
const pct = (x: number) => `${(100 * x).toFixed(2)} %`;

export class SpeedPanel {
  readonly root: HTMLDetailsElement;
  private readonly grid: GridSpec;
  private readonly runBtn: HTMLButtonElement;
  private readonly cancelBtn: HTMLButtonElement;
  private readonly progress: HTMLProgressElement;
  private readonly status: HTMLOutputElement;
  private readonly summaryBox: HTMLDivElement;
  private readonly plotBox: HTMLDivElement;
  private readonly tip: HTMLDivElement;
  private readonly tableBox: HTMLDivElement;
  private run: SweepRun | null = null;
  private rows: SweepRow[] = [];
  private outcome: SweepOutcome | null = null;
  private order: number[] = [];
  private current = -1;
  private drawQueued = false;

  constructor(
    private readonly host: LabHost,
    private readonly lab: LabState,
  ) {
    this.grid = lab.smallSweep ? SMALL_GRID : FULL_GRID;
    const n = sweepGrid(this.grid).length;
    this.runBtn = el(
      "button",
      { type: "button", "data-testid": "speed-run", class: "primary-btn" },
      "Run sweep",
    );
    this.cancelBtn = el("button", { type: "button", "data-testid": "speed-cancel" }, "Cancel");
    this.cancelBtn.disabled = true;
    this.progress = el("progress", {
      "data-testid": "speed-progress",
      max: "1",
      value: "0",
      "aria-label": "sweep progress",
    });
    this.status = el("output", {
      "data-testid": "speed-status",
      "aria-live": "polite",
      "data-state": "idle",
    });
    this.summaryBox = el("div", { class: "speed-summary", "data-testid": "speed-summary" });
    this.plotBox = el("div", { class: "speed-plot" });
    this.tip = el("div", { class: "speed-tip", role: "status", "data-testid": "speed-tip" });
    this.tip.hidden = true;
    this.tableBox = el("div", { class: "speed-table" });
    const depths = `max_depth 0…${this.grid.maxDepth}`;
    const cuts = this.grid.minContributions.map(cutoffLabel).join(", ");
    const intro = el(
      "p",
      { class: "hint" },
      `The grid of `,
      el("code", {}, "raytree bench"),
      ` for the current scene: ${depths} × min_contribution ${cuts} × offset ${this.grid.offsets.join("/")} (${n} settings), `,
      `each at most ${this.grid.maxSide} px on its longer side, timed as the median of ${this.grid.runs} run${this.grid.runs === 1 ? "" : "s"} `,
      `in the lab workers, against a reference rendered here at max_depth 32, min_contribution 0, robust. `,
      el("strong", {}, "f32 only in the browser"),
      ` (the CLI also compares with an f64 build: see docs/speed-vs-error.md).`,
    );
    const summary = el("summary", {}, el("span", { class: "lab-title" }, "Speed vs error"));
    summary.append(
      el("span", { class: "muted lab-sub" }, " what max_depth and min_contribution cost and buy"),
    );
    this.root = el(
      "details",
      { class: "panel lab speed-panel", id: "speed-panel", "data-testid": "speed-panel" },
      summary,
      el(
        "div",
        { class: "lab-body" },
        intro,
        el(
          "div",
          { class: "lab-row speed-controls" },
          this.runBtn,
          this.cancelBtn,
          this.progress,
          this.status,
        ),
        this.summaryBox,
        el("div", { class: "speed-plot-wrap" }, this.plotBox, this.tip),
        el(
          "p",
          { class: "hint" },
          "Hover a point for its setting; click it (or focus the plot, ←/→ to step by time, PageUp/PageDown along the Pareto front, Enter) to apply it to the main view. Large ringed points: the Pareto front (no other setting is both faster and closer).",
        ),
        this.tableBox,
      ),
    ) as HTMLDetailsElement;
    this.root.open = lab.labs.includes("speed");
    this.wire();
  }

  /** main.ts: a new scene was loaded (old results no longer apply). */
  sceneLoaded(): void {
    this.cancel();
    if (this.outcome) {
      this.rows = [];
      this.outcome = null;
      this.draw();
      this.setStatus("idle", "The scene changed: run the sweep again.");
    }
  }

  /** main.ts: settings changed (marks the applied point). */
  optionsChanged(): void {
    if (this.rows.length) this.queueDraw();
  }

  private wire(): void {
    this.root.addEventListener("toggle", () => {
      const open = this.root.open;
      const has = this.lab.labs.includes("speed");
      if (open && !has) this.lab.labs.push("speed");
      if (!open && has) this.lab.labs = this.lab.labs.filter((l) => l !== "speed");
      this.host.writeUrl();
    });
    this.runBtn.addEventListener("click", () => void this.start());
    this.cancelBtn.addEventListener("click", () => {
      this.cancel();
      this.setStatus("cancelled", "Cancelled.");
    });
  }

  private setStatus(state: string, text: string): void {
    this.status.dataset.state = state;
    this.status.textContent = text;
  }

  private cancel(): void {
    if (!this.run) return;
    this.run.cancel();
    this.run = null;
    this.runBtn.disabled = false;
    this.cancelBtn.disabled = true;
  }

  private async start(): Promise<void> {
    if (!this.host.info()) return;
    this.cancel();
    const run = new SweepRun(this.host, this.grid);
    this.run = run;
    this.rows = [];
    this.outcome = null;
    this.current = -1;
    this.summaryBox.replaceChildren();
    this.tableBox.replaceChildren();
    this.runBtn.disabled = true;
    this.cancelBtn.disabled = false;
    this.setStatus("running", "Rendering the reference (max_depth 32)…");
    this.draw();
    try {
      const outcome = await run.run({
        progress: (done, total, row) => {
          if (this.run !== run) return;
          this.progress.max = total;
          this.progress.value = done;
          if (row) {
            this.rows.push(row);
            this.queueDraw();
            this.setStatus("running", `${done - 1} of ${total - 1} settings…`);
          }
        },
      });
      if (this.run !== run) return;
      this.run = null;
      this.outcome = outcome;
      this.rows = outcome.rows;
      this.runBtn.disabled = false;
      this.cancelBtn.disabled = true;
      const front = outcome.rows.filter((r) => r.pareto).length;
      this.setStatus(
        "done",
        `Done: ${outcome.rows.length} settings in ${(outcome.wallMs / 1000).toFixed(1)} s on ${outcome.workers} worker${outcome.workers === 1 ? "" : "s"} (${outcome.camera.width}×${outcome.camera.height}); ${front} on the Pareto front.`,
      );
      this.status.dataset.pareto = String(front);
      this.status.dataset.wallMs = String(Math.round(outcome.wallMs));
      this.draw();
      this.showSummary(summarize(outcome.rows, outcome.reference), outcome);
      this.showTable(outcome.rows);
    } catch (e) {
      if (this.run !== run && run.isCancelled) return;
      this.run = null;
      this.runBtn.disabled = false;
      this.cancelBtn.disabled = true;
      this.setStatus("error", `The sweep failed: ${(e as Error).message.slice(0, 200)}`);
    }
  }

  private queueDraw(): void {
    if (this.drawQueued) return;
    this.drawQueued = true;
    requestAnimationFrame(() => {
      this.drawQueued = false;
      this.draw();
    });
  }

  private apply(row: SweepRow): void {
    this.host.apply({ ...row.setting });
    this.setStatus(this.status.dataset.state ?? "done", `Applied ${settingLabel(row.setting)}.`);
  }

  private draw(): void {
    const rows = this.rows;
    const W = 720;
    const H = 340;
    const m = { l: 58, r: 16, t: 14, b: 44 };
    const root = svg("svg", {
      viewBox: `0 0 ${W} ${H}`,
      role: "group",
      tabindex: "0",
      "data-testid": "speed-plot",
      "aria-label": rows.length
        ? `Time against error for ${rows.length} settings. Arrow keys step through them, Enter applies one.`
        : "Time against error (run the sweep to fill it)",
    });
    const maxMs = Math.max(1e-3, ...rows.map((r) => r.ms)) * 1.06;
    const maxE = Math.log1p(Math.max(1, ...rows.map((r) => r.error.rmse)) * 1.05);
    const x = (ms: number) => m.l + (ms / maxMs) * (W - m.l - m.r);
    const y = (e: number) => H - m.b - (Math.log1p(e) / maxE) * (H - m.t - m.b);
    // axes and grid
    const axis = svg("g", { class: "axis" });
    const step = niceStep(maxMs / 5);
    for (let v = 0; v <= maxMs; v += step) {
      axis.append(svg("line", { x1: x(v), x2: x(v), y1: m.t, y2: H - m.b, class: "gridline" }));
      const t = svg("text", { x: x(v), y: H - m.b + 16, "text-anchor": "middle" });
      t.textContent = step < 1 ? v.toFixed(1) : v.toFixed(0);
      axis.append(t);
    }
    for (const e of [0, 0.1, 0.3, 1, 3, 10, 30, 100]) {
      if (Math.log1p(e) > maxE) break;
      axis.append(svg("line", { x1: m.l, x2: W - m.r, y1: y(e), y2: y(e), class: "gridline" }));
      const t = svg("text", { x: m.l - 6, y: y(e) + 4, "text-anchor": "end" });
      t.textContent = String(e);
      axis.append(t);
    }
    const xl = svg("text", {
      x: (m.l + W - m.r) / 2,
      y: H - 8,
      "text-anchor": "middle",
      class: "axis-label",
    });
    xl.textContent = "time per render, ms (median)";
    const yl = svg("text", {
      x: 14,
      y: (m.t + H - m.b) / 2,
      "text-anchor": "middle",
      transform: `rotate(-90 14 ${(m.t + H - m.b) / 2})`,
      class: "axis-label",
    });
    yl.textContent = "RMSE vs reference, levels (log)";
    axis.append(xl, yl);
    root.append(axis);
    // Pareto front as a step line
    const front = rows.filter((r) => r.pareto).sort((a, b) => a.ms - b.ms);
    if (front.length > 1) {
      let d = "";
      front.forEach((r, i) => {
        d += `${i === 0 ? "M" : "L"}${x(r.ms).toFixed(1)},${y(r.error.rmse).toFixed(1)}`;
      });
      root.append(svg("path", { d, class: "front-line" }));
    }
    const eff = this.host.effective();
    this.order = rows.map((_, i) => i).sort((a, b) => (rows[a]?.ms ?? 0) - (rows[b]?.ms ?? 0));
    rows.forEach((r, i) => {
      const c = svg("circle", {
        cx: x(r.ms).toFixed(1),
        cy: y(r.error.rmse).toFixed(1),
        r: r.pareto ? 6 : 4,
        fill: COLOURS[r.setting.offset] ?? "#ccc",
        class: `pt${r.pareto ? " pareto" : ""}${i === this.current ? " current" : ""}${eff && sameSetting(r.setting, eff) ? " applied" : ""}`,
        "data-testid": "speed-point",
        "data-index": i,
        "data-pareto": String(r.pareto),
        "data-max-depth": r.setting.max_depth,
        "data-offset": r.setting.offset,
        "data-min-contribution": r.setting.min_contribution,
      });
      const title = svg("title");
      title.textContent = `${settingLabel(r.setting)}: ${f(r.ms)} ms, RMSE ${f(r.error.rmse, 3)}`;
      c.append(title);
      c.addEventListener("mouseenter", () => this.showTip(i));
      c.addEventListener("mouseleave", () => {
        if (this.current !== i) this.tip.hidden = true;
      });
      c.addEventListener("click", () => {
        this.current = i;
        this.apply(r);
        this.showTip(i);
      });
      root.append(c);
    });
    // legend
    const lg = svg("g", { class: "legend", transform: `translate(${W - m.r - 250}, ${m.t + 6})` });
    ["robust", "fixed", "none"]
      .filter((o) => this.grid.offsets.includes(o as never))
      .forEach((o, k) => {
        lg.append(svg("circle", { cx: k * 72 + 6, cy: 0, r: 5, fill: COLOURS[o] ?? "#ccc" }));
        const t = svg("text", { x: k * 72 + 15, y: 4 });
        t.textContent = o;
        lg.append(t);
      });
    root.append(lg);
    root.addEventListener("keydown", (ev) => this.onKey(ev));
    root.addEventListener("mouseleave", () => {
      if (this.current < 0) this.tip.hidden = true;
    });
    root.addEventListener("blur", () => {
      this.tip.hidden = true;
    });
    this.plotBox.replaceChildren(root);
  }

  private onKey(ev: KeyboardEvent): void {
    if (!this.rows.length) return;
    const pos = this.order.indexOf(this.current);
    const frontOrder = this.order.filter((i) => this.rows[i]?.pareto);
    let next: number | undefined;
    switch (ev.key) {
      case "ArrowRight":
      case "ArrowUp":
        next = this.order[Math.min(this.order.length - 1, pos + 1)];
        break;
      case "ArrowLeft":
      case "ArrowDown":
        next = this.order[Math.max(0, pos < 0 ? 0 : pos - 1)];
        break;
      case "Home":
        next = this.order[0];
        break;
      case "End":
        next = this.order.at(-1);
        break;
      case "PageDown":
      case "PageUp": {
        const cur = this.rows[this.current]?.ms ?? (ev.key === "PageDown" ? -1 : Infinity);
        next =
          ev.key === "PageDown"
            ? (frontOrder.find((i) => (this.rows[i]?.ms ?? 0) > cur) ?? frontOrder.at(-1))
            : ([...frontOrder].reverse().find((i) => (this.rows[i]?.ms ?? 0) < cur) ?? frontOrder[0]);
        break;
      }
      case "Enter":
      case " ": {
        const r = this.rows[this.current];
        if (r) this.apply(r);
        ev.preventDefault();
        return;
      }
      default:
        return;
    }
    ev.preventDefault();
    if (next === undefined) return;
    this.current = next;
    for (const c of this.plotBox.querySelectorAll("circle.pt"))
      c.classList.toggle("current", c.getAttribute("data-index") === String(next));
    this.showTip(next);
  }

  private showTip(i: number): void {
    const r = this.rows[i];
    if (!r) return;
    const c = r.counts;
    this.tip.replaceChildren(
      el("strong", {}, settingLabel(r.setting)),
      el("br"),
      `${f(r.ms)} ms · ${r.rays.toLocaleString("en")} rays (primary ${c[0]}, reflected ${c[1]}, transmitted ${c[2]}, shadow ${c[3]})`,
      el("br"),
      `max ${r.error.max_diff} levels · RMSE ${f(r.error.rmse, 3)} · ${pct(r.error.share_over_one)} of pixels > 1 level`,
      r.pareto ? el("span", { class: "tag" }, "Pareto front") : "",
    );
    const pt = this.plotBox.querySelector<SVGCircleElement>(`circle[data-index="${i}"]`);
    const box = this.plotBox.getBoundingClientRect();
    if (pt) {
      const b = pt.getBoundingClientRect();
      const left = Math.min(box.width - 320, Math.max(0, b.left - box.left + 12));
      this.tip.style.left = `${left}px`;
      this.tip.style.top = `${Math.max(0, b.top - box.top - 70)}px`;
    }
    this.tip.hidden = false;
  }

  private showSummary(s: SweepSummary, o: SweepOutcome): void {
    const box = this.summaryBox;
    box.replaceChildren();
    const nc = s.noCutoff;
    const rec = s.recommended;
    const headline = el("p", { class: "headline", "data-testid": "speed-headline" });
    const c256 =
      s.cutoffs.find((r) => Math.abs(r.setting.min_contribution - 1 / 256) < 1e-12) ?? s.cutoffs[0];
    // A cutoff that saves (almost) no rays saves no time either: timing noise is all that differs.
    if (nc && c256 && c256.rays >= 0.98 * nc.rays) {
      headline.append(
        el("strong", {}, "min_contribution cuts (almost) nothing here: "),
        `few rays of this scene fall below a weight of ${cutoffLabel(c256.setting.min_contribution)} before max_depth ${s.deepest} stops them, so that cutoff casts about the same rays (${c256.rays.toLocaleString("en")} against ${nc.rays.toLocaleString("en")}) and the time difference is noise; here only max_depth trades speed for error. Try the classroom lesson (or the full grid), where weights shrink at every bounce.`,
      );
    } else if (nc && c256) {
      const saved = 1 - c256.ms / nc.ms;
      headline.append(
        el("strong", {}, "The cutoff buys most of the speed for almost none of the error: "),
        `at max_depth ${s.deepest}, min_contribution ${cutoffLabel(c256.setting.min_contribution)} takes ${f(c256.ms)} ms instead of ${f(nc.ms)} ms (${saved >= 0 ? "−" : "+"}${Math.abs(100 * saved).toFixed(0)} % time, ${(100 * (1 - c256.rays / Math.max(1, nc.rays))).toFixed(0)} % fewer rays) `,
        `for an RMSE of ${f(c256.error.rmse, 3)} instead of ${f(nc.error.rmse, 3)} levels (largest difference ${c256.error.max_diff}, ${pct(c256.error.share_over_one)} of pixels more than one level off).`,
      );
    }
    box.append(headline);
    const ref = el(
      "p",
      {},
      `Reference (robust, max_depth 32, no cutoff; its render split over the workers, time summed): ${f(s.reference.ms)} ms, ${s.reference.rays.toLocaleString("en")} rays at ${o.camera.width}×${o.camera.height}. `,
    );
    if (rec)
      ref.append(
        "Fastest robust setting within one level on 99.9 % of pixels: ",
        el("strong", { "data-testid": "speed-recommended" }, settingLabel(rec.setting)),
        `, ${f(rec.ms)} ms (${(s.reference.ms / Math.max(1e-6, rec.ms)).toFixed(1)}× faster than the reference), RMSE ${f(rec.error.rmse, 3)}, max ${rec.error.max_diff} levels.`,
      );
    box.append(ref);
    if (nc && s.cutoffs.length) {
      const t = el("table", { class: "mini" });
      t.append(
        el(
          "thead",
          {},
          el(
            "tr",
            {},
            ...[
              `robust, max_depth ${s.deepest}: min_contribution`,
              "ms",
              "rays",
              "RMSE",
              "max",
              "> 1 level",
            ].map((h) => el("th", { scope: "col" }, h)),
          ),
        ),
      );
      const body = el("tbody");
      for (const r of [nc, ...s.cutoffs])
        body.append(
          el(
            "tr",
            {},
            el("th", { scope: "row" }, cutoffLabel(r.setting.min_contribution)),
            el("td", {}, f(r.ms)),
            el("td", {}, r.rays.toLocaleString("en")),
            el("td", {}, f(r.error.rmse, 3)),
            el("td", {}, String(r.error.max_diff)),
            el("td", {}, pct(r.error.share_over_one)),
          ),
        );
      t.append(body);
      box.append(t);
    }
  }

  private showTable(rows: SweepRow[]): void {
    const front = rows.filter((r) => r.pareto).sort((a, b) => a.ms - b.ms);
    const t = el("table", { class: "mini", "data-testid": "speed-pareto" });
    t.append(
      el("caption", {}, `Pareto front (${front.length} settings, fastest first)`),
      el(
        "thead",
        {},
        el(
          "tr",
          {},
          ...[
            "offset",
            "max_depth",
            "min_contribution",
            "ms",
            "rays (p / r / t / s)",
            "max",
            "RMSE",
            "> 1 level",
            "",
          ].map((h) => el("th", { scope: "col" }, h)),
        ),
      ),
    );
    const body = el("tbody");
    for (const r of front) {
      const b = el("button", { type: "button", class: "small" }, "Apply");
      b.setAttribute("aria-label", `Apply ${settingLabel(r.setting)}`);
      b.addEventListener("click", () => this.apply(r));
      const c = r.counts;
      body.append(
        el(
          "tr",
          {},
          el("td", {}, r.setting.offset),
          el("td", {}, String(r.setting.max_depth)),
          el("td", {}, cutoffLabel(r.setting.min_contribution)),
          el("td", {}, f(r.ms)),
          el("td", {}, `${r.rays.toLocaleString("en")} (${c[0]} / ${c[1]} / ${c[2]} / ${c[3]})`),
          el("td", {}, String(r.error.max_diff)),
          el("td", {}, f(r.error.rmse, 3)),
          el("td", {}, pct(r.error.share_over_one)),
          el("td", {}, b),
        ),
      );
    }
    t.append(body);
    this.tableBox.replaceChildren(t);
  }
}

function niceStep(raw: number): number {
  const p = 10 ** Math.floor(Math.log10(raw));
  const m = raw / p;
  return (m < 1.5 ? 1 : m < 3.5 ? 2 : m < 7.5 ? 5 : 10) * p;
}
