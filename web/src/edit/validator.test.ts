import { afterEach, beforeEach, describe, expect, it, vi } from "vitest";
import {
  type FromValidator,
  SceneValidator,
  SUPERSEDED,
  type ToValidator,
  VALIDATE_DEADLINE_MS,
  VALIDATE_GRACE_MS,
  type ValidatorWorkerLike,
} from "./validator";

/** A validation worker that answers only when told (or never): its "validate" is ok unless the text says "bad". */
class FakeValidatorWorker implements ValidatorWorkerLike {
  onmessage: ((ev: MessageEvent<FromValidator>) => void) | null = null;
  onerror: ((ev: ErrorEvent) => void) | null = null;
  readonly queue: ToValidator[] = [];
  terminated = false;
  postMessage(m: ToValidator): void {
    if (this.terminated) throw new Error("posted to a terminated worker");
    this.queue.push(m);
  }
  terminate(): void {
    this.terminated = true;
  }
  answer(reply?: (m: ToValidator) => FromValidator): void {
    const m = this.queue.shift();
    if (!m || this.terminated) throw new Error("nothing to answer");
    const ok = !m.text.includes("bad");
    const r = reply?.(m) ?? {
      id: m.id,
      result: JSON.stringify({
        ok,
        errors: ok ? [] : [{ path: "x", message: "bad", line: 1 }],
        warnings: [],
      }),
    };
    this.onmessage?.({ data: r } as MessageEvent<FromValidator>);
  }
}

function setup() {
  const made: FakeValidatorWorker[] = [];
  const v = new SceneValidator(() => {
    const w = new FakeValidatorWorker();
    made.push(w);
    return w;
  });
  return { v, made, last: () => made.at(-1) as FakeValidatorWorker };
}

beforeEach(() => {
  vi.useFakeTimers();
});
afterEach(() => {
  vi.useRealTimers();
});

describe("SceneValidator", () => {
  it("answers in a worker started on first use, and reuses it", async () => {
    const { v, made, last } = setup();
    expect(made.length).toBe(0);
    const a = v.validate("{}");
    last().answer();
    await expect(a).resolves.toMatchObject({ ok: true });
    const b = v.validate('"bad"');
    last().answer();
    await expect(b).resolves.toMatchObject({ ok: false, errors: [{ message: "bad" }] });
    expect(made.length).toBe(1);
  });

  it("a newer text supersedes the one waiting; the running one finishes within the grace", async () => {
    const { v, last } = setup();
    const a = v.validate("a");
    const b = v.validate("b");
    const c = v.validate("c");
    await expect(b).rejects.toThrow(SUPERSEDED);
    last().answer();
    await expect(a).resolves.toMatchObject({ ok: true });
    expect(last().queue.map((m) => m.text)).toEqual(["c"]);
    last().answer();
    await expect(c).resolves.toMatchObject({ ok: true });
  });

  it("a check still running a grace period after a newer text arrived is abandoned for it", async () => {
    const { v, made, last } = setup();
    const slow = v.validate("huge");
    const slowFailed = expect(slow).rejects.toThrow(SUPERSEDED);
    await vi.advanceTimersByTimeAsync(200);
    const next = v.validate("next");
    await vi.advanceTimersByTimeAsync(VALIDATE_GRACE_MS - 10);
    expect(made.length).toBe(1);
    await vi.advanceTimersByTimeAsync(20);
    await slowFailed;
    expect(made[0]?.terminated).toBe(true);
    expect(made.length).toBe(2);
    last().answer();
    await expect(next).resolves.toMatchObject({ ok: true });
  });

  it("a check that overruns its deadline fails with a clear message; the next one gets a fresh worker", async () => {
    const { v, made, last } = setup();
    const slow = v.validate("huge");
    const failed = expect(slow).rejects.toThrow(/took longer than 10 s, so the check was stopped/);
    await vi.advanceTimersByTimeAsync(VALIDATE_DEADLINE_MS + 1);
    await failed;
    expect(made[0]?.terminated).toBe(true);
    const next = v.validate("{}");
    last().answer();
    await expect(next).resolves.toMatchObject({ ok: true });
    expect(made.length).toBe(2);
  });

  it("a worker that fails (error reply or error event) is replaced", async () => {
    const { v, made, last } = setup();
    const a = v.validate("{}");
    last().answer((m) => ({ id: m.id, error: "the validator failed (RuntimeError: unreachable)" }));
    await expect(a).rejects.toThrow("RuntimeError: unreachable");
    const b = v.validate("{}");
    last().onerror?.({ message: "" } as ErrorEvent);
    await expect(b).rejects.toThrow("its worker did not start");
    const c = v.validate("{}");
    last().answer();
    await expect(c).resolves.toMatchObject({ ok: true });
    expect(made.length).toBe(3);
    expect(made.slice(0, 2).every((w) => w.terminated)).toBe(true);
  });
});
