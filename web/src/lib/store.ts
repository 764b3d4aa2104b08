// A small state store with subscriptions: the one place a page keeps its state. Panels read it,
// change it through `update`, and subscribe to the part they draw (a selector) so that each panel
// redraws only when what it shows has changed.

export type Listener<S> = (state: Readonly<S>, previous: Readonly<S>) => void;

export class Store<S extends object> {
  private current: S;
  private readonly listeners = new Set<Listener<S>>();
  /** Updates made by listeners while notifying: applied after the current round, in order. */
  private queue: Partial<S>[] = [];
  private notifying = false;

  constructor(initial: S) {
    this.current = initial;
  }

  get state(): Readonly<S> {
    return this.current;
  }

  /**
   * Replaces the named fields (shallowly: a field's new value must be a new object for a change
   * inside it to be seen) and notifies every listener once if any field changed (by `Object.is`).
   * An update made from inside a listener runs after every listener has seen the current one, so
   * listeners always see the states in the order they were made.
   */
  update(patch: Partial<S>): void {
    this.queue.push(patch);
    if (this.notifying) return;
    this.notifying = true;
    try {
      for (let p = this.queue.shift(); p; p = this.queue.shift()) {
        const previous = this.current;
        const changed = (Object.keys(p) as (keyof S)[]).some((k) => !Object.is(previous[k], p[k]));
        if (!changed) continue;
        this.current = { ...previous, ...p };
        for (const l of [...this.listeners]) l(this.current, previous);
      }
    } finally {
      this.notifying = false;
      this.queue = [];
    }
  }

  /** Calls `listener` after every change; returns the function that unsubscribes it. */
  subscribe(listener: Listener<S>): () => void {
    this.listeners.add(listener);
    return () => this.listeners.delete(listener);
  }

  /**
   * Calls `onChange(value, previous)` whenever `select(state)` changes (by `Object.is`): the way a
   * panel follows only its part. Selectors must return a stored value or a primitive (a new
   * array or object on every call would count as a change every time).
   */
  watch<T>(select: (s: Readonly<S>) => T, onChange: (value: T, previous: T) => void): () => void {
    return this.subscribe((s, prev) => {
      const v = select(s);
      const before = select(prev);
      if (!Object.is(v, before)) onChange(v, before);
    });
  }
}

/**
 * What a panel sees of a store whose state has at least the fields `S`: the panels of a part
 * declare the state they read (e.g. `InspectState`), and the app's store, whose state has them
 * all, is given to each of them as this.
 */
export interface Watchable<S extends object> {
  readonly state: Readonly<S>;
  watch<T>(select: (s: Readonly<S>) => T, onChange: (value: T, previous: T) => void): () => void;
}
