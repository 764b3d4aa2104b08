import { deflateRawSync } from "node:zlib";
import { describe, expect, it } from "vitest";
import { linkWithScene } from "../app/sharePanel";
import {
  decodeScene,
  encodeScene,
  MAX_FRAGMENT_CHARS,
  MAX_LINK_CHARS,
  MAX_LINK_SCENE_BYTES,
  sceneFragment,
  withSceneFragment,
} from "./sceneLink";

const scene = JSON.stringify({ camera: { eye: [0, 0, 5] }, materials: { "glass ✓": { ior: 1.5 } } }, null, 2);
const b64url = (b: Buffer) => b.toString("base64").replace(/\+/g, "-").replace(/\//g, "_").replace(/=+$/, "");

describe("a scene in a link's #scene= fragment", () => {
  it("round-trips any text (UTF-8) and compresses it into base64url", async () => {
    const data = await encodeScene(scene);
    expect(data).toMatch(/^[A-Za-z0-9_-]+$/);
    expect(data.length).toBeLessThan(scene.length);
    expect(await decodeScene(data)).toEqual({ text: scene });
    // the format is plain raw deflate: another implementation's output reads too
    expect(await decodeScene(b64url(deflateRawSync(Buffer.from(scene))))).toEqual({ text: scene });
  });

  it("reads a link a tool rewrote: percent-encoded, padded, or in plain base64", async () => {
    const packed = deflateRawSync(Buffer.from(scene));
    const plain = packed.toString("base64");
    expect(plain).toMatch(/[+/=]/);
    expect(await decodeScene(plain)).toEqual({ text: scene });
    expect(await decodeScene(encodeURIComponent(plain))).toEqual({ text: scene });
    expect(await decodeScene(`${await encodeScene(scene)}==`.replace(/==$/, "="))).toEqual({ text: scene });
    expect(await decodeScene("%E0%A4%A")).toEqual({ error: expect.stringContaining("not base64url") });
  });

  it("is found in a hash and replaces only the fragment of a link", () => {
    expect(sceneFragment("#scene=abc")).toBe("abc");
    expect(sceneFragment("#x=1&scene=abc")).toBe("abc");
    expect(sceneFragment("#scenery=abc")).toBeNull();
    expect(sceneFragment("")).toBeNull();
    const href = "https://host/lab/?lesson=classroom&pixel=1,2#old";
    expect(withSceneFragment(href, "abc")).toBe("https://host/lab/?lesson=classroom&pixel=1,2#scene=abc");
    expect(withSceneFragment(href, null)).toBe("https://host/lab/?lesson=classroom&pixel=1,2");
  });

  it("refuses a deflate bomb at the inflated-size cap, without inflating it whole", async () => {
    const bomb = b64url(deflateRawSync(Buffer.alloc(40 * 1024 * 1024, 32)));
    expect(bomb.length).toBeLessThan(MAX_FRAGMENT_CHARS);
    const r = await decodeScene(bomb);
    expect(r).toEqual({ error: expect.stringContaining("inflates to more than 1,024 KB") });
    // just under the cap is fine
    const ok = await decodeScene(b64url(deflateRawSync(Buffer.alloc(MAX_LINK_SCENE_BYTES, 32))));
    expect("text" in ok && ok.text.length).toBe(MAX_LINK_SCENE_BYTES);
  });

  it("refuses over-long, non-base64url, non-deflate and non-UTF-8 data with a reason", async () => {
    expect(await decodeScene("A".repeat(MAX_FRAGMENT_CHARS + 1))).toEqual({
      error: expect.stringContaining("65,537 characters long"),
    });
    expect(await decodeScene("<script>")).toEqual({ error: expect.stringContaining("not base64url") });
    expect(await decodeScene("")).toEqual({ error: expect.stringContaining("not base64url") });
    expect(await decodeScene(b64url(Buffer.from("not deflate at all, just text")))).toEqual({
      error: expect.stringContaining("not deflate data"),
    });
    const cut = await encodeScene(scene);
    expect(await decodeScene(cut.slice(0, cut.length / 2))).toHaveProperty("error");
    expect(await decodeScene(b64url(deflateRawSync(Buffer.from([0xff, 0xfe, 0x00]))))).toEqual({
      error: expect.stringContaining("not UTF-8"),
    });
  });

  it("goes into the link only while the link fits MAX_LINK_CHARS", () => {
    const base = "https://host/lab/?lesson=classroom#stale";
    expect(linkWithScene(base, null)).toEqual({ href: "https://host/lab/?lesson=classroom", tooLong: null });
    expect(linkWithScene(base, "abc")).toEqual({
      href: "https://host/lab/?lesson=classroom#scene=abc",
      tooLong: null,
    });
    const big = "x".repeat(MAX_LINK_CHARS);
    const r = linkWithScene(base, big);
    expect(r.href).toBe("https://host/lab/?lesson=classroom");
    expect(r.tooLong).toBe("https://host/lab/?lesson=classroom#scene=".length + MAX_LINK_CHARS);
  });
});
