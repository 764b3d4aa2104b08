import { fileURLToPath } from "node:url";
import type { Plugin } from "vite";
import { defineConfig } from "vitest/config";

const repoRoot = fileURLToPath(new URL(".", import.meta.url));

/**
 * The pages' Content-Security-Policy (a <meta> in each web/*.html) allows style elements only from
 * files, which is what the build makes. The dev server instead injects the CSS that modules import
 * as <style> elements, so there, and only there, the policy also allows inline style elements.
 */
function devServerCsp(): Plugin {
  return {
    name: "raytree-dev-csp",
    apply: "serve",
    transformIndexHtml(html) {
      return html.replace(/(style-src-elem 'self')(?=[;"])/, "$1 'unsafe-inline'");
    },
  };
}

export default defineConfig({
  root: "web",
  // Relative base: the built site works from any folder of any static server.
  base: "./",
  publicDir: false,
  plugins: [devServerCsp()],
  build: {
    outDir: "../dist",
    emptyOutDir: true,
    target: "es2022",
    assetsInlineLimit: 0,
    rolldownOptions: {
      // bench.html: the performance bench page (npm run bench:perf drives it; docs/performance.md).
      input: {
        main: fileURLToPath(new URL("web/index.html", import.meta.url)),
        bench: fileURLToPath(new URL("web/bench.html", import.meta.url)),
        // embed.html: a lecture demo for an iframe (issue 5; web/src/embed.ts).
        embed: fileURLToPath(new URL("web/embed.html", import.meta.url)),
      },
    },
  },
  worker: {
    format: "es",
  },
  server: {
    host: "127.0.0.1",
    port: 5173,
    // The lessons live outside web/ (imported at build time).
    fs: { allow: [repoRoot] },
  },
  preview: {
    host: "127.0.0.1",
    port: 4173,
  },
  test: {
    root: ".",
    include: ["web/src/**/*.test.ts"],
    environment: "node",
  },
});
