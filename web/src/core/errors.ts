// The core's errors as the page shows them. Every throwing wasm call throws one shape, the JSON
// of a `CoreError` {errors, warnings} (docs/wasm-api.md); anything else that fails (a wasm trap, a
// worker that broke) arrives as plain text and is shown as one line.
import type { CoreError, Diagnostic } from "./types";

export interface ErrorReport {
  errors: Diagnostic[];
  warnings: Diagnostic[];
  /** Text that was not a CoreError (e.g. a worker failure). */
  text: string | null;
}

const isDiag = (d: unknown): d is Diagnostic =>
  !!d && typeof d === "object" && typeof (d as Diagnostic).message === "string";

/** A CoreError's JSON, or null when `text` is something else. */
export function parseCoreError(text: string): CoreError | null {
  let v: unknown;
  try {
    v = JSON.parse(text);
  } catch {
    return null;
  }
  if (!v || typeof v !== "object" || Array.isArray(v)) return null;
  const { errors, warnings } = v as Partial<CoreError>;
  if (!Array.isArray(errors) || !Array.isArray(warnings)) return null;
  if (!errors.every(isDiag) || !warnings.every(isDiag)) return null;
  if (errors.length === 0 && warnings.length === 0) return null;
  return { errors, warnings };
}

export function parseErrorText(text: string): ErrorReport {
  const e = parseCoreError(text);
  return e ? { ...e, text: null } : { errors: [], warnings: [], text };
}

export function diagnosticText(d: Diagnostic): string {
  const where = d.line != null ? ` (line ${d.line}${d.column != null ? `, column ${d.column}` : ""})` : "";
  return `${d.path ? `${d.path}: ` : ""}${d.message}${where}`;
}

/** A failure's text as lines to show: one per error diagnostic (plain text as one line), and the warnings. */
export function errorLines(text: string): { errors: string[]; warnings: Diagnostic[] } {
  const r = parseErrorText(text);
  const errors = r.errors.map(diagnosticText);
  if (r.text !== null) errors.push(r.text);
  return { errors, warnings: r.warnings };
}
