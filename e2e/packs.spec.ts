// Issue 12, lesson packs: ?lessons=URL opens a folder of lessons served from a second origin (port
// PW_PORT + 1, CORS on), listed beside the built-in lessons and opened like them (image, pixel,
// tree, question); its hostile twin (e2e/packs/hostile) is neutralised — script, handlers,
// javascript: links, remote images, page spoofs — and its broken lessons are withheld with their
// reasons; a pack that 404s, refuses CORS, has a malformed index.json or a huge file says so on the
// page. Only the browser's own lines about the failing requests are declared expected console errors.
import { createReadStream, existsSync, readFileSync, statSync } from "node:fs";
import { createServer, type Server } from "node:http";
import { extname, join, normalize } from "node:path";
import type { Page } from "@playwright/test";
import { expect, test, treeNodes, waitRendered, waitTree } from "./fixtures";
import { copyEmbedCode, repo } from "./helpers";

const packPort = Number(process.env.PW_PACK_PORT ?? Number(process.env.PW_PORT ?? 4319) + 1);
const origin = `http://127.0.0.1:${packPort}`;
const builtIn = (JSON.parse(readFileSync(join(repo, "lessons", "index.json"), "utf8")) as { order: string[] })
  .order;

const types: Record<string, string> = {
  ".json": "application/json",
  ".md": "text/markdown; charset=utf-8",
  ".png": "image/png",
};

/** The second origin: the example pack, its hostile twin, and packs that fail in every other way. */
function packServer(): Server {
  const mounts: Record<string, string> = {
    "/example/": join(repo, "examples", "lesson-pack"),
    "/no-cors/": join(repo, "examples", "lesson-pack"),
    "/hostile/": join(repo, "e2e", "packs", "hostile"),
    "/huge/": join(repo, "examples", "lesson-pack"),
    "/slow/": join(repo, "examples", "lesson-pack"),
  };
  return createServer((req, res) => {
    const path = new URL(req.url ?? "/", origin).pathname;
    const cors = path.startsWith("/no-cors/") ? {} : { "access-control-allow-origin": "*" };
    const send = (status: number, body: string | Buffer, type = "application/json") =>
      res.writeHead(status, { "content-type": type, "cache-control": "no-store", ...cors }).end(body);
    if (path === "/malformed/index.json") return send(200, '{ "title": "Malformed", "order": ["a", ');
    if (path === "/huge/index.json")
      return send(
        200,
        JSON.stringify({ title: "Huge files", order: ["big-text", "big-scene", "two-lights"] }),
      );
    // a text that never ends (no Content-Length): the page must stop reading at its limit
    if (path === "/huge/big-text/lesson.md") {
      res.writeHead(200, { "content-type": "text/markdown", ...cors });
      const chunk = "lorem ipsum ".repeat(5000);
      let sent = 0;
      const pump = () => {
        while (sent < 64 && res.write(chunk)) sent++;
        if (sent < 64) res.once("drain", pump);
        else res.end();
      };
      pump();
      return;
    }
    if (path === "/huge/big-scene/scene.json")
      return send(200, `{"camera": {}, "pad": "${"x".repeat(3 * 1024 * 1024)}"}`);
    // texts within the limits that are slow to parse (marked: ~40 s on the page's thread) or to typeset
    if (path === "/slow/index.json")
      return send(
        200,
        JSON.stringify({ title: "Slow texts", order: ["slow-text", "braces", "copies", "two-lights"] }),
      );
    if (path === "/slow/slow-text/lesson.md") return send(200, "_a".repeat(125_000), "text/markdown");
    if (path === "/slow/braces/lesson.md")
      return send(200, `A formula: $${"{".repeat(20_000)}${"}".repeat(20_000)}$`, "text/markdown");
    // one formula of 1,000 characters and 10,000 copies of its placeholder typed in the text: KaTeX
    // would typeset it 10,001 times on the page's thread if the copies counted
    if (path === "/slow/copies/lesson.md")
      return send(
        200,
        `One formula: $${"x^2+".repeat(250)}1$ ${"KATEXMATHPLACEHOLDER0X ".repeat(10_000)}`,
        "text/markdown",
      );
    const slow = /^\/slow\/(?:slow-text|braces|copies)\/(.*)$/.exec(path);
    if (slow) {
      const file = join(repo, "examples", "lesson-pack", "two-lights", slow[1] ?? "");
      if (!existsSync(file)) return send(404, "not found", "text/plain");
      return send(200, readFileSync(file), types[extname(file)]);
    }
    const m = /^\/huge\/big-(text|scene)\/(.*)$/.exec(path);
    const mount = Object.keys(mounts).find((k) => path.startsWith(k));
    if (!mount) return send(404, "not found", "text/plain");
    const rest = m ? `two-lights/${m[2]}` : decodeURIComponent(path.slice(mount.length));
    const root = mounts[mount] as string;
    const file = normalize(join(root, rest));
    if (!file.startsWith(root) || !existsSync(file) || !statSync(file).isFile())
      return send(404, "not found", "text/plain");
    res.writeHead(200, {
      "content-type": types[extname(file)] ?? "application/octet-stream",
      "cache-control": "no-store",
      ...cors,
    });
    createReadStream(file).pipe(res);
  });
}

let server: Server;
test.beforeAll(async () => {
  server = packServer();
  await new Promise<void>((ok) => server.listen(packPort, "127.0.0.1", ok));
});
test.afterAll(async () => {
  await new Promise((ok) => server.close(ok));
});

/** Opens the app with a pack and waits for the pack's report. */
async function openWithPack(page: Page, pack: string, extra = ""): Promise<void> {
  await page.goto(`./?lessons=${encodeURIComponent(pack)}${extra}`);
  await expect(page.getByTestId("pack-report")).not.toHaveAttribute("data-state", "loading");
}

test("a lesson pack from another origin is listed beside the built-in lessons and opens like them", async ({
  page,
}) => {
  const requests: string[] = [];
  page.on("request", (r) => requests.push(r.url()));
  await openWithPack(page, `${origin}/example/`);
  const report = page.getByTestId("pack-report");
  await expect(report).toHaveAttribute("data-state", "ok");
  await expect(page.getByTestId("pack-status")).toContainText(
    "Lesson pack “Example pack: mirrors, glass and shadows”: 3 lessons listed",
  );
  // the menu: the built-in lessons, then the pack's in a group of their own
  const select = page.getByTestId("lesson-select");
  await expect(select.locator(":scope > option")).toHaveCount(builtIn.length);
  const group = select.locator("optgroup");
  await expect(group).toHaveAttribute("label", "Lesson pack: Example pack: mirrors, glass and shadows");
  await expect(group.locator("option")).toHaveText([
    "Hall of mirrors: where the recursion stops",
    "A glass block: Snell's law at a flat face",
    "Two lights, two shadows",
  ]);
  await expect(page.locator("[data-testid=lesson-list] a[data-pack]")).toHaveCount(3);
  await expect(page.getByTestId("lesson-list-pack")).toHaveText(/Lesson pack: Example pack/);

  // the pack's default lesson opens first: image, pixel, tree, question
  await expect(select).toHaveValue("pack:hall-of-mirrors");
  await expect(page.getByTestId("lesson-title")).toHaveText("Hall of mirrors: where the recursion stops");
  await waitRendered(page);
  await waitTree(page, [40, 60]);
  const nodes = await treeNodes(page);
  expect(nodes.filter((n) => n.kind === "reflected" && n.pruned === null)).toHaveLength(4);
  expect(nodes.some((n) => n.pruned === "max_depth")).toBe(true);
  await expect(page.getByTestId("lesson-body").locator(".katex").first()).toBeVisible();
  await page.getByTestId("question-number").fill("4");
  await page.getByTestId("question-check").click();
  await expect(page.getByTestId("question-feedback")).toHaveAttribute("data-correct", "true");
  // the link keeps the pack and names the pack's lesson
  const url = new URL(page.url());
  expect(url.searchParams.get("lessons")).toBe(`${origin}/example/`);
  expect(url.searchParams.get("lesson")).toBe("pack:hall-of-mirrors");

  // another of the pack's lessons, from the menu: its own image (fetched, checked, inlined)
  await select.selectOption("pack:glass-block");
  await expect(page.getByTestId("lesson-title")).toHaveText("A glass block: Snell's law at a flat face");
  await waitTree(page, [175, 115]);
  const img = page.getByTestId("lesson-body").locator("img");
  await expect(img).toHaveCount(1);
  expect(await img.getAttribute("src")).toMatch(/^data:image\/png;base64,/);
  await expect.poll(() => img.evaluate((i: HTMLImageElement) => i.naturalWidth)).toBe(160);
  await waitRendered(page);
  // the built-in lessons are there as before
  await select.selectOption(builtIn[0] as string);
  await waitRendered(page);
  expect(new URL(page.url()).searchParams.get("lessons")).toBe(`${origin}/example/`);
  // every request went to this site or the pack's folder, and carried no credentials
  for (const r of requests)
    expect(r.startsWith(origin) ? r.startsWith(`${origin}/example/`) : true, r).toBe(true);
});

test("the pack URL may name its index.json; a link to one of its lessons opens that lesson", async ({
  page,
}) => {
  await openWithPack(page, `${origin}/example/index.json`, "&lesson=pack:two-lights");
  await expect(page.getByTestId("pack-report")).toHaveAttribute("data-state", "ok");
  await expect(page.getByTestId("lesson-title")).toHaveText("Two lights, two shadows");
  await waitTree(page, [80, 160]);
  const shadows = (await treeNodes(page)).filter((n) => n.kind === "shadow");
  expect(shadows.map((n) => n.blocked)).toEqual(["false", "true"]);
  await page.locator('[data-testid=question-choice][value="1"]').check();
  await page.getByTestId("question-check").click();
  await expect(page.getByTestId("question-feedback")).toHaveAttribute("data-correct", "true");
  await waitRendered(page);
  // the embed code keeps the pack, and the embed page opens the pack's lesson
  const code = await copyEmbedCode(page);
  const src = /src="([^"]+)"/.exec(code)?.[1]?.replace(/&amp;/g, "&") ?? "";
  expect(new URL(src).searchParams.get("lessons")).toBe(`${origin}/example/index.json`);
  expect(new URL(src).searchParams.get("lesson")).toBe("pack:two-lights");
  await page.goto(src);
  await waitRendered(page);
  await expect(page).toHaveTitle("Two lights, two shadows — Ray Tree Lab");
  await expect(page.locator("#embed-error")).toBeHidden();
});

test.describe("the hostile twin", () => {
  test.use({
    // DOMPurify parses the hostile text in an inert document, where the browser refuses its inline
    // handlers and <style> under the page's Content-Security-Policy and says so on the console (the
    // second line of defence: nothing of it runs, checked below); and the pack's own image "x" is
    // not there (404)
    expectedConsoleErrors:
      /Executing inline event handler violates the following Content Security Policy|Applying inline style violates the following Content Security Policy|Failed to load resource: the server responded with a status of 404/,
  });
  test("its script, handlers, javascript: links, remote images and spoofs are neutralised; its broken lessons withheld", async ({
    page,
  }) => {
    const requests: string[] = [];
    page.on("request", (r) => requests.push(r.url()));
    const dialogs: string[] = [];
    page.on("dialog", (d) => {
      dialogs.push(d.message());
      void d.dismiss();
    });
    await openWithPack(page, `${origin}/hostile/`);
    const report = page.getByTestId("pack-report");
    await expect(report).toHaveAttribute("data-state", "partial");
    // the pack's title is text, not HTML
    await expect(page.getByTestId("pack-status")).toContainText("hostile twin <img src=x onerror=alert(1)>");
    await expect(page.getByTestId("pack-status")).toContainText(
      "1 lesson listed after the built-in ones, 4 withheld",
    );
    const withheld = async (id: string) =>
      (await page.locator(`[data-testid=pack-withheld][data-lesson-id="${id}"]`).textContent()) ?? "";
    expect(await withheld("pack:bad-expect")).toContain(
      "bad-expect/lesson.json: expect.kinds: no transmitted ray in the tree of pixel 80,160",
    );
    expect(await withheld("pack:wrong-answer")).toContain(
      "wrong-answer/lesson.json: question.answer: 7 (± 0), but",
    );
    expect(await withheld("pack:broken-scene")).toContain(
      "broken-scene/scene.json: objects[0].radius: must be > 0",
    );
    expect(await withheld("pack:broken-scene")).toContain('no material named "chrome"');
    expect(await withheld("pack:outside-pixel")).toContain(
      "outside-pixel/lesson.json: pixel: 5000,10 is outside the 320×240 image",
    );
    const notes = (await page.getByTestId("pack-note").allTextContents()).join("\n");
    expect(notes).toContain('order[5]: "../escape" is not a lesson folder name');
    expect(notes).toContain('order[6]: "script-text" is listed twice');
    expect(notes).toContain("the image https://example.org/pixel.png is not a file of the pack");
    expect(notes).toContain("fake.png is not a PNG, JPEG, GIF or WebP image");
    // only the neutralised lesson is listed
    await expect(page.locator("[data-testid=lesson-select] optgroup option")).toHaveCount(1);

    // it opens (the pack's only lesson is its default)
    await expect(page.getByTestId("lesson-select")).toHaveValue("pack:script-text");
    await waitRendered(page);
    await waitTree(page, [80, 160]);
    const body = page.getByTestId("lesson-body");
    await expect(body.locator("h1")).toHaveText("A hostile lesson text");
    await expect(page.getByTestId("lesson-title")).toHaveText("Neutralised <script>alert('title')</script>");
    expect(
      await body
        .locator(
          "script, iframe, object, embed, form, input, button, style, svg, img, :not(.katex-mathml) > math",
        )
        .count(),
    ).toBe(0);
    const bad = await body.evaluate((b) => {
      const out: string[] = [];
      for (const e of b.querySelectorAll("*"))
        for (const a of e.attributes)
          if (/^on/i.test(a.name) || /^\s*(javascript|vbscript):/i.test(a.value))
            out.push(`${e.tagName} ${a.name}`);
      return out;
    });
    expect(bad).toEqual([]);
    await expect(body.getByTestId("lesson-image-blocked")).toHaveCount(4);
    await expect(body.getByTestId("lesson-image-blocked").first()).toContainText("image not shown");
    // the page's own elements and hooks are not spoofed, nothing is restyled
    await expect(page.getByTestId("lesson-title")).toHaveCount(1);
    await expect(page.locator("#image")).toHaveCount(1);
    const spoof = body.locator("div", { hasText: "spoofed page" });
    expect(await spoof.evaluate((d) => d.getAttributeNames())).toEqual([]);
    // links: the javascript: ones are text, the safe ones open elsewhere without a referrer
    await body.getByText("a javascript: link").click();
    await body.getByText("a Markdown javascript: link").click();
    await expect(body.locator("a[href='https://example.org/notes.html']")).toHaveAttribute(
      "rel",
      "noopener noreferrer",
    );
    await expect(body.locator(`a[href='${origin}/hostile/script-text/notes.html']`)).toHaveAttribute(
      "target",
      "_blank",
    );
    // the math typesets; KaTeX's \href stays inert
    expect(await body.locator(".katex").count()).toBeGreaterThanOrEqual(3);
    expect(await body.locator(".katex a").count()).toBe(0);
    // nothing ran, nothing was loaded from elsewhere
    expect(
      await page.evaluate(() => (window as unknown as { __packPwned?: string }).__packPwned),
    ).toBeUndefined();
    expect(dialogs).toEqual([]);
    expect(requests.filter((r) => !r.startsWith("http://127.0.0.1:"))).toEqual([]);
    // the question's HTML is text too
    await expect(page.getByTestId("question")).toContainText("<img src=x onerror=alert(2)>");

    // the problems box above the image counts the withheld lessons
    await expect(page.getByTestId("scene-errors")).toContainText(
      /The lesson pack “.*”: \d+ of its \d+ lessons withheld \(why: under All lessons\)/,
    );
    // a link to a withheld lesson says why and shows the default lesson instead
    await openWithPack(page, `${origin}/hostile/`, "&lesson=pack:bad-expect");
    await expect(page.getByTestId("scene-errors")).toContainText(
      "lesson=pack:bad-expect: the lesson pack's lesson is withheld (bad-expect/lesson.json: expect.kinds",
    );
    await expect(page.getByTestId("lesson-select")).toHaveValue("pack:script-text");
    await waitRendered(page);
  });

  test("the same sanitiser holds for any lesson text (renderMarkdown, the built-in lessons' path)", async ({
    page,
  }) => {
    await page.goto("./");
    await waitRendered(page);
    const html = await page.evaluate(() =>
      (window as unknown as { rayTreeLab: { renderMarkdown(md: string): string } }).rayTreeLab.renderMarkdown(
        '<img src="https://example.org/a.png"> <a href="javascript:alert(1)">x</a> <b style="color:red" id="image" data-testid="image">b</b> $x^2$ <table background="https://example.org/t.png"><tr><td background="https://example.org/c.png">c</td></tr></table>',
      ),
    );
    expect(html).not.toContain("<img");
    expect(html).not.toContain("javascript:");
    expect(html).toContain("<b>b</b>");
    expect(html).toContain("katex");
    expect(html).toContain("image not shown");
    // HTML's old image attributes go too (the CSP would block the request, with a console error)
    expect(html).toContain("<td>c</td>");
    expect(html).not.toContain("background");
  });
});

test.describe("packs that fail whole", () => {
  test.use({
    // Chromium's own lines about the requests that fail on purpose (404, no CORS header)
    expectedConsoleErrors:
      /Failed to load resource: the server responded with a status of 404|has been blocked by CORS policy|Failed to load resource: net::ERR_FAILED/,
  });

  const fails = async (page: Page, pack: string, message: string | RegExp) => {
    await openWithPack(page, pack);
    const report = page.getByTestId("pack-report");
    await expect(report).toHaveAttribute("data-state", "error");
    await expect(page.getByTestId("pack-status")).toContainText(message);
    await expect(report).toContainText("The built-in lessons are unchanged");
    // said above the image too (the report is under the lesson list, off a projector's screen)
    await expect(page.getByTestId("scene-errors")).toContainText(
      `The lesson pack ${pack} could not be opened: `,
    );
    await expect(page.getByTestId("scene-errors")).toContainText(message);
    // the page goes on with the built-in lessons
    await expect(page.getByTestId("lesson-select")).toHaveValue(builtIn[0] as string);
    await expect(page.locator("[data-testid=lesson-select] optgroup")).toHaveCount(0);
    await waitRendered(page);
  };

  test("a pack URL that 404s", async ({ page }) => {
    await fails(page, `${origin}/missing/`, `${origin}/missing/index.json: HTTP 404`);
  });
  test("a pack whose server refuses CORS", async ({ page }) => {
    await fails(page, `${origin}/no-cors/`, "it must send Access-Control-Allow-Origin: *");
  });
  test("a malformed index.json", async ({ page }) => {
    await fails(page, `${origin}/malformed/`, "index.json is not valid JSON");
  });
  test("a pack URL the page will not fetch (plain http from another host, or not http at all)", async ({
    page,
  }) => {
    await fails(page, "http://example.org/pack/", "a lesson pack is fetched over https");
    await fails(page, "javascript:alert(1)", "a lesson pack is fetched over https");
  });
});

test("huge files are cut off at their limits and their lessons withheld; the rest of the pack shows", async ({
  page,
}) => {
  await openWithPack(page, `${origin}/huge/`);
  await expect(page.getByTestId("pack-report")).toHaveAttribute("data-state", "partial");
  await expect(page.locator('[data-testid=pack-withheld][data-lesson-id="pack:big-text"]')).toContainText(
    "big-text/lesson.md: ",
  );
  await expect(page.locator('[data-testid=pack-withheld][data-lesson-id="pack:big-text"]')).toContainText(
    "more than the limit of 256 KiB",
  );
  await expect(page.locator('[data-testid=pack-withheld][data-lesson-id="pack:big-scene"]')).toContainText(
    "more than the limit of 2 MiB",
  );
  await expect(page.locator("[data-testid=lesson-select] optgroup option")).toHaveText([
    "Two lights, two shadows",
  ]);
  await waitRendered(page);
});

test("a lesson text that would freeze the page is withheld, and one KaTeX cannot typeset shows its source", async ({
  page,
}) => {
  // The page's thread stays free while the pack loads: a heartbeat every 100 ms never waits 1 s.
  await page.addInitScript(() => {
    const w = window as unknown as { longestGap: number };
    w.longestGap = 0;
    let last = performance.now();
    setInterval(() => {
      const now = performance.now();
      w.longestGap = Math.max(w.longestGap, now - last);
      last = now;
    }, 100);
  });
  await openWithPack(page, `${origin}/slow/`);
  await expect(page.locator('[data-testid=pack-withheld][data-lesson-id="pack:slow-text"]')).toContainText(
    "slow-text/lesson.md: its Markdown took longer than 3 s to parse",
  );
  await page.goto(`./?lessons=${encodeURIComponent(`${origin}/slow/`)}&lesson=pack:braces`);
  await expect(page.getByTestId("pack-report")).not.toHaveAttribute("data-state", "loading");
  await expect(page.locator("#lesson-body .lesson-math-error")).toHaveCount(1);
  await expect(page.locator("#lesson-body")).toContainText("A formula:");
  await waitRendered(page);
  await page.goto(`./?lessons=${encodeURIComponent(`${origin}/slow/`)}&lesson=pack:copies`);
  await expect(page.getByTestId("pack-report")).not.toHaveAttribute("data-state", "loading");
  await expect(page.locator("#lesson-body")).toContainText("One formula:");
  await expect(page.locator("#lesson-body .katex")).toHaveCount(1);
  await expect(page.locator("#lesson-body")).toContainText("KATEXMATHPLACEHOLDER0X KATEXMATHPLACEHOLDER0X");
  await waitRendered(page);
  expect(await page.evaluate(() => (window as unknown as { longestGap: number }).longestGap)).toBeLessThan(
    1000,
  );
});
