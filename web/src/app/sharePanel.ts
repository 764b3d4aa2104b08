// Sharing the view: "Copy link to this view" (the link also shown in a read-only field), "Copy embed
// code" (an iframe of embed.html for slides) and "Export PNG" (the image with its ray overlay). An
// edited scene travels in the link itself, compressed into the #scene= fragment (edit/sceneLink.ts);
// when that link would be longer than MAX_LINK_CHARS the scene is downloaded as a file instead, with
// a message saying so, and the link opens the lesson's own scene (docs/sharing.md).

import { encodeScene, MAX_LINK_CHARS, withSceneFragment } from "../edit/sceneLink";
import { compositeCanvas, downloadPng, exportFileName } from "../lib/exportPng";
import { PIN_FRAGMENT_KEY } from "../views/scenePin";
import { isSceneAb } from "../views/viewState";
import type { App } from "./app";
import { embedSnippet, embedUrl } from "./embedCode";

export interface ShareElements {
  copyLink: HTMLButtonElement;
  /** The read-only field the copied link is put in (`[data-testid=share-link]`), and its box. */
  shareBox: HTMLElement | null;
  shareLink: HTMLInputElement | null;
  /** Why the scene is not in the link (too long), with the download button. */
  shareNote: HTMLElement | null;
  copyEmbed: HTMLButtonElement | null;
  embedBox: HTMLElement | null;
  embedCode: HTMLTextAreaElement | null;
  /** Closes the embed box (so does Esc in it), and the focus goes back to `copyEmbed`. */
  embedClose: HTMLButtonElement | null;
  exportPng: HTMLButtonElement | null;
  image: HTMLCanvasElement;
  overlay: HTMLCanvasElement;
}

/** A button's label says what happened for a moment (ms), then returns. */
const FEEDBACK_MS = 1800;

function feedback(btn: HTMLButtonElement, text: string, label: string): void {
  btn.textContent = text;
  window.setTimeout(() => {
    btn.textContent = label;
  }, FEEDBACK_MS);
}

/** What a link carries: `href`, and whether the edited scene had to be left out (too long). */
export interface ShareLink {
  href: string;
  /** The link with the scene would have had this many characters (null: it fits, or no edit). */
  tooLong: number | null;
  /** Set when the A/B's pinned revision (#sceneb=) had to be left out (the link keeps A's scene if it fits). */
  pinLeftOut?: true;
}

/**
 * The link to a view: `base` (a URL without the scene) plus the edited scene's #scene= fragment and
 * the A/B comparison's pinned revision's #sceneb= (`pinData`, views/scenePin.ts) when there are
 * some and the whole link fits in MAX_LINK_CHARS. Too long, the pin is left out first (the link's
 * own view, A, matters most), then the scene.
 */
export function linkWithScene(
  base: string,
  sceneData: string | null,
  pinData: string | null = null,
): ShareLink {
  const plain = withSceneFragment(base, null);
  if (sceneData === null && pinData === null) return { href: plain, tooLong: null };
  const full = withSceneFragment(base, sceneData, [[PIN_FRAGMENT_KEY, pinData]]);
  if (full.length <= MAX_LINK_CHARS) return { href: full, tooLong: null };
  if (pinData === null) return { href: plain, tooLong: full.length };
  const withA = withSceneFragment(base, sceneData);
  if (sceneData === null || withA.length <= MAX_LINK_CHARS)
    return { href: withA, tooLong: full.length, pinLeftOut: true };
  return { href: plain, tooLong: full.length, pinLeftOut: true };
}

export class SharePanel {
  private readonly e: ShareElements;

  constructor(
    private readonly app: App,
    e: ShareElements,
    /** Redraws the overlay at the current state before it is exported. */
    redraw: () => void,
  ) {
    this.e = e;
    e.copyLink.addEventListener("click", async () => {
      const label = "Copy link to this view";
      const sceneData = await this.sceneData();
      const link = linkWithScene(location.href, sceneData, await this.pinData());
      if (e.shareBox) e.shareBox.hidden = false;
      if (e.shareLink) e.shareLink.value = link.href;
      this.note(
        link.tooLong,
        "link",
        link.pinLeftOut === true && (sceneData === null || link.href.includes("#scene=")),
      );
      try {
        await navigator.clipboard.writeText(link.href);
        feedback(e.copyLink, link.tooLong ? "Link copied (without the scene)" : "Link copied", label);
      } catch {
        e.shareLink?.select();
        feedback(e.copyLink, "Copy failed: copy the link below", label);
      }
    });
    e.exportPng?.addEventListener("click", () => {
      redraw();
      const v = this.app.view;
      void downloadPng(compositeCanvas(e.image, e.overlay), exportFileName(v.lesson, v.pixel, v.step));
    });
    const btn = e.copyEmbed;
    const closeEmbed = () => {
      if (!e.embedBox || e.embedBox.hidden) return;
      e.embedBox.hidden = true;
      btn?.focus();
    };
    e.embedClose?.addEventListener("click", closeEmbed);
    e.embedBox?.addEventListener("keydown", (ev) => {
      if (ev.key === "Escape") {
        // the box's Esc closes the box and does nothing else (the stepper's Esc would stop stepping)
        ev.preventDefault();
        ev.stopPropagation();
        closeEmbed();
      }
    });
    btn?.addEventListener("click", async () => {
      const info = this.app.info;
      const data = await this.sceneData();
      const pin = await this.pinData();
      const fits =
        (data === null && pin === null) ||
        embedUrl(location.href, this.app.view, data, pin).length <= MAX_LINK_CHARS;
      // Too long with the pinned revision: the edited scene alone, if it fits.
      const fitsA = data === null || embedUrl(location.href, this.app.view, data).length <= MAX_LINK_CHARS;
      const code = embedSnippet(
        location.href,
        this.app.view,
        info?.camera.width ?? 480,
        info?.camera.height ?? 360,
        this.app.state.lesson?.title,
        fits || fitsA ? data : null,
        fits ? pin : null,
      );
      if (e.embedBox && e.embedCode) {
        e.embedBox.hidden = false;
        e.embedCode.value = code;
        e.embedCode.select();
      }
      this.note(
        fits ? null : embedUrl(location.href, this.app.view, data, pin).length,
        "embed code",
        !fits && fitsA && pin !== null,
      );
      try {
        await navigator.clipboard.writeText(code);
        feedback(
          btn,
          fits ? "Embed code copied" : "Embed code copied (without the scene)",
          "Copy embed code",
        );
      } catch {
        feedback(btn, "Embed code below", "Copy embed code");
      }
    });
  }

  /** Whether the scene in view is an edit the link must carry (not the lesson's, not a preset). */
  private edited(): boolean {
    const s = this.app.state;
    return s.customScene && s.preset === null && s.sceneJson !== "";
  }

  private async sceneData(): Promise<string | null> {
    return this.edited() ? encodeScene(this.app.state.sceneJson) : null;
  }

  /** The A/B's pinned revision as #sceneb= data, when B is the pinned revision (ab=scene:pinned). */
  private async pinData(): Promise<string | null> {
    const v = this.app.state.views;
    return isSceneAb(v.ab) && v.ab.value === "pinned" && v.pin ? encodeScene(v.pin.text) : null;
  }

  /** Says the scene was left out of a link of `length` characters (null: clears the note), and
   * downloads the scene file so it can be sent along. `pinOnly`: only the A/B's pinned revision
   * was left out (the link keeps the edited scene); its file is downloaded instead. */
  private note(length: number | null, what: "link" | "embed code", pinOnly = false): void {
    const box = this.e.shareNote;
    if (!box) return;
    if (length === null) {
      box.hidden = true;
      box.replaceChildren();
      return;
    }
    if (this.e.shareBox) this.e.shareBox.hidden = false;
    box.hidden = false;
    if (pinOnly) {
      const p = document.createElement("span");
      p.textContent = `The pinned revision B is too large for the ${what} as well: with it the ${what} would be ${length.toLocaleString("en")} characters, and links carry up to ${MAX_LINK_CHARS.toLocaleString("en")}. The ${what} keeps the edited scene (A) without B; B's file was downloaded — send it along (open it, "Pin this scene as B", then open the link).`;
      box.replaceChildren(p);
      this.download(this.app.state.views.pin?.text ?? "", "pinned-b");
      return;
    }
    const p = document.createElement("span");
    p.textContent = `The edited scene is too large for a link: the ${what} would be ${length.toLocaleString("en")} characters, and links carry up to ${MAX_LINK_CHARS.toLocaleString("en")}. The ${what} opens the lesson's own scene; the scene file was downloaded — send it along (it opens with "Open scene file…" under Scene JSON, or host it and link it with ?scene=URL). `;
    const again = document.createElement("button");
    again.type = "button";
    again.className = "small";
    again.dataset.testid = "share-download";
    again.textContent = "Download the scene file";
    again.addEventListener("click", () => this.download());
    box.replaceChildren(p, again);
    this.download();
  }

  /** Downloads the scene in view (or `text`, named `<lesson>.<suffix>.scene.json`) as a file. */
  download(text = this.app.state.sceneJson, suffix: string | null = null): void {
    const a = document.createElement("a");
    a.href = URL.createObjectURL(new Blob([text], { type: "application/json" }));
    a.download = `${this.app.view.lesson ?? "scene"}${suffix ? `.${suffix}` : ""}.scene.json`;
    document.body.append(a);
    a.click();
    a.remove();
    window.setTimeout(() => URL.revokeObjectURL(a.href), 10_000);
  }
}
