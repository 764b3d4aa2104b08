import { describe, expect, it } from "vitest";
import { loadPresets } from "./presets";

describe("epsilon presets", () => {
  it("reads every preset of lessons/epsilon/presets/index.json with its scene", () => {
    const { presets, problems } = loadPresets();
    expect(problems).toEqual([]);
    expect(presets.map((p) => p.id)).toContain("acne");
    for (const p of presets) expect(() => JSON.parse(p.sceneJson)).not.toThrow();
  });
});
