import { describe, expect, it } from "vitest";
import { emptyState, parseState, serializeState } from "./urlState";

describe("URL state: step and presenter (issue 5)", () => {
  it("parses step=N and presenter=1", () => {
    const { state, problems } = parseState("?lesson=reflection&pixel=190,140&step=12&presenter=1");
    expect(problems).toEqual([]);
    expect(state).toMatchObject({ lesson: "reflection", pixel: [190, 140], step: 12, presenter: true });
  });
  it("step 0 is a step (not absent) and round-trips", () => {
    const s = { ...emptyState(), lesson: "classroom", pixel: [1, 2] as [number, number], step: 0 };
    expect(serializeState(s)).toBe("?lesson=classroom&pixel=1,2&step=0");
    expect(parseState(serializeState(s)).state).toEqual(s);
  });
  it("rejects bad steps and presenter values, listing them", () => {
    const { state, problems } = parseState("?step=-1&presenter=maybe");
    expect(state.step).toBeNull();
    expect(state.presenter).toBe(false);
    expect(problems).toHaveLength(2);
    expect(parseState("?step=2.5").state.step).toBeNull();
  });
  it("presenter off is not written", () => {
    expect(serializeState({ ...emptyState(), presenter: false, step: null })).toBe("");
    expect(parseState("?presenter=0").state.presenter).toBe(false);
  });
});
