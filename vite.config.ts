import { fileURLToPath } from "node:url";
import { defineConfig } from "vitest/config";

const repoRoot = fileURLToPath(new URL(".", import.meta.url));

export default defineConfig({
  root: "web",
  // Relative base: the built site works from any folder of any static server.
  base: "./",
  publicDir: false,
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
