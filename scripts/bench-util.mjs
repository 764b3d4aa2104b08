// Helpers the Chromium benchmarks share (scripts/bench-perf.mjs, scripts/bench-lessons.mjs, and
// the browser's launch for scripts/bench-optimizations.mjs too): the command line, logging,
// running a build step, launching Chromium, the load average and the statistics they quote.
import { execFileSync } from "node:child_process";
import { existsSync } from "node:fs";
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

/**
 * Launches Chromium at `executablePath` for a bench whose static server `server` (a child
 * process) is already started. Checks first that the browser is there, so a machine without it
 * gets the command that installs it; on any failure the server is stopped before the error
 * propagates, so it does not keep the bench's port (the next run's `EADDRINUSE`).
 */
export async function launchBenchBrowser(chromium, executablePath, args, server) {
  try {
    if (!existsSync(executablePath)) {
      throw new Error(
        `Chromium is not at ${executablePath}: run \`bash scripts/setup.sh --browser\` (Debian's chromium) or set CHROMIUM_PATH`,
      );
    }
    return await chromium.launch({ executablePath, args });
  } catch (e) {
    server.kill();
    throw e;
  }
}

/**
 * The first frame after a page load as a student gets it: a new browser context of `browser`
 * (nothing of the page compiled, optimised or cached), the bench page at `url` loaded, `sceneJson`
 * loaded on 2 workers of the `simd` build, one frame. Fresh workers in a page that has rendered
 * before start faster: V8 keeps the module's optimised code within the page's process.
 * Its page errors and console errors go to `onError`, as the calling bench treats its own page's.
 * Returns the frame's and the scene load's ms.
 */
export async function freshPageFrame(browser, url, sceneJson, simd, onError) {
  const context = await browser.newContext();
  try {
    const page = await context.newPage();
    page.on("pageerror", (e) => onError(e.message));
    page.on("console", (m) => m.type() === "error" && onError(m.text()));
    await page.goto(url);
    await page.waitForFunction(() => window.rayTreeBench?.ready === true);
    const req = { sceneJson, workers: 2, runs: 1, warmup: 0, simd };
    const r = await page.evaluate((q) => window.rayTreeBench.run(q), req);
    if (r.build !== simd) throw new Error(`asked for the ${simd} build, the workers ran ${r.build}`);
    return { ms: r.runs[0].ms, loadMs: r.loadMs };
  } finally {
    await context.close();
  }
}
