import katex from "katex";
import { describe, expect, it } from "vitest";
import { breakable } from "./stepper";

describe("breakable: where a step's formula may wrap", () => {
  it("breaks after \\quad gaps, a vector's commas and a text's commas", () => {
    expect(breakable("a = 1,\\quad b = (1,\\ 2)")).toBe("a = 1,\\quad\\allowbreak b = (1,\\allowbreak\\ 2)");
    expect(breakable("x\\quad(\\text{glass})")).toBe("x\\quad\\allowbreak (\\text{glass})");
    expect(breakable("\\text{light 0 blocked, light 1 behind}")).toBe(
      "\\text{light 0 blocked,}\\allowbreak\\text{ light 1 behind}",
    );
  });
  it("a long text without commas breaks at its spaces", () => {
    expect(breakable("\\Rightarrow\\; \\text{blocked by clay sphere \\#1}")).toBe(
      "\\Rightarrow\\; \\text{blocked}\\allowbreak\\text{ by}\\allowbreak\\text{ clay}\\allowbreak\\text{ sphere}\\allowbreak\\text{ \\#1}",
    );
    expect(breakable("\\text{glass sphere \\#1}")).toBe("\\text{glass sphere \\#1}");
  });
  it("leaves \\qquad and commands that start with quad alone", () => {
    expect(breakable("a\\qquad b")).toBe("a\\qquad b");
    expect(breakable("a\\quadx")).toBe("a\\quadx");
  });
  it("keeps every step formula valid TeX", () => {
    for (const tex of [
      "I_{diffuse} = k_d \\sum_{i\\ \\text{lit}} I_i,\\quad \\text{not counted: light 0 blocked, light 1 blocked} \\;\\Rightarrow\\; I = 0",
      "t_{\\min} = 5.0263,\\quad \\mathbf P = (0.6791,\\ 0.3465,\\ 1.68)\\quad(\\text{glass sphere \\#1})",
      "t_{blocker} = 0.0001 < d_{light} = 4.2 \\;\\Rightarrow\\; \\text{blocked by clay sphere \\#1}\\ (\\text{self-hit: shadow acne}),\\ I_{0} \\to 0",
    ])
      expect(() => katex.renderToString(breakable(tex), { throwOnError: true })).not.toThrow();
  });
});
