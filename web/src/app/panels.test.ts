// @vitest-environment happy-dom
import { describe, expect, it } from "vitest";
import { ProblemsPanel } from "./problemsPanel";
import { SettingsPanel } from "./settingsPanel";
import { settle, TEST_LESSON, testApp } from "./testApp";

const open = (app: ReturnType<typeof testApp>["app"]) =>
  app.openLesson(TEST_LESSON, null, (l) => l.sceneJson);

function settingsDom() {
  document.body.innerHTML = `<form id="f"><input id="md"><input id="mc"><input id="ep">
    <select id="off"><option value="robust">robust</option><option value="fixed">fixed</option><option value="none">none</option></select>
    <div id="terms"></div><button type="button" id="reset"></button><p id="err" hidden></p></form>`;
  const q = <T extends HTMLElement>(id: string) => document.getElementById(id) as T;
  return {
    form: q<HTMLFormElement>("f"),
    maxDepth: q<HTMLInputElement>("md"),
    minContribution: q<HTMLInputElement>("mc"),
    epsilon: q<HTMLInputElement>("ep"),
    offset: q<HTMLSelectElement>("off"),
    terms: q<HTMLElement>("terms"),
    reset: q<HTMLButtonElement>("reset"),
    error: q<HTMLElement>("err"),
  };
}

describe("SettingsPanel", () => {
  it("shows the scene's settings, and a changed field becomes an override", async () => {
    const { app } = testApp();
    const e = settingsDom();
    new SettingsPanel(app, e);
    await open(app);
    await settle();
    expect(e.maxDepth.value).toBe("5");
    expect(e.minContribution.value).toBe("0.004");
    expect(e.offset.value).toBe("robust");
    e.maxDepth.value = "2";
    e.maxDepth.dispatchEvent(new Event("change"));
    expect(app.view.max_depth).toBe(2);
    e.offset.value = "fixed";
    e.offset.dispatchEvent(new Event("change"));
    expect(app.view.offset).toBe("fixed");
  });

  it("a bad value is named and changes nothing", async () => {
    const { app } = testApp();
    const e = settingsDom();
    new SettingsPanel(app, e);
    await open(app);
    await settle();
    e.maxDepth.value = "2.5";
    e.maxDepth.dispatchEvent(new Event("change"));
    expect(e.error.hidden).toBe(false);
    expect(e.error.textContent).toContain("max_depth must be a whole number");
    expect(app.view.max_depth).toBeNull();
  });

  it("a value past the core's range is named, not sent to the core", async () => {
    const { app } = testApp();
    const e = settingsDom();
    new SettingsPanel(app, e);
    await open(app);
    await settle();
    e.maxDepth.value = "100";
    e.minContribution.value = "5";
    e.maxDepth.dispatchEvent(new Event("change"));
    expect(e.error.hidden).toBe(false);
    expect(e.error.textContent).toBe(
      "max_depth must be a whole number from 0 to 64; min_contribution must be a number from 0 to 1",
    );
    expect(app.view.max_depth).toBeNull();
    expect(app.view.min_contribution).toBeNull();
    e.maxDepth.value = "64";
    e.minContribution.value = "1";
    e.maxDepth.dispatchEvent(new Event("change"));
    expect(e.error.hidden).toBe(true);
    expect(app.view.max_depth).toBe(64);
  });

  it("term switches turn terms off, and reset brings the scene's settings back", async () => {
    const { app } = testApp();
    const e = settingsDom();
    new SettingsPanel(app, e);
    await open(app);
    await settle();
    const shadows = e.terms.querySelector<HTMLInputElement>("#term-shadows");
    expect(shadows?.checked).toBe(true);
    if (!shadows) return;
    shadows.checked = false;
    shadows.dispatchEvent(new Event("change"));
    expect(app.view.off).toEqual(["shadows"]);
    expect(app.optionsJson()).toContain('"shadows":false');
    e.reset.click();
    expect(app.view.off).toEqual([]);
    expect(shadows.checked).toBe(true);
  });

  it("settings changed elsewhere (a lab) show in the fields", async () => {
    const { app } = testApp();
    const e = settingsDom();
    new SettingsPanel(app, e);
    await open(app);
    await settle();
    app.applySettings({ epsilon: 0.5 });
    expect(e.epsilon.value).toBe("0.5");
  });
});

describe("ProblemsPanel", () => {
  it("lists the scene's errors under their heading and says error", async () => {
    const { app } = testApp();
    document.body.innerHTML = `<div id="p" hidden></div>`;
    const host = document.getElementById("p") as HTMLElement;
    new ProblemsPanel(app, host);
    expect(host.hidden).toBe(true);
    expect(host.dataset.state).toBe("ok");
    await open(app);
    await settle();
    await app.useScene('{"bad": 1}');
    await settle();
    expect(host.hidden).toBe(false);
    expect(host.dataset.state).toBe("error");
    expect(host.querySelector("h4")?.textContent).toBe("The edited scene has errors");
    expect(host.querySelector("li")?.textContent).toBe("objects[0].radius: must be > 0");
  });

  it("a link problem is a warning", () => {
    const { app } = testApp();
    document.body.innerHTML = `<div id="p" hidden></div>`;
    const host = document.getElementById("p") as HTMLElement;
    new ProblemsPanel(app, host);
    app.addUrlProblem("pixel=x: expected X,Y");
    expect(host.dataset.state).toBe("warning");
    expect(host.textContent).toContain("Ignored in the link");
  });
});
