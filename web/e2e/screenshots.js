// Remakes the README's screenshots in headless chromium from the current binary:
//   docs/replay.png      replay.html of scenarios/paper-lookahead.toml at t = 21 s
//   docs/playground.png  the playground after a Run of every controller on the paper scene
//   docs/maze.png        compare.html of scenarios/maps/maze.toml (the map under the runs)
// Usage: node web/e2e/screenshots.js (after `cd web/e2e && npm ci`; ASGISM=path to the
// binary, default target/release/asgism).
"use strict";
const fs = require("node:fs");
const os = require("node:os");
const path = require("node:path");
const { execFileSync } = require("node:child_process");
const { ROOT, ASGISM, launch, startServer, stopServer } = require("./lib.js");

const DOCS = path.join(ROOT, "docs");

async function main() {
  const tmp = fs.mkdtempSync(path.join(os.tmpdir(), "asgism-shots-"));
  const server = await startServer();
  const browser = await launch({ viewport: { width: 1240, height: 900 } });
  try {
    const page = await browser.context.newPage();
    // replay.html of the look-ahead paper scene at t = 21 s.
    const run = path.join(tmp, "run");
    execFileSync(ASGISM, ["run", path.join(ROOT, "scenarios/paper-lookahead.toml"), "--out", run], { stdio: "ignore" });
    await page.goto("file://" + path.join(run, "replay.html"));
    await page.waitForFunction(() => window.asgReplay);
    await page.evaluate(() => window.asgReplay.seek(21));
    await page.screenshot({ path: path.join(DOCS, "replay.png"), fullPage: true });
    // compare.html of the maze map scene at t = 15 s.
    const maze = path.join(tmp, "maze");
    execFileSync(ASGISM, ["compare", path.join(ROOT, "scenarios/maps/maze.toml"), "--controllers", "asg-ism-safe,plan-track,smc,apf", "--out", maze], { stdio: "ignore" });
    await page.goto("file://" + path.join(maze, "compare.html"));
    await page.waitForFunction(() => window.asgReplay);
    await page.evaluate(() => window.asgReplay.seek(15));
    await page.screenshot({ path: path.join(DOCS, "maze.png"), fullPage: true });
    // The playground after a Run of every controller on the paper scene.
    await page.goto(server.url);
    await page.waitForFunction(() => window.playground && window.playground.ready);
    for (const n of await page.evaluate(() => window.playground.names)) {
      await page.locator(`input[data-controller='${n}']`).setChecked(true);
    }
    await page.click("#run");
    await page.waitForFunction(() => window.playground.runs === 1 && !window.playground.abort, null, { timeout: 180000 });
    await page.evaluate(() => { window.playground.viewer.seek(20); document.activeElement.blur(); });
    await page.screenshot({ path: path.join(DOCS, "playground.png"), fullPage: true });
  } finally {
    await browser.close();
    stopServer(server);
    fs.rmSync(tmp, { recursive: true, force: true });
  }
  for (const f of ["replay.png", "maze.png", "playground.png"]) {
    console.log(`wrote docs/${f} (${fs.statSync(path.join(DOCS, f)).size} bytes)`);
  }
}

main().catch((e) => { console.error(e); process.exit(1); });
