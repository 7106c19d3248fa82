// Shared helpers of the browser tests: Debian's chromium, headless, with the flags
// that keep it off the (closed) network, and a fresh profile per launch.
"use strict";
const fs = require("node:fs");
const os = require("node:os");
const path = require("node:path");
const { chromium } = require("playwright-core");

const ROOT = path.resolve(__dirname, "..", "..");
const CHROMIUM = process.env.CHROMIUM || "/usr/bin/chromium";
const ASGISM = process.env.ASGISM || path.join(ROOT, "target", "release", "asgism");
const SHOTS = path.join(ROOT, "target", "e2e");

const FLAGS = [
  "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
  "--disable-background-networking", "--disable-component-update", "--disable-sync",
];

/** A persistent context on a fresh --user-data-dir (`extra`: more context options, e.g.
 * a viewport, deviceScaleFactor, hasTouch); close() also removes the profile. */
async function launch(extra = {}) {
  const profile = fs.mkdtempSync(path.join(os.tmpdir(), "asgism-e2e-profile-"));
  const context = await chromium.launchPersistentContext(profile, {
    executablePath: CHROMIUM,
    headless: true,
    args: FLAGS,
    viewport: { width: 1280, height: 900 },
    ...extra,
  });
  const close = async () => {
    await context.close();
    fs.rmSync(profile, { recursive: true, force: true });
  };
  return { context, close };
}

function shotPath(name) {
  fs.mkdirSync(SHOTS, { recursive: true });
  return path.join(SHOTS, name);
}

module.exports = { ROOT, ASGISM, CHROMIUM, FLAGS, launch, shotPath };

const { spawn, execFileSync } = require("node:child_process");

/** Starts `asgism serve --port 0` and resolves with { url, proc } once it listens. */
function startServer(extraArgs = []) {
  return new Promise((resolve, reject) => {
    const proc = spawn(ASGISM, ["serve", "--host", "127.0.0.1", "--port", "0", ...extraArgs], {
      stdio: ["ignore", "pipe", "pipe"],
    });
    let out = "";
    const timer = setTimeout(() => reject(new Error("asgism serve did not start: " + out)), 20000);
    proc.stdout.on("data", (d) => {
      out += d;
      const m = out.match(/listening on (http:\/\/127\.0\.0\.1:\d+\/)/);
      if (m) {
        clearTimeout(timer);
        resolve({ url: m[1], proc });
      }
    });
    proc.stderr.on("data", (d) => { out += d; });
    proc.on("exit", (code) => { clearTimeout(timer); reject(new Error(`asgism serve exited (${code}): ${out}`)); });
  });
}

function stopServer(s) {
  if (s && s.proc && s.proc.exitCode === null) {
    s.proc.removeAllListeners("exit");
    s.proc.kill("SIGTERM");
  }
}

/** Runs `asgism run ARGS` and returns its output directory. */
function asgismRun(args, outDir) {
  execFileSync(ASGISM, ["run", ...args, "--out", outDir], { stdio: ["ignore", "ignore", "pipe"] });
  return outDir;
}

/** Number of canvas pixels that are not (near) white. */
async function inkedPixels(page, selector) {
  return page.evaluate((sel) => {
    const cv = typeof sel === "string" ? document.querySelector(sel) : sel;
    const d = cv.getContext("2d").getImageData(0, 0, cv.width, cv.height).data;
    let n = 0;
    for (let i = 0; i < d.length; i += 4) {
      if (d[i] < 240 || d[i + 1] < 240 || d[i + 2] < 240) n++;
    }
    return n;
  }, selector);
}

/** A cheap hash of a canvas' pixels. */
async function canvasHash(page, selector) {
  return page.evaluate((sel) => {
    const cv = document.querySelector(sel);
    const d = cv.getContext("2d").getImageData(0, 0, cv.width, cv.height).data;
    let h = 2166136261;
    for (let i = 0; i < d.length; i += 7) h = Math.imul(h ^ d[i], 16777619) >>> 0;
    return h;
  }, selector);
}

Object.assign(module.exports, { startServer, stopServer, asgismRun, inkedPixels, canvasHash });
