// The labs' part of the URL: lab=epsilon|speed (comma-separated when both are open), preset=<id>,
// highlight=1 and sweep=small. Kept apart from urlState.ts (the view's state) and appended to its
// query, so a link reopens the lab with the same preset and highlight. Pure (labState.test.ts).

export type LabName = "epsilon" | "speed";
const LABS: readonly LabName[] = ["epsilon", "speed"];
const PRESET_ID = /^[a-z0-9][a-z0-9-]*$/;

export interface LabState {
  labs: LabName[];
  preset: string | null;
  highlight: boolean;
  /** The reduced sweep grid (tests, slow machines). */
  smallSweep: boolean;
}

export const emptyLabState = (): LabState => ({
  labs: [],
  preset: null,
  highlight: false,
  smallSweep: false,
});

export function parseLabState(search: string): { state: LabState; problems: string[] } {
  const q = new URLSearchParams(search.startsWith("?") ? search.slice(1) : search);
  const state = emptyLabState();
  const problems: string[] = [];
  const lab = q.get("lab");
  if (lab !== null) {
    for (const part of lab.split(",")) {
      if (part === "") continue;
      if ((LABS as readonly string[]).includes(part)) {
        if (!state.labs.includes(part as LabName)) state.labs.push(part as LabName);
      } else problems.push(`lab=${lab}: expected ${LABS.join(" or ")}`);
    }
  }
  const preset = q.get("preset");
  if (preset !== null) {
    if (PRESET_ID.test(preset)) state.preset = preset;
    else problems.push(`preset=${preset}: not a preset name`);
  }
  const hl = q.get("highlight");
  if (hl !== null) {
    if (hl === "1" || hl === "on" || hl === "true") state.highlight = true;
    else if (!(hl === "0" || hl === "off" || hl === "false"))
      problems.push(`highlight=${hl}: expected 1 or 0`);
  }
  const sweep = q.get("sweep");
  if (sweep !== null) {
    if (sweep === "small") state.smallSweep = true;
    else if (sweep !== "full") problems.push(`sweep=${sweep}: expected small or full`);
  }
  return { state, problems };
}

/** The lab's parameters, in order, for appending to the view's query. */
export function labParams(s: LabState): [string, string][] {
  const out: [string, string][] = [];
  if (s.labs.length) out.push(["lab", LABS.filter((l) => s.labs.includes(l)).join(",")]);
  if (s.preset !== null) out.push(["preset", s.preset]);
  if (s.highlight) out.push(["highlight", "1"]);
  if (s.smallSweep) out.push(["sweep", "small"]);
  return out;
}

/** Appends params to a query string ("" or "?a=b…"), replacing keys already there. */
export function withParams(query: string, params: [string, string][]): string {
  const q = new URLSearchParams(query.startsWith("?") ? query.slice(1) : query);
  for (const [k, v] of params) q.set(k, v);
  const s = q.toString().replace(/%2C/g, ",");
  return s ? `?${s}` : "";
}
