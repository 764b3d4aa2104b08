// The scene editor's validation, run in a worker (validateWorker.ts) with a deadline: the page's
// thread only posts the text and reads the small result. The editor only wants the answer for its
// latest text, so a newer call supersedes a waiting one, and one still running after a grace
// period is abandoned (its worker terminated: wasm cannot be interrupted). A check that overruns
// the deadline, or a worker that fails, gets its worker replaced by a fresh one on the next call.
import type { ValidationResult } from "../core/types";

export interface ToValidator {
  id: number;
  text: string;
}
/** `result`: validate()'s JSON (a ValidationResult); `error`: why it could not run. */
export type FromValidator = { id: number; result: string } | { id: number; error: string };

/** The part of a Worker the validator uses (so tests can substitute fakes). */
export interface ValidatorWorkerLike {
  postMessage(message: ToValidator): void;
  onmessage: ((ev: MessageEvent<FromValidator>) => void) | null;
  onerror: ((ev: ErrorEvent) => void) | null;
  terminate(): void;
}

/**
 * How long one check may run, ms. A lesson validates in under 5 ms; a 100k-triangle mesh (the
 * import limit) in 1.4–2.7 s on a busy 2-core machine.
 */
export const VALIDATE_DEADLINE_MS = 10_000;
/** How long a check whose text is no longer wanted may go on before its worker is replaced, ms. */
export const VALIDATE_GRACE_MS = 1_000;

/** The rejection of a call that a newer one replaced (the editor ignores those). */
export const SUPERSEDED = "superseded by a newer check";

interface Check {
  id: number;
  text: string;
  resolve(r: ValidationResult): void;
  reject(e: Error): void;
  /** When the worker started on it, clock ms. */
  startedAt: number;
  /** When a newer text arrived while it ran (its answer is then useless), clock ms. */
  unwantedAt: number | null;
}

export interface ValidatorOptions {
  deadlineMs?: number;
  graceMs?: number;
  /** The clock the deadline is measured with, ms. */
  clock?: () => number;
}

export class SceneValidator {
  private worker: ValidatorWorkerLike | null = null;
  private running: Check | null = null;
  private waiting: Check | null = null;
  private timer: ReturnType<typeof setTimeout> | undefined;
  private nextId = 1;
  private readonly deadlineMs: number;
  private readonly graceMs: number;
  private readonly clock: () => number;
  /** Workers started so far (the first, and every replacement). */
  started = 0;

  constructor(
    private readonly make: () => ValidatorWorkerLike,
    opts: ValidatorOptions = {},
  ) {
    this.deadlineMs = opts.deadlineMs ?? VALIDATE_DEADLINE_MS;
    this.graceMs = opts.graceMs ?? VALIDATE_GRACE_MS;
    this.clock = opts.clock ?? (() => performance.now());
  }

  /** The core's verdict on `text`. Rejects when superseded, overrun, or the worker failed. */
  validate(text: string): Promise<ValidationResult> {
    return new Promise<ValidationResult>((resolve, reject) => {
      const check: Check = { id: this.nextId++, text, resolve, reject, startedAt: 0, unwantedAt: null };
      this.waiting?.reject(new Error(SUPERSEDED));
      this.waiting = check;
      const running = this.running;
      if (!running) {
        this.startNext();
        return;
      }
      running.unwantedAt ??= this.clock();
      this.arm();
    });
  }

  /** Stops the worker; what is pending rejects. */
  terminate(): void {
    clearTimeout(this.timer);
    this.dropWorker();
    this.running?.reject(new Error("the validator was stopped"));
    this.waiting?.reject(new Error("the validator was stopped"));
    this.running = null;
    this.waiting = null;
  }

  private startNext(): void {
    const check = this.waiting;
    this.waiting = null;
    this.running = check;
    if (!check) {
      clearTimeout(this.timer);
      return;
    }
    let worker = this.worker;
    if (!worker) {
      try {
        worker = this.spawn();
      } catch (e) {
        this.running = null;
        check.reject(new Error(`could not start the validator: ${(e as Error).message}`));
        return;
      }
    }
    check.startedAt = this.clock();
    worker.postMessage({ id: check.id, text: check.text });
    this.arm();
  }

  private spawn(): ValidatorWorkerLike {
    const worker = this.make();
    this.started += 1;
    this.worker = worker;
    worker.onmessage = (ev) => {
      if (this.worker === worker) this.answered(ev.data);
    };
    worker.onerror = (ev) => {
      if (this.worker !== worker) return;
      this.fail(`the validator failed (${ev.message || "its worker did not start"})`);
    };
    return worker;
  }

  /** The timer of the running check: its deadline, or the grace when a newer text waits. */
  private arm(): void {
    clearTimeout(this.timer);
    const check = this.running;
    if (!check) return;
    let at = check.startedAt + this.deadlineMs;
    if (check.unwantedAt !== null) at = Math.min(at, check.unwantedAt + this.graceMs);
    this.timer = setTimeout(() => this.expired(check), Math.max(0, at - this.clock()));
  }

  private expired(check: Check): void {
    if (this.running !== check) return;
    const overrun = this.clock() >= check.startedAt + this.deadlineMs;
    this.fail(
      overrun
        ? `checking the scene took longer than ${this.deadlineMs / 1000} s, so the check was stopped (is the scene very large?)`
        : SUPERSEDED,
    );
  }

  /** The running check fails with `message`; its worker is dropped; the waiting one starts. */
  private fail(message: string): void {
    const check = this.running;
    this.dropWorker();
    this.running = null;
    check?.reject(new Error(message));
    this.startNext();
  }

  private answered(reply: FromValidator): void {
    const check = this.running;
    if (!check || reply.id !== check.id) return;
    if ("error" in reply) {
      this.fail(reply.error);
      return;
    }
    this.running = null;
    try {
      check.resolve(JSON.parse(reply.result) as ValidationResult);
    } catch (e) {
      check.reject(new Error(`the validator's answer is not JSON: ${(e as Error).message}`));
    }
    this.startNext();
  }

  private dropWorker(): void {
    const w = this.worker;
    this.worker = null;
    if (!w) return;
    w.onmessage = null;
    w.onerror = null;
    w.terminate();
  }
}
