// The "copy embed code" snippet: an <iframe> of embed.html showing this view (lesson, pixel, step and
// tracer settings, and an edited scene in the #scene= fragment), sized to the image.
import { withSceneFragment } from "../edit/sceneLink";
import { withParams } from "../labs/labState";
import { serializeState, type UrlState } from "../lib/urlState";
import { packParam, withPackParam } from "../teach/pack";
import { PIN_FRAGMENT_KEY } from "../views/scenePin";

const escapeAttr = (s: string) =>
  s.replace(/&/g, "&amp;").replace(/"/g, "&quot;").replace(/</g, "&lt;").replace(/>/g, "&gt;");

/**
 * The embed page's URL for a state, next to the page at `pageHref` (its lesson pack and its
 * whole-image view and A/B setting, `view=`, `ab=`, `abmode=`, kept); `sceneData`: an edited
 * scene's #scene= data (edit/sceneLink.ts); `pinData`: the A/B's pinned revision's #sceneb= data.
 */
export function embedUrl(
  pageHref: string,
  state: UrlState,
  sceneData: string | null = null,
  pinData: string | null = null,
): string {
  let q = withPackParam(
    serializeState({ ...state, orbit: null, workers: null, presenter: false }),
    packParam(new URL(pageHref).search),
  );
  // The whole-image view and the A/B setting of the page's link (views/viewState.ts).
  const page = new URL(pageHref).searchParams;
  const views: [string, string][] = [];
  for (const k of ["view", "ab", "abmode"]) {
    const v = page.get(k);
    if (v !== null) views.push([k, v]);
  }
  if (views.length) q = withParams(q, views).replace(/%3A/g, ":");
  return withSceneFragment(new URL(`embed.html${q}`, pageHref).href, sceneData, [
    [PIN_FRAGMENT_KEY, pinData],
  ]);
}

export function embedSnippet(
  pageHref: string,
  state: UrlState,
  width: number,
  height: number,
  title?: string,
  sceneData: string | null = null,
  pinData: string | null = null,
): string {
  // room for the minimal stepper under the image
  const h = Math.round(height + 64);
  return `<iframe src="${escapeAttr(embedUrl(pageHref, state, sceneData, pinData))}" width="${Math.round(width)}" height="${h}" style="border:0;max-width:100%" loading="lazy" title="${escapeAttr(`Ray Tree Lab: ${title ?? "ray tree"}`)}"></iframe>`;
}
