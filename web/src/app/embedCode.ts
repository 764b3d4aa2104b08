// The "copy embed code" snippet: an <iframe> of embed.html showing this view (lesson, pixel, step and
// tracer settings, and an edited scene in the #scene= fragment), sized to the image.
import { withSceneFragment } from "../edit/sceneLink";
import { serializeState, type UrlState } from "../lib/urlState";

const escapeAttr = (s: string) =>
  s.replace(/&/g, "&amp;").replace(/"/g, "&quot;").replace(/</g, "&lt;").replace(/>/g, "&gt;");

/** The embed page's URL for a state, next to the page at `pageHref`; `sceneData`: an edited scene's
 * #scene= data (edit/sceneLink.ts). */
export function embedUrl(pageHref: string, state: UrlState, sceneData: string | null = null): string {
  const q = serializeState({ ...state, orbit: null, workers: null, presenter: false });
  return withSceneFragment(new URL(`embed.html${q}`, pageHref).href, sceneData);
}

export function embedSnippet(
  pageHref: string,
  state: UrlState,
  width: number,
  height: number,
  title?: string,
  sceneData: string | null = null,
): string {
  // room for the minimal stepper under the image
  const h = Math.round(height + 64);
  return `<iframe src="${escapeAttr(embedUrl(pageHref, state, sceneData))}" width="${Math.round(width)}" height="${h}" style="border:0;max-width:100%" loading="lazy" title="${escapeAttr(`Ray Tree Lab: ${title ?? "ray tree"}`)}"></iframe>`;
}
