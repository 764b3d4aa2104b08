import { describe, expect, it } from "vitest";
import { markdownParts, placeholder, placeholdersAsSource, protectMath, splitPlaceholders } from "./markdown";

describe("protectMath", () => {
  it("cuts out inline and display math", () => {
    const r = protectMath(
      "Snell: $n_{in}\\sin\\theta_{in}$ and\n\n$$\\beta = \\frac{n_{in}}{n_{out}}$$\n",
      "T",
    );
    expect(r.math).toEqual([
      { tex: "n_{in}\\sin\\theta_{in}", display: false },
      { tex: "\\beta = \\frac{n_{in}}{n_{out}}", display: true },
    ]);
    expect(r.text).toBe(`Snell: ${placeholder(0, "T")} and\n\n${placeholder(1, "T")}\n`);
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
    const { html, math, tag } = markdownParts(md);
    expect(math).toEqual([{ tex: "a_1 *b* _c_\n  + d_2", display: true }]);
    expect(html).toBe(`<p>${placeholder(0, tag)}</p>\n`);
  });

  it("an inline formula does not cross a blank line", () => {
    expect(protectMath("$a\n\nb$").math).toEqual([]);
  });
});

describe("markdownParts / splitPlaceholders", () => {
  it("renders Markdown around the math", () => {
    const { html, tag } = markdownParts("# Title\n\n**bold** $x^2$ `code`\n\n- item");
    expect(html).toContain("<h1>Title</h1>");
    expect(html).toContain(`<strong>bold</strong> ${placeholder(0, tag)} <code>code</code>`);
    expect(html).toContain("<li>item</li>");
  });
  it("each text gets a tag of its own, so a text cannot imitate its placeholders", () => {
    const a = markdownParts("$x$").tag;
    const b = markdownParts("$x$").tag;
    expect(a).toMatch(/^[A-Z]{12}$/);
    expect(a).not.toBe(b);
  });
  it("cuts a text at its placeholders", () => {
    const P = (i: number) => placeholder(i, "T");
    expect(splitPlaceholders(`a ${P(0)} b ${P(1)}`, "T", 2, new Set())).toEqual(["a ", 0, " b ", 1]);
    // another tag's (an imitation) is text
    expect(splitPlaceholders(`a ${placeholder(0, "U")}`, "T", 1, new Set())).toEqual([
      `a ${placeholder(0, "U")}`,
    ]);
  });
  it("places each formula once", () => {
    const P = placeholder(0, "T");
    const used = new Set<number>();
    expect(splitPlaceholders(`${P} ${P}`, "T", 1, used)).toEqual([0, ` ${P}`]);
    expect(splitPlaceholders(P, "T", 1, used)).toEqual([P]);
    expect(splitPlaceholders(placeholder(7, "T"), "T", 1, new Set())).toEqual([placeholder(7, "T")]);
  });
  it("a placeholder in an attribute or code becomes its formula's source; unknown ones are kept", () => {
    const math = [
      { tex: "x", display: false },
      { tex: "y", display: true },
    ];
    const P = (i: number) => placeholder(i, "T");
    expect(placeholdersAsSource(`t ${P(0)} ${P(1)} ${P(3)}`, "T", math)).toBe(`t $x$ $$y$$ ${P(3)}`);
  });
});
