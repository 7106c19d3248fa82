// asgism serve: load the paper scene, run, drag an obstacle onto the drawn path, run
// again: the path and the table change.
"use strict";
const test = require("node:test");
const assert = require("node:assert/strict");
const { launch, shotPath, startServer, stopServer, canvasHash } = require("../lib.js");

// Fast controllers keep the suite short; the page lists whatever the server knows.
const PICK = ["asg-ism/look-ahead", "apf", "smc"];

test("playground: drag an obstacle onto the path, run, the results change", async () => {
  const server = await startServer();
  const { context, close } = await launch();
  const errors = [];
  try {
    const page = await context.newPage();
    page.on("pageerror", (e) => errors.push(e.message));
    await page.goto(server.url);
    await page.waitForFunction(() => window.playground && window.playground.ready);
    const names = await page.evaluate(() => window.playground.names);
    for (const n of PICK) assert.ok(names.includes(n), `${n} is offered`);
    for (const n of names) {
      await page.locator(`input[data-controller='${n}']`).setChecked(PICK.includes(n));
    }
    await page.click("#run");
    await page.waitForFunction(() => window.playground.runs === 1 && !window.playground.abort, null, { timeout: 60000 });
    const first = await page.evaluate(() => ({
      table: window.playground.lastTable,
      path: window.playground.last.replay.runs[0].frames.x.slice(),
      controllers: window.playground.last.controllers,
    }));
    assert.deepEqual(first.controllers, PICK);
    // Each controller's path was drawn as soon as its run arrived, before the answer.
    assert.equal(await page.evaluate(() => window.playground.partialDraws), PICK.length);
    assert.equal(await page.locator("#table tr").count(), 1 + PICK.length);
    const drawn1 = await canvasHash(page, "#editor");

    // Drag obstacle #2 (the ellipse at (14, 7)) onto the look-ahead path, 40 % along.
    const pos = await page.evaluate(() => {
      const pg = window.playground, f = pg.last.replay.runs[0].frames;
      const i = Math.floor(f.x.length * 0.4);
      const o = pg.file.obstacles[1];
      return { from: pg.toPx(o.center[0], o.center[1]), to: pg.toPx(f.x[i], f.y[i]), center: o.center.slice() };
    });
    const box = await page.locator("#editor").boundingBox();
    await page.mouse.move(box.x + pos.from[0], box.y + pos.from[1]);
    await page.mouse.down();
    await page.mouse.move(box.x + (pos.from[0] + pos.to[0]) / 2, box.y + (pos.from[1] + pos.to[1]) / 2, { steps: 5 });
    await page.mouse.move(box.x + pos.to[0], box.y + pos.to[1], { steps: 5 });
    await page.mouse.up();
    const moved = await page.evaluate(() => window.playground.file.obstacles[1].center);
    assert.notDeepEqual(moved, pos.center, "the obstacle moved");

    await page.click("#run");
    await page.waitForFunction(() => window.playground.runs === 2 && !window.playground.abort, null, { timeout: 60000 });
    const second = await page.evaluate(() => ({
      table: window.playground.lastTable,
      path: window.playground.last.replay.runs[0].frames.x.slice(),
    }));
    assert.notEqual(second.table, first.table, "the table changed");
    assert.notDeepEqual(second.path, first.path, "the path changed");
    assert.notEqual(await canvasHash(page, "#editor"), drawn1, "the drawing changed");
    await page.screenshot({ path: shotPath("playground.png"), fullPage: true });
  } finally {
    await close();
    stopServer(server);
  }
  assert.deepEqual(errors, [], "no script errors");
});
