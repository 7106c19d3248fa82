// Measurements for the README's "See it move" section (not assertions):
//  1. time from pressing Run to the drawn result in the playground, paper scene, every
//     controller (the first run, then the median of 5 more);
//  2. POST /api/run throughput of the paper scene with 8 concurrent clients on
//     loopback (requests per second, p50 and p99 latency);
// and the screenshots docs/replay.png (a replay mid-run) and docs/playground.png.
// Usage: node measure.js [--requests-per-client N] [--no-shots]
"use strict";
const fs = require("node:fs");
const os = require("node:os");
const path = require("node:path");
const http = require("node:http");
const { ROOT, launch, startServer, stopServer, asgismRun } = require("./lib.js");

const argv = process.argv.slice(2);
const perClient = Number(argv[argv.indexOf("--requests-per-client") + 1]) || 25;
const shots = !argv.includes("--no-shots");

function post(url, body) {
  return new Promise((resolve, reject) => {
    const t0 = process.hrtime.bigint();
    const req = http.request(url, { method: "POST", agent: false, headers: { "content-type": "application/json" } }, (res) => {
      res.resume();
      res.on("end", () => resolve({ status: res.statusCode, ms: Number(process.hrtime.bigint() - t0) / 1e6 }));
    });
    req.on("error", reject);
    req.end(body);
  });
}

function pct(sorted, p) { return sorted[Math.min(sorted.length - 1, Math.floor(p / 100 * sorted.length))]; }
function median(a) { const s = [...a].sort((x, y) => x - y); return s[Math.floor(s.length / 2)]; }

(async () => {
  console.log(`machine: ${os.cpus().length} cores, load average ${os.loadavg().map((v) => v.toFixed(1)).join(" ")}`);
  const server = await startServer(["--max-concurrent", "8", "--time-limit", "600"]);
  const { context, close } = await launch();
  try {
    // 1. Run to drawn result.
    const page = await context.newPage();
    await page.goto(server.url);
    await page.waitForFunction(() => window.playground && window.playground.ready);
    const times = [];
    let firstRun = null;
    for (let k = 0; k <= 5; k++) {
      await page.click("#run");
      await page.waitForFunction((n) => window.playground.runs === n && !window.playground.abort, k + 1, { timeout: 600000 });
      const ms = await page.evaluate(() => window.playground.lastRunMs);
      const server_ms = await page.evaluate(() => window.playground.last.elapsed_ms);
      const phases = await page.evaluate(() => window.playground.lastPhases);
      console.log(`  run ${k}: ${ms.toFixed(0)} ms: server ${server_ms.toFixed(0)} ms, answer read ` +
        `${phases.answer_ms.toFixed(0)} ms, table and viewer built ${phases.shown_ms.toFixed(0)} ms, painted ${ms.toFixed(0)} ms`);
      if (k > 0) times.push([ms, server_ms]);
      else firstRun = [ms, server_ms];
    }
    const names = await page.evaluate(() => window.playground.last.controllers);
    console.log(`run to drawn result, paper scene, ${names.length} controllers (${names.join(", ")}): ` +
      `first run ${firstRun[0].toFixed(0)} ms (server ${firstRun[1].toFixed(0)} ms), then ` +
      `median ${median(times.map((t) => t[0])).toFixed(0)} ms (server ${median(times.map((t) => t[1])).toFixed(0)} ms) over ${times.length} runs`);
    const per = {};
    for (const n of names) {
      const body = JSON.stringify({ controllers: [n] });
      const r = [];
      for (let k = 0; k < 3; k++) r.push((await post(server.url + "api/run", body)).ms);
      per[n] = median(r);
    }
    console.log("POST /api/run per controller, median of 3 (ms): " + Object.entries(per).map(([n, v]) => `${n} ${v.toFixed(0)}`).join(", "));
    if (shots) {
      await page.evaluate(() => window.playground.viewer.seek(25));
      await page.screenshot({ path: path.join(ROOT, "docs", "playground.png"), fullPage: true });
      const out = fs.mkdtempSync(path.join(os.tmpdir(), "asgism-measure-"));
      asgismRun([path.join(ROOT, "scenarios", "paper-lookahead.toml")], out);
      const rp = await context.newPage();
      await rp.setViewportSize({ width: 1260, height: 720 });
      await rp.goto("file://" + path.join(out, "replay.html"));
      await rp.waitForFunction(() => window.asgReplay !== undefined);
      await rp.evaluate(() => window.asgReplay.seek(21));
      await rp.screenshot({ path: path.join(ROOT, "docs", "replay.png"), fullPage: true });
      fs.rmSync(out, { recursive: true, force: true });
      console.log("wrote docs/playground.png, docs/replay.png");
    }
  } finally {
    await close();
  }
  // 2. Throughput: 8 clients, each sending perClient requests one after another.
  try {
    const body = "{}"; // the built-in paper scene, its own controller, with trajectories
    await post(server.url + "api/run", body);
    const lat = [];
    const status = {};
    const t0 = process.hrtime.bigint();
    await Promise.all(Array.from({ length: 8 }, async () => {
      for (let k = 0; k < perClient; k++) {
        const r = await post(server.url + "api/run", body);
        status[r.status] = (status[r.status] || 0) + 1;
        lat.push(r.ms);
      }
    }));
    const secs = Number(process.hrtime.bigint() - t0) / 1e9;
    lat.sort((a, b) => a - b);
    console.log(`POST /api/run, paper scene, 8 concurrent clients, ${lat.length} requests: ` +
      `${(lat.length / secs).toFixed(1)} req/s, p50 ${pct(lat, 50).toFixed(0)} ms, p99 ${pct(lat, 99).toFixed(0)} ms, statuses ${JSON.stringify(status)}`);
  } finally {
    stopServer(server);
  }
})().catch((e) => { console.error(e); process.exit(1); });
