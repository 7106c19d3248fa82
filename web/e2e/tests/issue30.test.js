// Issue #30's bugs, one test each (each failed on the code before the fix), on one
// server: a result whose scene changed during its run, Load and old results, the
// replay's keys in the playground, the slider under the keys, apf's colour, an
// obstacle over the start, the CLI's warnings, the minor ones (footprint 0, an empty
// Duration, the Play button's width, lock files) and the screen ones (devicePixelRatio,
// 390 px, touch, Delete and keyboard editing, the wheel).
"use strict";
const { test, before, after } = require("node:test");
const assert = require("node:assert/strict");
const fs = require("node:fs");
const os = require("node:os");
const path = require("node:path");
const { ROOT, launch, startServer, stopServer, asgismRun } = require("../lib.js");

let server;
before(async () => { server = await startServer(); });
after(() => stopServer(server));

/** A fresh page on the playground with only `pick` ticked; also returns the script errors. */
async function playground(pick, extra) {
  const b = await launch(extra);
  const page = await b.context.newPage();
  const errors = [];
  page.on("pageerror", (e) => errors.push(e.message));
  await page.goto(server.url);
  await page.waitForFunction(() => window.playground && window.playground.ready);
  const names = await page.evaluate(() => window.playground.names);
  for (const n of names) await page.locator(`input[data-controller='${n}']`).setChecked(pick.includes(n));
  return { page, errors, close: b.close };
}
async function runOnce(page, n) {
  await page.click("#run");
  await page.waitForFunction((k) => window.playground.runs === k && !window.playground.abort, n, { timeout: 60000 });
}
/** Adds a circle obstacle (m) through the page's own edit path. */
async function addCircle(page, x, y, r) {
  await page.click("#add-circle");
  await page.evaluate(([x, y, r]) => {
    const pg = window.playground, o = pg.file.obstacles[pg.file.obstacles.length - 1];
    o.center = [x, y]; o.radius = r;
  }, [x, y, r]);
}

let replayDir;
function replayFile() {
  if (!replayDir) {
    replayDir = fs.mkdtempSync(path.join(os.tmpdir(), "asgism-e2e-i30-"));
    asgismRun([path.join(ROOT, "scenarios", "paper-lookahead.toml"), "--set", "simulation.duration=20"], path.join(replayDir, "o"));
  }
  return path.join(replayDir, "o", "replay.html");
}
after(() => { if (replayDir) fs.rmSync(replayDir, { recursive: true, force: true }); });

test("bug 1: an edit during a run leaves its result stale", async () => {
  const { page, errors, close } = await playground(["smc"]);
  try {
    // Hold the request until the scene has been edited, as a drag during a long run.
    let release;
    const gate = new Promise((ok) => { release = ok; });
    await page.route("**/api/compare/stream", async (route) => { await gate; await route.continue(); });
    await page.click("#run");
    await page.waitForFunction(() => !!window.playground.abort);
    const pos = await page.evaluate(() => {
      const pg = window.playground, o = pg.file.obstacles[1];
      return { from: pg.toPx(o.center[0], o.center[1]), to: pg.toPx(12, 3) };
    });
    const box = await page.locator("#editor").boundingBox();
    await page.mouse.move(box.x + pos.from[0], box.y + pos.from[1]);
    await page.mouse.down();
    await page.mouse.move(box.x + pos.to[0], box.y + pos.to[1], { steps: 6 });
    await page.mouse.up();
    release();
    await page.waitForFunction(() => window.playground.runs === 1 && !window.playground.abort, null, { timeout: 60000 });
    assert.equal(await page.evaluate(() => window.playground.stale), true, "the result is stale");
    assert.equal(await page.locator("#table table.stale").count(), 1, "the table is greyed");
    assert.equal(await page.locator("#stale-note").isVisible(), true, "the page says why");
    assert.deepEqual(errors, []);
  } finally { await close(); }
});

test("bug 2: Load clears the old results", async () => {
  const { page, errors, close } = await playground(["smc"]);
  try {
    await runOnce(page, 1);
    assert.equal(await page.locator("#viewer canvas").count() > 0, true);
    await page.selectOption("#scene-select", "cluttered");
    await page.click("#load");
    await page.waitForFunction(() => window.playground.file && window.playground.file.name !== "paper" && !window.playground.last);
    assert.equal(await page.locator("#viewer canvas").count(), 0, "no old replay");
    assert.equal(await page.textContent("#status"), "", "no old 'done in'");
    assert.equal(await page.locator("#export-csv").isDisabled(), true, "no CSV of nothing");
    assert.equal(await page.textContent("#table"), "");
    assert.deepEqual(errors, []);
  } finally { await close(); }
});

test("bug 3: after Run, Space plays the playground's replay and does not run again", async () => {
  const { page, errors, close } = await playground(["smc"]);
  try {
    await runOnce(page, 1);
    await page.keyboard.press("Space");
    await page.waitForTimeout(300);
    assert.equal(await page.evaluate(() => window.playground.viewer.playing), true, "Space plays");
    assert.equal(await page.evaluate(() => window.playground.runs), 1, "no second run");
    assert.equal(await page.evaluate(() => !!window.playground.abort), false);
    assert.deepEqual(errors, []);
  } finally { await close(); }
});

test("bug 4: replay.html: after a slider drag, Space moves the thumb with the time", async () => {
  const b = await launch();
  try {
    const page = await b.context.newPage();
    await page.goto("file://" + replayFile());
    await page.waitForFunction(() => window.asgReplay !== undefined);
    await page.locator(".asg-slider").fill("2");
    await page.locator(".asg-slider").focus();
    await page.keyboard.press("Space");
    await page.waitForTimeout(400);
    await page.keyboard.press("Space");
    const t = await page.evaluate(() => window.asgReplay.t);
    assert.ok(t > 2.1, `time went on (${t})`);
    const v = parseFloat(await page.locator(".asg-slider").inputValue());
    assert.ok(Math.abs(v - t) < 0.02, `thumb ${v} at the time ${t}`);
  } finally { await b.close(); }
});

/** sRGB distance of two #rrggbb colours. */
function dist(a, b) {
  const p = (c) => [1, 3, 5].map((i) => parseInt(c.slice(i, i + 2), 16));
  const x = p(a), y = p(b);
  return Math.hypot(x[0] - y[0], x[1] - y[1], x[2] - y[2]);
}

test("bug 5: apf is not the collision red, and a controller's colour does not depend on the others", async () => {
  const { page, errors, close } = await playground(["apf"]);
  try {
    await runOnce(page, 1);
    const alone = await page.evaluate(() => { const v = window.playground.viewer; return AsgReplay.COLORS[v.slotOf(0)]; });
    const collision = await page.evaluate(() => AsgReplay.COLLISION);
    assert.ok(dist(alone, collision) > 120, `apf ${alone} far from the collision red ${collision}`);
    const all = await page.evaluate(() => AsgReplay.COLORS);
    for (const c of all) assert.ok(dist(c, collision) > 90, `${c} is not the collision red`);
    await page.locator("input[data-controller='asg-ism/full-state']").setChecked(true);
    await page.locator("input[data-controller='smc']").setChecked(true);
    await runOnce(page, 2);
    const withOthers = await page.evaluate(() => {
      const v = window.playground.viewer, k = v.data.runs.findIndex((r) => r.label === "apf");
      return AsgReplay.COLORS[v.slotOf(k)];
    });
    assert.equal(withOthers, alone, "apf keeps its colour");
    assert.deepEqual(errors, []);
  } finally { await close(); }
});

test("bug 6: an obstacle over the start refuses asg-ism-safe only; the others run", async () => {
  const { page, errors, close } = await playground(["smc", "asg-ism-safe", "apf"]);
  try {
    const start = await page.evaluate(() => [window.playground.file.start.x, window.playground.file.start.y]);
    await addCircle(page, start[0], start[1], 0.5);
    await runOnce(page, 1);
    assert.equal(await page.textContent("#error"), "", "no error");
    assert.deepEqual(await page.evaluate(() => window.playground.last.controllers), ["apf", "smc"], "in registry order, asg-ism-safe left out");
    const row = page.locator("#table tr.refused");
    assert.equal(await row.count(), 1);
    assert.match(await row.textContent(), /asg-ism-safe.*refused: .*asg-ism-safe/);
    assert.equal(await page.locator("#table tr").count(), 4, "header, two runs, one refused row");
    assert.deepEqual(errors, []);
  } finally { await close(); }
});

test("bug 7: the CLI's warnings reach the page (goal inside an obstacle)", async () => {
  const { page, errors, close } = await playground(["smc"]);
  try {
    const goal = await page.evaluate(() => [window.playground.file.goal.x, window.playground.file.goal.y]);
    await addCircle(page, goal[0], goal[1], 1);
    await runOnce(page, 1);
    assert.match(await page.textContent("#warnings"), /warning: goal = \(8, 13\) is inside obstacles\[3\]/);
    assert.deepEqual(errors, []);
  } finally { await close(); }
});

test("bug 8: footprint 0 stays 0 (said), an empty Duration is refused, Play does not move the slider, no lock files", async () => {
  const { page, errors, close } = await playground(["smc"]);
  try {
    assert.equal(await page.inputValue("#footprint"), "0", "the paper's own footprint");
    assert.match(await page.textContent("#footprint-note"), /asgism compare's default 0\.2 m/);
    const dl = page.waitForEvent("download");
    await page.click("#export-toml");
    const text = fs.readFileSync(await (await dl).path(), "utf8");
    assert.match(text, /footprint_radius = 0\.0/, "the export keeps 0");
    await page.fill("#duration", "");
    await page.click("#run");
    assert.match(await page.textContent("#error"), /Duration \(s\): "" is not a number/);
    assert.deepEqual(await page.evaluate(() => [!!window.playground.abort, window.playground.runs]), [false, 0], "nothing ran");
    await page.fill("#duration", "20");
    await runOnce(page, 1);
    const x0 = (await page.locator("#viewer .asg-slider").boundingBox()).x;
    await page.click("#viewer .asg-play");
    const x1 = (await page.locator("#viewer .asg-slider").boundingBox()).x;
    assert.equal(x1, x0, "the slider stays put when Play becomes Pause");
    assert.deepEqual(errors, []);
  } finally { await close(); }
  const file = replayFile();
  assert.deepEqual(fs.readdirSync(path.dirname(file)).filter((n) => n.startsWith(".asgism")), [], "no lock file left");
});

test("bug 9: devicePixelRatio 2 draws at 2×, 390 px has no horizontal scroll", async () => {
  const { page, errors, close } = await playground(["smc", "apf"], { viewport: { width: 390, height: 800 }, deviceScaleFactor: 2 });
  try {
    await runOnce(page, 1);
    const sizes = await page.evaluate(() => [...document.querySelectorAll("canvas")].map((c) => [c.width, c.getBoundingClientRect().width, c.width / parseFloat(c.style.width)]));
    for (const [w, , r] of sizes) assert.equal(r, 2, `backing store at 2× (${w})`);
    const scroll = await page.evaluate(() => [document.documentElement.scrollWidth, window.innerWidth]);
    assert.ok(scroll[0] <= scroll[1], `no horizontal scroll (${scroll})`);
    assert.deepEqual(errors, []);
  } finally { await close(); }
  const b = await launch({ viewport: { width: 390, height: 800 }, deviceScaleFactor: 2 });
  try {
    const page = await b.context.newPage();
    await page.goto("file://" + replayFile());
    await page.waitForFunction(() => window.asgReplay !== undefined);
    const cv = await page.evaluate(() => { const c = window.asgReplay.sceneCanvas; return c.width / parseFloat(c.style.width); });
    assert.equal(cv, 2);
    const scroll = await page.evaluate(() => [document.documentElement.scrollWidth, window.innerWidth]);
    assert.ok(scroll[0] <= scroll[1], `replay.html: no horizontal scroll (${scroll})`);
  } finally { await b.close(); }
});

test("bug 9: touch drag moves the start; keyboard: Tab to the editor, arrows move, Delete deletes; the wheel scrolls", async () => {
  const { page, errors, close } = await playground(["smc"], { hasTouch: true });
  try {
    // Touch: drag the start by 60 px to the right.
    const sp = await page.evaluate(() => { const pg = window.playground; return pg.toPx(pg.file.start.x, pg.file.start.y); });
    const box = await page.locator("#editor").boundingBox();
    const cdp = await page.context().newCDPSession(page);
    const at = (dx) => [{ x: box.x + sp[0] + dx, y: box.y + sp[1] }];
    await cdp.send("Input.dispatchTouchEvent", { type: "touchStart", touchPoints: at(0) });
    for (let k = 1; k <= 6; k++) await cdp.send("Input.dispatchTouchEvent", { type: "touchMove", touchPoints: at(10 * k) });
    await cdp.send("Input.dispatchTouchEvent", { type: "touchEnd", touchPoints: [] });
    const moved = await page.evaluate(() => window.playground.file.start.x);
    assert.ok(moved > -8 + 1, `the start moved right by touch (x = ${moved})`);

    // Keyboard only: Tab until the editor has focus.
    await page.evaluate(() => document.activeElement && document.activeElement.blur());
    let k = 0;
    while (k++ < 60 && !(await page.evaluate(() => document.activeElement && document.activeElement.id === "editor"))) await page.keyboard.press("Tab");
    assert.equal(await page.evaluate(() => document.activeElement.id), "editor", "Tab reaches the editor");
    await page.keyboard.press("]");
    const sel = await page.evaluate(() => window.playground.sel);
    const c0 = await page.evaluate((s) => window.playground.file.obstacles[s].center.slice(), sel);
    await page.keyboard.press("Shift+ArrowRight");
    await page.keyboard.press("ArrowUp");
    const c1 = await page.evaluate((s) => window.playground.file.obstacles[s].center.slice(), sel);
    assert.ok(Math.abs(c1[0] - c0[0] - 1) < 1e-9 && Math.abs(c1[1] - c0[1] - 0.1) < 1e-9, `moved by (1, 0.1): ${c0} → ${c1}`);
    const n = await page.evaluate(() => window.playground.file.obstacles.length);
    await page.keyboard.press("Delete");
    assert.equal(await page.evaluate(() => window.playground.file.obstacles.length), n - 1, "Delete deletes");
    await page.keyboard.press("Control+z");
    assert.equal(await page.evaluate(() => window.playground.file.obstacles.length), n, "Ctrl+Z undoes");

    // The wheel over the editor with an obstacle selected scrolls the page, not the obstacle.
    await page.setViewportSize({ width: 1280, height: 500 });
    const before = await page.evaluate((s) => JSON.stringify(window.playground.file.obstacles[s]), sel);
    const b2 = await page.locator("#editor").boundingBox();
    await page.mouse.move(b2.x + 100, b2.y + 100);
    await page.mouse.wheel(0, 200);
    await page.waitForTimeout(300);
    assert.equal(await page.evaluate((s) => JSON.stringify(window.playground.file.obstacles[s]), sel), before, "the wheel leaves the obstacle");
    assert.ok((await page.evaluate(() => window.scrollY)) > 0, "the page scrolled");
    assert.deepEqual(errors, []);
  } finally { await close(); }
});
