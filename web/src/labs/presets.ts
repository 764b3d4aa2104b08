// The epsilon lab's preset scenes, read at build time from lessons/epsilon/presets/ (index.json
// lists them; the acne preset reuses the epsilon lesson's own scene, ../scene.json).
import type { OffsetMethod } from "../core/types";

export interface Preset {
  id: string;
  title: string;
  /** What to look for, and why it happens. */
  look: string;
  sceneJson: string;
  /** The settings that show the failure (applied when the preset is chosen). */
  failure: { offset: OffsetMethod; epsilon: number };
  pixel: [number, number] | null;
}

const files = import.meta.glob<string>(
  ["../../../lessons/epsilon/presets/*.json", "../../../lessons/epsilon/scene.json"],
  {
    query: "?raw",
    import: "default",
    eager: true,
  },
);

interface IndexEntry {
  id: string;
  title: string;
  scene: string;
  failure: { offset: OffsetMethod; epsilon: number };
  pixel?: [number, number];
  look?: string;
}

/** Resolves "contact.json" / "../scene.json" against lessons/epsilon/presets/. */
function sceneText(rel: string): string | undefined {
  const parts = ["..", "..", "..", "lessons", "epsilon", "presets"];
  for (const p of rel.split("/")) {
    if (p === "..") parts.pop();
    else if (p !== ".") parts.push(p);
  }
  return files[parts.join("/")];
}

export function loadPresets(): { presets: Preset[]; problems: string[] } {
  const problems: string[] = [];
  const text = files["../../../lessons/epsilon/presets/index.json"];
  if (text === undefined) return { presets: [], problems: ["lessons/epsilon/presets/index.json is missing"] };
  let entries: IndexEntry[] = [];
  try {
    entries = (JSON.parse(text) as { presets: IndexEntry[] }).presets ?? [];
  } catch (e) {
    return { presets: [], problems: [`lessons/epsilon/presets/index.json: ${(e as Error).message}`] };
  }
  const presets: Preset[] = [];
  for (const e of entries) {
    const scene = sceneText(e.scene);
    if (scene === undefined) {
      problems.push(`epsilon preset ${e.id}: ${e.scene} not found`);
      continue;
    }
    presets.push({
      id: e.id,
      title: e.title,
      look: e.look ?? "",
      sceneJson: scene,
      failure: e.failure,
      pixel: e.pixel ?? null,
    });
  }
  return { presets, problems };
}
