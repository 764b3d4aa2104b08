import { CompletionContext, type CompletionResult } from "@codemirror/autocomplete";
import { json } from "@codemirror/lang-json";
import { ensureSyntaxTree } from "@codemirror/language";
import { EditorState } from "@codemirror/state";
import { describe, expect, it } from "vitest";
import { completionChange, materialNames, sceneCompletion } from "./completion";

/** The completion at "|" in `text`. */
function complete(text: string, explicit = false): CompletionResult | null {
  const pos = text.indexOf("|");
  const state = EditorState.create({ doc: text.replace("|", ""), extensions: [json()] });
  ensureSyntaxTree(state, state.doc.length, 5000);
  return sceneCompletion(new CompletionContext(state, pos, explicit));
}
const labels = (r: CompletionResult | null) => r?.options.map((o) => o.label) ?? [];

const SCENE = `{
  "camera": { "eye": [0, 0, 5], "target": [0, 0, 0], "up": [0, 1, 0], "fov_y_deg": 40, "width": 8, "height": 8 },
  "materials": { "glass": { "ior": 1.5 }, "red clay": { "diffuse": [0.8, 0.2, 0.1] } },
  "objects": [
    { "type": "sphere", "center": [0, 0, 0], "radius": 1, "material": "glass" }
  ]
}`;

describe("the editor's completion", () => {
  it("offers the fields the format allows where the cursor is, less those already there", () => {
    expect(labels(complete(SCENE.replace('"camera"', '"|camera"')))).toEqual(
      expect.arrayContaining(["camera", "background", "ambient", "lights", "render"]),
    );
    const inCamera = complete(SCENE.replace('"height": 8 }', '"height": 8, "| }'));
    expect(labels(inCamera)).toEqual([]);
    const inCamera2 = complete(SCENE.replace('"width": 8, "height": 8 }', '"| }'));
    expect(labels(inCamera2)).toEqual(["width", "height"]);
    const inMaterial = labels(complete(SCENE.replace('{ "ior": 1.5 }', '{ "ior": 1.5, "sp| }')));
    expect(inMaterial).toEqual(["emission", "ambient", "diffuse", "specular", "transmission", "shininess"]);
    const inSphere = labels(complete(SCENE.replace('"material": "glass" }', '"material": "glass", "| }')));
    expect(inSphere).toEqual([]);
    const inPlane = labels(
      complete(SCENE.replace('"material": "glass" }', '"material": "glass" },\n    { "type": "plane", "| }')),
    );
    expect(inPlane).toEqual(["material", "point", "normal"]);
    const inTerms = labels(complete('{ "render": { "terms": { "sh| } } }'));
    expect(inTerms).toContain("shadows");
  });

  it("filters by the word after the quote; a pick replaces the quotes, a key gets its colon", () => {
    const r = complete('{ "render": { "max_d|" } }');
    expect(r?.from).toBe('{ "render": { "'.length);
    expect(r?.validFor instanceof RegExp && r.validFor.test("max_d")).toBe(true);
    const doc = '{ "render": { "max_d" } }';
    const state = EditorState.create({ doc });
    const start = '{ "render": { '.length;
    const ch = completionChange(state, start, start + '"max_d'.length, '"max_depth": ');
    const after = state.update({ changes: ch }).state.doc.toString();
    expect(after).toBe('{ "render": { "max_depth":  } }');
    // without a quote typed, only the word is replaced
    const bare = EditorState.create({ doc: "{ max }" });
    expect(completionChange(bare, 2, 5, '"max_depth": ')).toEqual({
      from: 2,
      to: 5,
      insert: '"max_depth": ',
    });
  });

  it("offers the scene's material names at an object's material, and the kinds at its type", () => {
    const r = complete(SCENE.replace('"material": "glass"', '"material": "|'));
    expect(labels(r)).toEqual(["glass", "red clay"]);
    expect(labels(complete(SCENE.replace('"type": "sphere"', '"type": "|')))).toEqual([
      "sphere",
      "plane",
      "triangle",
      "mesh",
      "box",
    ]);
    expect(labels(complete('{ "render": { "offset": "|" } }'))).toEqual(["robust", "fixed", "none"]);
    // a value that is not one of those gets no completion
    expect(complete(SCENE.replace('"radius": 1', '"radius": "|'))).toBeNull();
  });

  it("reads the material names from the text", () => {
    const state = EditorState.create({ doc: SCENE, extensions: [json()] });
    ensureSyntaxTree(state, state.doc.length, 5000);
    expect(materialNames(state)).toEqual(["glass", "red clay"]);
  });
});
