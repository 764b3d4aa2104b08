import { describe, expect, it } from "vitest";
import { TERM_NAMES } from "../core/types";
import { emptyState, parseState, tracerOptions } from "./urlState";

describe("tracerOptions", () => {
  it("passes only the settings a link sets, and every term switch", () => {
    const none = tracerOptions(emptyState());
    expect(Object.keys(none)).toEqual(["terms"]);
    expect(Object.values(none.terms ?? {}).every((on) => on)).toBe(true);
    expect(Object.keys(none.terms ?? {}).sort()).toEqual([...TERM_NAMES].sort());

    const { state } = parseState("?max_depth=2&min_contribution=0.01&epsilon=1e-5&offset=fixed&shadows=off");
    const o = tracerOptions(state);
    expect(o).toMatchObject({ max_depth: 2, min_contribution: 0.01, epsilon: 1e-5, offset: "fixed" });
    expect(o.terms?.shadows).toBe(false);
    expect(o.terms?.diffuse).toBe(true);
  });
});
