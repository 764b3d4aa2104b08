import { describe, expect, it } from "vitest";
import { markdownToHtml, placeholder, protectMath, restoreMath } from "./markdown";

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
    const html = markdownToHtml(md, (m) => `<M d=${m.display}>${m.tex}</M>`);
    expect(html).toContain("<M d=true>a_1 *b* _c_\n  + d_2</M>");
    expect(html).not.toContain("<em>");
  });

  it("an inline formula does not cross a blank line", () => {
    expect(protectMath("$a\n\nb$").math).toEqual([]);
  });
});

describe("restoreMath / markdownToHtml", () => {
  it("renders Markdown around the math", () => {
    const html = markdownToHtml("# Title\n\n**bold** $x^2$ `code`\n\n- item", (m) => `[${m.tex}]`);
    expect(html).toContain("<h1>Title</h1>");
    expect(html).toContain("<strong>bold</strong> [x^2] <code>code</code>");
    expect(html).toContain("<li>item</li>");
  });
  it("unknown placeholders are kept", () => {
    expect(restoreMath(placeholder(3), [], () => "x")).toBe(placeholder(3));
  });
});
