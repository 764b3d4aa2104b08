import { describe, expect, it } from "vitest";
import { EPSILON_SCALE, formatEpsilon, positionToValue, roundSig, valueToPosition } from "./logSlider";

describe("log slider", () => {
  it("spans 1e-7 … 1 over seven decades, 20 steps each", () => {
    expect(positionToValue(0)).toBe(1e-7);
    expect(positionToValue(EPSILON_SCALE.steps)).toBe(1);
    expect(positionToValue(20)).toBe(1e-6);
    expect(positionToValue(60)).toBe(1e-4);
    expect(positionToValue(70)).toBe(3.2e-4);
    expect(positionToValue(-5)).toBe(1e-7);
    expect(positionToValue(1e9)).toBe(1);
  });
  it("round-trips every position", () => {
    for (let p = 0; p <= EPSILON_SCALE.steps; p++) expect(valueToPosition(positionToValue(p))).toBe(p);
  });
  it("maps values to the nearest position, clamping outside the range", () => {
    expect(valueToPosition(1e-4)).toBe(60);
    expect(valueToPosition(0.3)).toBe(130);
    expect(valueToPosition(0)).toBe(0);
    expect(valueToPosition(1e-12)).toBe(0);
    expect(valueToPosition(50)).toBe(140);
    expect(valueToPosition(Number.NaN)).toBe(0);
  });
  it("is monotonic", () => {
    for (let p = 1; p <= EPSILON_SCALE.steps; p++)
      expect(positionToValue(p)).toBeGreaterThan(positionToValue(p - 1));
  });
  it("formats epsilons briefly", () => {
    expect(formatEpsilon(1e-4)).toBe("1e-4");
    expect(formatEpsilon(3.2e-4)).toBe("3.2e-4");
    expect(formatEpsilon(0.3)).toBe("0.3");
    expect(formatEpsilon(1)).toBe("1");
    expect(formatEpsilon(0)).toBe("0");
    expect(roundSig(0.000123456, 3)).toBe(0.000123);
  });
});
