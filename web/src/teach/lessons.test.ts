import { existsSync, readdirSync } from "node:fs";
import { describe, expect, it } from "vitest";
import { loadCatalog } from "./lessons";

describe("lesson catalog (built from lessons/)", () => {
  const catalog = loadCatalog();
  const onDisk = readdirSync(new URL("../../../lessons", import.meta.url), { withFileTypes: true })
    .filter(
      (d) => d.isDirectory() && existsSync(new URL(`../../../lessons/${d.name}/scene.json`, import.meta.url)),
    )
    .map((d) => d.name)
    .sort();

  it("has one lesson per lessons/<id>/scene.json", () => {
    expect(catalog.lessons.map((l) => l.id).sort()).toEqual(onDisk);
  });

  it("has a default lesson that exists, and every scene parses as JSON", () => {
    expect(catalog.defaultId).not.toBeNull();
    expect(catalog.lessons.some((l) => l.id === catalog.defaultId)).toBe(true);
    for (const l of catalog.lessons) {
      expect(() => JSON.parse(l.sceneJson), l.id).not.toThrow();
      expect(l.title.length).toBeGreaterThan(0);
    }
  });
});
