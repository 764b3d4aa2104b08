// Loading a lesson pack (pack.ts) over a fake network: the example pack from disk, and every way a
// pack can be wrong — each must end in a message naming the file (and field), never a throw.
import { existsSync, readFileSync } from "node:fs";
import { join, resolve } from "node:path";
import { describe, expect, it } from "vitest";
import { markdownParts } from "./markdown";
import { markdownError } from "./markdownOffThread";
import {
  type FetchLike,
  imageSources,
  imageType,
  loadPack,
  PACK_LIMITS,
  packParam,
  packUrls,
  withPackParam,
} from "./pack";
import { checkPackTrees, type PackTracer } from "./packCheck";

const HOST = "https://packs.example/";
const PAGE = "https://lab.example/app/?lessons=x";

/** A fake server: files under `root` at HOST/<mount>/, extra routes by URL. */
function server(root: string, mount: string, routes: Record<string, () => Response> = {}) {
  const seen: string[] = [];
  const f: FetchLike = async (url, init) => {
    seen.push(url);
    expect(init.credentials).toBe("omit");
    const r = routes[url];
    if (r) return r();
    if (!url.startsWith(`${HOST}${mount}`))
      return new Response("not found", { status: 404, statusText: "Not Found" });
    const file = join(root, decodeURIComponent(url.slice(HOST.length + mount.length)));
    if (!existsSync(file)) return new Response("not found", { status: 404, statusText: "Not Found" });
    return new Response(readFileSync(file));
  };
  return { fetch: f, seen };
}
const example = resolve("examples/lesson-pack");
const hostile = resolve("e2e/packs/hostile");

describe("packParam / packUrls", () => {
  it("reads ?lessons= and accepts the folder or its index.json", () => {
    expect(packParam("?lesson=x&lessons=https://a.example/p/")).toBe("https://a.example/p/");
    expect(packParam("?lesson=x")).toBeNull();
    expect(packUrls("https://a.example/p", PAGE)).toEqual({
      index: "https://a.example/p/index.json",
      base: "https://a.example/p/",
    });
    expect(packUrls("https://a.example/p/index.json", PAGE)).toEqual({
      index: "https://a.example/p/index.json",
      base: "https://a.example/p/",
    });
    expect(packUrls("https://a.example/p/course.json", PAGE)).toEqual({
      index: "https://a.example/p/course.json",
      base: "https://a.example/p/",
    });
    // relative to the page; http only from this site or a loopback host
    expect(packUrls("packs/one/", PAGE)).toMatchObject({
      index: "https://lab.example/app/packs/one/index.json",
    });
    expect(packUrls("http://127.0.0.1:4400/", PAGE)).toMatchObject({
      index: "http://127.0.0.1:4400/index.json",
    });
    expect(packUrls("http://example.org/p/", PAGE)).toHaveProperty("error");
    expect(packUrls("javascript:alert(1)", PAGE)).toHaveProperty("error");
    expect(packUrls("data:application/json,{}", PAGE)).toHaveProperty("error");
    expect(packUrls("https://u:p@a.example/p/", PAGE)).toHaveProperty("error");
  });
});

describe("withPackParam", () => {
  it("keeps the pack in a link, readable, and round-trips through packParam", () => {
    const q = withPackParam("?lesson=pack:two-lights&pixel=80,160", "https://a.example/p/?v=2&x=1");
    expect(q).toBe("?lesson=pack:two-lights&pixel=80,160&lessons=https://a.example/p/%3Fv%3D2%26x%3D1");
    expect(packParam(q)).toBe("https://a.example/p/?v=2&x=1");
    expect(new URLSearchParams(q).get("lesson")).toBe("pack:two-lights");
    expect(withPackParam("", null)).toBe("");
  });
});

describe("loadPack", () => {
  it("loads the example pack: every lesson, its scenes, text and own image", async () => {
    const s = server(example, "ex/");
    const p = await loadPack(`${HOST}ex/`, { fetch: s.fetch, pageHref: PAGE });
    expect(p.report.error).toBeNull();
    expect(p.report.withheld).toEqual([]);
    expect(p.report.title).toBe("Example pack: mirrors, glass and shadows");
    expect(p.lessons.map((l) => l.id)).toEqual([
      "pack:hall-of-mirrors",
      "pack:glass-block",
      "pack:two-lights",
    ]);
    expect(p.defaultId).toBe("pack:hall-of-mirrors");
    const glass = p.lessons[1];
    expect(glass?.markdown).toContain("Snell");
    expect(glass?.source?.base).toBe(`${HOST}ex/glass-block/`);
    expect(glass?.source?.images["figure.png"]).toMatch(/^data:image\/png;base64,iVBOR/);
    expect(glass?.pixel).toEqual([175, 115]);
  });

  it("a pack that is not there, or refuses to be read, is one clear error", async () => {
    const s = server(example, "ex/");
    const missing = await loadPack(`${HOST}nothing/`, { fetch: s.fetch, pageHref: PAGE });
    expect(missing.report.error).toMatch(/index\.json could not be read: .*nothing\/index\.json: HTTP 404/);
    expect(missing.lessons).toEqual([]);
    const refused = await loadPack(`${HOST}ex/`, {
      fetch: () => Promise.reject(new TypeError("Failed to fetch")),
      pageHref: PAGE,
    });
    expect(refused.report.error).toMatch(/Access-Control-Allow-Origin/);
  });

  it("a malformed index.json names what is wrong", async () => {
    const idx = (body: string) =>
      loadPack(`${HOST}bad/`, {
        fetch: server(example, "ex/", { [`${HOST}bad/index.json`]: () => new Response(body) }).fetch,
        pageHref: PAGE,
      });
    expect((await idx("{ order: [")).report.error).toMatch(/^index\.json is not valid JSON/);
    expect((await idx("[1, 2]")).report.error).toMatch(/must be an object/);
    expect((await idx('{"title": "x"}')).report.error).toMatch(/"order" is required/);
    expect((await idx('{"order": []}')).report.error).toMatch(/lists no lesson folder/);
    expect((await idx('{"order": ["../etc", 3]}')).report.notes.join("\n")).toMatch(
      /order\[0\].*order\[1\]/s,
    );
  });

  it("limits sizes while the file streams (a lying or absent Content-Length does not help)", async () => {
    let pulled = 0;
    const endless = () =>
      new Response(
        new ReadableStream({
          pull(c) {
            pulled++;
            c.enqueue(new Uint8Array(64 * 1024).fill(0x61));
          },
        }),
      );
    const s = server(example, "ex/", { [`${HOST}ex/two-lights/lesson.md`]: endless });
    const p = await loadPack(`${HOST}ex/`, { fetch: s.fetch, pageHref: PAGE });
    const w = p.report.withheld.find((x) => x.id === "pack:two-lights");
    expect(w?.reasons.join()).toMatch(/two-lights\/lesson\.md: .* more than the limit of 256 KiB/);
    expect(pulled).toBeLessThan(10); // it stopped reading
    expect(p.lessons.map((l) => l.id)).toEqual(["pack:hall-of-mirrors", "pack:glass-block"]);

    const bigIndex = server(example, "ex/", {
      [`${HOST}ex/index.json`]: () => new Response("x".repeat(PACK_LIMITS.indexBytes + 1)),
    });
    expect((await loadPack(`${HOST}ex/`, { fetch: bigIndex.fetch, pageHref: PAGE })).report.error).toMatch(
      /64 KiB/,
    );
  });

  it("limits the lessons of a pack and the bytes of a whole pack", async () => {
    const s = server(example, "ex/");
    const two = await loadPack(`${HOST}ex/`, { fetch: s.fetch, pageHref: PAGE, limits: { lessons: 2 } });
    expect(two.lessons.length).toBe(2);
    expect(two.report.notes.join()).toMatch(/lists 3 lessons; a pack shows at most 2/);
    const small = await loadPack(`${HOST}ex/`, {
      fetch: s.fetch,
      pageHref: PAGE,
      limits: { packBytes: 4000 },
    });
    expect(JSON.stringify(small.report)).toMatch(/larger than .* in all/);
  });

  it("a lesson text that is slow to parse, or has too many formulas, is withheld with why", async () => {
    const s = server(example, "ex/", {
      [`${HOST}ex/two-lights/lesson.md`]: () => new Response("$x$ ".repeat(30)),
    });
    // the page's parser rejects after its deadline (markdownOffThread.ts); here, a stand-in
    const p = await loadPack(`${HOST}ex/`, {
      fetch: s.fetch,
      pageHref: PAGE,
      limits: { formulasPerLesson: 10 },
      markdown: async (md, ms) => {
        if (md.includes("Snell")) throw new Error(`its Markdown took longer than ${ms / 1000} s to parse`);
        return markdownParts(md);
      },
    });
    const reasons = (id: string) => p.report.withheld.find((x) => x.id === id)?.reasons.join() ?? "";
    expect(reasons("pack:glass-block")).toMatch(/glass-block\/lesson\.md: its Markdown took longer than 3 s/);
    expect(reasons("pack:two-lights")).toMatch(/two-lights\/lesson\.md: 30 formulas; at most 10/);
    expect(p.lessons.map((l) => l.id)).toEqual(["pack:hall-of-mirrors"]);
    // what the page shows is what was parsed here
    expect(p.lessons[0]?.source?.parsed?.html).toContain("<p>");
  });

  it("names marked's failures without its plea", () => {
    expect(
      markdownError(
        "Maximum call stack size exceeded\nPlease report this to https://github.com/markedjs/marked.",
      ),
    ).toBe("its Markdown is nested too deeply to render (Maximum call stack size exceeded)");
    expect(markdownError("boom")).toBe("its Markdown could not be parsed: boom");
  });

  it("a file that does not answer in time is reported", async () => {
    const s = server(example, "ex/", {
      [`${HOST}ex/index.json`]: () => new Response(new ReadableStream({ pull: () => new Promise(() => {}) })),
    });
    const p = await loadPack(`${HOST}ex/`, { fetch: s.fetch, pageHref: PAGE, limits: { fileMs: 50 } });
    expect(p.report.error).toMatch(/within 0\.05 s/);
  });

  it("the hostile pack: broken lessons withheld with their file and field; its script text still listed", async () => {
    const s = server(hostile, "h/");
    const p = await loadPack(`${HOST}h/`, { fetch: s.fetch, pageHref: PAGE });
    expect(p.report.error).toBeNull();
    // the tree checks come later (packCheck); these are listed so far
    expect(p.lessons.map((l) => l.id)).toEqual([
      "pack:script-text",
      "pack:bad-expect",
      "pack:wrong-answer",
      "pack:broken-scene",
      "pack:outside-pixel",
    ]);
    const notes = p.report.notes.join("\n");
    expect(notes).toMatch(/order\[5\]: "\.\.\/escape" is not a lesson folder name/);
    expect(notes).toMatch(/order\[6\]: "script-text" is listed twice/);
    expect(notes).toMatch(/index\.json: extra: unknown field/);
    expect(notes).toMatch(/fake\.png is not a PNG/);
    expect(notes).toMatch(/https:\/\/example\.org\/pixel\.png is not a file of the pack/);
    // nothing outside the pack was requested
    expect(s.seen.every((u) => u.startsWith(`${HOST}h/`))).toBe(true);
  });
});

describe("checkPackTrees (with a fake tracer: the browser uses the core in a worker)", () => {
  const tree = JSON.parse(readFileSync(resolve("web/src/teach/fixtures/tir-tree.json"), "utf8"));
  const tracer = (): PackTracer & { ended: boolean } => {
    const t = {
      ended: false,
      load: async (_id: number, json: string) => {
        if (json.includes('"radius": -1')) throw new Error("objects[0].radius: must be > 0 (line 6)");
        return JSON.stringify({ camera: { width: 320, height: 240 } });
      },
      trace: async () => JSON.stringify(tree),
      terminate() {
        t.ended = true;
      },
    };
    return t;
  };
  it("withholds the lessons whose scene, pixel or expect fail, naming file and field", async () => {
    const s = server(hostile, "h/");
    const loaded = await loadPack(`${HOST}h/`, { fetch: s.fetch, pageHref: PAGE });
    const t = tracer();
    const p = await checkPackTrees(loaded, t);
    expect(t.ended).toBe(true);
    const why = Object.fromEntries(p.report.withheld.map((w) => [w.id, w.reasons.join("\n")]));
    expect(why["pack:broken-scene"]).toMatch(/broken-scene\/scene\.json: objects\[0\]\.radius/);
    expect(why["pack:outside-pixel"]).toMatch(
      /outside-pixel\/lesson\.json: pixel: 5000,10 is outside the 320×240 image/,
    );
    expect(why["pack:wrong-answer"]).toMatch(
      /wrong-answer\/lesson\.json: question\.answer: 7 \(± 0\), but the number of nodes/,
    );
    expect(p.report.listed).not.toContain("pack:broken-scene");
  });

  it("checks the whole pack within its budget: the lessons it does not reach are withheld, unchecked", async () => {
    const s = server(example, "ex/");
    const loaded = await loadPack(`${HOST}ex/`, { fetch: s.fetch, pageHref: PAGE });
    const t = tracer();
    // every tree takes 80 ms (a runaway scene takes the workers' 20 s): the budget is 100 ms
    t.trace = () => new Promise((ok) => setTimeout(() => ok(JSON.stringify(tree)), 80));
    const p = await checkPackTrees(loaded, t, undefined, 100);
    expect(t.ended).toBe(true);
    const why = Object.fromEntries(p.report.withheld.map((w) => [w.id, w.reasons.join("\n")]));
    expect(why["pack:glass-block"]).toMatch(
      /glass-block: its tree was not traced in time: .* longer than 0\.1 s in all/,
    );
    expect(why["pack:two-lights"]).toMatch(/two-lights: not checked: .* longer than 0\.1 s in all/);
    // the first was checked in time (the fake tree may fail its expect, but not the budget)
    expect(why["pack:hall-of-mirrors"] ?? "").not.toMatch(/in all/);
  });
});

describe("imageType / imageSources", () => {
  it("knows an image by its bytes, not its name", () => {
    expect(imageType(new Uint8Array([0x89, 0x50, 0x4e, 0x47, 0x0d, 0x0a, 0x1a, 0x0a]))).toBe("image/png");
    expect(imageType(new TextEncoder().encode("<svg onload=alert(1)>"))).toBeNull();
  });
  it("finds Markdown and HTML images", () => {
    expect(imageSources('![a](one.png) <img src="two.png"> <img src=three.gif alt=x>')).toEqual([
      "one.png",
      "two.png",
      "three.gif",
    ]);
  });
});
