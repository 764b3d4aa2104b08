import { deflateRawSync } from "node:zlib";
import { describe, expect, it } from "vitest";
import { linkWithScene } from "../app/sharePanel";
import type { ValidationResult } from "../core/types";
import {
  encodeScene,
  fragmentField,
  MAX_FRAGMENT_CHARS,
  MAX_LINK_CHARS,
  sceneFragment,
  withFragmentField,
  withSceneFragment,
} from "../edit/sceneLink";
import {
  loadPin,
  MAX_STORED_PIN_CHARS,
  PIN_LINK_WHAT,
  pinFromLink,
  type ScenePin,
  savePin,
} from "./scenePin";

const b64url = (b: Buffer) => b.toString("base64").replace(/\+/g, "-").replace(/\//g, "_").replace(/=+$/, "");
const scene = JSON.stringify({ camera: { eye: [0, 0, 5] }, materials: { glass: { ior: 1.5 } } });

/** A validator that accepts everything, or reports the given diagnostics. */
const accept = async (): Promise<ValidationResult> => ({ ok: true, errors: [], warnings: [] });
const refuse = (n: number) => async (): Promise<ValidationResult> => ({
  ok: false,
  errors: Array.from({ length: n }, (_, i) => ({
    path: `materials.glass.ior`,
    message: `must be a number ≥ 1 (${i})`,
    line: 3 + i,
    column: 7,
  })),
  warnings: [],
});

class MemoryStorage {
  data = new Map<string, string>();
  getItem(k: string) {
    return this.data.get(k) ?? null;
  }
  setItem(k: string, v: string) {
    this.data.set(k, v);
  }
  removeItem(k: string) {
    this.data.delete(k);
  }
}

describe("the pinned revision B in a link (#sceneb=)", () => {
  it("sits beside #scene= in the fragment and reads back", async () => {
    const a = await encodeScene('{"a": 1}');
    const b = await encodeScene(scene);
    const href = withSceneFragment("https://host/lab/?lesson=stopping&ab=scene:pinned", a, [["sceneb", b]]);
    const hash = new URL(href).hash;
    expect(hash).toBe(`#scene=${a}&sceneb=${b}`);
    expect(sceneFragment(hash)).toBe(a);
    expect(fragmentField(hash, "sceneb")).toBe(b);
    expect(await pinFromLink(hash, accept)).toEqual({ text: scene });
    // only B: the lesson's scene is A
    expect(new URL(withSceneFragment("https://host/", null, [["sceneb", b]])).hash).toBe(`#sceneb=${b}`);
    expect(await pinFromLink("#scene=abc", accept)).toBeNull();
    // dropping one field keeps the other
    expect(withFragmentField(hash, "scene", null)).toBe(`#sceneb=${b}`);
    expect(withFragmentField(hash, "sceneb", null)).toBe(`#scene=${a}`);
    expect(withFragmentField(`#sceneb=${b}`, "sceneb", null)).toBe("");
  });

  it("refuses hostile data with a clear message naming #sceneb=, before and while inflating", async () => {
    const long = await pinFromLink(`#sceneb=${"A".repeat(MAX_FRAGMENT_CHARS + 1)}`, accept);
    expect(long).toEqual({
      error: `${PIN_LINK_WHAT} is 65,537 characters long; links may carry up to 65,536.`,
    });
    expect(await pinFromLink("#sceneb=<script>alert(1)</script>", accept)).toEqual({
      error: `${PIN_LINK_WHAT} is not base64url data: the link may have been cut short.`,
    });
    expect(await pinFromLink("#sceneb=AAAA", accept)).toEqual({
      error: `${PIN_LINK_WHAT} is not deflate data: the link may have been cut short or changed.`,
    });
    // a deflate bomb stops at the 1 MB cap
    const bomb = b64url(deflateRawSync(Buffer.alloc(40 * 1024 * 1024, 32)));
    expect(bomb.length).toBeLessThan(MAX_FRAGMENT_CHARS);
    expect(await pinFromLink(`#sceneb=${bomb}`, accept)).toEqual({
      error: `${PIN_LINK_WHAT} inflates to more than 1,024 KB; scenes in links may be up to 1,024 KB.`,
    });
    const latin1 = b64url(deflateRawSync(Buffer.from([0xff, 0xfe, 0x7b])));
    expect(await pinFromLink(`#sceneb=${latin1}`, accept)).toEqual({
      error: `${PIN_LINK_WHAT} is not UTF-8 text.`,
    });
  });

  it("is validated by the core before it is used: the errors name their field and line", async () => {
    const hash = `#sceneb=${await encodeScene(scene)}`;
    expect(await pinFromLink(hash, refuse(1))).toEqual({
      error: `${PIN_LINK_WHAT} is not a valid scene: materials.glass.ior: must be a number ≥ 1 (0) (line 3, column 7)`,
    });
    const many = await pinFromLink(hash, refuse(5));
    expect("error" in (many ?? {}) && (many as { error: string }).error).toMatch(
      /\(2\) \(line 5, column 7\) \(and 2 more\)$/,
    );
    const broken = await pinFromLink(hash, async () => {
      throw new Error("validator worker failed");
    });
    expect(broken).toEqual({ error: `${PIN_LINK_WHAT} could not be checked: validator worker failed` });
  });

  it("is kept per lesson in storage, and a pin too large to keep is not", () => {
    const storage = new MemoryStorage() as unknown as Storage;
    const pin: ScenePin = { text: scene, lessonId: "stopping", from: "pin", at: 1_700_000_000_000 };
    expect(savePin(storage, "stopping", pin)).toBe(true);
    expect(loadPin(storage, "stopping")).toEqual(pin);
    expect(loadPin(storage, "epsilon")).toBeNull();
    expect(savePin(storage, "stopping", { ...pin, text: "x".repeat(MAX_STORED_PIN_CHARS + 1) })).toBe(false);
    expect(loadPin(storage, "stopping")).toBeNull();
    (storage as unknown as MemoryStorage).setItem("raytreelab:pin:epsilon", "{not json");
    expect(loadPin(storage, "epsilon")).toBeNull();
    (storage as unknown as MemoryStorage).setItem("raytreelab:pin:epsilon", '{"text": 5}');
    expect(loadPin(storage, "epsilon")).toBeNull();
    expect(loadPin(null, "stopping")).toBeNull();
  });

  it("goes into a copied link after the edited scene, and is left out first when too long", () => {
    const base = "https://host/lab/?lesson=stopping&ab=scene:pinned";
    expect(linkWithScene(base, "aaa", "bbb")).toEqual({
      href: `${base}#scene=aaa&sceneb=bbb`,
      tooLong: null,
    });
    expect(linkWithScene(base, null, "bbb")).toEqual({ href: `${base}#sceneb=bbb`, tooLong: null });
    const big = "b".repeat(MAX_LINK_CHARS);
    const r = linkWithScene(base, "aaa", big);
    expect(r.href).toBe(`${base}#scene=aaa`);
    expect(r.pinLeftOut).toBe(true);
    expect(r.tooLong).toBeGreaterThan(MAX_LINK_CHARS);
    const both = linkWithScene(base, big, "bbb");
    expect(both.href).toBe(base);
    expect(both.pinLeftOut).toBe(true);
  });
});
