// The scene a link brings (docs/sharing.md): the #scene= fragment (sceneLink.ts) wins over
// ?scene=URL (sceneFetch.ts). Both pages (the app and embed.html) read it the same way; the text is
// then loaded like any scene, so the core validates it and its errors show like the editor's.
import { fetchScene, sceneUrl } from "./sceneFetch";
import { decodeScene, sceneFragment } from "./sceneLink";

/** A scene from a link: its text and where it came from (for the status line). */
export interface SharedScene {
  text: string;
  source: string;
  /** Whether the core accepted it (set by the app after validating; an invalid one is shown with
   * its errors over the lesson's scene). */
  valid?: boolean;
}

/** The link's scene, why it could not be read, or null when the link has none. */
export async function incomingScene(
  hash: string,
  sceneParam: string | null,
  pageHref: string,
  fetchImpl?: typeof fetch,
): Promise<SharedScene | { error: string } | null> {
  const data = sceneFragment(hash);
  if (data !== null) {
    const r = await decodeScene(data);
    return "error" in r ? r : { text: r.text, source: "the link" };
  }
  if (sceneParam === null) return null;
  const u = sceneUrl(sceneParam, pageHref);
  if ("error" in u) return u;
  const r = await fetchScene(u.url, fetchImpl ? { fetch: fetchImpl } : {});
  return "error" in r ? r : { text: r.text, source: r.url };
}
