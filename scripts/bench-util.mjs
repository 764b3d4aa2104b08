// Helpers the Chromium benchmarks share (scripts/bench-perf.mjs, scripts/bench-lessons.mjs): the
// command line, logging, running a build step, the load average and the statistics they quote.
import { execFileSync } from "node:child_process";
import os from "node:os";
import path from "node:path";

/** `--name` switches and `--name value` flags of `argv`, each taken out of it once read. */
export function cliArgs(argv = process.argv.slice(2)) {
  const args = [...argv];
  return {
    has(name) {
      const i = args.indexOf(name);
      if (i >= 0) args.splice(i, 1);
      return i >= 0;
    },
    flag(name, fallback) {
      const i = args.indexOf(name);
      if (i < 0) return fallback;
      const v = args[i + 1];
      args.splice(i, 2);
      return v;
    },
  };
}

/** A logger to stderr, each line tagged `[tag]`. */
export const logger =
  (tag) =>
  (...a) =>
    console.error(`[${tag}]`, ...a);

/** Runs a command with its output shown, logging it first; throws when it fails. */
export const runner =
  (log) =>
  (cmd, argv, opts = {}) => {
    log(`$ ${cmd} ${argv.join(" ")}`);
    return execFileSync(cmd, argv, { stdio: ["ignore", "inherit", "inherit"], ...opts });
  };

/** The 1, 5 and 15-minute load averages, two decimals. */
export const loadAverage = () => os.loadavg().map((x) => Number(x.toFixed(2)));

export const median = (xs) => {
  const s = [...xs].sort((a, b) => a - b);
  const m = s.length >> 1;
  return s.length % 2 ? s[m] : (s[m - 1] + s[m]) / 2;
};

/** (max − min) / median: the spread of a set of timings. */
export const spread = (xs) => (xs.length > 1 ? (Math.max(...xs) - Math.min(...xs)) / median(xs) : 0);

/**
 * Builds what the Chromium benchmarks run: the native CLI, both wasm builds and the site with its
 * bench page, into `distDir` (target/bench-dist/, so the e2e tests' dist/ is left alone).
 */
export function buildBench(run, root, distDir) {
  run("cargo", ["build", "--release", "--bin", "raytree"], { cwd: path.join(root, "wasm-core") });
  run("bash", [path.join(root, "scripts", "build-wasm.sh")]);
  run("npx", ["vite", "build", "--outDir", distDir, "--emptyOutDir"], { cwd: root });
}
