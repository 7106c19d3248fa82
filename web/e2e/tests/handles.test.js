// The editor's drag handles: resize and rotate an ellipse, a circle and a polygon by
// dragging their handles; the exported scenario TOML carries the new shapes and
// `asgism run` accepts it.
"use strict";
const test = require("node:test");
const assert = require("node:assert/strict");
const fs = require("node:fs");
const os = require("node:os");
const path = require("node:path");
const { execFileSync } = require("node:child_process");
const { ASGISM, launch, shotPath, startServer, stopServer } = require("../lib.js");

/** Principal axes of A (as the page computes them). */
function axes(A) {
  const p = A[0][0], q = 0.5 * (A[0][1] + A[1][0]), r = A[1][1];
  const mean = 0.5 * (p + r), rad = Math.sqrt(0.25 * (p - r) ** 2 + q * q);
  const l0 = mean - rad, l1 = mean + rad;
  let v0 = Math.abs(q) > 1e-300 ? [q, l0 - p] : (p <= r ? [1, 0] : [0, 1]);
  const n = Math.hypot(...v0); v0 = [v0[0] / n, v0[1] / n];
  return { v0, e0: 1 / Math.sqrt(l0), e1: 1 / Math.sqrt(l1) };
}
/** Vertices of {n·p ≤ b}. */
function vertices(hp) {
  const pts = [];
  for (let i = 0; i < hp.length; i++) for (let j = i + 1; j < hp.length; j++) {
    const a = hp[i], b = hp[j], det = a[0] * b[1] - a[1] * b[0];
    if (Math.abs(det) < 1e-12) continue;
    const x = (a[2] * b[1] - a[1] * b[2]) / det, y = (a[0] * b[2] - a[2] * b[0]) / det;
    if (hp.every((h) => h[0] * x + h[1] * y <= h[2] + 1e-6)) pts.push([x, y]);
  }
  return pts;
}
function centroid(pts) { return [pts.reduce((s, p) => s + p[0], 0) / pts.length, pts.reduce((s, p) => s + p[1], 0) / pts.length]; }
/** Undirected axis angle difference in (−90°, 90°]. */
function axisTurn(a, b) { let d = (Math.atan2(b[1], b[0]) - Math.atan2(a[1], a[0])) * 180 / Math.PI; while (d > 90) d -= 180; while (d <= -90) d += 180; return d; }

/** The [[obstacles]] blocks of an exported TOML, as objects with their raw values. */
function tomlObstacles(text) {
  return text.split("[[obstacles]]").slice(1).map((blk) => {
    const field = (k) => { const m = blk.match(new RegExp("^" + k + " = (.*)$", "m")); return m ? m[1] : null; };
    const o = { kind: JSON.parse(field("kind")) };
    for (const k of ["center", "a", "radius", "half_planes"]) if (field(k) !== null) o[k] = JSON.parse(field(k));
    return o;
  });
}

// Mouse events land on whole CSS pixels, so targets are whole pixels and expected
// values are computed from them; tolerances are a pixel or two.
const round = (p) => [Math.round(p[0]), Math.round(p[1])];
async function drag(page, from, to) {
  const box = await page.locator("#editor").boundingBox();
  box.x = Math.round(box.x); box.y = Math.round(box.y);
  await page.mouse.move(box.x + from[0], box.y + from[1]);
  await page.mouse.down();
  for (let k = 1; k <= 8; k++) {
    await page.mouse.move(box.x + from[0] + (to[0] - from[0]) * k / 8, box.y + from[1] + (to[1] - from[1]) * k / 8);
  }
  await page.mouse.up();
}
async function click(page, at) {
  const box = await page.locator("#editor").boundingBox();
  await page.mouse.click(box.x + at[0], box.y + at[1]);
}
const handle = (hs, kind, i) => hs.find((h) => h.kind === kind && (i === undefined || h.i === i));

test("editor: drag handles resize and rotate ellipses, circles and polygons; the TOML follows", async () => {
  const server = await startServer();
  const { context, close } = await launch();
  const errors = [];
  const tmp = fs.mkdtempSync(path.join(os.tmpdir(), "asgism-e2e-handles-"));
  try {
    const page = await context.newPage();
    page.on("pageerror", (e) => errors.push(e.message));
    await page.goto(server.url);
    await page.waitForFunction(() => window.playground && window.playground.ready);
    const px = (x, y) => page.evaluate(([x, y]) => window.playground.toPx(x, y), [x, y]);
    const world = (p) => page.evaluate((p) => window.playground.toWorld(p[0], p[1]), p);
    const scale = await page.evaluate(() => window.playground.view.s); // px per m

    // Ellipse 0 (centre (0, 0)): select it, no handles before.
    assert.equal((await page.evaluate(() => window.playground.handles())).length, 0);
    await click(page, await px(0, 0));
    assert.equal(await page.evaluate(() => window.playground.sel), 0);
    let hs = await page.evaluate(() => window.playground.handles());
    assert.equal(hs.length, 3, "two axis handles and a rotation handle");
    const a0 = axes(await page.evaluate(() => window.playground.file.obstacles[0].a));
    // Major semi-axis +1.5 m: drag its handle 1.5 m further out along the axis.
    const h0 = handle(hs, "axis", 0);
    const out = round([h0.px[0] + 1.5 * scale * a0.v0[0], h0.px[1] - 1.5 * scale * a0.v0[1]]);
    await drag(page, h0.px, out);
    const wo = await world(out), want0 = Math.abs(wo[0] * a0.v0[0] + wo[1] * a0.v0[1]);
    assert.ok(want0 > a0.e0 + 1.4, "the drag goes 1.5 m out");
    const a1 = axes(await page.evaluate(() => window.playground.file.obstacles[0].a));
    assert.ok(Math.abs(a1.e0 - want0) < 1.5 / scale, `major semi-axis ${a0.e0} → ${a1.e0}, want ${want0}`);
    assert.ok(Math.abs(a1.e1 - a0.e1) < 1e-3, `minor semi-axis kept: ${a0.e1} → ${a1.e1}`);
    assert.ok(Math.abs(axisTurn(a0.v0, a1.v0)) < 0.5, "orientation kept");
    // Minor semi-axis to 0.5 m.
    hs = await page.evaluate(() => window.playground.handles());
    const h1 = handle(hs, "axis", 1);
    const c0 = await px(0, 0);
    const v1 = [-a1.v0[1], a1.v0[0]];
    const in1 = round([c0[0] + 0.5 * scale * v1[0], c0[1] - 0.5 * scale * v1[1]]);
    await drag(page, h1.px, in1);
    const wi = await world(in1), want1 = Math.abs(wi[0] * v1[0] + wi[1] * v1[1]);
    const a2 = axes(await page.evaluate(() => window.playground.file.obstacles[0].a));
    assert.ok(Math.abs(a2.e1 - want1) < 1.5 / scale && Math.abs(want1 - 0.5) < 0.1, `minor semi-axis ${a1.e1} → ${a2.e1}, want ${want1}`);
    assert.ok(Math.abs(a2.e0 - a1.e0) < 1e-3, "major semi-axis kept");
    // Rotate by +60°: sweep the rotation handle around the centre.
    hs = await page.evaluate(() => window.playground.handles());
    const hr = handle(hs, "rotate");
    const rad = Math.hypot(hr.px[0] - c0[0], hr.px[1] - c0[1]);
    const ang0 = Math.atan2(-(hr.px[1] - c0[1]), hr.px[0] - c0[0]);
    const box = await page.locator("#editor").boundingBox();
    await page.mouse.move(box.x + hr.px[0], box.y + hr.px[1]);
    await page.mouse.down();
    for (let k = 1; k <= 12; k++) {
      const t = ang0 + (Math.PI / 3) * k / 12;
      await page.mouse.move(box.x + c0[0] + rad * Math.cos(t), box.y + c0[1] - rad * Math.sin(t));
    }
    await page.mouse.up();
    const a3 = axes(await page.evaluate(() => window.playground.file.obstacles[0].a));
    assert.ok(Math.abs(axisTurn(a2.v0, a3.v0) - 60) < 2, `turned ${axisTurn(a2.v0, a3.v0)}°`);
    assert.ok(Math.abs(a3.e0 - a2.e0) < 2e-3 && Math.abs(a3.e1 - a2.e1) < 2e-3, "rotation keeps the semi-axes");

    // A new circle (at the view centre, away from the obstacles after moving the view
    // centre is not needed: it is selected on creation); radius to 2 m by its handle.
    await page.click("#add-circle");
    const ci = await page.evaluate(() => window.playground.file.obstacles.length - 1);
    const cc = await page.evaluate((k) => window.playground.file.obstacles[k].center, ci);
    hs = await page.evaluate(() => window.playground.handles());
    assert.deepEqual(hs.map((h) => h.kind), ["radius"]);
    const ccp = await px(cc[0], cc[1]);
    const rim = round([ccp[0] + 2 * scale, ccp[1]]), wr = await world(rim);
    await drag(page, hs[0].px, rim);
    const r = await page.evaluate((k) => window.playground.file.obstacles[k].radius, ci);
    const wantR = Math.hypot(wr[0] - cc[0], wr[1] - cc[1]);
    assert.ok(Math.abs(r - wantR) < 1.5 / scale && Math.abs(r - 2) < 0.1, `radius ${r}, want ${wantR}`);

    // The triangle (obstacle 2): select it, scale ×1.5 about its centre, rotate −45°.
    const tri0 = await page.evaluate(() => window.playground.file.obstacles[2].half_planes);
    const v0 = vertices(tri0), g0 = centroid(v0);
    await click(page, await px(g0[0], g0[1]));
    assert.equal(await page.evaluate(() => window.playground.sel), 2);
    hs = await page.evaluate(() => window.playground.handles());
    const hsc = handle(hs, "scale"), gp = await px(g0[0], g0[1]);
    const grab = round(hsc.px), to15 = round([gp[0] + 1.5 * (hsc.px[0] - gp[0]), gp[1] + 1.5 * (hsc.px[1] - gp[1])]);
    await drag(page, grab, to15);
    const wantK = Math.hypot(to15[0] - gp[0], to15[1] - gp[1]) / Math.hypot(grab[0] - gp[0], grab[1] - gp[1]);
    const v1s = vertices(await page.evaluate(() => window.playground.file.obstacles[2].half_planes));
    const g1 = centroid(v1s);
    assert.ok(Math.hypot(g1[0] - g0[0], g1[1] - g0[1]) < 0.02, "scaled about its centre");
    const rOf = (vs, g) => Math.max(...vs.map((p) => Math.hypot(p[0] - g[0], p[1] - g[1])));
    assert.ok(Math.abs(rOf(v1s, g1) / rOf(v0, g0) - wantK) < 0.01 && Math.abs(wantK - 1.5) < 0.02, `scale ${rOf(v1s, g1) / rOf(v0, g0)}, want ${wantK}`);
    hs = await page.evaluate(() => window.playground.handles());
    const hrp = handle(hs, "rotate");
    const rr = Math.hypot(hrp.px[0] - gp[0], hrp.px[1] - gp[1]);
    await page.mouse.move(box.x + hrp.px[0], box.y + hrp.px[1]);
    await page.mouse.down();
    for (let k = 1; k <= 9; k++) {
      const t = Math.PI / 2 - (Math.PI / 4) * k / 9;
      await page.mouse.move(box.x + gp[0] + rr * Math.cos(t), box.y + gp[1] - rr * Math.sin(t));
    }
    await page.mouse.up();
    const v2s = vertices(await page.evaluate(() => window.playground.file.obstacles[2].half_planes));
    const g2 = centroid(v2s);
    // Every vertex turned by −45° about the centre.
    for (const p of v1s) {
      const t = Math.atan2(p[1] - g1[1], p[0] - g1[0]) - Math.PI / 4, d = Math.hypot(p[0] - g1[0], p[1] - g1[1]);
      const want = [g2[0] + d * Math.cos(t), g2[1] + d * Math.sin(t)];
      const near = Math.min(...v2s.map((q) => Math.hypot(q[0] - want[0], q[1] - want[1])));
      assert.ok(near < 0.05, `vertex ${p} rotated: nearest ${near} m`);
    }
    await page.screenshot({ path: shotPath("handles.png"), fullPage: true });

    // Export: the TOML carries exactly the edited shapes, and `asgism run` takes it.
    const [dl] = await Promise.all([page.waitForEvent("download"), page.click("#export-toml")]);
    const file = path.join(tmp, "edited.toml");
    await dl.saveAs(file);
    const text = fs.readFileSync(file, "utf8");
    const obs = tomlObstacles(text);
    const state = await page.evaluate(() => window.playground.file.obstacles);
    assert.equal(obs.length, state.length);
    assert.deepEqual(obs[0].a, state[0].a, "ellipse matrix");
    const ax = axes(obs[0].a);
    assert.ok(Math.abs(ax.e0 - a3.e0) < 1e-4 && Math.abs(ax.e1 - a3.e1) < 1e-4, "the TOML's semi-axes");
    assert.ok(Math.abs(axisTurn(a0.v0, ax.v0) - 60) < 2, "the TOML's orientation");
    assert.equal(obs[ci].radius, r, "circle radius");
    assert.deepEqual(obs[2].half_planes, state[2].half_planes, "polygon half-planes");
    assert.notDeepEqual(obs[2].half_planes, tri0);
    execFileSync(ASGISM, ["run", file, "--no-figures", "--set", "simulation.duration=1", "--out", path.join(tmp, "out")],
      { stdio: ["ignore", "ignore", "pipe"] });
    assert.ok(fs.existsSync(path.join(tmp, "out", "summary.json")));
  } finally {
    await close();
    stopServer(server);
    fs.rmSync(tmp, { recursive: true, force: true });
  }
  assert.deepEqual(errors, [], "no script errors");
});
