// A scene carried in a link's fragment: `#scene=` + base64url(deflate-raw(UTF-8 scene text)), made and
// read with the browser's CompressionStream / DecompressionStream (no library, nothing for the CSP to
// allow). The fragment is never sent to a server, so a link holds an edited scene without any
// hosting. A fragment is untrusted input, like a scene file: its length is checked before it is
// decoded, the inflated text is capped while it streams out (a deflate bomb stops at the cap, it is
// never inflated whole), and the text is then validated by the core like any other scene.
// docs/sharing.md documents the format and these limits.

import { readCapped } from "../lib/readCapped";

/** The fragment's key: `#scene=<data>`. */
export const SCENE_FRAGMENT_KEY = "scene";

/**
 * The longest link "Copy link" and "Copy embed code" make, characters. Browsers accept far longer
 * URLs (Chromium 2 MB), but links travel through mail, chat, learning platforms and slide tools that
 * cut or refuse long ones; 8,192 characters hold every lesson's scene (under 1,000 each) and edited
 * scenes of 15–30 KB of JSON. Past it the scene goes as a file.
 */
export const MAX_LINK_CHARS = 8_192;

/** The longest `#scene=` data read, characters (checked before decoding anything). */
export const MAX_FRAGMENT_CHARS = 64 * 1024;

/**
 * The largest scene text a fragment may inflate to, bytes. Deflate compresses up to ~1000:1, so
 * 64 K characters of fragment could otherwise expand to ~48 MB; a scene that fits a link is far
 * below this.
 */
export const MAX_LINK_SCENE_BYTES = 1024 * 1024;

const FORMAT = "deflate-raw" as CompressionFormat;

function toBase64Url(bytes: Uint8Array): string {
  let bin = "";
  const CHUNK = 0x8000;
  for (let i = 0; i < bytes.length; i += CHUNK)
    bin += String.fromCharCode(...bytes.subarray(i, Math.min(bytes.length, i + CHUNK)));
  return btoa(bin).replace(/\+/g, "-").replace(/\//g, "_").replace(/=+$/, "");
}

/**
 * The bytes of base64url text, or null when it is not base64url. Also read as sent on by tools
 * that rewrite links: percent-encoded (a chat or mail client), with `=` padding, or in plain
 * base64's alphabet (`+` and `/`); each maps to the same bytes.
 */
function fromBase64Url(sent: string): Uint8Array | null {
  let s = sent;
  if (s.includes("%")) {
    try {
      s = decodeURIComponent(s);
    } catch {
      return null;
    }
  }
  s = s.replace(/=+$/, "");
  if (!/^[A-Za-z0-9_+/-]*$/.test(s) || s.length % 4 === 1) return null;
  s = s.replace(/\+/g, "-").replace(/\//g, "_");
  const b64 = s.replace(/-/g, "+").replace(/_/g, "/") + "===".slice((s.length + 3) % 4);
  try {
    const bin = atob(b64);
    const out = new Uint8Array(bin.length);
    for (let i = 0; i < bin.length; i++) out[i] = bin.charCodeAt(i);
    return out;
  } catch {
    return null;
  }
}

/** The fragment data (without `#scene=`) for a scene text. */
export async function encodeScene(text: string): Promise<string> {
  const bytes = new TextEncoder().encode(text);
  const stream = new Blob([bytes]).stream().pipeThrough(new CompressionStream(FORMAT));
  const packed = await readCapped(stream, Number.POSITIVE_INFINITY);
  return toBase64Url(packed as Uint8Array);
}

export type DecodedScene = { text: string } | { error: string };

const kb = (n: number) => `${Math.round(n / 1024).toLocaleString("en")} KB`;

/**
 * The scene text in fragment data, or why it cannot be read. `what` names the field in the errors
 * (another field of the same format, e.g. the A/B comparison's pinned revision `#sceneb=`, is read
 * under the same limits).
 */
export async function decodeScene(
  data: string,
  maxBytes = MAX_LINK_SCENE_BYTES,
  what = `The scene in this link (#${SCENE_FRAGMENT_KEY}=)`,
): Promise<DecodedScene> {
  const bad = (why: string) => ({ error: `${what} ${why}` });
  if (data.length > MAX_FRAGMENT_CHARS)
    return bad(
      `is ${data.length.toLocaleString("en")} characters long; links may carry up to ${MAX_FRAGMENT_CHARS.toLocaleString("en")}.`,
    );
  const bytes = fromBase64Url(data);
  if (!bytes || bytes.length === 0) return bad("is not base64url data: the link may have been cut short.");
  let out: Uint8Array | "too-large";
  try {
    const stream = new Blob([bytes as BlobPart]).stream().pipeThrough(new DecompressionStream(FORMAT));
    out = await readCapped(stream, maxBytes);
  } catch {
    return bad("is not deflate data: the link may have been cut short or changed.");
  }
  if (out === "too-large")
    return bad(`inflates to more than ${kb(maxBytes)}; scenes in links may be up to ${kb(maxBytes)}.`);
  try {
    return { text: new TextDecoder("utf-8", { fatal: true }).decode(out) };
  } catch {
    return bad("is not UTF-8 text.");
  }
}

/** The `#scene=` data of a location hash, or null when it has none. */
export function sceneFragment(hash: string): string | null {
  return fragmentField(hash, SCENE_FRAGMENT_KEY);
}

/** The data of field `key` in a location hash (`#a=…&b=…`), or null when it has none. */
export function fragmentField(hash: string, key: string): string | null {
  const h = hash.startsWith("#") ? hash.slice(1) : hash;
  for (const part of h.split("&")) {
    const eq = part.indexOf("=");
    if (eq > 0 && part.slice(0, eq) === key) return part.slice(eq + 1);
  }
  return null;
}

/**
 * A location hash with field `key` set to `data` (or removed, with null), the other fields kept in
 * their order; "" when no field is left.
 */
export function withFragmentField(hash: string, key: string, data: string | null): string {
  const h = hash.startsWith("#") ? hash.slice(1) : hash;
  const parts = h.split("&").filter((p) => p !== "" && p.slice(0, p.indexOf("=")) !== key);
  if (data !== null) parts.push(`${key}=${data}`);
  return parts.length ? `#${parts.join("&")}` : "";
}

/**
 * `href` with its fragment replaced by `#scene=<data>` (or removed, with null). `extra`: further
 * fields of the same format after it (the A/B comparison's pinned revision, `sceneb`), each left
 * out when its data is null.
 */
export function withSceneFragment(
  href: string,
  data: string | null,
  extra: readonly (readonly [string, string | null])[] = [],
): string {
  const u = new URL(href);
  const parts = [[SCENE_FRAGMENT_KEY, data] as const, ...extra]
    .filter(([, d]) => d !== null)
    .map(([k, d]) => `${k}=${d}`);
  u.hash = parts.join("&");
  return u.href;
}
