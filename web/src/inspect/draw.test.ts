import { describe, expect, it } from "vitest";
import { pick } from "./draw";

describe("pick (hover hit-testing of drawn rays)", () => {
  const drawn = [
    { id: "0.1", a: { x: 0, y: 0 }, b: { x: 100, y: 0 } },
    { id: "0.2", a: { x: 0, y: 10 }, b: { x: 100, y: 10 } },
    { id: "0", a: { x: 50, y: 50 }, b: { x: 50, y: 50 } },
  ];
  it("returns the nearest segment within the tolerance", () => {
    expect(pick(drawn, { x: 40, y: 3 })).toBe("0.1");
    expect(pick(drawn, { x: 40, y: 7 })).toBe("0.2");
    expect(pick(drawn, { x: 52, y: 51 })).toBe("0");
    expect(pick(drawn, { x: 40, y: 30 })).toBeNull();
    // beyond a segment's end, distance is to the end point
    expect(pick(drawn, { x: 110, y: 0 }, 5)).toBeNull();
    expect(pick(drawn, { x: 104, y: 0 }, 5)).toBe("0.1");
  });
});
