import { describe, expect, it } from "vitest";
import { emptyState, parseState, serializeState, type UrlState } from "./urlState";

describe("URL state", () => {
  it("parses the documented parameters", () => {
    const { state, problems } = parseState(
      "?lesson=classroom&pixel=340,300&max_depth=2&min_contribution=0.01&epsilon=1e-5&offset=fixed&shadows=off&specular=0",
    );
    expect(problems).toEqual([]);
    expect(state).toEqual({
      ...emptyState(),
      lesson: "classroom",
      pixel: [340, 300],
      max_depth: 2,
      min_contribution: 0.01,
      epsilon: 1e-5,
      offset: "fixed",
      off: ["specular", "shadows"],
    });
  });

  it("round-trips serialize → parse for many states", () => {
    const states: UrlState[] = [
      emptyState(),
      { ...emptyState(), lesson: "total-internal-reflection", pixel: [0, 511] },
      {
        lesson: "epsilon",
        pixel: [12, 7],
        max_depth: 0,
        min_contribution: 0,
        epsilon: 0.000123,
        offset: "none",
        off: ["emission", "ambient", "diffuse", "specular", "shadows", "reflection", "transmission"],
        orbit: { yaw: -35.5, pitch: 12.25, distance: 8.75 },
        workers: 1,
        step: 42,
        presenter: true,
        scene: "https://example.org/scenes/a scene.json?v=2&x=1#top",
      },
      { ...emptyState(), max_depth: 17, epsilon: 1e-12, off: ["transmission"] },
    ];
    for (const s of states) {
      const text = serializeState(s);
      expect(parseState(text)).toEqual({ state: s, problems: [] });
      // and parse → serialize is stable
      expect(serializeState(parseState(text).state)).toBe(text);
    }
  });

  it("writes pixel with a literal comma and nothing for defaults", () => {
    expect(serializeState({ ...emptyState(), lesson: "classroom", pixel: [3, 4] })).toBe(
      "?lesson=classroom&pixel=3,4",
    );
    expect(serializeState(emptyState())).toBe("");
  });

  it("rejects malformed values with a reason and keeps the rest", () => {
    const { state, problems } = parseState(
      "lesson=../etc&pixel=1;2&max_depth=-1&min_contribution=abc&epsilon=&offset=wobbly&shadows=maybe&orbit=1,2&workers=99&max_depth=3",
    );
    expect(state.lesson).toBeNull();
    expect(state.pixel).toBeNull();
    expect(state.max_depth).toBeNull(); // the first max_depth wins and it is bad
    expect(state.min_contribution).toBeNull();
    expect(state.epsilon).toBeNull();
    expect(state.offset).toBeNull();
    expect(state.off).toEqual([]);
    expect(state.orbit).toBeNull();
    expect(state.workers).toBeNull();
    expect(problems.length).toBe(9);
    expect(problems[0]).toContain("lesson");
  });
});
