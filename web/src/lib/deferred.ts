// A promise with its resolve and reject functions, for a caller that settles it later (a worker's
// reply). `Promise.withResolvers` does this from ES2024; the project targets ES2022 and its unit
// tests run under Node 20, which lacks it.

export interface Deferred<T> {
  promise: Promise<T>;
  resolve(value: T): void;
  reject(e: Error): void;
}

export function deferred<T>(): Deferred<T> {
  let resolve: (value: T) => void = () => {};
  let reject: (e: Error) => void = () => {};
  const promise = new Promise<T>((res, rej) => {
    resolve = res;
    reject = rej;
  });
  return { promise, resolve, reject };
}
