// replay.html written by `asgism run`, opened from disk: the canvases draw, time
// advances while playing and stops when paused, the keys and the slider seek.
"use strict";
const test = require("node:test");
const assert = require("node:assert/strict");
const fs = require("node:fs");
const os = require("node:os");
const path = require("node:path");
const { ROOT, launch, shotPath, asgismRun, inkedPixels, canvasHash } = require("../lib.js");

test("replay.html from disk draws and plays", async () => {
  const out = fs.mkdtempSync(path.join(os.tmpdir(), "asgism-e2e-run-"));
  asgismRun([path.join(ROOT, "scenarios", "paper-lookahead.toml")], out);
  const file = path.join(out, "replay.html");
  assert.ok(fs.statSync(file).size < 1_000_000, "replay.html under 1 MB");
  const { context, close } = await launch();
  const errors = [];
  const requests = [];
  try {
    const page = await context.newPage();
    page.on("pageerror", (e) => errors.push(e.message));
    page.on("request", (r) => { if (!r.url().startsWith("file:")) requests.push(r.url()); });
    await page.goto("file://" + file);
    await page.waitForFunction(() => window.asgReplay !== undefined);
    // Everything drawn: the scene (obstacles, trail, vehicle), the four panels of the
    // control and the five of the motion.
    assert.ok((await inkedPixels(page, ".asg-scene")) > 20000, "the scene canvas draws");
    const panels = await page.$$(".asg-panel");
    assert.equal(panels.length, 9);
    for (const p of panels) assert.ok((await inkedPixels(page, p)) > 3000, "a panel draws");
    const tEnd = await page.evaluate(() => window.asgReplay.tEnd);
    assert.ok(tEnd > 59, `the run lasts 60 s (${tEnd})`);
    assert.equal(await page.evaluate(() => window.asgReplay.t), 0);
    const before = await canvasHash(page, ".asg-scene");

    // Space plays at ×16: time advances, the vehicle moves.
    await page.selectOption(".asg-speed", "16");
    await page.locator("body").press("Space");
    await page.waitForTimeout(600);
    const t1 = await page.evaluate(() => window.asgReplay.t);
    assert.ok(t1 > 1, `time advanced while playing (${t1} s)`);
    assert.equal(await page.evaluate(() => window.asgReplay.playing), true);
    assert.notEqual(await canvasHash(page, ".asg-scene"), before, "the scene was redrawn");
    // Space pauses: time stays.
    await page.locator("body").press("Space");
    const t2 = await page.evaluate(() => window.asgReplay.t);
    await page.waitForTimeout(300);
    assert.equal(await page.evaluate(() => window.asgReplay.t), t2, "paused");
    // Arrows seek by 1 s, Home goes back to 0.
    await page.locator("body").press("ArrowRight");
    assert.ok(Math.abs((await page.evaluate(() => window.asgReplay.t)) - (t2 + 1)) < 1e-9);
    await page.locator("body").press("Home");
    assert.equal(await page.evaluate(() => window.asgReplay.t), 0);
    // The slider seeks; the time label follows.
    await page.locator(".asg-slider").fill("20");
    assert.equal(await page.evaluate(() => window.asgReplay.t), 20);
    assert.match(await page.textContent(".asg-time"), /^20\.00 \/ 60\.00 s$/);
    // Collisions of this run are marked.
    const marks = await page.evaluate(() => window.asgReplay.data.runs[0].collisions.length);
    assert.ok(marks > 0, "the look-ahead run's obstacle entries are in the data");
    await page.screenshot({ path: shotPath("replay.png"), fullPage: true });
  } finally {
    await close();
    fs.rmSync(out, { recursive: true, force: true });
  }
  assert.deepEqual(errors, [], "no script errors");
  assert.deepEqual(requests, [], "no network requests");
});
