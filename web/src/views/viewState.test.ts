import { describe, expect, it } from "vitest";
import { abText, isSceneAb, optionsB, parseAb, parseViewsState, viewsParams } from "./viewState";

describe("viewState", () => {
  it("reads view=, ab= and abmode= and writes them back", () => {
    const { state, problems } = parseViewsState("?view=depth&ab=max_depth:2&abmode=swipe");
    expect(problems).toEqual([]);
    expect(state).toEqual({
      view: "depth",
      ab: { option: "max_depth", value: 2 },
      abMode: "swipe",
      pin: null,
    });
    expect(viewsParams(state)).toEqual([
      ["view", "depth"],
      ["ab", "max_depth:2"],
      ["abmode", "swipe"],
    ]);
    expect(viewsParams(parseViewsState("").state)).toEqual([]);
  });

  it("takes every tracer option and term switch, and says why it refuses one", () => {
    expect(parseAb("offset:fixed").ab).toEqual({ option: "offset", value: "fixed" });
    expect(parseAb("min_contribution:0.05").ab).toEqual({ option: "min_contribution", value: 0.05 });
    expect(parseAb("epsilon:1e-7").ab).toEqual({ option: "epsilon", value: 1e-7 });
    expect(parseAb("transmission:off").ab).toEqual({ option: "transmission", value: false });
    expect(abText({ option: "shadows", value: false })).toBe("shadows:off");
    expect(parseAb("max_depth:-1").problem).toContain("max_depth must be a whole number");
    expect(parseAb("offset:tiny").problem).toContain("offset must be one of");
    expect(parseAb("colour:1").problem).toContain("expected OPTION:VALUE");
    expect(parseViewsState("?view=bogus").problems[0]).toContain("view=bogus");
  });

  it("takes a second scene revision as B: the lesson's original or the pinned one", () => {
    expect(parseAb("scene:original").ab).toEqual({ option: "scene", value: "original" });
    expect(parseAb("scene:pinned").ab).toEqual({ option: "scene", value: "pinned" });
    expect(abText({ option: "scene", value: "pinned" })).toBe("scene:pinned");
    const { state } = parseViewsState("?ab=scene:original&abmode=diff");
    expect(isSceneAb(state.ab)).toBe(true);
    expect(isSceneAb(parseAb("max_depth:1").ab)).toBe(false);
    expect(viewsParams(state)).toEqual([
      ["ab", "scene:original"],
      ["abmode", "diff"],
    ]);
    // The pin's text never goes into the query (it travels as #sceneb=).
    expect(viewsParams({ ...state, pin: { text: "{}", lessonId: "x", from: "pin", at: 1 } })).toEqual(
      viewsParams(state),
    );
    const r = parseAb("scene:v2");
    expect(r.ab).toBeNull();
    expect(r.problem).toBe(
      "ab=scene:v2: scene must be original (the lesson's own scene) or pinned (the revision pinned as B, in the link's #sceneb=)",
    );
    expect(parseAb("scene").problem).toContain("scene must be original");
    // B renders with A's settings: only the scene differs.
    const a = { max_depth: 3, terms: { shadows: false } };
    expect(optionsB(a, { option: "scene", value: "original" })).toEqual(a);
    expect(JSON.stringify(optionsB(a, { option: "scene", value: "pinned" }))).toBe(JSON.stringify(a));
  });

  it("changes only B's one setting", () => {
    const a = { max_depth: 5, terms: { shadows: true, reflection: true } };
    expect(optionsB(a, { option: "max_depth", value: 1 })).toEqual({ ...a, max_depth: 1 });
    expect(optionsB(a, { option: "reflection", value: false })).toEqual({
      max_depth: 5,
      terms: { shadows: true, reflection: false },
    });
    expect(a.terms.reflection).toBe(true);
  });
});
