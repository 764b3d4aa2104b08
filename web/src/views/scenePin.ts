// A pinned revision: the scene text an instructor kept as the A/B comparison's B ("Pin this scene
// as B") while going on editing A, compared with ab=scene:pinned. It is kept per lesson in
// localStorage (like the editor's edits), so a reload keeps it, and it travels in a copied link as
// a second fragment field beside the edited scene: `#scene=<A>&sceneb=<B>`, the same format
// (edit/sceneLink.ts: deflate-raw + base64url) read under the same limits, then validated by the
// core before it is used. A pin that came with a link is shown without replacing the receiver's
// own stored pin until they pin a revision of their own (docs/aov.md, docs/sharing.md). Pure apart
// from the storage it is given (scenePin.test.ts).

import { diagnosticText } from "../core/errors";
import type { ValidationResult } from "../core/types";
import { decodeScene, fragmentField } from "../edit/sceneLink";

/** The fragment field of the pinned revision: `#sceneb=<data>`. */
export const PIN_FRAGMENT_KEY = "sceneb";

const KEY = "raytreelab:pin:";

/**
 * The longest pinned text kept in localStorage, characters (the editor keeps edits up to
 * 1,000,000 characters for text and last valid text together; a pin is one text). A larger pin (an
 * imported mesh) lives in the page only.
 */
export const MAX_STORED_PIN_CHARS = 500_000;

export interface ScenePin {
  /** The pinned scene text (it loaded in the core when it was pinned, or was validated from a link). */
  text: string;
  /** The lesson it was pinned on (a pin belongs to one lesson, like an edit). */
  lessonId: string | null;
  /** Pinned here ("pin", kept in localStorage) or came with the link ("link", not stored). */
  from: "pin" | "link";
  /** When it was pinned, ms since the epoch (0 when unknown: a pin from a link). */
  at: number;
}

export function loadPin(storage: Storage | null, lessonId: string): ScenePin | null {
  try {
    const raw = storage?.getItem(KEY + lessonId);
    if (!raw) return null;
    const v = JSON.parse(raw) as Partial<{ text: unknown; at: unknown }>;
    if (typeof v.text === "string" && v.text !== "")
      return { text: v.text, lessonId, from: "pin", at: typeof v.at === "number" ? v.at : 0 };
  } catch {
    // unreadable: ignore
  }
  return null;
}

/** Keeps (or with null forgets) a lesson's pin; returns false when it was too large to keep. */
export function savePin(storage: Storage | null, lessonId: string, pin: ScenePin | null): boolean {
  const tooLarge = pin !== null && pin.text.length > MAX_STORED_PIN_CHARS;
  try {
    if (pin === null || tooLarge) storage?.removeItem(KEY + lessonId);
    else storage?.setItem(KEY + lessonId, JSON.stringify({ text: pin.text, at: pin.at }));
  } catch {
    // storage full or blocked: the pin still lives in the page
  }
  return !tooLarge;
}

/** How the errors about a link's pinned revision begin. */
export const PIN_LINK_WHAT = `The pinned revision B in this link (#${PIN_FRAGMENT_KEY}=)`;

/**
 * The pinned revision a location hash carries: its text once the core's validator accepts it, why
 * it was refused (the fragment's limits, then the scene's errors, at most three, with their line),
 * or null when the hash has none. Never throws.
 */
export async function pinFromLink(
  hash: string,
  validate: (text: string) => Promise<ValidationResult>,
): Promise<{ text: string } | { error: string } | null> {
  const data = fragmentField(hash, PIN_FRAGMENT_KEY);
  if (data === null) return null;
  const r = await decodeScene(data, undefined, PIN_LINK_WHAT);
  if ("error" in r) return r;
  let v: ValidationResult;
  try {
    v = await validate(r.text);
  } catch (e) {
    return { error: `${PIN_LINK_WHAT} could not be checked: ${(e as Error).message}` };
  }
  if (v.ok) return { text: r.text };
  const lines = v.errors.slice(0, 3).map(diagnosticText);
  const more = v.errors.length > 3 ? ` (and ${v.errors.length - 3} more)` : "";
  return { error: `${PIN_LINK_WHAT} is not a valid scene: ${lines.join("; ")}${more}` };
}

/** "pinned 14:03", or "from the link". */
export function pinLabel(pin: ScenePin): string {
  if (pin.from === "link" || !pin.at) return "the revision pinned in the link";
  const d = new Date(pin.at);
  const hm = `${String(d.getHours()).padStart(2, "0")}:${String(d.getMinutes()).padStart(2, "0")}`;
  return `the revision pinned at ${hm}`;
}
