// Shared fixture: every test fails on a console error or an uncaught page error, except the console
// errors a test declares expected with `test.use({ expectedConsoleErrors: /…/ })` (the browser's
// own lines about a failed request that the test makes on purpose, e.g. a lesson pack that 404s).
import { test as base, expect, type Page } from "@playwright/test";

export const test = base.extend<{ consoleErrors: string[]; expectedConsoleErrors: RegExp | null }>({
  expectedConsoleErrors: [null, { option: true }],
  consoleErrors: [
    async ({ page, expectedConsoleErrors }, use) => {
      const errors: string[] = [];
      page.on("console", (msg) => {
        if (msg.type() !== "error") return;
        const text = msg.text();
        if (expectedConsoleErrors?.test(text)) return;
        errors.push(`console.error: ${text}`);
      });
      page.on("pageerror", (err) => errors.push(`pageerror: ${err.message}`));
      await use(errors);
      expect(errors, "console errors / page errors").toEqual([]);
    },
    { auto: true },
  ],
});
export { expect };

export interface NodeInfo {
  kind: string;
  depth: number;
  entering: string | null;
  pruned: string | null;
  blocked: string | null;
  id: string;
}

/** The tree panel's nodes in document (depth-first) order. */
export async function treeNodes(page: Page): Promise<NodeInfo[]> {
  return page.locator("[data-testid=ray-tree] [data-testid=ray-node]").evaluateAll((els) =>
    els.map((e) => ({
      kind: e.getAttribute("data-kind") ?? "",
      depth: Number(e.getAttribute("data-depth")),
      entering: e.getAttribute("data-entering"),
      pruned: e.getAttribute("data-pruned"),
      blocked: e.getAttribute("data-blocked"),
      id: e.getAttribute("data-node-id") ?? "",
    })),
  );
}

export async function waitRendered(page: Page): Promise<void> {
  await expect(page.getByTestId("image")).toHaveAttribute("data-render-state", "done", { timeout: 60_000 });
}

/** Waits for the tree of pixel x,y traced with options containing `optionsFragment`. */
export async function waitTree(page: Page, pixel: [number, number], optionsFragment = ""): Promise<void> {
  const tree = page.getByTestId("ray-tree");
  await expect(tree).toHaveAttribute("data-tree-state", "ready");
  await expect(tree).toHaveAttribute("data-pixel", `${pixel[0]},${pixel[1]}`);
  if (optionsFragment)
    await expect(tree).toHaveAttribute("data-options", new RegExp(escapeRe(optionsFragment)));
}

const escapeRe = (s: string) => s.replace(/[.*+?^${}()|[\]\\]/g, "\\$&");
