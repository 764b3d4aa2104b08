// Sharing the view: "Copy link to this view", "Copy embed code" (an iframe of embed.html for
// slides) and "Export PNG" (the image with its ray overlay).

import { compositeCanvas, downloadPng, exportFileName } from "../lib/exportPng";
import type { App } from "./app";
import { embedSnippet } from "./embedCode";

export interface ShareElements {
  copyLink: HTMLButtonElement;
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

export class SharePanel {
  constructor(
    private readonly app: App,
    e: ShareElements,
    /** Redraws the overlay at the current state before it is exported. */
    redraw: () => void,
  ) {
    e.copyLink.addEventListener("click", async () => {
      try {
        await navigator.clipboard.writeText(location.href);
        feedback(e.copyLink, "Link copied", "Copy link to this view");
      } catch {
        feedback(e.copyLink, "Copy failed: use the address bar", "Copy link to this view");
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
      const code = embedSnippet(
        location.href,
        this.app.view,
        info?.camera.width ?? 480,
        info?.camera.height ?? 360,
        this.app.state.lesson?.title,
      );
      if (e.embedBox && e.embedCode) {
        e.embedBox.hidden = false;
        e.embedCode.value = code;
        e.embedCode.select();
      }
      try {
        await navigator.clipboard.writeText(code);
        feedback(btn, "Embed code copied", "Copy embed code");
      } catch {
        feedback(btn, "Embed code below", "Copy embed code");
      }
    });
  }
}
