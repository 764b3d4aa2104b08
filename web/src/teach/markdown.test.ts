import { describe, expect, it } from "vitest";
import { markdownParts, placeholder, placeholdersAsSource, protectMath, splitPlaceholders } from "./markdown";

describe("protectMath", () => {
  it("cuts out inline and display math", () => {
    const r = protectMath("Snell: $n_{in}\\sin\\theta_{in}$ and\n\n$$\\beta = \\frac{n_{in}}{n_{out}}$$\n");
    expect(r.math).toEqual([
      { tex: "n_{in}\\sin\\theta_{in}", display: false },
      { tex: "\\beta = \\frac{n_{in}}{n_{out}}", display: true },
    ]);
    expect(r.text).toBe(`Snell: ${placeholder(0)} and\n\n${placeholder(1)}\n`);
  });

  it("leaves code spans, fenced blocks, escaped and lone dollars alone", () => {
    const md = "cost `$x_1$` is \\$5, or $ 3 each\n\n```\n$a_b$\n```\n$k_t$";
    const r = protectMath(md);
    expect(r.math).toEqual([{ tex: "k_t", display: false }]);
    expect(r.text).toContain("`$x_1$`");
    expect(r.text).toContain("```\n$a_b$\n```");
    expect(r.text).toContain("\\$5, or $ 3 each");
  });

  it("multi-line display math and underscores survive Markdown", () => {
    const md = "$$a_1 *b* _c_\n  + d_2$$";
    const { html, math } = markdownParts(md);
    expect(math).toEqual([{ tex: "a_1 *b* _c_\n  + d_2", display: true }]);
    expect(html).toBe(`<p>${placeholder(0)}</p>\n`);
  });

  it("an inline formula does not cross a blank line", () => {
    expect(protectMath("$a\n\nb$").math).toEqual([]);
  });
});

describe("markdownParts / splitPlaceholders", () => {
  it("renders Markdown around the math", () => {
    const { html } = markdownParts("# Title\n\n**bold** $x^2$ `code`\n\n- item");
    expect(html).toContain("<h1>Title</h1>");
    expect(html).toContain(`<strong>bold</strong> ${placeholder(0)} <code>code</code>`);
    expect(html).toContain("<li>item</li>");
  });
  it("cuts a text at its placeholders", () => {
    expect(splitPlaceholders(`a ${placeholder(0)} b ${placeholder(1)}`, 2, new Set())).toEqual([
      "a ",
      0,
      " b ",
      1,
    ]);
  });
  it("places each formula once, and only the text's own: a typed placeholder stays text", () => {
    // a text of one formula and 10,000 copies of its placeholder typesets it once, not 10,001 times
    const md = `$x^2$ ${placeholder(0).repeat(3)} ${placeholder(7)}`;
    const { html, math } = markdownParts(md);
    expect(math.length).toBe(1);
    const parts = splitPlaceholders(html, math.length, new Set());
    expect(parts.filter((p) => typeof p === "number")).toEqual([0]);
    expect(parts.join("")).toContain(`${placeholder(0).repeat(3)} ${placeholder(7)}`);
    // and once across the text's nodes
    const used = new Set<number>();
    expect(splitPlaceholders(placeholder(0), 1, used)).toEqual([0]);
    expect(splitPlaceholders(placeholder(0), 1, used)).toEqual([placeholder(0)]);
  });
  it("a placeholder in an attribute becomes its formula's source; unknown ones are kept", () => {
    const math = [
      { tex: "x", display: false },
      { tex: "y", display: true },
    ];
    expect(placeholdersAsSource(`t ${placeholder(0)} ${placeholder(1)} ${placeholder(3)}`, math)).toBe(
      `t $x$ $$y$$ ${placeholder(3)}`,
    );
  });
});
