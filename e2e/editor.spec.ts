// The scene editor (CodeMirror, web/src/edit/codeEditor.ts): the core's diagnostics at their line and
// column, search, completion of the format's fields and the scene's material names, undo/redo,
// bracket matching and folding — typed with the keyboard as a user does.
import { expect, test, waitRendered } from "./fixtures";
import { openSceneEditor, sceneEditorContent, sceneText, setSceneText } from "./helpers";

const SCENE = `{
  "camera": { "eye": [0, 0.5, 5], "target": [0, 0, 0], "up": [0, 1, 0], "fov_y_deg": 40, "width": 160, "height": 120 },
  "materials": {
    "glass": { "specular": 0.1, "transmission": 0.9, "ior": 1.5 },
    "clay": { "ambient": 0.2, "diffuse": [0.8, 0.3, 0.2] }
  },
  "ambient": 0.3,
  "lights": [{ "position": [5, 8, 5], "color": 0.8 }],
  "objects": [
    { "type": "sphere", "center": [0, 0, 0], "radius": 1 },
    { "type": "plane", "point": [0, -1, 0], "normal": [0, 1, 0], "material": "clay" }
  ]
}`;
const SPHERE_LINE = 10;

test("the editor marks the core's errors at their line and column, searches, completes, undoes, folds", async ({
  page,
}) => {
  await page.goto("./?lesson=ray-casting");
  await waitRendered(page);
  await openSceneEditor(page);
  const status = page.getByTestId("editor-status");
  const editor = page.getByTestId("scene-editor");

  // a misspelt field: marked on its line, and underlined exactly where it is (its column)
  await setSceneText(page, SCENE.replace('"radius": 1', '"raduis": 1'));
  await expect(status).toHaveAttribute("data-state", "invalid");
  await expect(editor.getByTestId("error-line").first()).toHaveAttribute("data-line", String(SPHERE_LINE));
  const marked = editor.locator(".cm-lintRange-error");
  await expect(marked).not.toHaveCount(0);
  await expect(marked.filter({ hasText: '"raduis"' })).toHaveCount(1);
  await expect(sceneEditorContent(page)).toHaveAttribute("aria-invalid", "true");
  // the error list's "go to line" puts the cursor on it
  await page.getByTestId("editor-errors").getByTestId("goto-line").first().click();
  await expect(editor.locator(".cm-activeLine")).toContainText('"raduis": 1');

  // the sphere without a material: search for its radius (Ctrl-F), then complete the field and the name
  await setSceneText(page, SCENE);
  await expect(status).toHaveAttribute("data-state", "invalid");
  await expect(page.getByTestId("editor-errors")).toContainText("material");
  await sceneEditorContent(page).click();
  await page.keyboard.press("ControlOrMeta+f");
  const search = editor.locator(".cm-search input[name=search]");
  await expect(search).toBeFocused();
  await search.pressSequentially('"radius": 1');
  await search.press("Enter");
  await search.press("Escape");
  await expect(sceneEditorContent(page)).toBeFocused();
  await page.keyboard.press("ArrowRight");
  await page.keyboard.type(', "ma');
  const popup = editor.locator(".cm-tooltip-autocomplete");
  await expect(popup).toBeVisible();
  const options = popup.locator("li .cm-completionLabel");
  await expect(options).toHaveText(["material"]);
  // CodeMirror ignores keys for its `interactionDelay` (75 ms) after a completion list opens, so
  // that fast typing cannot pick by accident: a person reads the list first, and so does this test.
  const accept = async () => {
    await page.waitForTimeout(150);
    await page.keyboard.press("Enter");
  };
  await accept();
  await page.keyboard.type('"');
  await expect(options).toHaveText(["clay", "glass"]);
  await page.keyboard.type("gl");
  await expect(options).toHaveText(["glass"]);
  await accept();
  const completed = SCENE.replace('"radius": 1 }', '"radius": 1, "material": "glass" }');
  await expect.poll(() => sceneText(page)).toBe(completed);
  await expect(status).toHaveAttribute("data-state", "valid");
  await expect(page.getByTestId("lesson-title")).toContainText("edited scene");
  await waitRendered(page);

  // undo and redo (the editor's history)
  const walk = async (key: string, target: string) => {
    for (let i = 0; i < 12 && (await sceneText(page)) !== target; i++) await page.keyboard.press(key);
    return sceneText(page);
  };
  await page.keyboard.press("ControlOrMeta+z");
  await expect.poll(() => sceneText(page)).not.toBe(completed);
  expect(await walk("ControlOrMeta+z", SCENE)).toBe(SCENE);
  // redo: Ctrl-Y (Cmd-Shift-Z on a Mac)
  expect(await walk("Control+y", completed)).toBe(completed);
  await expect(status).toHaveAttribute("data-state", "valid");

  // the page's shortcut keys (N, B, H, P) are text in the editor
  await page.keyboard.press("ControlOrMeta+End");
  await page.keyboard.type("\nnbhp");
  await expect.poll(async () => (await sceneText(page)).endsWith("}\nnbhp")).toBe(true);
  await expect(page.locator("body")).not.toHaveClass(/presenter/);
  await expect(page.getByTestId("overlay-toggle")).toHaveAttribute("aria-pressed", "false");
  for (let i = 0; i < 5; i++) await page.keyboard.press("Backspace");
  await expect.poll(() => sceneText(page)).toBe(completed);
  await expect(status).toHaveAttribute("data-state", "valid");

  // bracket matching: the cursor after the sphere's closing brace marks it and its opening one
  await page.keyboard.press("End");
  await page.keyboard.press("ArrowLeft");
  await expect(editor.locator(".cm-matchingBracket")).toHaveCount(2);

  // folding: the materials block folds to a placeholder and opens again
  const foldMarkers = editor.locator(".cm-foldGutter .cm-gutterElement span[title='Fold line']");
  await expect(foldMarkers.first()).toBeAttached();
  const before = await editor.locator(".cm-line").count();
  await editor.locator(".cm-foldGutter .cm-gutterElement").nth(2).locator("span").click();
  await expect(editor.locator(".cm-foldPlaceholder")).toHaveCount(1);
  expect(await editor.locator(".cm-line").count()).toBeLessThan(before);
  // unfold everything from the keyboard (Ctrl-Alt-])
  await sceneEditorContent(page).focus();
  await page.keyboard.press("Control+Alt+BracketRight");
  await expect(editor.locator(".cm-foldPlaceholder")).toHaveCount(0);
  // folding changes only the view, not the text
  expect(await sceneText(page)).toBe(completed);
});
