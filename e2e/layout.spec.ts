// The page's layout in the rooms it is used in (issue 12): a projector in presenter mode (the image
// at least 60 % of the screen's height beside the stepper, the tree and inspection view one key
// away), a desktop (the image grows with the window, the columns resize), a phone and a tablet (no
// sideways scrolling, the image full width, panels stacked image → stepper → tree → lesson, a tap
// picks a pixel, one finger orbits and two pinch the inspection view). Screenshots for the README
// (@screenshot, with UPDATE_SCREENSHOT=1: npm run screenshots).
import { readFileSync } from "node:fs";
import { join } from "node:path";
import type { Page } from "@playwright/test";
import { expect, test, waitRendered, waitTree } from "./fixtures";
import { repo } from "./helpers";

const lessonPixel = (id: string) =>
  (JSON.parse(readFileSync(join(repo, "lessons", id, "lesson.json"), "utf8")) as { pixel: [number, number] })
    .pixel;

const box = async (page: Page, selector: string) => {
  const b = await page.locator(selector).first().boundingBox();
  if (!b) throw new Error(`${selector} has no box`);
  return b;
};

/** The page has no sideways scrolling. */
const noSidewaysScroll = (page: Page) =>
  page.evaluate(() => ({ scroll: document.documentElement.scrollWidth, inner: window.innerWidth }));

for (const [w, h] of [
  [1280, 720],
  [1920, 1080],
] as const) {
  test(`presenter mode at ${w}×${h}: the image takes ≥ 60 % of the height beside the stepper`, async ({
    page,
  }) => {
    await page.setViewportSize({ width: w, height: h });
    for (const id of ["classroom", "reflection"]) {
      await page.goto(`./?lesson=${id}&presenter=1`);
      await waitTree(page, lessonPixel(id));
      await waitRendered(page);
      const img = await box(page, "#image");
      expect(img.height, `${id}: the image's height`).toBeGreaterThanOrEqual(0.6 * h);
      // all of it on the screen, without scrolling
      expect(img.y).toBeGreaterThanOrEqual(0);
      expect(img.y + img.height).toBeLessThanOrEqual(h + 0.5);
      expect(img.x + img.width).toBeLessThanOrEqual(w);
      // the stepper beside it, the step's formula and call stack in large type
      const step = await box(page, "#stepper-panel");
      expect(step.x).toBeGreaterThanOrEqual(img.x + img.width);
      expect(step.y + step.height).toBeLessThanOrEqual(h + 0.5);
      await page.locator("body").click({ position: { x: 2, y: 2 } });
      await page.keyboard.press("PageDown");
      await expect(page.getByTestId("stepper")).toHaveAttribute("data-step", "0");
      await page.keyboard.press("PageDown");
      const sizes = await page.evaluate(() => ({
        formula: Number.parseFloat(
          getComputedStyle(document.querySelector(".step-formula") as Element).fontSize,
        ),
        stack: Number.parseFloat(getComputedStyle(document.querySelector(".call-stack") as Element).fontSize),
      }));
      expect(sizes.formula).toBeGreaterThanOrEqual(28);
      expect(sizes.stack).toBeGreaterThanOrEqual(20);
      // the tree and inspection view are one key away, not always on screen
      await expect(page.locator("#tree-panel")).toBeHidden();
      await expect(page.locator(".inspect-panel")).toBeHidden();
      await page.keyboard.press("t");
      await expect(page.locator("#tree-panel")).toBeVisible();
      await expect(page.locator(".inspect-panel")).toBeVisible();
      await expect(page.getByTestId("presenter-panels")).toHaveAttribute("aria-pressed", "true");
      const tree = await box(page, "#tree-panel");
      expect(tree.y + tree.height).toBeLessThanOrEqual(h + 0.5);
      // the stepper's column under the drawer takes no focus (Tab would land on hidden controls)
      expect(await page.locator("#stepper-panel").evaluate((e) => (e as HTMLElement).inert)).toBe(true);
      await page.keyboard.press("t");
      await expect(page.locator("#tree-panel")).toBeHidden();
      expect(await page.locator("#stepper-panel").evaluate((e) => (e as HTMLElement).inert)).toBe(false);
      // Page Up (a clicker's back) still steps, and so do the arrows some clickers send
      await page.keyboard.press("PageUp");
      await expect(page.getByTestId("stepper")).toHaveAttribute("data-step", "0");
      await page.locator("body").click({ position: { x: 2, y: 2 } });
      await page.keyboard.press("ArrowRight");
      await expect(page.getByTestId("stepper")).toHaveAttribute("data-step", "1");
      await page.keyboard.press("ArrowLeft");
      await expect(page.getByTestId("stepper")).toHaveAttribute("data-step", "0");
      expect((await noSidewaysScroll(page)).scroll).toBeLessThanOrEqual(w);
    }
  });
}

test("presenter mode at 1280×720: a link's problems box is readable and the image stays on the one screen", async ({
  page,
}) => {
  await page.setViewportSize({ width: 1280, height: 720 });
  // an unknown lesson and three bad parameters: the box lists them above the image
  await page.goto("./?lesson=nope&presenter=1&max_depth=99&epsilon=-1&pixel=abc");
  await waitRendered(page);
  const errors = page.getByTestId("scene-errors");
  await expect(errors).toBeVisible();
  const colours = await errors.evaluate((e) => {
    const rgb = (c: string) => (c.match(/[\d.]+/g) ?? []).slice(0, 3).map(Number);
    // relative luminance (WCAG 2)
    const lum = (c: string) => {
      const [r, g, b] = rgb(c).map((v) => {
        const s = v / 255;
        return s <= 0.03928 ? s / 12.92 : ((s + 0.055) / 1.055) ** 2.4;
      });
      return 0.2126 * (r ?? 0) + 0.7152 * (g ?? 0) + 0.0722 * (b ?? 0);
    };
    const li = e.querySelector("li") as Element;
    const a = lum(getComputedStyle(e).backgroundColor);
    const b = lum(getComputedStyle(li).color);
    return (Math.max(a, b) + 0.05) / (Math.min(a, b) + 0.05);
  });
  expect(colours, "the list's contrast against the box").toBeGreaterThanOrEqual(4.5);
  const img = await box(page, "#image");
  const err = await box(page, "#scene-errors");
  expect(img.y).toBeGreaterThanOrEqual(err.y + err.height);
  expect(img.y + img.height).toBeLessThanOrEqual(720.5);
  expect(await page.evaluate(() => document.documentElement.scrollHeight)).toBeLessThanOrEqual(720);
});

test("presenter mode at 1280×720: the drawer opens on the current ray, and the stepper does not show through", async ({
  page,
}) => {
  await page.setViewportSize({ width: 1280, height: 720 });
  await page.goto("./?lesson=classroom&presenter=1&step=40");
  await waitTree(page, lessonPixel("classroom"));
  await expect(page.getByTestId("stepper")).toHaveAttribute("data-step", "40");
  await page.keyboard.press("t");
  await expect(page.locator("#tree-panel")).toBeVisible();
  const row = await box(page, "#ray-tree li.step-current > .node-row");
  const panel = await box(page, "#tree-panel");
  expect(row.y).toBeGreaterThanOrEqual(panel.y);
  expect(row.y + row.height).toBeLessThanOrEqual(panel.y + panel.height);
  await expect(page.locator("#stepper-panel")).toHaveCSS("visibility", "hidden");
  // the clicker still steps under the drawer, and the tree follows
  await page.keyboard.press("PageDown");
  await expect(page.getByTestId("stepper")).toHaveAttribute("data-step", "41");
  await page.keyboard.press("t");
  await expect(page.locator("#stepper-panel")).toHaveCSS("visibility", "visible");
});

test("presenter mode at 1280×720: a whole-image view keeps the image large (its legend only)", async ({
  page,
}) => {
  await page.setViewportSize({ width: 1280, height: 720 });
  await page.goto("./?lesson=stopping&view=depth&presenter=1");
  await waitRendered(page);
  await expect(page.getByTestId("view-legend")).toBeVisible();
  await expect(page.getByTestId("view-histogram")).toBeHidden();
  // 315 px (44 % of the height) with the histogram and the totals
  const img = await box(page, "#image");
  expect(img.height).toBeGreaterThanOrEqual(0.55 * 720);
  expect(img.y + img.height).toBeLessThanOrEqual(720.5);
});

test("presenter mode at 1280×720: every step's formula fits its box, and each step shows its innermost frame", async ({
  page,
}) => {
  // A clicker cannot scroll: a formula cut at the box's edge, or a call stack below the fold, is lost.
  await page.setViewportSize({ width: 1280, height: 720 });
  // (epsilon: its shadow ray's "blocked by clay sphere #1" is a long text without a comma)
  for (const id of ["classroom", "total-internal-reflection", "epsilon"]) {
    await page.goto(`./?lesson=${id}&presenter=1`);
    await waitTree(page, lessonPixel(id));
    await page.locator("body").click({ position: { x: 2, y: 2 } });
    const steps = Number(await page.getByTestId("stepper").getAttribute("data-steps"));
    expect(steps).toBeGreaterThan(id === "epsilon" ? 5 : 50);
    const bad: string[] = [];
    for (let k = 0; k < steps; k++) {
      await page.keyboard.press("PageDown");
      await expect(page.getByTestId("stepper")).toHaveAttribute("data-step", String(k));
      const r = await page.evaluate(() => {
        const f = document.querySelector(".step-formula") as HTMLElement;
        const panel = (document.querySelector("#stepper-panel") as HTMLElement).getBoundingClientRect();
        const frame = document.querySelector("[data-testid=stack-frame]")?.getBoundingClientRect();
        const title = (
          document.querySelector("[data-testid=step-title]") as HTMLElement
        ).getBoundingClientRect();
        return {
          over: f.scrollWidth - f.clientWidth,
          size: Number.parseFloat(getComputedStyle(f).fontSize),
          frameShown: !frame || frame.bottom <= panel.bottom + 1 || title.top <= panel.top + 1,
          titleShown: title.top >= panel.top - 1,
        };
      });
      if (r.over > 1) bad.push(`${id} step ${k}: the formula is ${r.over} px too wide`);
      if (r.size < 20) bad.push(`${id} step ${k}: the formula's type is ${r.size} px`);
      if (!r.frameShown) bad.push(`${id} step ${k}: the innermost frame is below the fold`);
      if (!r.titleShown) bad.push(`${id} step ${k}: the step's title scrolled away`);
    }
    expect(bad).toEqual([]);
  }
});

test("desktop: the image grows with the window and the columns resize", async ({ page }) => {
  const id = "classroom";
  await page.setViewportSize({ width: 1440, height: 1000 });
  await page.goto(`./?lesson=${id}`);
  await waitTree(page, lessonPixel(id));
  await waitRendered(page);
  const size = await page.locator("#image").evaluate((c: HTMLCanvasElement) => [c.width, c.height]);
  const at1440 = await box(page, "#image");
  // at least its own size (512 px), all of it on the screen
  expect(at1440.width).toBeGreaterThanOrEqual(size[0] ?? 0);
  expect(at1440.y + at1440.height).toBeLessThanOrEqual(1000);
  // the lesson text under the image, in the image's column
  const lesson = await box(page, "[data-testid=lesson-body]");
  expect(lesson.y).toBeGreaterThan(at1440.y + at1440.height);
  expect(lesson.x).toBeLessThan(at1440.x + at1440.width);
  await page.setViewportSize({ width: 1920, height: 1200 });
  await expect.poll(async () => (await box(page, "#image")).width).toBeGreaterThan(at1440.width + 50);
  // the splitter between the columns: keys narrow and widen the image's column
  const split = page.getByTestId("column-splitter");
  await expect(split).toBeVisible();
  const before = (await box(page, "#image")).width;
  await split.focus();
  for (let i = 0; i < 4; i++) await split.press("ArrowLeft");
  await expect.poll(async () => (await box(page, "#image")).width).toBeLessThan(before - 40);
  await split.press("Home");
  await expect.poll(async () => (await box(page, "#image")).width).toBeCloseTo(before, 0);
  // and a drag
  const s = await box(page, "[data-testid=column-splitter]");
  await page.mouse.move(s.x + s.width / 2, s.y + 100);
  await page.mouse.down();
  await page.mouse.move(s.x + s.width / 2 - 200, s.y + 100, { steps: 4 });
  await page.mouse.up();
  await expect.poll(async () => (await box(page, "#image")).width).toBeLessThan(before - 100);
  expect(await page.evaluate(() => localStorage.getItem("raytree.layout.mainColumn"))).not.toBeNull();
  await page.evaluate(() => localStorage.removeItem("raytree.layout.mainColumn"));
});

for (const [name, w, h] of [
  ["phone", 390, 844],
  ["tablet", 768, 1024],
] as const) {
  test.describe(`${name} ${w}×${h}`, () => {
    test.use({ viewport: { width: w, height: h }, hasTouch: true, isMobile: false });

    test(`${name}: no sideways scrolling, the image full width, panels stacked, a tap picks a pixel`, async ({
      page,
    }) => {
      for (const id of ["classroom", "transmission"]) {
        await page.goto(`./?lesson=${id}`);
        await waitTree(page, lessonPixel(id));
        await waitRendered(page);
        const s = await noSidewaysScroll(page);
        expect(s.scroll, `${id}: the page's width`).toBeLessThanOrEqual(s.inner);
        // the page's width less any scroll bar
        const client = await page.evaluate(() => document.body.getBoundingClientRect().width);
        const img = await box(page, "#image");
        expect(img.width, `${id}: the image's width`).toBeGreaterThanOrEqual(client - 2);
        const order = await Promise.all(
          ["#image", "#stepper-panel", "#tree-panel", "#lesson-panel"].map(
            async (sel) => (await box(page, sel)).y,
          ),
        );
        for (let i = 1; i < order.length; i++) expect(order[i]).toBeGreaterThan(order[i - 1] ?? 0);
        // nothing of the page's own is drawn over the image: the view switch is in the panel's head
        await expect(page.locator("#image-stack [data-testid=view-select]")).toHaveCount(0);
        const sw = await box(page, "[data-testid=view-select]");
        expect(sw.y + sw.height, `${id}: the view switch ends above the image`).toBeLessThanOrEqual(img.y);
        // on a phone, the image and the Step button fit on one screen (scrolled to the image's top)
        const step = await box(page, "[data-testid=step-next]");
        if (name === "phone")
          expect(step.y + step.height - img.y, `${id}: from the image's top to Step`).toBeLessThanOrEqual(h);
        // an A/B panel with nothing compared says no result
        await expect(page.getByTestId("ab-panel")).toHaveAttribute("data-state", "idle");
        await expect(page.locator(".ab-count")).toBeHidden();
      }
      // a finger's tap targets: the tree's expand arrows at least 32 px
      const twisty = await box(page, "#tree-panel .twisty:not([hidden])");
      expect(Math.min(twisty.width, twisty.height), "the tree's expand arrow").toBeGreaterThanOrEqual(32);
      // and the folding headings
      const summaries = await page
        .locator("summary:visible")
        .evaluateAll((ss) =>
          ss.map((e) => [e.textContent?.trim().slice(0, 30), e.getBoundingClientRect().height]),
        );
      expect(summaries.length).toBeGreaterThan(2);
      for (const [what, height] of summaries)
        expect(height, `the heading ${what}`).toBeGreaterThanOrEqual(32);
      // a presenter=1 link opened here keeps the page's width (presenter mode's one screen is a projector's)
      await page.goto("./?lesson=classroom&presenter=1");
      await waitTree(page, lessonPixel("classroom"));
      const sp = await noSidewaysScroll(page);
      expect(sp.scroll, "presenter=1: the page's width").toBeLessThanOrEqual(sp.inner);
      // a tap on the image picks the pixel under the finger
      await page.locator("#image").scrollIntoViewIfNeeded();
      const img = await box(page, "#image");
      const size = await page.locator("#image").evaluate((c: HTMLCanvasElement) => [c.width, c.height]);
      const [pw, ph] = [size[0] ?? 1, size[1] ?? 1];
      const target: [number, number] = [Math.floor(pw * 0.3), Math.floor(ph * 0.6)];
      await page.touchscreen.tap(
        img.x + ((target[0] + 0.5) * img.width) / pw,
        img.y + ((target[1] + 0.5) * img.height) / ph,
      );
      await waitTree(page, target);
      await expect(page.getByTestId("selected-pixel")).toHaveText(`${target[0]},${target[1]}`);
    });

    test(`${name}: one finger orbits and two pinch the inspection view`, async ({ page }) => {
      const id = "reflection";
      await page.goto(`./?lesson=${id}`);
      await waitTree(page, lessonPixel(id));
      await waitRendered(page);
      const stack = page.locator("#inspect-stack");
      await stack.scrollIntoViewIfNeeded();
      await page.waitForFunction(
        () => document.getElementById("inspect-stack")?.dataset.renderState === "done",
      );
      const b = await box(page, "#inspect-stack");
      const cx = b.x + b.width / 2;
      const cy = b.y + b.height / 2;
      const cdp = await page.context().newCDPSession(page);
      const touch = (type: "touchStart" | "touchMove" | "touchEnd", points: { x: number; y: number }[]) =>
        cdp.send("Input.dispatchTouchEvent", {
          type,
          touchPoints: points.map((p, i) => ({ x: p.x, y: p.y, id: i, radiusX: 4, radiusY: 4, force: 1 })),
        });
      const orbit = () =>
        page.evaluate(
          () =>
            (
              window as unknown as {
                rayTreeLab: { state(): { orbit: { yaw: number; distance: number } | null } };
              }
            ).rayTreeLab.state().orbit,
        );
      // one finger across: the orbit turns
      await touch("touchStart", [{ x: cx - 40, y: cy }]);
      for (let i = 1; i <= 5; i++) await touch("touchMove", [{ x: cx - 40 + i * 16, y: cy }]);
      await touch("touchEnd", []);
      await expect.poll(async () => (await orbit())?.yaw ?? null).not.toBeNull();
      const turned = await orbit();
      // two fingers apart: zoom in (the orbit's distance shrinks)
      await touch("touchStart", [
        { x: cx - 20, y: cy },
        { x: cx + 20, y: cy },
      ]);
      for (let i = 1; i <= 5; i++)
        await touch("touchMove", [
          { x: cx - 20 - i * 12, y: cy },
          { x: cx + 20 + i * 12, y: cy },
        ]);
      await touch("touchEnd", []);
      await expect
        .poll(async () => (await orbit())?.distance ?? Number.POSITIVE_INFINITY)
        .toBeLessThan((turned?.distance ?? 0) * 0.6);
    });
  });
}

// ---------------------------------------------------------------------------------------------- screenshots
const shots = !process.env.UPDATE_SCREENSHOT;

test("@screenshot presenter mode at 1280×720 (docs/presenter.png)", async ({ page }) => {
  test.skip(shots, "set UPDATE_SCREENSHOT=1 (npm run screenshots) to regenerate docs/presenter.png");
  await page.setViewportSize({ width: 1280, height: 720 });
  await page.emulateMedia({ colorScheme: "dark" });
  await page.goto("./?lesson=classroom&presenter=1");
  await waitTree(page, lessonPixel("classroom"));
  await waitRendered(page);
  await page.locator("body").click({ position: { x: 2, y: 2 } });
  for (let i = 0; i < 6; i++) await page.keyboard.press("PageDown");
  await page.screenshot({ path: `${repo}/docs/presenter.png` });
});

test("@screenshot focus mode on the classroom pixel (docs/focus-mode.png)", async ({ page }) => {
  test.skip(shots, "set UPDATE_SCREENSHOT=1 (npm run screenshots) to regenerate docs/focus-mode.png");
  await page.setViewportSize({ width: 1440, height: 1000 });
  await page.emulateMedia({ colorScheme: "dark" });
  await page.goto("./?lesson=classroom");
  await waitTree(page, lessonPixel("classroom"));
  await waitRendered(page);
  await page.locator("body").click({ position: { x: 2, y: 2 } });
  for (let i = 0; i < 12; i++) await page.keyboard.press("n");
  await expect(page.locator("#overlay")).toHaveAttribute("data-focus", "on");
  await page.locator(".image-panel").screenshot({ path: `${repo}/docs/focus-mode.png` });
});

test.describe("phone screenshot", () => {
  test.use({ viewport: { width: 390, height: 844 }, hasTouch: true });
  test("@screenshot the phone layout (docs/phone.png)", async ({ page }) => {
    test.skip(shots, "set UPDATE_SCREENSHOT=1 (npm run screenshots) to regenerate docs/phone.png");
    await page.emulateMedia({ colorScheme: "dark" });
    await page.goto("./?lesson=transmission");
    await waitTree(page, lessonPixel("transmission"));
    await waitRendered(page);
    await page.screenshot({ path: `${repo}/docs/phone.png` });
  });
});
