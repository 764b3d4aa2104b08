import { describe, expect, it } from "vitest";
import { abText, optionsB, parseAb, parseViewsState, viewsParams } from "./viewState";

describe("viewState", () => {
  it("reads view=, ab= and abmode= and writes them back", () => {
    const { state, problems } = parseViewsState("?view=depth&ab=max_depth:2&abmode=swipe");
    expect(problems).toEqual([]);
    expect(state).toEqual({ view: "depth", ab: { option: "max_depth", value: 2 }, abMode: "swipe" });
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
