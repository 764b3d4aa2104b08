// Which revision is pinned as the A/B's B (scenePin.ts), over the page's life: "Pin this scene as
// B" keeps the scene in use (stored for its lesson), another lesson brings its own stored pin, and
// a pin that came with a link (#sceneb=) is read, checked by the core's validator and used without
// replacing the receiver's stored pin; it stays in the address bar while it is the pin in use and
// is taken out of it when another pin replaces it. The pin itself lives in the app's state
// (views.pin); this keeps it in step with the lesson, the storage and the link.

import type { ValidationResult } from "../core/types";
import { withFragmentField } from "../edit/sceneLink";
import type { ViewsHost } from "./host";
import { loadPin, PIN_FRAGMENT_KEY, pinFromLink, type ScenePin, savePin } from "./scenePin";

export class PinKeeper {
  /** The link's pinned revision: being read, or why it was refused (null: none, or it is in use). */
  linkPin: "reading" | { error: string } | null = null;

  constructor(
    private readonly app: ViewsHost,
    /** Where pins are kept per lesson (null: only in the page). */
    private readonly storage: Storage | null,
    /** Called when what the link's pin is changes (reading, refused) without the pin changing. */
    private readonly changed: () => void,
  ) {
    // A pin belongs to its lesson: another lesson brings its own stored pin (or none).
    app.store.watch(
      (st) => st.lesson,
      () => this.followLesson(),
    );
    this.followLesson();
  }

  /**
   * Pins the scene in use as B and makes B that pin (ab=scene:pinned). Returns whether it was kept
   * in storage (false: too large, it lives in the page only), or null when no scene is loaded.
   */
  pin(): boolean | null {
    const st = this.app.state;
    if (!st.scene || st.sceneJson === "") return null;
    const pin: ScenePin = {
      text: st.sceneJson,
      lessonId: st.lesson?.id ?? null,
      from: "pin",
      at: Date.now(),
    };
    const kept = pin.lessonId === null || savePin(this.storage, pin.lessonId, pin);
    this.dropLinkPin();
    this.app.setViews({ pin, ab: { option: "scene", value: "pinned" } });
    return kept;
  }

  /**
   * Reads the pinned revision a link carries (`#sceneb=`), checked by `validate` (the core's
   * validator) before it is used; a refused one is reported with its reason (and taken out of the
   * address bar). The link's pin is used for `lessonId` without replacing the pin stored for it.
   */
  async adoptLinkPin(
    hash: string,
    lessonId: string | null,
    validate: (text: string) => Promise<ValidationResult>,
  ): Promise<void> {
    if (!hash.includes(`${PIN_FRAGMENT_KEY}=`)) return;
    this.linkPin = "reading";
    this.changed();
    const r = await pinFromLink(hash, validate);
    if (r === null) {
      this.linkPin = null;
      return;
    }
    if ("error" in r) {
      this.linkPin = r;
      this.app.addUrlProblem(r.error);
      this.dropLinkPin();
      this.changed();
      return;
    }
    this.linkPin = null;
    const now = this.app.state.lesson?.id ?? lessonId;
    if (now !== lessonId) return;
    this.app.setViews({ pin: { text: r.text, lessonId, from: "link", at: 0 } });
  }

  /** The stored pin of the lesson in view, unless the pin in use is already that lesson's. */
  private followLesson(): void {
    const lesson = this.app.state.lesson;
    const pin = this.app.state.views.pin;
    if (!lesson || pin?.lessonId === lesson.id) return;
    if (pin?.from === "link") this.dropLinkPin();
    const stored = loadPin(this.storage, lesson.id);
    if (stored !== pin) this.app.setViews({ pin: stored });
  }

  /** Takes the link's #sceneb= out of the address bar (its pin is no longer the one in use). */
  private dropLinkPin(): void {
    if (!location.hash.includes(`${PIN_FRAGMENT_KEY}=`)) return;
    const hash = withFragmentField(location.hash, PIN_FRAGMENT_KEY, null);
    history.replaceState(null, "", `${location.pathname}${location.search}${hash}`);
  }
}
