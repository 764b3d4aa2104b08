import { readFileSync } from "node:fs";
import { resolve } from "node:path";
import { describe, expect, it } from "vitest";
import { parseState } from "../lib/urlState";
import { inRange, rangeText, SETTING_RANGES } from "./settingRanges";

describe("SETTING_RANGES", () => {
  it("are the core's (wasm-core/src/options.rs)", () => {
    const rs = readFileSync(resolve("wasm-core/src/options.rs"), "utf8");
    expect(rs).toContain(`pub const MAX_DEPTH_LIMIT: u64 = ${SETTING_RANGES.max_depth.max};`);
    expect(rs).toMatch(/"min_contribution"\)[\s\S]{0,80}number_in\(x, &p, 0\.0, 1\.0,/);
    expect(rs).toMatch(/"epsilon"\)[\s\S]{0,80}number_in\(x, &p, 0\.0, 1e6,/);
  });
  it("say what a setting takes, and check it", () => {
    expect(rangeText("max_depth")).toBe("a whole number from 0 to 64");
    expect(rangeText("epsilon")).toBe("a number from 0 to 1e6");
    expect(inRange("max_depth", 64)).toBe(true);
    expect(inRange("max_depth", 65)).toBe(false);
    expect(inRange("max_depth", 2.5)).toBe(false);
    expect(inRange("min_contribution", 1.5)).toBe(false);
    expect(inRange("epsilon", Number.NaN)).toBe(false);
  });
  it("a link's value past them is ignored with its reason (it used to fail the render)", () => {
    const { state, problems } = parseState("?max_depth=65&min_contribution=5&epsilon=1e7&pixel=1,2");
    expect(state.max_depth).toBeNull();
    expect(state.min_contribution).toBeNull();
    expect(state.epsilon).toBeNull();
    expect(problems).toEqual([
      "max_depth=65: expected a whole number from 0 to 64",
      "min_contribution=5: expected a number from 0 to 1",
      "epsilon=1e7: expected a number from 0 to 1e6",
    ]);
  });
});
