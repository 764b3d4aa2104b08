import { defineConfig } from "@playwright/test";

// PW_PORT moves the server (two checkouts can run their suites side by side).
const port = Number(process.env.PW_PORT ?? 4319);
// PW_BASE_URL=http://127.0.0.1:5173/ runs the specs against an already running server (e.g. npm start).
const external = process.env.PW_BASE_URL;

export default defineConfig({
  testDir: "e2e",
  outputDir: "test-results",
  timeout: 90_000,
  expect: { timeout: 30_000 },
  fullyParallel: false,
  workers: 1,
  retries: 0,
  reporter: [["list"]],
  use: {
    baseURL: external ?? `http://127.0.0.1:${port}/lab/`,
    browserName: "chromium",
    viewport: { width: 1440, height: 1000 },
    launchOptions: {
      executablePath: process.env.CHROMIUM_PATH ?? "/usr/bin/chromium",
      args: [
        "--no-sandbox",
        "--disable-gpu",
        "--disable-background-networking",
        "--disable-component-update",
        "--disable-sync",
        "--no-first-run",
      ],
    },
    trace: "off",
    screenshot: "only-on-failure",
  },
  webServer: external
    ? undefined
    : {
        // Serves the built site (npm test runs `vite build` first) from a sub-folder.
        command: `node e2e/serve.mjs dist ${port}`,
        url: `http://127.0.0.1:${port}/lab/`,
        reuseExistingServer: false,
        timeout: 30_000,
      },
});
