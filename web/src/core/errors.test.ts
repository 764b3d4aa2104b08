import { describe, expect, it } from "vitest";
import { diagnosticText, parseErrorText } from "./errors";

describe("error text", () => {
  it("reads a validation report", () => {
    const r = parseErrorText(
      '{"ok":false,"errors":[{"path":"camera","message":"must be an object","line":1,"column":2}],"warnings":[]}',
    );
    expect(r.errors.length).toBe(1);
    expect(r.text).toBeNull();
    expect(diagnosticText(r.errors[0] ?? { path: "", message: "", line: null, column: null })).toBe(
      "camera: must be an object (line 1, column 2)",
    );
  });
  it("reads a Diagnostic[] and falls back to plain text", () => {
    expect(
      parseErrorText('[{"path":"max_depth","message":"too big","line":null,"column":null}]').errors[0]?.path,
    ).toBe("max_depth");
    expect(parseErrorText("worker crashed").text).toBe("worker crashed");
    expect(parseErrorText('{"ok":false,"errors":[],"warnings":[]}').text).toContain("ok");
  });
});
