// Issue #30's features: per-run show/hide and solo, the readout of every run at the
// cursor and at the hovered time, the shared link (open it in a new page: same scene,
// same results), PNG and WebM export (decoded back by the browser), and axe-core's
// contrast check with 0 violations on the playground and on compare.html.
"use strict";
const { test, before, after } = require("node:test");
const assert = require("node:assert/strict");
const fs = require("node:fs");
const os = require("node:os");
const path = require("node:path");
const { execFileSync } = require("node:child_process");
const { ASGISM, launch, startServer, stopServer, canvasHash } = require("../lib.js");

const AXE = fs.readFileSync(require.resolve("axe-core/axe.min.js"), "utf8");
let server, browser, compareDir;
before(async () => { server = await startServer(); browser = await launch(); });
after(async () => { await browser.close(); stopServer(server); if (compareDir) fs.rmSync(compareDir, { recursive: true, force: true }); });

async function playground(pick, url) {
  const page = await browser.context.newPage();
  const errors = [];
  page.on("pageerror", (e) => errors.push(e.message));
  await page.goto(url || server.url);
  await page.waitForFunction(() => window.playground && window.playground.ready);
  if (pick) {
    const names = await page.evaluate(() => window.playground.names);
    for (const n of names) await page.locator(`input[data-controller='${n}']`).setChecked(pick.includes(n));
  }
  return { page, errors };
}
async function runOnce(page, n) {
  await page.click("#run");
  await page.waitForFunction((k) => window.playground.runs === k && !window.playground.abort, n, { timeout: 60000 });
}
const summaries = (page) => page.evaluate(() => window.playground.last.runs.map((r) => {
  const s = Object.assign({}, r.summary); delete s.mean_update_ns; return [r.controller, s];
}));

test("show/hide, solo and the readout of every run", async () => {
  const { page, errors } = await playground(["asg-ism/full-state", "smc", "apf"]);
  await runOnce(page, 1);
  const panel = "#viewer .asg-panel";
  const all = await canvasHash(page, panel);
  // Untick full-state: hidden, the torque panel redrawn (rescaled to the others).
  await page.locator("#viewer input[data-run='0']").setChecked(false);
  assert.deepEqual(await page.evaluate(() => window.playground.viewer.hidden), [true, false, false]);
  assert.notEqual(await canvasHash(page, panel), all, "the panel changed");
  assert.equal(await page.locator("#viewer .asg-readout tr").count(), 1 + 2, "the readout lists the shown runs");
  // Solo apf, then solo again shows every run.
  const k = await page.evaluate(() => window.playground.viewer.data.runs.findIndex((r) => r.label === "apf"));
  await page.locator(`#viewer button.asg-solo[data-run='${k}']`).click();
  assert.deepEqual(await page.evaluate(() => window.playground.viewer.hidden.map((h) => !h)), [0, 1, 2].map((j) => j === k));
  await page.locator(`#viewer button.asg-solo[data-run='${k}']`).click();
  assert.deepEqual(await page.evaluate(() => window.playground.viewer.hidden), [false, false, false]);
  assert.equal(await canvasHash(page, panel), all, "every run drawn again as before");
  // Hover the middle of a panel: the readout gives every run's values at that time,
  // the same as the data at that time.
  await page.locator(panel).first().scrollIntoViewIfNeeded();
  const box = await page.locator(panel).first().boundingBox();
  await page.mouse.move(box.x + box.width / 2, box.y + box.height / 2);
  const cap = await page.textContent("#viewer .asg-readout caption");
  const m = cap.match(/hovered time t = ([0-9.]+) s/);
  assert.ok(m, cap);
  const t = parseFloat(m[1]);
  assert.ok(t > 5, `the middle of the panel is a later time (${t})`);
  const rows = await page.$$eval("#viewer .asg-readout tr", (trs) => trs.slice(1).map((tr) => [...tr.children].map((td) => td.textContent)));
  assert.equal(rows.length, 3);
  const expect = await page.evaluate((t) => window.playground.viewer.valuesAt(t), t);
  rows.forEach((r, j) => {
    assert.equal(r[0], expect[j].label);
    assert.ok(Math.abs(parseFloat(r[1]) - expect[j].values.x) < 0.01, `x of ${r[0]}`);
  });
  await page.mouse.move(1, 1);
  assert.match(await page.textContent("#viewer .asg-readout caption"), /at the cursor t = /);
  assert.deepEqual(errors, []);
  await page.close();
});

test("a shared link opens the same scene with the same results, and the scene stays out of the requests", async () => {
  const { page, errors } = await playground(["smc", "apf"]);
  await page.click("#add-circle");
  await page.fill("#goal-x", "7");
  await page.dispatchEvent("#goal-x", "change");
  await page.click("#share");
  const url = await page.inputValue("#share-url");
  assert.match(url, /#scene=[A-Za-z0-9_-]+$/);
  await runOnce(page, 1);
  const file = await page.evaluate(() => window.playground.file);
  const first = await summaries(page);
  const requests = [];
  const other = await playground(null, url);
  other.page.on("request", (r) => requests.push(r.url()));
  assert.deepEqual(await other.page.evaluate(() => window.playground.file), file, "same scene");
  await runOnce(other.page, 1);
  assert.deepEqual(await summaries(other.page), first, "same results");
  for (const u of requests) assert.ok(!u.includes("scene="), `no request carries the fragment (${u})`);
  assert.deepEqual(errors.concat(other.errors), []);
  await page.close(); await other.page.close();
});

test("PNG and WebM export: non-empty files of the right type that the browser decodes", async () => {
  const { page, errors } = await playground(["smc"]);
  await page.fill("#duration", "4");
  await runOnce(page, 1);
  const png = await page.evaluate(async () => {
    const b = await window.playground.viewer.exportPng(), img = await createImageBitmap(b);
    return { size: b.size, type: b.type, w: img.width, cw: window.playground.viewer.sceneCanvas.width };
  });
  assert.ok(png.size > 1000, `PNG of ${png.size} bytes`);
  assert.equal(png.type, "image/png");
  assert.equal(png.w, png.cw, "decoded at the canvas' size");
  const webm = await page.evaluate(async () => {
    const v = window.playground.viewer;
    v.setSpeed(2);
    const b = await v.recordWebm();
    const video = document.createElement("video");
    video.muted = true; video.src = URL.createObjectURL(b);
    const ok = await new Promise((res) => { video.onloadeddata = () => res(true); video.onerror = () => res(false); });
    return { size: b.size, type: b.type, decoded: ok, w: video.videoWidth };
  });
  assert.ok(webm.size > 1000, `WebM of ${webm.size} bytes`);
  assert.equal(webm.type, "video/webm");
  assert.equal(webm.decoded, true, "the browser decodes it");
  assert.ok(webm.w > 0, "with a frame size");
  // The buttons download the same kinds of files.
  const dl = page.waitForEvent("download");
  await page.click("#viewer .asg-png");
  assert.match((await dl).suggestedFilename(), /^replay-t[0-9.]+s\.png$/);
  assert.deepEqual(errors, []);
  await page.close();
});

async function axe(page) {
  await page.addScriptTag({ content: AXE });
  return page.evaluate(async () => {
    const r = await window.axe.run(document, { runOnly: { type: "tag", values: ["wcag2a", "wcag2aa"] } });
    return r.violations.map((v) => v.id + ": " + v.nodes.slice(0, 3).map((n) => n.target.join(" ") + " (" + n.failureSummary.replace(/\s+/g, " ").slice(0, 200) + ")").join(", "));
  });
}

test("axe-core: 0 violations (WCAG 2 A and AA, contrast included) on the playground and compare.html", async () => {
  const { page } = await playground(["asg-ism/look-ahead", "smc", "apf", "cbf"]);
  await runOnce(page, 1);
  assert.deepEqual(await axe(page), [], "playground");
  await page.click("#add-circle");
  assert.deepEqual(await axe(page), [], "playground with a stale result");
  await page.close();
  compareDir = fs.mkdtempSync(path.join(os.tmpdir(), "asgism-e2e-cmp-"));
  execFileSync(ASGISM, ["compare", "--set", "simulation.duration=10", "--out", compareDir], { stdio: ["ignore", "ignore", "pipe"] });
  const p2 = await browser.context.newPage();
  await p2.goto("file://" + path.join(compareDir, "compare.html"));
  await p2.waitForFunction(() => window.asgReplay !== undefined);
  assert.deepEqual(await axe(p2), [], "compare.html");
  await p2.close();
});

test("pan, zoom, fit and follow in the replay", async () => {
  const { page, errors } = await playground(["smc", "apf"]);
  await runOnce(page, 1);
  const v0 = await page.evaluate(() => window.playground.viewer.view);
  const h0 = await canvasHash(page, "#viewer .asg-scene");
  await page.click("#viewer .asg-zoom-in");
  const v1 = await page.evaluate(() => window.playground.viewer.view);
  assert.ok(Math.abs(v1.s / v0.s - 1.5) < 1e-9, "zoomed ×1.5");
  assert.notEqual(await canvasHash(page, "#viewer .asg-scene"), h0, "redrawn");
  // Drag 100 px to the right: the centre moves 100 px / s to the left.
  const box = await page.locator("#viewer .asg-scene").boundingBox();
  await page.mouse.move(box.x + 200, box.y + 200);
  await page.mouse.down();
  await page.mouse.move(box.x + 300, box.y + 200, { steps: 4 });
  await page.mouse.up();
  const v2 = await page.evaluate(() => window.playground.viewer.view);
  assert.ok(Math.abs((v1.cx - v2.cx) * v1.s - 100) < 1, `panned (${v1.cx} → ${v2.cx})`);
  await page.click("#viewer .asg-fit");
  assert.deepEqual(await page.evaluate(() => window.playground.viewer.view), v0, "fit restores the view");
  assert.equal(await canvasHash(page, "#viewer .asg-scene"), h0, "and the drawing");
  // Follow run 0: the view centres on its vehicle.
  await page.selectOption("#viewer .asg-follow", "0");
  await page.evaluate(() => window.playground.viewer.seek(10));
  const f = await page.evaluate(() => { const v = window.playground.viewer, p = AsgReplay.poseAt(v.data.runs[0], 10); return [v.view, p]; });
  assert.ok(Math.abs(f[0].cx - f[1].x) < 1e-9 && Math.abs(f[0].cy - f[1].y) < 1e-9, "centred on the followed vehicle");
  assert.deepEqual(errors, []);
  await page.close();
});
