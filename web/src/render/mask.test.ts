import { describe, expect, it } from "vitest";
import { countMask, MASK_RGBA, maskCountText, maskToRgba } from "./mask";

describe("self-hit mask", () => {
  it("paints set pixels magenta and leaves the rest transparent", () => {
    const rgba = maskToRgba(new Uint8Array([0, 1, 0, 1]));
    expect(rgba.length).toBe(16);
    expect([...rgba.slice(0, 4)]).toEqual([0, 0, 0, 0]);
    expect([...rgba.slice(4, 8)]).toEqual([...MASK_RGBA]);
    expect([...rgba.slice(12, 16)]).toEqual([...MASK_RGBA]);
  });
  it("counts set pixels and says how many", () => {
    expect(countMask([0, 1, 1, 0, 2])).toBe(3);
    expect(maskCountText(0, 100)).toBe("0 of 100 pixels (0 %)");
    expect(maskCountText(1234, 76800)).toBe("1,234 of 76,800 pixels (1.61 %)");
    expect(maskCountText(1, 1e6)).toBe("1 of 1,000,000 pixels (< 0.01 %)");
  });
});
