import { describe, expect, it } from "vitest";
import { fetchScene, sceneUrl } from "./sceneFetch";
import { incomingScene } from "./sharedScene";

const url = "https://scenes.example/a.json";
const answer =
  (body: BodyInit | null, init: ResponseInit = {}): typeof fetch =>
  async () =>
    new Response(body, init);

describe("?scene=URL", () => {
  it("takes http(s) URLs, relative ones against the page", () => {
    expect(sceneUrl("https://a.example/s.json", "https://lab/")).toEqual({ url: "https://a.example/s.json" });
    expect(sceneUrl("scenes/s.json", "https://lab/x/index.html")).toEqual({
      url: "https://lab/x/scenes/s.json",
    });
    expect(sceneUrl("javascript:alert(1)", "https://lab/")).toEqual({
      error: "scene=javascript:alert(1): only http and https URLs are opened",
    });
    expect(sceneUrl("data:application/json,{}", "https://lab/")).toHaveProperty("error");
    expect(sceneUrl("http://[bad", "https://lab/")).toEqual({ error: "scene=http://[bad: not a URL" });
    // a user name and password: refused, and the password not shown
    const cred = sceneUrl("http://u:secret@host.example/s.json", "https://lab/");
    expect(cred).toEqual({
      error: expect.stringContaining("scene=http://host.example/s.json (with a user name or password)"),
    });
    expect(JSON.stringify(cred)).not.toContain("secret");
  });

  it("fetches the text, without credentials", async () => {
    let seen: RequestInit | undefined;
    const f: typeof fetch = async (_u, init) => {
      seen = init;
      return new Response('{"camera":1}');
    };
    expect(await fetchScene(url, { fetch: f })).toEqual({ text: '{"camera":1}', url });
    expect(seen).toMatchObject({ mode: "cors", credentials: "omit" });
  });

  it("says why it could not: refused (CORS, network), not found, too large, stalled", async () => {
    const refused: typeof fetch = async () => {
      throw new TypeError("Failed to fetch");
    };
    expect(await fetchScene(url, { fetch: refused })).toEqual({
      error: expect.stringMatching(
        /^Could not open the scene at https:\/\/scenes\.example\/a\.json: the request failed.*Access-Control-Allow-Origin/,
      ),
    });
    expect(
      await fetchScene(url, { fetch: answer("nope", { status: 404, statusText: "Not Found" }) }),
    ).toEqual({
      error: `Could not open the scene at ${url}: the server answered 404 Not Found.`,
    });
    expect(
      await fetchScene(url, {
        fetch: answer("{}", { headers: { "content-length": String(9 * 1024 * 1024) } }),
      }),
    ).toEqual({ error: expect.stringContaining("it is 9 MB; scene files of up to 8 MB can be opened") });
    // a body larger than it says (or without a length) is cut off while it streams
    expect(await fetchScene(url, { fetch: answer("x".repeat(2000)), maxBytes: 1000 })).toEqual({
      error: expect.stringContaining("larger than"),
    });
    const stall: typeof fetch = (_u, init) =>
      new Promise((_, reject) => init?.signal?.addEventListener("abort", () => reject(new Error("aborted"))));
    expect(await fetchScene(url, { fetch: stall, deadlineMs: 10 })).toEqual({
      error: expect.stringContaining("no answer within"),
    });
  });

  it("the #scene= fragment wins over ?scene=", async () => {
    const never: typeof fetch = async () => {
      throw new Error("must not fetch");
    };
    expect(await incomingScene("", null, "https://lab/", never)).toBeNull();
    expect(await incomingScene("#scene=%%", url, "https://lab/", never)).toEqual({
      error: expect.stringContaining("not base64url"),
    });
    expect(await incomingScene("", url, "https://lab/", answer("{}"))).toEqual({ text: "{}", source: url });
  });
});
