// @vitest-environment happy-dom
// The A/B panel's scene revisions on an App with fake workers: pinning keeps the scene in use as B
// (stored per lesson, ab=scene:pinned), B's text is loaded into workers of its own (never the
// image's), a lesson without a pin says how to make one, and a reload brings the stored pin back.
import { describe, expect, it, vi } from "vitest";
import { settle, TEST_LESSON, testApp } from "../app/testApp";
import type { FakeTracerWorker } from "../render/fakeWorker";
import { AbPanel } from "./abPanel";
import { StatsService } from "./statsRender";

class MemoryStorage {
  data = new Map<string, string>();
  getItem(k: string) {
    return this.data.get(k) ?? null;
  }
  setItem(k: string, v: string) {
    this.data.set(k, v);
  }
  removeItem(k: string) {
    this.data.delete(k);
  }
}

const loads = (ws: FakeTracerWorker[]) =>
  ws.flatMap((w) =>
    w.posted.filter((m) => m.type === "load").map((m) => (m as { sceneJson: string }).sceneJson),
  );

function setUp(storage: Storage) {
  const t = testApp();
  const treeA = document.createElement("ul");
  const panel = new AbPanel(t.app, new StatsService(t.app.renderPool), treeA, storage);
  document.body.replaceChildren(panel.root);
  return { ...t, panel };
}

describe("AbPanel: B as a second scene revision", () => {
  it("pins the scene in use as B, keeps it per lesson, and loads it into B's own workers", async () => {
    const storage = new MemoryStorage() as unknown as Storage;
    const { app, workers, panel } = setUp(storage);
    await app.openLesson(TEST_LESSON, null, (l) => l.sceneJson);
    await settle();
    const before = workers.length;
    const status = panel.root.querySelector("[data-testid=ab-summary]");
    // No pin yet: B = scene:pinned says how to make one, and makes no workers.
    app.setViews({ ab: { option: "scene", value: "pinned" } });
    await settle();
    expect(status?.textContent).toContain(
      'No revision is pinned for this lesson yet: press "Pin this scene as B"',
    );
    expect(panel.root.dataset.state).toBe("idle");
    expect(workers.length).toBe(before);

    const pin = panel.root.querySelector<HTMLButtonElement>("[data-testid=ab-pin]");
    expect(pin?.disabled).toBe(false);
    pin?.click();
    await settle(40);
    expect(app.state.views.ab).toEqual({ option: "scene", value: "pinned" });
    expect(app.state.views.pin?.text).toBe(TEST_LESSON.sceneJson);
    expect(JSON.parse(storage.getItem("raytreelab:pin:test") ?? "{}").text).toBe(TEST_LESSON.sceneJson);
    // B's workers are new ones, holding the pinned text; the image's workers got only A's loads.
    const bWorkers = workers.slice(before);
    expect(bWorkers.length).toBeGreaterThan(0);
    expect(loads(bWorkers)).toContain(TEST_LESSON.sceneJson);
    expect(loads(workers.slice(0, before)).every((t) => t === TEST_LESSON.sceneJson)).toBe(true);
    expect(status?.textContent).toContain("the same text as A");
    await vi.waitFor(() => expect(panel.root.dataset.state).toBe("done"), { timeout: 5_000 });

    // An edit of A: B keeps the pinned text (loaded once), A renders the edit.
    await app.useScene('{"scene": "edited"}');
    await settle(40);
    expect(status?.textContent).toContain("A: the edited scene · B: the revision pinned at");
    expect(loads(bWorkers).filter((t) => t === TEST_LESSON.sceneJson)).toHaveLength(bWorkers.length);
    expect(loads(bWorkers)).not.toContain('{"scene": "edited"}');

    // B = the lesson's original: its text goes to B's workers.
    app.setViews({ ab: { option: "scene", value: "original" } });
    await settle(40);
    expect(status?.textContent).toContain("B: the lesson's original scene");
  });

  it("a reload brings the lesson's stored pin back", async () => {
    const storage = new MemoryStorage() as unknown as Storage;
    storage.setItem("raytreelab:pin:test", JSON.stringify({ text: '{"scene": "pinned"}', at: 1 }));
    const { app, panel } = setUp(storage);
    await app.openLesson(TEST_LESSON, null, (l) => l.sceneJson);
    await settle();
    expect(app.state.views.pin).toEqual({
      text: '{"scene": "pinned"}',
      lessonId: "test",
      from: "pin",
      at: 1,
    });
    expect(panel.root.querySelector("[data-testid=ab-pin-status]")?.textContent).toContain(
      "B = scene:pinned is",
    );
  });

  it("a link's hostile pin is refused, reported, and leaves the stored pin alone", async () => {
    const storage = new MemoryStorage() as unknown as Storage;
    storage.setItem("raytreelab:pin:test", JSON.stringify({ text: '{"scene": "mine"}', at: 1 }));
    const { app, panel } = setUp(storage);
    await app.openLesson(TEST_LESSON, null, (l) => l.sceneJson);
    await settle();
    await panel.adoptLinkPin("#sceneb=%%%", "test", async () => ({ ok: true, errors: [], warnings: [] }));
    expect(app.state.problems.url).toEqual([
      "The pinned revision B in this link (#sceneb=) is not base64url data: the link may have been cut short.",
    ]);
    expect(app.state.views.pin?.text).toBe('{"scene": "mine"}');
    expect(storage.getItem("raytreelab:pin:test")).toContain("mine");
  });
});
