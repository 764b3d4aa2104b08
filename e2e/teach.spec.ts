// Issue 5: lessons (text, tree promises, questions), the stepper, the scene editor, embed mode in an
// iframe of another origin, presenter mode and PNG export. Every test uses the console-error fixture.
import { readFileSync } from "node:fs";
import { createServer, type Server } from "node:http";
import { join } from "node:path";
import { deflateRawSync } from "node:zlib";
import type { Page } from "@playwright/test";
import { PNG } from "pngjs";
import { expect, test, treeNodes, waitRendered, waitTree } from "./fixtures";
import { copyEmbedCode, openSceneEditor, repo, sceneText, setSceneText } from "./helpers";

interface LessonJson {
  title: string;
  pixel: [number, number];
  question: {
    kind: "choice" | "number";
    answer: number;
    choices?: string[];
    tolerance?: number;
  };
  expect: { kinds: string[]; pruned: string[]; entering: boolean[]; hit_object: number };
}

const index = JSON.parse(readFileSync(join(repo, "lessons", "index.json"), "utf8")) as {
  default: string;
  order: string[];
};
const lessonJson = (id: string): LessonJson =>
  JSON.parse(readFileSync(join(repo, "lessons", id, "lesson.json"), "utf8")) as LessonJson;

type Lab = {
  rayTreeLab: {
    tree(): { hit: { object: number } | null; candidates?: { t: number }[] } | null;
    stepper(): {
      step: number | null;
      current: string | null;
      steps: { kind: string; nodeId: string; line: number; frames: number }[];
    };
    renderMarkdown(md: string, source?: unknown): string;
  };
};

async function stepperState(page: Page) {
  return page.evaluate(() => {
    const st = document.querySelector<HTMLElement>("[data-testid=stepper]");
    const cls = [...document.querySelectorAll<HTMLElement>("#ray-tree [data-node-id]")].map(
      (li) =>
        `${li.dataset.nodeId}:${li.classList.contains("step-current") ? "C" : ""}${li.classList.contains("step-pending") ? "P" : ""}`,
    );
    return {
      step: st?.dataset.step,
      node: st?.dataset.nodeId,
      kind: st?.dataset.kind,
      line: st?.dataset.line,
      title: document.querySelector("[data-testid=step-title]")?.textContent,
      tex: document.querySelector<HTMLElement>("[data-testid=step-formula]")?.dataset.tex,
      stack: [...document.querySelectorAll("[data-testid=stack-frame]")].map((e) => e.textContent),
      exec: document.querySelector("[data-testid=pseudo-code] .exec")?.getAttribute("data-line"),
      tree: cls.join(" "),
      url: new URL(location.href).searchParams.get("step"),
    };
  });
}

// ---------------------------------------------------------------------------------------------- lessons
test.describe("each lesson", () => {
  for (const id of index.order) {
    test(`lesson ${id}: loads, renders, shows its promised tree, its question is answerable`, async ({
      page,
    }) => {
      const l = lessonJson(id);
      await page.goto(`./?lesson=${id}`);
      await waitRendered(page);
      await expect(page.getByTestId("lesson-title")).toHaveText(l.title);
      await expect(page.getByTestId("scene-errors")).not.toHaveAttribute("data-state", "error");
      // the lesson text: Markdown rendered, formulas typeset, nothing raw
      const body = page.getByTestId("lesson-body");
      await expect(body.locator("h1, h2").first()).toBeVisible();
      const md = readFileSync(join(repo, "lessons", id, "lesson.md"), "utf8");
      if (md.includes("$")) await expect(body.locator(".katex").first()).toBeAttached();
      expect(await body.locator("script").count()).toBe(0);

      await waitTree(page, l.pixel);
      const nodes = await treeNodes(page);
      const kinds = new Set(nodes.map((n) => n.kind));
      for (const k of l.expect.kinds) expect(kinds, `kind ${k}`).toContain(k);
      const pruned = new Set(nodes.map((n) => n.pruned).filter((p) => p !== null));
      for (const p of l.expect.pruned) expect(pruned, `pruned ${p}`).toContain(p);
      const entering = new Set(nodes.map((n) => n.entering).filter((e) => e !== null));
      for (const e of l.expect.entering) expect(entering, `entering ${e}`).toContain(String(e));
      const hit = await page.evaluate(() => (window as unknown as Lab).rayTreeLab.tree()?.hit?.object);
      expect(hit).toBe(l.expect.hit_object);

      // the question: a wrong answer first, then the right one
      const q = page.getByTestId("question");
      const feedback = page.getByTestId("question-feedback");
      if (l.question.kind === "choice") {
        const wrong = l.question.answer === 0 ? 1 : 0;
        await q.locator(`[data-testid=question-choice][value="${wrong}"]`).check();
        await page.getByTestId("question-check").click();
        await expect(feedback).toHaveAttribute("data-correct", "false");
        await q.locator(`[data-testid=question-choice][value="${l.question.answer}"]`).check();
      } else {
        const input = page.getByTestId("question-number");
        await input.fill(String(l.question.answer + 2 * (l.question.tolerance ?? 0) + 1));
        await page.getByTestId("question-check").click();
        await expect(feedback).toHaveAttribute("data-correct", "false");
        await input.fill(String(l.question.answer));
      }
      await page.getByTestId("question-check").click();
      await expect(feedback).toHaveAttribute("data-correct", "true");
      await expect(page.getByTestId("question-explanation")).toBeVisible();
    });
  }
});

test("lesson list and next/previous navigation; the default lesson opens first", async ({ page }) => {
  await page.goto("./");
  await waitRendered(page);
  await expect(page.getByTestId("lesson-select")).toHaveValue(index.default);
  await expect(page.getByTestId("lesson-prev")).toBeDisabled();
  await page.getByTestId("lesson-next").click();
  await expect(page).toHaveURL(new RegExp(`lesson=${index.order[1]}`));
  await expect(page.getByTestId("lesson-title")).toHaveText(lessonJson(index.order[1] ?? "").title);
  await page.getByTestId("lesson-prev").click();
  await expect(page).toHaveURL(new RegExp(`lesson=${index.default}`));
  await page.getByText("All lessons").click();
  const last = index.order.at(-1) ?? "";
  await page.getByTestId("lesson-list").locator(`a[data-lesson-id="${last}"]`).click();
  await expect(page).toHaveURL(new RegExp(`lesson=${last}`));
  await expect(page.getByTestId("lesson-next")).toBeDisabled();
  await waitRendered(page);
});

test("a lesson's settings apply when it opens; the URL wins", async ({ page }) => {
  await page.goto("./?lesson=reflection");
  await waitTree(page, lessonJson("reflection").pixel, '"max_depth":3');
  await expect(page.getByTestId("max-depth")).toHaveValue("3");
  await page.goto("./?lesson=reflection&max_depth=1");
  await waitTree(page, lessonJson("reflection").pixel, '"max_depth":1');
  await expect(page.getByTestId("max-depth")).toHaveValue("1");
  await waitRendered(page);
});

test("lesson Markdown is sanitized; math survives", async ({ page, consoleErrors }) => {
  await page.goto("./?lesson=ray-casting");
  await waitRendered(page);
  const before = consoleErrors.length;
  const html = await page.evaluate(() =>
    (window as unknown as Lab).rayTreeLab.renderMarkdown(
      '# T\n\n<img src=x onerror="window.pwned=1"> <script>window.pwned=2</script> [a](javascript:alert(1)) <iframe src="https://example.com"></iframe>\n\n$x_1^2$ and $$\\frac{a}{b}$$',
    ),
  );
  expect(html).not.toMatch(/onerror|<script|javascript:|<iframe/i);
  expect(html).toContain("katex");
  expect(html).toContain("<h1>T</h1>");
  expect(html).toContain('<annotation encoding="application/x-tex">x_1^2</annotation>');
  // Parsing the hostile text (DOMPurify parses it in an inert document) makes the browser refuse the
  // img's inline onerror under the page's Content-Security-Policy and say so on the console: the
  // expected refusal, a second line of defence; any other console error still fails the test.
  const fresh = consoleErrors.splice(before);
  for (const e of fresh)
    expect(e).toMatch(/inline event handler violates the following Content Security Policy/);
});

test("lesson formulas go back each once, into text outside code, never into an attribute", async ({
  page,
}) => {
  await page.goto("./?lesson=ray-casting");
  await waitRendered(page);
  const P = "KATEXMATHPLACEHOLDER0X";
  const shown = await page.evaluate(
    ({ P }) => {
      const render = (md: string, source?: unknown) => {
        const d = document.createElement("div");
        d.innerHTML = (window as unknown as Lab).rayTreeLab.renderMarkdown(md, source);
        return d;
      };
      const count = (d: Element) => d.querySelectorAll(".katex").length;
      // one formula and 2,000 copies of its placeholder, typed or made of an entity and a comment:
      // KaTeX runs once, not 2,001 times (a pack's limit on formulas counts the real ones only)
      const copies = render(
        `$x^2$ ${`${P} `.repeat(2000)} KATEXMATH&#80;LACEHOLDER0X KATEXMATH<!-- -->PLACEHOLDER0X`,
      );
      // a formula in a link's title or an attribute: its source there (KaTeX's HTML would break out)
      const attrs = render('[a](https://example.com "see $x_1$") and <abbr title="$y$">y</abbr>');
      const code = render(`$z$ and \`${P}\``);
      // a formula in an indented code block or an author's <code>: its source, as written
      const inCode = render("    indented $x^2$ code\n\nand <code>$y$</code>");
      // a typed placeholder before the real formula does not take its place
      const first = render(`${P} then $a$`);
      // a pack's formulas typeset with its parse, used as they came and sanitized again
      const packed = render("not shown: the pack's parse is", {
        pack: { title: "p", url: "https://example.com/p/index.json" },
        packBase: "https://example.com/p/",
        base: "https://example.com/p/l/",
        images: {},
        parsed: {
          html: "<p>KATEXMATHTP0X</p>",
          tag: "T",
          math: [{ tex: "q", display: false }],
          typeset: ["<b>Q</b><script>window.pwned=3</script>"],
        },
      });
      return {
        copies: [count(copies), copies.textContent?.split(P).length ?? 0],
        link: attrs.querySelector("a")?.getAttribute("title"),
        abbr: attrs.querySelector("abbr")?.getAttribute("title"),
        attrsKatex: count(attrs),
        code: [count(code), code.querySelector("code")?.textContent],
        inCode: [count(inCode), [...inCode.querySelectorAll("code")].map((c) => c.textContent)],
        first: [count(first), first.textContent?.startsWith(P)],
        packed: packed.innerHTML,
      };
    },
    { P },
  );
  expect(shown.copies).toEqual([1, 2003]);
  expect(shown.link).toBe("see $x_1$");
  expect(shown.abbr).toBe("$y$");
  expect(shown.attrsKatex).toBe(0);
  expect(shown.code).toEqual([1, P]);
  expect(shown.inCode).toEqual([0, ["indented $x^2$ code\n", "$y$"]]);
  expect(shown.first).toEqual([1, true]);
  expect(shown.packed).toMatch(/^<p><b>Q<\/b><\/p>\s*$/);
});

// ---------------------------------------------------------------------------------------------- stepper
test("stepper: the step order is the tree's depth-first order; back restores; over/out; jump; step= link", async ({
  page,
}) => {
  const l = lessonJson("transmission");
  await page.goto("./?lesson=transmission&max_depth=2");
  await waitRendered(page);
  await waitTree(page, l.pixel, '"max_depth":2');
  const ids = (await treeNodes(page)).map((n) => n.id);
  const script = await page.evaluate(() => (window as unknown as Lab).rayTreeLab.stepper().steps);
  expect(script.length).toBeGreaterThan(ids.length);

  // walk every step with the keyboard (N), recording the state
  await page.locator("body").click({ position: { x: 5, y: 5 } });
  const seen: string[] = [];
  const states: Awaited<ReturnType<typeof stepperState>>[] = [];
  for (let k = 0; k < script.length; k++) {
    await page.keyboard.press("n");
    await expect(page.getByTestId("stepper")).toHaveAttribute("data-step", String(k));
    const s = await stepperState(page);
    states.push(s);
    expect(s.url).toBe(String(k));
    expect(s.exec).toBe(s.line);
    expect(s.tree).toContain(`${s.node}:C`);
    if (s.node && !seen.includes(s.node)) seen.push(s.node);
  }
  expect(seen).toEqual(ids);
  expect(states.at(-1)?.kind).toBe("return");
  await expect(page.getByTestId("step-next")).toBeDisabled();

  // stepping back returns exactly the earlier state, all the way
  for (let k = script.length - 2; k >= 0; k -= 7) {
    await page.evaluate((to) => {
      const b = document.querySelector<HTMLButtonElement>("[data-testid=step-restart]");
      b?.click();
      for (let i = 0; i < to + 1; i++)
        document.querySelector<HTMLButtonElement>("[data-testid=step-next]")?.click();
    }, k);
    await page.getByTestId("step-back").click();
    expect(await stepperState(page)).toEqual(states[k]);
  }

  // Snell's law at the primary hit: both angles in the formula
  const snell = script.findIndex((s) => s.kind === "snell");
  await page.evaluate(() => document.querySelector<HTMLButtonElement>("[data-testid=step-restart]")?.click());
  for (let i = 0; i < snell; i++) await page.keyboard.press("n");
  const atSnell = await stepperState(page);
  expect(atSnell.kind).toBe("snell");
  expect(atSnell.tex).toMatch(/\\sin 38\.4\d*\^\\circ/);
  expect(atSnell.tex).toMatch(/\\sin 24\.4\d*\^\\circ/);
  await expect(page.getByTestId("step-formula").locator(".katex").first()).toBeVisible();

  // step over a recursive call lands on its accumulation, in the same frame
  const call = script.findIndex((s, i) => i > 0 && s.kind === "call");
  await page.getByTestId("step-restart").click();
  for (let i = 0; i < call; i++) await page.keyboard.press("n");
  await page.keyboard.press("o");
  const over = await stepperState(page);
  expect(over.kind).toBe("accumulate");
  expect(over.node).toBe(script[call]?.nodeId);
  expect(over.stack.length).toBe(script[call]?.frames);

  // step out from inside a call returns to the caller's accumulation
  const inside = script.findIndex((s) => s.frames === 2);
  await page.getByTestId("step-restart").click();
  for (let i = 0; i < inside; i++) await page.keyboard.press("n");
  await page.getByTestId("step-out").click();
  const out = await stepperState(page);
  expect(out.kind).toBe("accumulate");
  expect(out.stack.length).toBe(1);

  // clicking a node jumps to its first step
  const target = ids[Math.floor(ids.length / 2)] ?? "0";
  const row = page.locator(`[data-testid=ray-node][data-node-id="${target}"] > .node-row`);
  await row.scrollIntoViewIfNeeded();
  await row.click();
  expect((await stepperState(page)).node).toBe(target);
  const firstOfTarget = script.findIndex((s) => s.nodeId === target);
  await expect(page.getByTestId("stepper")).toHaveAttribute("data-step", String(firstOfTarget));

  // run to end (E), then a link with step= reopens the same state
  await page.keyboard.press("e");
  await expect(page.getByTestId("stepper")).toHaveAttribute("data-step", String(script.length - 1));
  await page.keyboard.press("b");
  await page.keyboard.press("b");
  const here = await stepperState(page);
  const url = page.url();
  expect(url).toContain(`step=${script.length - 3}`);
  await page.goto(url);
  await waitTree(page, l.pixel, '"max_depth":2');
  await expect(page.getByTestId("stepper")).toHaveAttribute("data-step", String(script.length - 3));
  expect(await stepperState(page)).toEqual(here);
  // Escape stops stepping: the whole tree shows again
  await page.locator("body").click({ position: { x: 5, y: 5 } });
  await page.keyboard.press("Escape");
  await expect(page.getByTestId("stepper")).toHaveAttribute("data-step", "");
  expect(page.url()).not.toContain("step=");
  await waitRendered(page);
});

// ---------------------------------------------------------------------------------------------- editor
test("editor: a bad edit shows its line and keeps the last good render; reload keeps the edit; reset restores", async ({
  page,
}) => {
  await page.goto("./?lesson=ray-casting");
  await waitRendered(page);
  const canvas = page.getByTestId("image");
  const snapshot = () => canvas.evaluate((c: HTMLCanvasElement) => c.toDataURL("image/png"));
  const original = await snapshot();
  await openSceneEditor(page);
  const lessonText = await sceneText(page);
  const lines = lessonText.split("\n");
  const bgLine = lines.findIndex((s) => s.includes('"background"'));
  expect(bgLine).toBeGreaterThanOrEqual(0);

  // a syntax error: remove the comma at the end of the background line
  const broken = lines.map((s, i) => (i === bgLine ? s.replace(/,\s*$/, "") : s)).join("\n");
  await setSceneText(page, broken);
  const errors = page.getByTestId("scene-errors");
  await expect(errors).toHaveAttribute("data-state", "error");
  await expect(errors).toContainText(/line \d+/);
  await expect(page.getByTestId("error-line").first()).toBeVisible();
  const errLine = Number(await page.getByTestId("error-line").first().getAttribute("data-line"));
  expect(Math.abs(errLine - (bgLine + 1))).toBeLessThanOrEqual(1);
  await expect(page.getByTestId("editor-status")).toHaveAttribute("data-state", "invalid");
  await expect(canvas).toHaveAttribute("data-render-state", "done");
  expect(await snapshot()).toBe(original);

  // reload: the bad text is still in the editor, the last good image still shows
  await page.reload();
  await waitRendered(page);
  await openSceneEditor(page);
  await expect.poll(() => sceneText(page)).toBe(broken);
  await expect(errors).toHaveAttribute("data-state", "error");
  expect(await snapshot()).toBe(original);

  // a valid edit (another background colour) renders after a pause and survives a reload
  const scene = JSON.parse(lessonText) as { background: number[] };
  scene.background = [0.9, 0.2, 0.1];
  const edited = JSON.stringify(scene, null, 2);
  await setSceneText(page, edited);
  await expect(page.getByTestId("editor-status")).toHaveAttribute("data-state", "valid");
  await expect(errors).not.toHaveAttribute("data-state", "error");
  await expect(page.getByTestId("lesson-title")).toContainText("edited scene");
  await waitRendered(page);
  await expect.poll(snapshot).not.toBe(original);
  await page.reload();
  await waitRendered(page);
  await openSceneEditor(page);
  await expect.poll(() => sceneText(page)).toBe(edited);
  expect(await snapshot()).not.toBe(original);

  // an OBJ mesh import (a square, fan-triangulated, negative indices) adds a mesh object
  const fileInput = page.getByTestId("obj-file");
  await fileInput.setInputFiles({
    name: "quad.obj",
    mimeType: "text/plain",
    buffer: Buffer.from(
      "v -0.5 -0.5 1.5\nv 0.5 -0.5 1.5\nv 0.5 0.5 1.5\nv -0.5 0.5 1.5\nvt 0 0\nf -4/1 -3/1 -2/1 -1/1\n",
    ),
  });
  await expect.poll(() => sceneText(page)).toMatch(/"type": "mesh"/);
  expect(await sceneText(page)).toMatch(/"triangles": \[\s*\[0, 1, 2\],\s*\[0, 2, 3\]\s*\]/);
  await expect(page.getByTestId("editor-status")).toHaveAttribute("data-state", "valid");
  await waitRendered(page);
  // a malformed OBJ is reported with its line, the scene is unchanged
  const before = await sceneText(page);
  await fileInput.setInputFiles({
    name: "bad.obj",
    mimeType: "text/plain",
    buffer: Buffer.from("v 0 0 0\nf 1 2 3\n"),
  });
  await expect(page.getByTestId("editor-errors")).toContainText("OBJ line 2");
  expect(await sceneText(page)).toBe(before);

  // reset: the lesson's scene again, and the edit is forgotten
  await page.getByRole("button", { name: "Reset to the lesson's scene" }).click();
  await expect.poll(() => sceneText(page)).toBe(lessonText);
  await waitRendered(page);
  await expect.poll(snapshot).toBe(original);
  await expect(errors).not.toHaveAttribute("data-state", "error");
  await page.reload();
  await waitRendered(page);
  await expect.poll(() => sceneText(page)).toBe(lessonText);
});

// ---------------------------------------------------------------------------------------------- embed
function serveOuter(html: string): Promise<{ server: Server; url: string }> {
  return new Promise((resolve) => {
    const server = createServer((_req, res) => {
      res.writeHead(200, { "content-type": "text/html; charset=utf-8" });
      res.end(html);
    });
    // "localhost" on another port: another origin than the app's 127.0.0.1
    server.listen(0, "127.0.0.1", () => {
      const a = server.address();
      const port = typeof a === "object" && a ? a.port : 0;
      resolve({ server, url: `http://localhost:${port}/slides.html` });
    });
  });
}

test("embed mode works in an iframe of another origin, from the copied embed code", async ({
  page,
  baseURL,
}) => {
  const l = lessonJson("transmission");
  await page.goto(`./?lesson=transmission&pixel=${l.pixel.join(",")}`);
  await waitTree(page, l.pixel);
  await page.locator("body").click({ position: { x: 5, y: 5 } });
  for (let i = 0; i < 4; i++) await page.keyboard.press("n");
  const code = await copyEmbedCode(page);
  expect(code).toMatch(/^<iframe src="[^"]*embed\.html\?lesson=transmission&amp;pixel=240,175&amp;step=3"/);
  await waitRendered(page);

  const { server, url } = await serveOuter(
    `<!doctype html><html><body style="margin:0;background:#222"><h1 style="color:#fff">A slide</h1>${code}</body></html>`,
  );
  try {
    await page.goto(url);
    const appOrigin = new URL(baseURL ?? "").origin;
    expect(new URL(url).origin).not.toBe(appOrigin);
    const frame = page.frameLocator("iframe");
    await expect(frame.getByTestId("image")).toHaveAttribute("data-render-state", "done", {
      timeout: 60_000,
    });
    await expect(frame.locator("#image-stack")).toHaveAttribute("data-tree-state", "ready");
    const stepper = frame.getByTestId("stepper");
    await expect(stepper).toHaveAttribute("data-step", "3");
    await frame.getByTestId("step-next").click();
    await expect(stepper).toHaveAttribute("data-step", "4");
    await frame.getByTestId("step-back").click();
    await expect(stepper).toHaveAttribute("data-step", "3");
    // only the image, overlay and the minimal stepper; sized to the iframe
    const f = page.frames().find((x) => x.url().includes("embed.html"));
    if (!f) throw new Error("no embed frame");
    expect(new URL(f.url()).origin).toBe(appOrigin);
    const facts = await f.evaluate(() => ({
      isolated: self.crossOriginIsolated,
      w: document.documentElement.clientWidth,
      h: document.documentElement.clientHeight,
      canvas: document.getElementById("image")?.getBoundingClientRect().toJSON() as DOMRect,
      panels: document.querySelectorAll(".panel, #ray-tree, .controls").length,
    }));
    expect(facts.isolated).toBe(false);
    expect(facts.panels).toBe(0);
    expect(facts.canvas.width).toBeLessThanOrEqual(facts.w + 0.5);
    expect(facts.canvas.bottom).toBeLessThanOrEqual(facts.h + 0.5);
    expect(facts.canvas.width).toBeGreaterThan(facts.w * 0.6);
    await page.screenshot({ path: "test-results/embed-cross-origin.png" });
  } finally {
    server.close();
  }
});

// ---------------------------------------------------------------------------------------------- presenter, export
test("presenter mode: toggle and presenter=1, one key advances the stepper", async ({ page }) => {
  const l = lessonJson("reflection");
  await page.goto("./?lesson=reflection&presenter=1");
  await waitTree(page, l.pixel);
  await expect(page.locator("body")).toHaveClass(/presenter/);
  await expect(page.getByTestId("presenter-toggle")).toHaveAttribute("aria-pressed", "true");
  await page.locator("body").click({ position: { x: 5, y: 5 } });
  await page.keyboard.press("PageDown");
  await expect(page.getByTestId("stepper")).toHaveAttribute("data-step", "0");
  await page.keyboard.press("Space");
  await expect(page.getByTestId("stepper")).toHaveAttribute("data-step", "1");
  await page.keyboard.press("PageUp");
  await expect(page.getByTestId("stepper")).toHaveAttribute("data-step", "0");
  // the render is dimmed while a tree is shown (CSS only: the canvas pixels are untouched)
  expect(await page.locator("#image").evaluate((c) => getComputedStyle(c).filter)).toContain("brightness");
  await waitRendered(page);
  await page.screenshot({ path: "test-results/presenter.png" });
  // the buttons' titles name presenter mode's keys (B blacks the screen out there, Esc keeps the step)
  await expect(page.getByTestId("step-back")).toHaveAttribute("title", "step back (comma, Page Up or ←)");
  await expect(page.getByTestId("step-stop")).toHaveAttribute("title", /no key in presenter mode/);
  await page.getByTestId("presenter-toggle").click();
  await expect(page.locator("body")).not.toHaveClass(/presenter/);
  expect(page.url()).not.toContain("presenter=");
  await expect(page.getByTestId("step-back")).toHaveAttribute("title", "step back (B)");
  await expect(page.getByTestId("step-stop")).toHaveAttribute(
    "title",
    "stop stepping (show the whole tree) (Escape)",
  );
});

test("presenter mode: a clicker steps whatever was clicked last; B blacks out; Esc keeps the step", async ({
  page,
}) => {
  const l = lessonJson("reflection");
  await page.goto("./?lesson=reflection&presenter=1");
  await waitTree(page, l.pixel);
  const stepper = page.getByTestId("stepper");
  const tree = page.getByTestId("ray-tree");
  await page.keyboard.press("PageDown");
  await expect(stepper).toHaveAttribute("data-step", "0");
  // A clicked stepper button: the arrows still step, and Space steps rather than pressing it.
  await page.getByTestId("step-next").click();
  await expect(stepper).toHaveAttribute("data-step", "1");
  await page.keyboard.press("ArrowRight");
  await expect(stepper).toHaveAttribute("data-step", "2");
  await page.keyboard.press("Space");
  await expect(stepper).toHaveAttribute("data-step", "3");
  // The clicked presenter toggle: Space steps, presenter mode stays on.
  await page.getByTestId("presenter-panels").click();
  await page.getByTestId("presenter-panels").click();
  await page.keyboard.press("Space");
  await expect(stepper).toHaveAttribute("data-step", "4");
  await expect(page.locator("body")).toHaveClass(/presenter/);
  // Focus as a click gives it (a pointer down, then the focus), without a click's own action.
  const clickFocus = (selector: string) =>
    page.evaluate((sel) => {
      (document.activeElement as HTMLElement | null)?.blur();
      document.dispatchEvent(new PointerEvent("pointerdown"));
      document.querySelector<HTMLElement>(sel)?.focus();
    }, selector);
  // The clicked lesson list: Page Down steps, the lesson stays.
  await clickFocus("#lesson-select");
  await page.keyboard.press("PageDown");
  await expect(stepper).toHaveAttribute("data-step", "5");
  await page.keyboard.press("ArrowDown");
  await expect(stepper).toHaveAttribute("data-step", "6");
  expect(new URL(page.url()).searchParams.get("lesson")).toBe("reflection");
  await expect(page.getByTestId("lesson-title")).toContainText(l.title);
  // A clicked image: the arrows step, the pixel stays.
  const pixel = await tree.getAttribute("data-pixel");
  await clickFocus("#image-stack");
  await page.keyboard.press("ArrowLeft");
  await expect(stepper).toHaveAttribute("data-step", "5");
  expect(await tree.getAttribute("data-pixel")).toBe(pixel);
  // B (a clicker's blank button) blacks the screen out; the next key only brings it back.
  await page.keyboard.press("b");
  await expect(page.getByTestId("presenter-blank")).toBeVisible();
  await page.keyboard.press("PageDown");
  await expect(page.getByTestId("presenter-blank")).toHaveCount(0);
  await expect(stepper).toHaveAttribute("data-step", "5");
  await page.keyboard.press(".");
  await expect(page.getByTestId("presenter-blank")).toBeVisible();
  await page.mouse.click(5, 5);
  await expect(page.getByTestId("presenter-blank")).toHaveCount(0);
  // Esc (a clicker's start/stop) keeps the step.
  await page.keyboard.press("Escape");
  await expect(stepper).toHaveAttribute("data-step", "5");
  // Copy embed code: its box floats over the one screen, the clicker still steps, Esc closes it.
  const layoutBottom = async () =>
    page.locator("main.layout").evaluate((m) => m.getBoundingClientRect().bottom);
  const bottom = await layoutBottom();
  await copyEmbedCode(page);
  await expect(page.getByTestId("embed-code")).toBeFocused();
  expect(await layoutBottom()).toBeCloseTo(bottom, 0);
  await page.keyboard.press("PageDown");
  await expect(stepper).toHaveAttribute("data-step", "6");
  // Esc on the box's Close button closes the box, and only that (the stepper's Esc stops stepping)
  await page.getByTestId("embed-close").focus();
  await page.keyboard.press("Escape");
  await expect(page.getByTestId("embed-box")).toBeHidden();
  await expect(page.getByTestId("copy-embed")).toBeFocused();
  await expect(stepper).toHaveAttribute("data-step", "6");
  // Reached with the keyboard, the image keeps its arrows: they move the pixel.
  await page.evaluate(() => (document.activeElement as HTMLElement | null)?.blur());
  await page.keyboard.press("Shift");
  await page.locator("#image-stack").focus();
  await page.keyboard.press("ArrowRight");
  await expect(tree).not.toHaveAttribute("data-pixel", pixel ?? "");
  // Then clicked (it has the focus already, so no focus event says so): the arrows step again.
  const box = await page.locator("#image").boundingBox();
  if (!box) throw new Error("no image");
  const moved = await tree.getAttribute("data-pixel");
  await page.mouse.click(box.x + box.width / 2, box.y + box.height / 2);
  await expect(tree).not.toHaveAttribute("data-pixel", moved ?? "");
  await expect(tree).toHaveAttribute("data-tree-state", "ready");
  const clicked = await tree.getAttribute("data-pixel");
  const step = (await stepper.getAttribute("data-step")) ?? "";
  await page.keyboard.press("ArrowRight");
  await expect(stepper).not.toHaveAttribute("data-step", step);
  expect(await tree.getAttribute("data-pixel")).toBe(clicked);
});

test("presenter keys leave what is not theirs: letters on the lesson list; T where there is no drawer", async ({
  page,
}) => {
  await page.goto("./?lesson=reflection&presenter=1");
  await waitTree(page, lessonJson("reflection").pixel);
  // a focused list box takes letters (they pick its options): T does not open the drawer there
  await page.locator("#lesson-select").focus();
  await page.keyboard.press("t");
  await expect(page.locator("body")).not.toHaveClass(/presenter-panels/);
  await page.keyboard.press("b");
  await expect(page.getByTestId("presenter-blank")).toHaveCount(0);
  // below 1000 px there is no drawer: T does nothing, and the stepper's column stays usable
  await page.goto("./?lesson=reflection&presenter=1");
  await waitTree(page, lessonJson("reflection").pixel);
  await page.setViewportSize({ width: 900, height: 700 });
  await page.keyboard.press("t");
  await expect(page.locator("body")).not.toHaveClass(/presenter-panels/);
  expect(await page.locator("#stepper-panel").evaluate((e) => (e as HTMLElement).inert)).toBe(false);
  // and a window narrowed with the drawer open gives the column back
  await page.setViewportSize({ width: 1280, height: 720 });
  await page.keyboard.press("t");
  await expect(page.locator("body")).toHaveClass(/presenter-panels/);
  expect(await page.locator("#stepper-panel").evaluate((e) => (e as HTMLElement).inert)).toBe(true);
  await page.setViewportSize({ width: 900, height: 700 });
  await expect
    .poll(() => page.locator("#stepper-panel").evaluate((e) => (e as HTMLElement).inert))
    .toBe(false);
  await page.getByTestId("step-next").click();
  await expect(page.getByTestId("stepper")).toHaveAttribute("data-step", "0");
});

test("presenter mode stays on, in the URL too, when the lesson changes", async ({ page }) => {
  await page.goto("./?lesson=reflection&presenter=1");
  await waitTree(page, lessonJson("reflection").pixel);
  await page.getByTestId("lesson-next").click();
  const next = index.order[index.order.indexOf("reflection") + 1] ?? "";
  await waitTree(page, lessonJson(next).pixel);
  await expect(page.locator("body")).toHaveClass(/presenter/);
  expect(new URL(page.url()).searchParams.get("presenter")).toBe("1");
  await page.reload();
  await waitTree(page, lessonJson(next).pixel);
  await expect(page.locator("body")).toHaveClass(/presenter/);
});

test("embed: a link's ignored parameters are named, and a clicker's arrows step", async ({ page }) => {
  await page.goto("./embed.html?lesson=reflection&pixel=abc&max_depth=-1&step=0");
  await waitRendered(page);
  const errors = page.getByTestId("scene-errors");
  await expect(errors).toContainText("Ignored in the link:");
  await expect(errors).toContainText("pixel=abc");
  await expect(errors).toContainText("max_depth=-1");
  // the message is not under the "Open in Ray Tree Lab" link
  const e = await errors.boundingBox();
  const link = await page.locator("#open-full").boundingBox();
  if (!e || !link) throw new Error("no box");
  expect(e.y).toBeGreaterThanOrEqual(link.y + link.height - 1);
  await page.goto("./embed.html?lesson=reflection&pixel=9999,9999");
  await waitRendered(page);
  await expect(errors).toContainText(
    `pixel=9999,9999: outside the 400×300 image; showing the lesson's pixel ${lessonJson("reflection").pixel.join(",")}`,
  );
  // the link in the address bar (and the "Open in Ray Tree Lab" link) no longer carries it
  expect(page.url()).not.toContain("9999");
  // the lesson's own pixel, stepped with the arrow keys
  await page.goto("./embed.html?lesson=reflection&step=0");
  await waitRendered(page);
  const stepper = page.getByTestId("stepper");
  await expect(stepper).toHaveAttribute("data-step", "0");
  await expect(errors).toBeHidden();
  await page.keyboard.press("ArrowRight");
  await expect(stepper).toHaveAttribute("data-step", "1");
  await page.keyboard.press("ArrowDown");
  await expect(stepper).toHaveAttribute("data-step", "2");
  await page.keyboard.press("ArrowLeft");
  await expect(stepper).toHaveAttribute("data-step", "1");
  // with a modifier the arrows are the browser's (Alt+← is back): not a step
  await page.keyboard.press("Control+ArrowRight");
  await expect(stepper).toHaveAttribute("data-step", "1");
  // a link's #scene= with a smaller camera than the lesson's pixel: the lesson's pixel is named, not
  // blamed on a pixel= the link does not have
  const scene = JSON.parse(readFileSync(join(repo, "lessons", "reflection", "scene.json"), "utf8"));
  scene.camera.width = 160;
  scene.camera.height = 120;
  const hash = deflateRawSync(Buffer.from(JSON.stringify(scene))).toString("base64url");
  await page.goto(`./embed.html?lesson=reflection#scene=${hash}`);
  await waitRendered(page);
  await expect(errors).toContainText(
    `the lesson's pixel ${lessonJson("reflection").pixel.join(",")}: outside the link's scene's 160×120 image`,
  );
  await expect(errors).not.toContainText("pixel=");
});

test("export PNG: the image with its overlay", async ({ page }) => {
  const l = lessonJson("transmission");
  await page.goto("./?lesson=transmission");
  await waitRendered(page);
  await waitTree(page, l.pixel);
  const [download] = await Promise.all([
    page.waitForEvent("download"),
    page.getByTestId("export-png").click(),
  ]);
  expect(download.suggestedFilename()).toBe(`raytree_transmission_px${l.pixel[0]}-${l.pixel[1]}.png`);
  const path = await download.path();
  const png = PNG.sync.read(readFileSync(path));
  const overlaySize = await page.locator("#overlay").evaluate((c: HTMLCanvasElement) => [c.width, c.height]);
  expect(png.width).toBe(overlaySize[0]);
  // the overlay's colours are in it: the transmitted rays' magenta (#e879f9)
  let magenta = 0;
  for (let i = 0; i < png.width * png.height; i++) {
    const r = png.data[i * 4] ?? 0;
    const g = png.data[i * 4 + 1] ?? 0;
    const b = png.data[i * 4 + 2] ?? 0;
    if (Math.abs(r - 0xe8) < 12 && Math.abs(g - 0x79) < 12 && Math.abs(b - 0xf9) < 12) magenta++;
  }
  expect(magenta).toBeGreaterThan(20);
});

// ---------------------------------------------------------------------------------------------- what a student reads
type TreeNodeJson = {
  direction: number[] | null;
  hit: { normal: number[]; entering: boolean } | null;
  children: TreeNodeJson[];
};

test("stepper: the normal step shows the sign of d·N_front, which decides entering, then the flip of N", async ({
  page,
}) => {
  const l = lessonJson("classroom");
  await page.goto("./?lesson=classroom");
  await waitTree(page, l.pixel);
  const tree = (await page.evaluate(() =>
    (window as unknown as Lab).rayTreeLab.tree(),
  )) as unknown as TreeNodeJson;
  const node = (id: string) =>
    id
      .split(".")
      .slice(1)
      .reduce((n, i) => n.children[Number(i)] as TreeNodeJson, tree);
  const script = await page.evaluate(() => (window as unknown as Lab).rayTreeLab.stepper().steps);
  const normals = script.map((s, i) => ({ ...s, i })).filter((s) => s.kind === "normal");
  const entering = normals.find((s) => node(s.nodeId).hit?.entering === true);
  const leaving = normals.find((s) => node(s.nodeId).hit?.entering === false);
  if (!entering || !leaving) throw new Error("the classroom pixel has no entering and leaving hit");
  for (const s of [entering, leaving]) {
    await page.evaluate((k) => {
      document.querySelector<HTMLButtonElement>("[data-testid=step-restart]")?.click();
      for (let i = 0; i < k; i++)
        document.querySelector<HTMLButtonElement>("[data-testid=step-next]")?.click();
    }, s.i);
    await expect(page.getByTestId("stepper")).toHaveAttribute("data-kind", "normal");
    const n = node(s.nodeId);
    const d = n.direction ?? [];
    const N = n.hit?.normal ?? [];
    const dN = d.reduce((a, x, k) => a + x * (N[k] ?? 0), 0);
    const front = n.hit?.entering ? dN : -dN;
    const text = page.getByTestId("step-text");
    // the test that decides, with its sign, then what it means for N
    if (n.hit?.entering) {
      expect(front).toBeLessThan(0);
      await expect(text).toContainText(/d·N_front = -\d\.\d+ < 0/);
      await expect(text).toContainText("N = N_front");
    } else {
      expect(front).toBeGreaterThan(0);
      await expect(text).toContainText(/d·N_front = \d\.\d+ > 0/);
      await expect(text).toContainText("flipped to −N_front");
    }
    const formula = page.getByTestId("step-formula");
    await expect(formula.locator(".katex").first()).toBeVisible();
    await expect(formula).toContainText("front");
    expect(await formula.getAttribute("data-tex")).toContain(
      n.hit?.entering ? "\\text{entering} = \\text{true}" : "\\mathbf N = -\\mathbf N_{front}",
    );
  }
  await waitRendered(page);
});

test("the tree header counts the rays cast apart from the nodes of rays not cast", async ({ page }) => {
  const l = lessonJson("classroom");
  await page.goto("./?lesson=classroom");
  await waitTree(page, l.pixel);
  const nodes = await treeNodes(page);
  const notCast = nodes.filter((n) => n.pruned !== null).length;
  expect(notCast).toBeGreaterThan(0);
  await expect(page.locator("#tree-status")).toContainText(
    `${nodes.length - notCast} rays cast + ${notCast} not cast`,
  );
  // the matte ball of the optimizations lesson: three rays cast, nothing else
  await page.goto("./?lesson=optimizations");
  await waitTree(page, lessonJson("optimizations").pixel);
  await expect(page.locator("#tree-status")).toContainText("· 3 rays cast ·");
  // and the render's rays by kind are on the page, as the lesson's table has them
  await waitRendered(page);
  await expect(page.getByTestId("render-kinds")).toHaveText(
    "Rays by kind: primary 120,000 · reflected 29,545 · transmitted 30,203 · shadow 244,373",
  );
});

test("in-and-out: its broken scene opens from the page, with the core's warnings, and the good one comes back", async ({
  page,
}) => {
  const l = lessonJson("in-and-out");
  await page.goto("./?lesson=in-and-out");
  await waitRendered(page);
  await waitTree(page, l.pixel);
  const scenes = page.getByTestId("lesson-scenes");
  await expect(scenes).toBeVisible();
  const broken = scenes.locator('[data-testid=lesson-scene][data-file="scene-broken.json"]');
  await expect(broken).toHaveText("Open scene-broken.json");
  await broken.click();
  await expect(page.getByTestId("lesson-title")).toContainText("scene-broken.json");
  await expect(broken).toHaveAttribute("aria-pressed", "true");
  await waitRendered(page);
  await expect
    .poll(() => sceneText(page))
    .toBe(readFileSync(join(repo, "lessons", "in-and-out", "scene-broken.json"), "utf8"));
  const warnings = page.getByTestId("lesson-scene-warnings");
  await expect(warnings).toContainText("inconsistent winding");
  await expect(warnings).toContainText("open mesh");
  // the workers have the broken scene loaded (its objects, not the lesson's)
  const info = await page.evaluate(
    () =>
      (window as unknown as { rayTreeLab: { sceneInfo(): { objects: unknown[] } } }).rayTreeLab.sceneInfo()
        .objects.length,
  );
  expect(info).toBe(
    (
      JSON.parse(readFileSync(join(repo, "lessons", "in-and-out", "scene-broken.json"), "utf8")) as {
        objects: unknown[];
      }
    ).objects.length,
  );
  // back to the lesson's own scene
  await scenes.locator('[data-testid=lesson-scene][data-file="scene.json"]').click();
  await expect(page.getByTestId("lesson-title")).toHaveText(l.title);
  await waitRendered(page);
  await expect
    .poll(() => sceneText(page))
    .toBe(readFileSync(join(repo, "lessons", "in-and-out", "scene.json"), "utf8"));
});

test("the rays drawn over the image and the inspection view hide and show again with H", async ({ page }) => {
  const l = lessonJson("total-internal-reflection");
  await page.goto("./?lesson=total-internal-reflection");
  await waitRendered(page);
  await waitTree(page, l.pixel);
  const overlay = page.locator("#overlay");
  const inspectOverlay = page.locator("#inspect-overlay");
  const toggle = page.getByTestId("overlay-toggle");
  const visibility = () => overlay.evaluate((c) => getComputedStyle(c).visibility);
  // the overlay has the tree drawn on it
  const painted = () =>
    overlay.evaluate((c: HTMLCanvasElement) => {
      const d = c.getContext("2d")?.getImageData(0, 0, c.width, c.height).data ?? new Uint8ClampedArray();
      let n = 0;
      for (let i = 3; i < d.length; i += 4) if ((d[i] ?? 0) > 0) n++;
      return n;
    });
  expect(await painted()).toBeGreaterThan(50);
  expect(await visibility()).toBe("visible");
  await page.locator("body").click({ position: { x: 5, y: 5 } });
  await page.keyboard.press("h");
  expect(await visibility()).toBe("hidden");
  expect(await inspectOverlay.evaluate((c) => getComputedStyle(c).visibility)).toBe("hidden");
  await expect(toggle).toHaveAttribute("aria-pressed", "true");
  await expect(toggle).toHaveText("Show rays");
  // the tree and the selected pixel stay
  await expect(page.getByTestId("ray-tree")).toHaveAttribute("data-pixel", l.pixel.join(","));
  await page.keyboard.press("H");
  expect(await visibility()).toBe("visible");
  expect(await inspectOverlay.evaluate((c) => getComputedStyle(c).visibility)).toBe("visible");
  await expect(toggle).toHaveAttribute("aria-pressed", "false");
  // the button does the same
  await toggle.click();
  expect(await visibility()).toBe("hidden");
  await toggle.click();
  expect(await visibility()).toBe("visible");
});

// ---------------------------------------------------------------------------------------------- candidates
test("ray-casting: the selected ray lists the crossings the closest-hit search rejected, with their t", async ({
  page,
}) => {
  const l = lessonJson("ray-casting");
  await page.goto("./?lesson=ray-casting");
  await waitRendered(page);
  await waitTree(page, l.pixel);
  // The lesson's pixel is selected: its primary ray hits red sphere #1 first.
  const details = page.locator("#node-details");
  await expect(details).toContainText("red sphere #1");
  const labels = await details.locator("dt code").allTextContents();
  expect(labels).toContain("candidates");
  const dd = details.locator("dt:has(code:text-is('candidates')) + dd");
  // The core's candidates (the same ray, its t values): leaving red #1, then blue #0 in and out.
  await expect(dd).toContainText(/t = 7\.21\d?: blue sphere #0, entering — farther/);
  await expect(dd).toContainText(/t = 8\.71\d?: blue sphere #0, leaving — farther/);
  await expect(dd).toContainText(/t = 5\.34\d?: red sphere #1, leaving — farther/);
  // And what the page shows is what the tree JSON holds: no maths in the UI.
  const tree = await page.evaluate(() => (window as unknown as Lab).rayTreeLab.tree());
  const ts = (tree?.candidates ?? []).map((c) => c.t.toPrecision(4));
  expect(ts).toEqual(expect.arrayContaining(["7.215", "8.716"]));
});
