// A long run in the playground shows its progress and Cancel stops it on the server:
// with one simulating place (--max-concurrent 1), a request that could not start
// while the cancelled one ran gets a place again right after Cancel.
"use strict";
const test = require("node:test");
const assert = require("node:assert/strict");
const { launch, shotPath, startServer, stopServer } = require("../lib.js");

test("playground: a long run shows progress and Cancel stops the server's work", async () => {
  const server = await startServer(["--max-concurrent", "1"]);
  const { context, close } = await launch();
  const errors = [];
  try {
    const page = await context.newPage();
    page.on("pageerror", (e) => errors.push(e.message));
    await page.goto(server.url);
    await page.waitForFunction(() => window.playground && window.playground.ready);
    const names = await page.evaluate(() => window.playground.names);
    const pick = ["asg-ism/look-ahead", "cbf"];
    for (const n of names) await page.locator(`input[data-controller='${n}']`).setChecked(pick.includes(n));
    // 2 × 2 × 10⁶ steps: minutes of work, far below the server's step cap.
    await page.fill("#duration", "2000");
    await page.dispatchEvent("#duration", "change");
    await page.click("#run");
    // Progress: events arrive, the bar moves, the status shows a percentage.
    await page.waitForFunction(() => {
      const p = window.playground.progress;
      return p && p.events >= 3 && p.done.some((d) => d > 0) && document.getElementById("progress").value > 0;
    }, null, { timeout: 60000 });
    assert.match(await page.textContent("#status"), /running 2 controller\(s\)… \d+ %/);
    assert.equal(await page.isVisible("#progress"), true);
    assert.equal(await page.isEnabled("#cancel"), true);
    await page.screenshot({ path: shotPath("progress.png"), fullPage: true });
    // While it runs the only place is taken.
    const busy = await page.evaluate(() => fetch("/api/run", { method: "POST", body: JSON.stringify({ trajectories: false, overrides: { "simulation.duration": 0.5 } }) }).then((r) => r.status));
    assert.equal(busy, 503);
    await page.click("#cancel");
    await page.waitForFunction(() => !window.playground.abort && window.playground.cancelled === 1);
    assert.equal(await page.textContent("#status"), "cancelled");
    assert.equal(await page.isVisible("#progress"), false);
    // The server stopped the runs: the place is free again (the runs had minutes left).
    const freed = await page.evaluate(async () => {
      for (let k = 0; k < 100; k++) {
        const r = await fetch("/api/run", { method: "POST", body: JSON.stringify({ trajectories: false, overrides: { "simulation.duration": 0.5 } }) });
        if (r.status === 200) return k;
        await new Promise((ok) => setTimeout(ok, 100));
      }
      return -1;
    });
    assert.ok(freed >= 0, "the cancelled runs still hold the server's place");
    // And a normal run still works.
    await page.fill("#duration", "5");
    await page.dispatchEvent("#duration", "change");
    await page.click("#run");
    await page.waitForFunction(() => window.playground.runs === 1 && !window.playground.abort, null, { timeout: 60000 });
    assert.match(await page.textContent("#status"), /^done in \d+ ms$/);
  } finally {
    await close();
    stopServer(server);
  }
  assert.deepEqual(errors, [], "no script errors");
});
