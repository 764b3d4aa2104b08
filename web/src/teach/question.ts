// A lesson's question (lesson.json "question"), answerable and checkable in the page: a choice among
// options or a number with a tolerance; the explanation appears once answered.

export interface ChoiceQuestion {
  kind: "choice";
  prompt: string;
  choices: string[];
  answer: number;
  explanation?: string;
}
export interface NumberQuestion {
  kind: "number";
  prompt: string;
  answer: number;
  tolerance: number;
  unit?: string;
  explanation?: string;
}
export type Question = ChoiceQuestion | NumberQuestion;

/** Reads a question from lesson.json data; null when it is missing or malformed. */
export function parseQuestion(v: unknown): Question | null {
  if (!v || typeof v !== "object") return null;
  const q = v as Record<string, unknown>;
  if (typeof q.prompt !== "string" || typeof q.answer !== "number") return null;
  const explanation = typeof q.explanation === "string" ? q.explanation : undefined;
  if (q.kind === "choice") {
    if (!Array.isArray(q.choices) || !q.choices.every((c) => typeof c === "string")) return null;
    if (!Number.isInteger(q.answer) || q.answer < 0 || q.answer >= q.choices.length) return null;
    return {
      kind: "choice",
      prompt: q.prompt,
      choices: q.choices as string[],
      answer: q.answer,
      explanation,
    };
  }
  if (q.kind === "number") {
    const tolerance = typeof q.tolerance === "number" && q.tolerance >= 0 ? q.tolerance : 0;
    const unit = typeof q.unit === "string" ? q.unit : undefined;
    return { kind: "number", prompt: q.prompt, answer: q.answer, tolerance, unit, explanation };
  }
  return null;
}

/** Parses a typed number: accepts "41.8", "41,8", "4.18e1", a trailing unit or degree sign. */
export function parseNumberAnswer(text: string): number | null {
  const m = /^\s*([+-]?(?:\d+(?:[.,]\d*)?|[.,]\d+)(?:e[+-]?\d+)?)\s*(?:°|[a-zA-Z ]*)\s*$/i.exec(text);
  if (!m?.[1]) return null;
  const v = Number(m[1].replace(",", "."));
  return Number.isFinite(v) ? v : null;
}

/** Whether an answer is right: the chosen index, or a number within the tolerance (plus rounding slack). */
export function checkAnswer(q: Question, given: number | null): boolean {
  if (given === null || !Number.isFinite(given)) return false;
  if (q.kind === "choice") return given === q.answer;
  return Math.abs(given - q.answer) <= q.tolerance + 1e-9 * Math.max(1, Math.abs(q.answer));
}

let seq = 0;

/** Renders the question into `host`; `onAnswer` is told each check. */
export function renderQuestion(host: HTMLElement, q: Question, onAnswer?: (correct: boolean) => void): void {
  const id = `q${++seq}`;
  const form = document.createElement("form");
  form.className = "quiz";
  form.dataset.testid = "question";
  form.dataset.kind = q.kind;
  const legend = document.createElement("p");
  legend.className = "quiz-prompt";
  legend.id = `${id}-prompt`;
  const b = document.createElement("strong");
  b.textContent = "Question: ";
  legend.append(b, document.createTextNode(q.prompt));
  form.setAttribute("aria-labelledby", legend.id);
  form.append(legend);
  let read: () => number | null;
  if (q.kind === "choice") {
    const group = document.createElement("div");
    group.setAttribute("role", "radiogroup");
    group.setAttribute("aria-labelledby", legend.id);
    group.className = "quiz-choices";
    q.choices.forEach((c, i) => {
      const label = document.createElement("label");
      const r = document.createElement("input");
      r.type = "radio";
      r.name = `${id}-choice`;
      r.value = String(i);
      r.dataset.testid = "question-choice";
      label.append(r, document.createTextNode(` ${c}`));
      group.append(label);
    });
    form.append(group);
    read = () => {
      const r = form.querySelector<HTMLInputElement>("input[type=radio]:checked");
      return r ? Number(r.value) : null;
    };
  } else {
    const label = document.createElement("label");
    label.className = "quiz-number";
    const input = document.createElement("input");
    input.type = "text";
    input.inputMode = "decimal";
    input.autocomplete = "off";
    input.dataset.testid = "question-number";
    input.setAttribute("aria-describedby", legend.id);
    label.append(document.createTextNode("Your answer "), input);
    if (q.unit) label.append(document.createTextNode(` ${q.unit}`));
    form.append(label);
    read = () => parseNumberAnswer(input.value);
  }
  const row = document.createElement("div");
  row.className = "row";
  const check = document.createElement("button");
  check.type = "submit";
  check.textContent = "Check answer";
  check.dataset.testid = "question-check";
  row.append(check);
  form.append(row);
  const feedback = document.createElement("div");
  feedback.className = "quiz-feedback";
  feedback.dataset.testid = "question-feedback";
  feedback.setAttribute("role", "status");
  feedback.hidden = true;
  form.append(feedback);
  form.addEventListener("submit", (ev) => {
    ev.preventDefault();
    const given = read();
    feedback.hidden = false;
    feedback.replaceChildren();
    if (given === null) {
      feedback.dataset.correct = "";
      feedback.className = "quiz-feedback unanswered";
      feedback.textContent = q.kind === "choice" ? "Choose an answer first." : "Type a number first.";
      return;
    }
    const ok = checkAnswer(q, given);
    feedback.dataset.correct = String(ok);
    feedback.className = `quiz-feedback ${ok ? "right" : "wrong"}`;
    const verdict = document.createElement("strong");
    verdict.textContent = ok
      ? "Correct."
      : q.kind === "choice"
        ? "Not quite — look at the tree again."
        : `Not quite (your ${given}${q.unit ? ` ${q.unit}` : ""}) — look at the tree again.`;
    feedback.append(verdict);
    if (q.explanation) {
      const p = document.createElement("p");
      p.dataset.testid = "question-explanation";
      const answer =
        q.kind === "choice"
          ? `Answer: ${q.choices[q.answer]}. `
          : `Answer: ${q.answer}${q.unit ? ` ${q.unit}` : ""}${q.tolerance ? ` (± ${q.tolerance})` : ""}. `;
      p.textContent = answer + q.explanation;
      feedback.append(p);
    }
    onAnswer?.(ok);
  });
  host.replaceChildren(form);
}
