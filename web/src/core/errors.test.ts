import { describe, expect, it } from "vitest";
import { diagnosticText, errorLines, parseCoreError, parseErrorText } from "./errors";

describe("error text", () => {
  it("reads a CoreError", () => {
    const r = parseErrorText(
      '{"errors":[{"path":"camera","message":"must be an object","line":1,"column":2}],"warnings":[]}',
    );
    expect(r.errors.length).toBe(1);
    expect(r.text).toBeNull();
    expect(diagnosticText(r.errors[0] ?? { path: "", message: "", line: null, column: null })).toBe(
      "camera: must be an object (line 1, column 2)",
    );
  });
  it("keeps warnings apart from errors", () => {
    const r = errorLines(
      '{"errors":[{"path":"max_depth","message":"too big","line":null,"column":null}],"warnings":[{"path":"objects[1]","message":"thin","line":3,"column":null}]}',
    );
    expect(r.errors).toEqual(["max_depth: too big"]);
    expect(r.warnings.map(diagnosticText)).toEqual(["objects[1]: thin (line 3)"]);
  });
  it("anything else is plain text, shown as one line", () => {
    expect(parseErrorText("worker crashed").text).toBe("worker crashed");
    expect(errorLines("RuntimeError: unreachable").errors).toEqual(["RuntimeError: unreachable"]);
    // the old shapes are not CoreErrors
    expect(parseCoreError('[{"path":"max_depth","message":"too big","line":null,"column":null}]')).toBeNull();
    expect(parseCoreError('{"errors":[],"warnings":[]}')).toBeNull();
    expect(parseCoreError('{"errors":[{"nope":1}],"warnings":[]}')).toBeNull();
  });
});
