import { describe, expect, it } from "vitest";
import { emptyState } from "../lib/urlState";
import { embedUrl } from "./embedCode";

describe("embedUrl", () => {
  it("keeps the page's whole-image view and A/B setting", () => {
    const state = { ...emptyState(), lesson: "stopping" };
    expect(embedUrl("http://x/lab/?lesson=stopping&view=depth&ab=max_depth:2", state)).toBe(
      "http://x/lab/embed.html?lesson=stopping&view=depth&ab=max_depth:2",
    );
    expect(embedUrl("http://x/lab/?lesson=stopping", state)).toBe("http://x/lab/embed.html?lesson=stopping");
  });
});
