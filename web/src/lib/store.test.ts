import { describe, expect, it } from "vitest";
import { Store } from "./store";

describe("Store", () => {
  it("notifies once per update that changes a field, with the previous state", () => {
    const s = new Store({ a: 1, b: "x" });
    const seen: [number, number][] = [];
    s.subscribe((st, prev) => seen.push([st.a, prev.a]));
    s.update({ a: 2, b: "y" });
    s.update({ a: 2 });
    expect(seen).toEqual([[2, 1]]);
    expect(s.state).toEqual({ a: 2, b: "y" });
  });

  it("watch follows only its part", () => {
    const s = new Store({ a: 1, b: 1 });
    const as: number[] = [];
    s.watch(
      (st) => st.a,
      (v) => as.push(v),
    );
    s.update({ b: 2 });
    s.update({ a: 3 });
    expect(as).toEqual([3]);
  });

  it("an update made by a listener runs after every listener saw the current one, in order", () => {
    const s = new Store({ n: 0 });
    const log: string[] = [];
    s.subscribe((st) => {
      log.push(`first ${st.n}`);
      if (st.n === 1) s.update({ n: 2 });
    });
    s.subscribe((st) => log.push(`second ${st.n}`));
    s.update({ n: 1 });
    expect(log).toEqual(["first 1", "second 1", "first 2", "second 2"]);
  });

  it("unsubscribing stops notifications", () => {
    const s = new Store({ n: 0 });
    let calls = 0;
    const off = s.subscribe(() => calls++);
    s.update({ n: 1 });
    off();
    s.update({ n: 2 });
    expect(calls).toBe(1);
  });
});
