import { describe, expect, it } from "vitest";
import { compareImages, DIFF_RGB, diffCountText, differenceRgba } from "./abDiff";

describe("abDiff", () => {
  it("counts pixels differing by more than one level in any channel, and the largest difference", () => {
    const a = [10, 10, 10, 255, 10, 10, 10, 255, 10, 10, 10, 255, 0, 0, 0, 255];
    const b = [10, 10, 10, 255, 11, 9, 11, 255, 10, 12, 10, 255, 0, 0, 200, 0];
    const d = compareImages(a, b, 4);
    expect(d).toEqual({ count: 2, pixels: 4, largest: 200 });
    expect(diffCountText(d)).toBe("2 pixels (50.00 %)");
    const v = differenceRgba(a, b, 4);
    expect([...v.slice(8, 11)]).toEqual([...DIFF_RGB]);
    expect([...v.slice(0, 4)]).toEqual([3, 3, 3, 255]);
  });
});
