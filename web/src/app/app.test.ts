// @vitest-environment happy-dom
import { describe, expect, it } from "vitest";
import { optionsKey } from "./app";
import { settle, TEST_LESSON, testApp } from "./testApp";

const open = (app: ReturnType<typeof testApp>["app"], pixel: [number, number] | null = [10, 20]) =>
  app.openLesson(TEST_LESSON, pixel, (l) => l.sceneJson);

describe("App", () => {
  it("opening a lesson loads the scene in every worker, then traces the pixel", async () => {
    const { app, workers } = testApp();
    const states: string[] = [];
    app.store.watch(
      (s) => s.sceneState,
      (v) => states.push(v),
    );
    await open(app);
    await settle();
    expect(states).toEqual(["loading", "ready"]);
    expect(workers).toHaveLength(3); // two render workers and the click worker
    for (const w of workers) expect(w.sent("load")).toHaveLength(1);
    expect(app.state.tree?.pixel).toEqual([10, 20]);
    expect(app.state.treeState).toBe("ready");
    expect(app.state.flat[0]?.id).toBe("0");
    expect(app.state.treeTrace?.options).toBe(app.optionsJson());
  });

  it("new settings trace the pixel again; equal settings do not", async () => {
    const { app, workers } = testApp();
    await open(app);
    await settle();
    const click = workers[2];
    const traces = () => click?.sent("trace").length ?? 0;
    const before = traces();
    app.applySettings({ max_depth: 2 });
    await settle();
    expect(traces()).toBe(before + 1);
    expect(app.state.tree?.settings.max_depth).toBe(2);
    app.applySettings({ max_depth: 2 });
    await settle();
    expect(traces()).toBe(before + 1);
  });

  it("a value equal to the scene's own is no override", async () => {
    const { app } = testApp();
    await open(app);
    await settle();
    app.applySettings({ max_depth: 5, min_contribution: 0.004, offset: "robust" });
    expect(app.view.max_depth).toBeNull();
    expect(app.view.min_contribution).toBeNull();
    expect(app.view.offset).toBeNull();
    app.applySettings({ epsilon: 0.01 });
    expect(app.view.epsilon).toBe(0.01);
    expect(optionsKey(app.state)).toContain('"epsilon":0.01');
  });

  it("only the latest trace lands: a slower, older answer is dropped", async () => {
    const { app } = testApp();
    await open(app, null);
    await settle();
    app.selectPixel(1, 1);
    app.selectPixel(300, 200);
    await settle();
    expect(app.state.tree?.pixel).toEqual([300, 200]);
  });

  it("a pixel is clamped to the image", async () => {
    const { app } = testApp();
    await open(app, null);
    await settle();
    app.selectPixel(9999, -5);
    expect(app.view.pixel).toEqual([319, 0]);
  });

  it("a link's pixel outside the image is reported and falls back to the lesson's", async () => {
    const { app } = testApp({ pixel: [500, 10] });
    await open(app, [500, 10]);
    await settle();
    expect(app.view.pixel).toEqual([230, 150]);
    expect(app.state.problems.url.join()).toContain(
      "pixel=500,10: outside the 320×240 image; showing the lesson's pixel 230,150",
    );
    expect(app.state.tree?.pixel).toEqual([230, 150]);
  });

  it("an epsilon-lab preset's link: the pixel falls back to the preset's own", async () => {
    const { app } = testApp({ pixel: [500, 10] });
    await app.useScene('{"scene": "preset"}', { preset: { title: "p", summary: "" } }, [12, 34]);
    await settle();
    expect(app.view.pixel).toEqual([12, 34]);
    expect(app.state.problems.url.join()).toContain(
      "pixel=500,10: outside the 320×240 image; showing the scene's pixel 12,34",
    );
  });

  it("a pixel outside a scene edited smaller is said in the tree's place, not blamed on the link", async () => {
    const { app } = testApp({ pixel: [300, 200] });
    await open(app, [300, 200]);
    await settle();
    expect(app.state.tree?.pixel).toEqual([300, 200]);
    await app.useScene('{"scene": "test", "camera": {"width": 100, "height": 80}}');
    await settle();
    expect(app.view.pixel).toBeNull();
    expect(app.state.problems.url).toEqual([]);
    expect(app.state.treeStatus).toBe(
      "The selected pixel 300,200 is outside this scene's 100×80 image: select a pixel.",
    );
  });

  it("a scene the core refuses lists its diagnostics and shows no tree", async () => {
    const { app } = testApp();
    await open(app);
    await settle();
    await app.useScene('{"bad": true}');
    await settle();
    expect(app.state.sceneState).toBe("error");
    expect(app.state.problems.load).toEqual(["objects[0].radius: must be > 0"]);
    expect(app.state.tree).toBeNull();
    expect(app.state.customScene).toBe(true);
  });
});
