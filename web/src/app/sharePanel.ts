// Sharing the view: "Copy link to this view" (the link also shown in a read-only field), "Copy embed
// code" (an iframe of embed.html for slides) and "Export PNG" (the image with its ray overlay). An
// edited scene travels in the link itself, compressed into the #scene= fragment (edit/sceneLink.ts);
// when that link would be longer than MAX_LINK_CHARS the scene is downloaded as a file instead, with
// a message saying so, and the link opens the lesson's own scene (docs/sharing.md).

import { encodeScene, MAX_LINK_CHARS, withSceneFragment } from "../edit/sceneLink";
import { compositeCanvas, downloadPng, exportFileName } from "../lib/exportPng";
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
}

/**
 * The link to a view: `base` (a URL without the scene) plus the edited scene's #scene= fragment when
 * there is one and the whole link fits in MAX_LINK_CHARS.
 */
export function linkWithScene(base: string, sceneData: string | null): ShareLink {
  const plain = withSceneFragment(base, null);
  if (sceneData === null) return { href: plain, tooLong: null };
  const full = withSceneFragment(base, sceneData);
  return full.length <= MAX_LINK_CHARS
    ? { href: full, tooLong: null }
    : { href: plain, tooLong: full.length };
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
      const link = linkWithScene(location.href, await this.sceneData());
      if (e.shareBox) e.shareBox.hidden = false;
      if (e.shareLink) e.shareLink.value = link.href;
      this.note(link.tooLong, "link");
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
    btn?.addEventListener("click", async () => {
      const info = this.app.info;
      const data = await this.sceneData();
      const fits = data === null || embedUrl(location.href, this.app.view, data).length <= MAX_LINK_CHARS;
      const code = embedSnippet(
        location.href,
        this.app.view,
        info?.camera.width ?? 480,
        info?.camera.height ?? 360,
        this.app.state.lesson?.title,
        fits ? data : null,
      );
      if (e.embedBox && e.embedCode) {
        e.embedBox.hidden = false;
        e.embedCode.value = code;
        e.embedCode.select();
      }
      this.note(fits ? null : embedUrl(location.href, this.app.view, data).length, "embed code");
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

  /** Says the scene was left out of a link of `length` characters (null: clears the note), and
   * downloads the scene file so it can be sent along. */
  private note(length: number | null, what: "link" | "embed code"): void {
    const box = this.e.shareNote;
    if (!box) return;
    if (length === null) {
      box.hidden = true;
      box.replaceChildren();
      return;
    }
    if (this.e.shareBox) this.e.shareBox.hidden = false;
    box.hidden = false;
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

  /** Downloads the scene in view as a file. */
  download(): void {
    const a = document.createElement("a");
    a.href = URL.createObjectURL(new Blob([this.app.state.sceneJson], { type: "application/json" }));
    a.download = `${this.app.view.lesson ?? "scene"}.scene.json`;
    document.body.append(a);
    a.click();
    a.remove();
    window.setTimeout(() => URL.revokeObjectURL(a.href), 10_000);
  }
}
