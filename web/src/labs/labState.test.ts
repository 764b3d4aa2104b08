import { describe, expect, it } from "vitest";
import { emptyLabState, labParams, parseLabState, withParams } from "./labState";

describe("lab URL state", () => {
  it("parses and round-trips lab, preset, highlight and sweep", () => {
    const { state, problems } = parseLabState("?lab=epsilon,speed&preset=thin-plate&highlight=1&sweep=small");
    expect(problems).toEqual([]);
    expect(state).toEqual({
      labs: ["epsilon", "speed"],
      preset: "thin-plate",
      highlight: true,
      smallSweep: true,
    });
    const q = withParams("", labParams(state));
    expect(q).toBe("?lab=epsilon,speed&preset=thin-plate&highlight=1&sweep=small");
    expect(parseLabState(q).state).toEqual(state);
  });
  it("ignores bad values and says why", () => {
    const { state, problems } = parseLabState("lab=nope&preset=../x&highlight=maybe&sweep=huge");
    expect(state).toEqual(emptyLabState());
    expect(problems).toHaveLength(4);
  });
  it("appends to the view's query without touching its keys", () => {
    expect(withParams("?lesson=epsilon&pixel=1,2", [["lab", "epsilon"]])).toBe(
      "?lesson=epsilon&pixel=1,2&lab=epsilon",
    );
    expect(withParams("", [])).toBe("");
    expect(labParams(emptyLabState())).toEqual([]);
  });
});
