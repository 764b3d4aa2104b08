// The worker pool's request/response calls (trace, info, sweep-render) by request id: each request
// message is answered by a reply of its own type or by a request-error (protocol.ts). A request
// counts on its slot while it waits (LabPool keeps mask tiles off a worker with requests). One
// that is abandoned, or whose worker died on it, is rejected at once and forgotten: a late reply is
// dropped. Posting, deadlines and replacing workers stay the pool's (workerPool.ts).
import { deferred } from "../lib/deferred";
import type { FromWorker, ToWorker } from "./protocol";

/** The request/response messages; each is answered by a reply of the same type or a request-error. */
export type RequestType = "trace" | "info" | "sweep-render";
export type RequestReply<T extends RequestType = RequestType> = Extract<FromWorker, { type: T }>;
/** The fields of a request message besides its type and the request id the pool adds. */
export type RequestFields<T extends RequestType> = Omit<Extract<ToWorker, { type: T }>, "type" | "requestId">;

/** A reply to a request: of its type, or the worker's error. */
type Answer = RequestReply | Extract<FromWorker, { type: "request-error" }>;

/** What a request counts on while it waits: its worker's slot. */
interface Counted {
  requests: number;
}

/** A request in flight. */
export interface Pending {
  slot: Counted;
  type: RequestType;
  /** Rejected already (abandoned, or its worker died): no longer waited for. */
  abandoned: boolean;
  resolve(reply: FromWorker): void;
  reject(e: Error): void;
}

export class Requests {
  private readonly pending = new Map<number, Pending>();
  private next = 1;

  /**
   * A new request of `type` on `slot`: its id (for the message), its record (for the pool's queue)
   * and the promise of `read` of its reply.
   */
  open<T extends RequestType, V>(
    slot: Counted,
    type: T,
    read: (reply: RequestReply<T>) => V,
  ): { requestId: number; pending: Pending; promise: Promise<V> } {
    const requestId = this.next++;
    const { promise, resolve, reject } = deferred<V>();
    const pending: Pending = {
      slot,
      type,
      abandoned: false,
      resolve: (reply) => resolve(read(reply as RequestReply<T>)),
      reject: (e) => reject(e),
    };
    slot.requests += 1;
    this.pending.set(requestId, pending);
    return { requestId, pending, promise };
  }

  /** The worker's answer to its request `pending` (null: none is known by the answer's id). */
  answer(msg: Answer, pending: Pending | null): void {
    if (!pending || pending.abandoned) return;
    this.forget(msg.requestId, pending);
    if (msg.type === "request-error") pending.reject(new Error(msg.error));
    else if (msg.type !== pending.type)
      pending.reject(new Error(`a ${pending.type} request got a ${msg.type} reply`));
    else pending.resolve(msg);
  }

  /** Rejects request `requestId` (its worker died on it) with `reason`, unless it was abandoned. */
  fail(requestId: number, pending: Pending, reason: string): void {
    if (pending.abandoned) return;
    this.forget(requestId, pending);
    pending.abandoned = true;
    pending.reject(new Error(`${reason}, so its worker was replaced`));
  }

  /** Rejects every request in flight with `message`; false when there was none. */
  abandonAll(message: string): boolean {
    if (this.pending.size === 0) return false;
    for (const [id, p] of this.pending) {
      this.forget(id, p);
      p.abandoned = true;
      p.reject(new Error(message));
    }
    return true;
  }

  private forget(requestId: number, p: Pending): void {
    this.pending.delete(requestId);
    p.slot.requests -= 1;
  }
}
