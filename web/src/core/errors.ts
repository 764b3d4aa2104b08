// Turning the core's error text (validation report JSON, Diagnostic[] JSON, or plain text) into lines.
import type { Diagnostic, ValidationResult } from "./types";

export interface ErrorReport {
  errors: Diagnostic[];
  warnings: Diagnostic[];
  /** Text that was not a diagnostic (e.g. a worker failure). */
  text: string | null;
}

const isDiag = (d: unknown): d is Diagnostic =>
  !!d && typeof d === "object" && typeof (d as Diagnostic).message === "string";

export function parseErrorText(text: string): ErrorReport {
  try {
    const v: unknown = JSON.parse(text);
    if (Array.isArray(v) && v.every(isDiag)) return { errors: v, warnings: [], text: null };
    if (v && typeof v === "object" && "errors" in v) {
      const r = v as ValidationResult;
      const errors = Array.isArray(r.errors) ? r.errors.filter(isDiag) : [];
      const warnings = Array.isArray(r.warnings) ? r.warnings.filter(isDiag) : [];
      if (errors.length || warnings.length) return { errors, warnings, text: null };
    }
  } catch {
    // not JSON: plain text below
  }
  return { errors: [], warnings: [], text };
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
