// Issue #30's second round and #26's web part: the plan and the grown obstacles (body
// + margin) on compare.html and in the playground, togglable; the panels of v, ω, the
// wheel rates and the distance to the goal; GIF export (decoded back by the browser);
// the bundled map scenes in the playground (the map drawn in the editor and under the
// runs) and the round trip: a map scene exported by the playground runs unchanged in
// `asgism run`, with the same result.
"use strict";
const { test, before, after } = require("node:test");
const assert = require("node:assert/strict");
const fs = require("node:fs");
const os = require("node:os");
const path = require("node:path");
const { execFileSync } = require("node:child_process");
const { ROOT, ASGISM, launch, startServer, stopServer, canvasHash, inkedPixels } = require("../lib.js");

let server, browser;
const tmp = fs.mkdtempSync(path.join(os.tmpdir(), "asgism-e2e-layers-"));
before(async () => { server = await startServer(); browser = await launch({ viewport: { width: 1300, height: 1000 } }); });
after(async () => { await browser.close(); stopServer(server); fs.rmSync(tmp, { recursive: true, force: true }); });

/** Pixels of a canvas in the colour of a map's occupied cells (#404040). */
function mapPixels(page, selector) {
  return page.evaluate((sel) => {
    const cv = document.querySelector(sel), d = cv.getContext("2d").getImageData(0, 0, cv.width, cv.height).data;
    let n = 0;
    for (let i = 0; i < d.length; i += 4) if (Math.abs(d[i] - 64) <= 2 && Math.abs(d[i + 1] - 64) <= 2 && Math.abs(d[i + 2] - 64) <= 2) n++;
    return n;
  }, selector);
}

/** `asgism compare ARGS` into a fresh directory; the page opened in the browser. */
async function comparePage(args, name) {
  const out = path.join(tmp, name);
  execFileSync(ASGISM, ["compare", ...args, "--out", out], { stdio: ["ignore", "ignore", "pipe"] });
  const file = path.join(out, "compare.html");
  const page = await browser.context.newPage();
  const errors = [];
  page.on("pageerror", (e) => errors.push(e.message));
  await page.goto("file://" + file);
  await page.waitForFunction(() => window.asgReplay);
  return { page, errors, file };
}

test("compare.html of the paper scene: plan and grown obstacles drawn and togglable, ≤ 1 MB", async () => {
  const { page, errors, file } = await comparePage([], "paper");
  const bytes = fs.statSync(file).size;
  assert.ok(bytes <= 1e6, `compare.html of the paper scene with every controller: ${bytes} bytes`);
  const plan = await page.evaluate(() => window.asgReplay.data.scene.plan);
  assert.equal(plan.controller, "asg-ism-safe");
  assert.equal(plan.keep_out, 0.3, "body 0.2 m + margin 0.1 m");
  assert.equal(plan.reached, true);
  assert.deepEqual(plan.path[0], [-8, -5], "the path starts at the start");
  const last = plan.path[plan.path.length - 1], goal = await page.evaluate(() => window.asgReplay.data.scene.goal);
  assert.ok(Math.hypot(last[0] - goal[0], last[1] - goal[1]) < 0.05, `and ends at the goal ${goal}: ${last}`);
  assert.deepEqual(await page.evaluate(() => window.asgReplay.layers), { map: false, grown: true, plan: true });
  // Each layer changes the scene when hidden, and hiding it again gives the same picture.
  await page.evaluate(() => { window.asgReplay.solo(0); window.asgReplay.seek(0); });
  const both = await canvasHash(page, ".asg-scene");
  for (const name of ["grown", "plan"]) {
    await page.locator(`input[data-layer='${name}']`).setChecked(false);
    assert.notEqual(await canvasHash(page, ".asg-scene"), both, `${name} hidden: the scene changed`);
    await page.locator(`input[data-layer='${name}']`).setChecked(true);
    assert.equal(await canvasHash(page, ".asg-scene"), both, `${name} shown again`);
  }
  // The grown area: a point 0.25 m outside the tip of ellipse #2's axis (body + margin
  // 0.3 m) is tinted; hidden, it is white.
  const tint = () => page.evaluate(() => {
    const v = window.asgReplay, cv = v.sceneCanvas, o = v.data.scene.obstacles[1].outline;
    const top = o.reduce((a, p) => (p[1] > a[1] ? p : a));
    const view = v.view, W = cv.width / cv.ratio, H = cv.height / cv.ratio;
    const X = 52 + (W - 64) / 2 + (top[0] - view.cx) * view.s, Y = 12 + (H - 52) / 2 - (top[1] + 0.25 - view.cy) * view.s;
    const d = cv.getContext("2d").getImageData(Math.round(X * cv.ratio), Math.round(Y * cv.ratio), 1, 1).data;
    return [d[0], d[1], d[2]];
  });
  const on = await tint();
  assert.ok(on[2] < 235 && on[0] > on[2], `tinted: ${on}`);
  await page.locator("input[data-layer='grown']").setChecked(false);
  const off = await tint();
  assert.ok(off.every((c) => c > 235), `white without the layer: ${off}`);
  assert.deepEqual(errors, []);
  await page.close();
});

test("compare.html: panels of v, ω, the wheel rates and the distance to the goal, and their readout", async () => {
  const { page, errors } = await comparePage(["--controllers", "asg-ism/look-ahead,smc"], "panels");
  // Nine panels, the five motion panels inked; v and ω as the kinematics give them
  // from the wheel rates, the distance to the goal from the position.
  assert.equal(await page.locator(".asg-panel").count(), 9);
  for (const key of ["v", "omega", "dphi_r", "dphi_l", "dist"]) {
    assert.ok(await inkedPixels(page, `.asg-panel[data-key='${key}']`) > 2000, `${key} panel drawn`);
  }
  const check = await page.evaluate(() => {
    const d = window.asgReplay.data, R = d.vehicle.wheel_radius, L = d.vehicle.half_track, f = d.runs[0].frames, i = 500;
    return {
      v: [f.v[i], R * (f.dphi_r[i] + f.dphi_l[i]) / 2], w: [f.omega[i], R * (f.dphi_r[i] - f.dphi_l[i]) / (2 * L)],
      dist: [f.dist[i], Math.hypot(f.x[i] - d.scene.goal[0], f.y[i] - d.scene.goal[1])],
      finite: Number.isFinite(f.dphi_r[i]) && Math.abs(f.v[i]) > 0,
      head: [...document.querySelectorAll(".asg-readout th")].map((t) => t.textContent),
    };
  });
  assert.ok(check.finite, "the wheel rates are recorded");
  for (const k of ["v", "w", "dist"]) assert.ok(Math.abs(check[k][0] - check[k][1]) < 1e-9, `${k}: ${check[k]}`);
  for (const h of ["v (m/s)", "ω (rad/s)", "φ̇_R (rad/s)", "φ̇_L (rad/s)", "to goal (m)"]) assert.ok(check.head.includes(h), `readout column ${h}`);
  assert.deepEqual(errors, []);
  await page.close();
});

test("GIF export: an image/gif of the asked frames that the browser decodes", async () => {
  const { page, errors } = await comparePage(["--controllers", "smc,apf"], "gif");
  const gif = await page.evaluate(async () => {
    const b = await window.asgReplay.exportGif({ frames: 12, width: 320 });
    const dec = new ImageDecoder({ data: await b.arrayBuffer(), type: "image/gif" });
    await dec.tracks.ready;
    const last = await dec.decode({ frameIndex: 11 });
    const cv = document.createElement("canvas"); cv.width = last.image.displayWidth; cv.height = last.image.displayHeight;
    const g = cv.getContext("2d"); g.drawImage(last.image, 0, 0);
    const px = g.getImageData(0, 0, cv.width, cv.height).data;
    let ink = 0;
    for (let i = 0; i < px.length; i += 4) if (px[i] < 200 || px[i + 1] < 200 || px[i + 2] < 200) ink++;
    return { size: b.size, type: b.type, frames: dec.tracks.selectedTrack.frameCount, w: cv.width, ink, t: window.asgReplay.t };
  });
  assert.equal(gif.type, "image/gif");
  assert.ok(gif.size > 1000, `GIF of ${gif.size} bytes`);
  assert.equal(gif.frames, 12, "every frame decoded");
  assert.equal(gif.w, 320);
  assert.ok(gif.ink > 1000, `the last frame shows the scene (${gif.ink} inked pixels)`);
  assert.equal(gif.t, 0, "the cursor is back where it was");
  const dl = page.waitForEvent("download");
  await page.click(".asg-gif");
  assert.equal((await dl).suggestedFilename(), "replay.gif");
  assert.deepEqual(errors, []);
  await page.close();
});

test("maps: compare.html of maps/maze draws the map under the runs, togglable", async () => {
  const { page, errors } = await comparePage([path.join(ROOT, "scenarios/maps/maze.toml"), "--controllers", "asg-ism-safe"], "maze");
  const map = await page.evaluate(() => { const m = window.asgReplay.data.scene.map; return { w: m.width, h: m.height, r: m.resolution, yaw: m.origin[2], n: m.cells.filter((c, i) => i % 2 === 1).reduce((a, b) => a + b, 0) }; });
  assert.deepEqual([map.w, map.h, map.r, map.yaw], [114, 114, 0.1, 0.5]);
  assert.equal(map.n, 114 * 114, "the run-length code covers every cell");
  await page.locator("input[data-layer='grown']").setChecked(false);
  const withMap = await mapPixels(page, ".asg-scene");
  await page.locator("input[data-layer='map']").setChecked(false);
  const without = await mapPixels(page, ".asg-scene");
  assert.ok(withMap > 5000 && without < 500, `the map's occupied cells are drawn: ${withMap} map-coloured pixels, ${without} without the layer`);
  assert.deepEqual(errors, []);
  await page.close();
});

test("maps: the playground loads maps/maze, draws its map, runs, and its exported TOML runs unchanged in asgism run", async () => {
  const page = await browser.context.newPage();
  const errors = [];
  page.on("pageerror", (e) => errors.push(e.message));
  await page.goto(server.url);
  await page.waitForFunction(() => window.playground && window.playground.ready);
  const blank = await mapPixels(page, "#editor");
  await page.selectOption("#scene-select", "maps/maze");
  await page.click("#load");
  await page.waitForFunction(() => window.playground.file && window.playground.file.map);
  const drawn = await mapPixels(page, "#editor");
  assert.ok(drawn > 5000 && blank < 500, `the editor draws the map: ${drawn} map-coloured pixels (${blank} on the paper scene)`);
  // Move the start a little (the editor's numbers), keep asg-ism-safe only, run.
  await page.fill("#start-x", "-5.4");
  await page.dispatchEvent("#start-x", "change");
  for (const n of await page.evaluate(() => window.playground.names)) await page.locator(`input[data-controller='${n}']`).setChecked(n === "asg-ism-safe");
  await page.click("#run");
  await page.waitForFunction(() => window.playground.runs === 1 && !window.playground.abort, null, { timeout: 120000 });
  const res = await page.evaluate(() => { const r = window.playground.last; return { s: r.runs[0].summary, map: !!r.replay.scene.map, plan: !!r.replay.scene.plan }; });
  assert.equal(res.map, true, "the replay has the map");
  assert.equal(res.plan, true, "and the plan");
  assert.equal(res.s.reached, true);
  assert.equal(res.s.collisions, 0);
  const [dl] = await Promise.all([page.waitForEvent("download"), page.click("#export-toml")]);
  const toml = path.join(tmp, "exported-maze.toml");
  await dl.saveAs(toml);
  assert.match(fs.readFileSync(toml, "utf8"), /\[map\][^[]*yaml = "[^"]*scenarios\/maps\/maze\.yaml"/);
  // From another directory: the exported file names its map absolutely.
  const out = path.join(tmp, "rt");
  execFileSync(ASGISM, ["run", toml, "--out", out, "--no-figures"], { cwd: os.tmpdir(), stdio: ["ignore", "ignore", "pipe"] });
  const cli = JSON.parse(fs.readFileSync(path.join(out, "summary.json"), "utf8"));
  for (const k of ["status", "reached", "time_to_goal", "final_distance", "min_clearance", "collisions", "control_effort", "max_abs_torque"]) {
    assert.deepEqual(cli[k], res.s[k], `${k}: asgism run ${cli[k]}, playground ${res.s[k]}`);
  }
  // A request naming another map file is refused before anything is read.
  const refused = await page.evaluate(async () => {
    const f = JSON.parse(JSON.stringify(window.playground.file));
    f.map.yaml = "/etc/hostname";
    const r = await fetch("/api/compare", { method: "POST", headers: { "content-type": "application/json" }, body: JSON.stringify({ scenario: f, controllers: ["smc"] }) });
    return { status: r.status, body: await r.json() };
  });
  assert.equal(refused.status, 400);
  assert.match(refused.body.error, /map\.yaml = "\/etc\/hostname": the playground reads only the maps of its bundled map scenes/);
  assert.deepEqual(errors, []);
  await page.close();
});
