/* asgism playground: a scene editor over the scenario file (the JSON form of
 * scenario.toml), the runs of POST /api/compare/stream (with progress and Cancel), the
 * comparison table and the replay
 * viewer of compare.html. Obstacles keep their file form (ellipse centre and matrix A,
 * circle centre and radius, polygon half-planes n·p ≤ b); moves, rotations and
 * resizes act on that form directly, so an untouched obstacle is sent back exactly. */
(function () {
  "use strict";
  var $ = function (id) { return document.getElementById(id); };
  var cv = $("editor"), g = cv.getContext("2d");
  var COLORS = AsgReplay.COLORS, DASHES = AsgReplay.DASHES;
  /* The editor's size in CSS pixels (its backing store is devicePixelRatio times
   * larger; on a narrow screen CSS shrinks it, and pointer positions are scaled back). */
  var CW = 640, CH = 560;
  var state = {
    file: null, names: [], view: null, sel: -1, drag: null, last: null, stale: false,
    abort: null, runs: 0, lastTable: "", partial: null, partialDraws: 0,
    gen: 0, undo: [], warnings: []
  };
  /* A controller's colour and dash: its place in the registry (/api/controllers). */
  function slotOf(name) { var i = state.names.indexOf(name); return i >= 0 ? i : 0; }
  function colorOf(name) { return COLORS[slotOf(name) % COLORS.length]; }
  function sizeEditor() { AsgReplay.sized(cv, CW, CH); }
  sizeEditor();
  window.playground = state;

  function api(method, path, body, signal) {
    return fetch(path, {
      method: method, signal: signal,
      headers: body ? { "content-type": "application/json" } : {},
      body: body ? JSON.stringify(body) : undefined
    }).then(function (r) {
      return r.json().then(function (j) {
        if (!r.ok) { throw new Error(j.error || ("HTTP " + r.status)); }
        return j;
      });
    });
  }
  function showError(e) { $("error").textContent = e ? "error: " + (e.message || e) : ""; }
  function r3(v) { return Math.round(v * 1e3) / 1e3; }
  function r6(v) { return Math.round(v * 1e6) / 1e6; }

  /* ---------- obstacle geometry in file form ---------- */
  function chiOf(o) { return o.chi !== null && o.chi !== undefined ? o.chi : state.file.cost.chi; }
  function polyVertices(hp) {
    var pts = [], i, j;
    for (i = 0; i < hp.length; i++) {
      for (j = i + 1; j < hp.length; j++) {
        var a = hp[i], b = hp[j], det = a[0] * b[1] - a[1] * b[0];
        if (Math.abs(det) < 1e-12) { continue; }
        var x = (a[2] * b[1] - a[1] * b[2]) / det, y = (a[0] * b[2] - a[2] * b[0]) / det;
        var ok = hp.every(function (h) { return h[0] * x + h[1] * y <= h[2] + 1e-9 * (1 + Math.abs(h[2])); });
        if (ok) { pts.push([x, y]); }
      }
    }
    if (!pts.length) { return pts; }
    var cx = 0, cy = 0;
    pts.forEach(function (p) { cx += p[0]; cy += p[1]; });
    cx /= pts.length; cy /= pts.length;
    pts.sort(function (p, q) { return Math.atan2(p[1] - cy, p[0] - cx) - Math.atan2(q[1] - cy, q[0] - cx); });
    return pts;
  }
  /* The principal axes of the ellipse (p − c)ᵀA(p − c) = 1: unit directions v0 (major),
   * v1 (minor) and semi-axes e0 ≥ e1 (m); null unless A is positive definite. */
  function ellipseAxes(A) {
    var p = A[0][0], q = 0.5 * (A[0][1] + A[1][0]), r = A[1][1];
    var mean = 0.5 * (p + r), rad = Math.sqrt(0.25 * (p - r) * (p - r) + q * q), l0 = mean - rad, l1 = mean + rad;
    if (!(l0 > 0)) { return null; }
    var v0 = Math.abs(q) > 1e-300 ? [q, l0 - p] : (p <= r ? [1, 0] : [0, 1]);
    var nn = Math.hypot(v0[0], v0[1]); v0 = [v0[0] / nn, v0[1] / nn];
    return { v0: v0, v1: [-v0[1], v0[0]], e0: 1 / Math.sqrt(l0), e1: 1 / Math.sqrt(l1) };
  }
  /* A = v0 v0ᵀ/e0² + v1 v1ᵀ/e1² (symmetric, rounded as the other edits). */
  function ellipseMatrix(ax) {
    var a0 = 1 / (ax.e0 * ax.e0), a1 = 1 / (ax.e1 * ax.e1), v0 = ax.v0, v1 = ax.v1;
    var p = a0 * v0[0] * v0[0] + a1 * v1[0] * v1[0];
    var q = a0 * v0[0] * v0[1] + a1 * v1[0] * v1[1];
    var r = a0 * v0[1] * v0[1] + a1 * v1[1] * v1[1];
    return [[r6(p), r6(q)], [r6(q), r6(r)]];
  }
  state.ellipseAxes = ellipseAxes;
  function outline(o) {
    var pts = [], k, n = 96;
    if (o.kind === "polygon") { return polyVertices(o.half_planes || []); }
    if (o.kind === "circle") {
      for (k = 0; k < n; k++) { var t = 2 * Math.PI * k / n; pts.push([o.center[0] + o.radius * Math.cos(t), o.center[1] + o.radius * Math.sin(t)]); }
      return pts;
    }
    var ax = ellipseAxes(o.a);
    if (!ax) { return pts; }
    var v0 = ax.v0, v1 = ax.v1, e0 = ax.e0, e1 = ax.e1;
    for (k = 0; k < n; k++) {
      var s = 2 * Math.PI * k / n, c = Math.cos(s), si = Math.sin(s);
      pts.push([o.center[0] + v0[0] * e0 * c + v1[0] * e1 * si, o.center[1] + v0[1] * e0 * c + v1[1] * e1 * si]);
    }
    return pts;
  }
  function centerOf(o) {
    if (o.kind !== "polygon") { return o.center.slice(); }
    var v = polyVertices(o.half_planes || []), cx = 0, cy = 0;
    v.forEach(function (p) { cx += p[0]; cy += p[1]; });
    return v.length ? [cx / v.length, cy / v.length] : [0, 0];
  }
  function contains(o, x, y) {
    if (o.kind === "circle") { return Math.hypot(x - o.center[0], y - o.center[1]) <= o.radius; }
    if (o.kind === "polygon") { return (o.half_planes || []).every(function (h) { return h[0] * x + h[1] * y <= h[2]; }); }
    var dx = x - o.center[0], dy = y - o.center[1], A = o.a;
    return dx * (A[0][0] * dx + A[0][1] * dy) + dy * (A[1][0] * dx + A[1][1] * dy) <= 1;
  }
  function translate(o, dx, dy) {
    if (o.kind === "polygon") {
      o.half_planes = o.half_planes.map(function (h) { return [h[0], h[1], r6(h[2] + h[0] * dx + h[1] * dy)]; });
    } else { o.center = [r3(o.center[0] + dx), r3(o.center[1] + dy)]; }
  }
  function rotate(o, phi) {
    var c = Math.cos(phi), s = Math.sin(phi), ctr = centerOf(o);
    if (o.kind === "ellipse") {
      var A = o.a, R = [[c, -s], [s, c]], RA = [[0, 0], [0, 0]], out = [[0, 0], [0, 0]], i, j, k;
      for (i = 0; i < 2; i++) { for (j = 0; j < 2; j++) { for (k = 0; k < 2; k++) { RA[i][j] += R[i][k] * A[k][j]; } } }
      for (i = 0; i < 2; i++) { for (j = 0; j < 2; j++) { for (k = 0; k < 2; k++) { out[i][j] += RA[i][k] * R[j][k]; } } }
      out[0][1] = out[1][0] = r6(0.5 * (out[0][1] + out[1][0]));
      o.a = [[r6(out[0][0]), out[0][1]], [out[1][0], r6(out[1][1])]];
    } else if (o.kind === "polygon") {
      o.half_planes = o.half_planes.map(function (h) {
        var nx = c * h[0] - s * h[1], ny = s * h[0] + c * h[1];
        var off = h[2] - (h[0] * ctr[0] + h[1] * ctr[1]);
        return [r6(nx), r6(ny), r6(nx * ctr[0] + ny * ctr[1] + off)];
      });
    }
  }
  function scale(o, k) {
    if (o.kind === "circle") { o.radius = r3(Math.max(0.05, o.radius * k)); return; }
    if (o.kind === "ellipse") { o.a = o.a.map(function (row) { return row.map(function (v) { return r6(v / (k * k)); }); }); return; }
    var ctr = centerOf(o);
    o.half_planes = o.half_planes.map(function (h) {
      var nc = h[0] * ctr[0] + h[1] * ctr[1];
      return [h[0], h[1], r6(nc + k * (h[2] - nc))];
    });
  }

  /* ---------- drag handles of the selected obstacle ----------
   * circle: "radius" on its rim; ellipse: "axis" 0 and 1 at the ends of its major and
   * minor semi-axes (each sets that semi-axis, keeping the other and the orientation)
   * and "rotate" beyond the major axis; polygon: "scale" at its farthest vertex (scales
   * it about its centre) and "rotate" above it. A rotation handle turns the obstacle
   * about its centre by the angle the pointer sweeps. */
  var HANDLE_OFFSET_PX = 28, HANDLE_HIT_PX = 9;
  function handles() {
    if (!state.file || state.sel < 0 || state.sel >= state.file.obstacles.length) { return []; }
    var o = state.file.obstacles[state.sel], c = centerOf(o), off = HANDLE_OFFSET_PX / state.view.s, out = [];
    if (o.kind === "circle") {
      out.push({ kind: "radius", w: [c[0] + o.radius, c[1]] });
    } else if (o.kind === "ellipse") {
      var ax = ellipseAxes(o.a);
      if (!ax) { return []; }
      out.push({ kind: "axis", i: 0, w: [c[0] + ax.v0[0] * ax.e0, c[1] + ax.v0[1] * ax.e0] });
      out.push({ kind: "axis", i: 1, w: [c[0] + ax.v1[0] * ax.e1, c[1] + ax.v1[1] * ax.e1] });
      out.push({ kind: "rotate", w: [c[0] + ax.v0[0] * (ax.e0 + off), c[1] + ax.v0[1] * (ax.e0 + off)] });
    } else {
      var far = null, R = 0;
      polyVertices(o.half_planes || []).forEach(function (p) { var d = Math.hypot(p[0] - c[0], p[1] - c[1]); if (d > R) { R = d; far = p; } });
      if (!far) { return []; }
      out.push({ kind: "scale", w: far.slice() });
      out.push({ kind: "rotate", w: [c[0], c[1] + R + off] });
    }
    out.forEach(function (h) { h.px = toPx(h.w[0], h.w[1]); h.center = c; });
    return out;
  }
  state.handles = handles;
  function hitHandle(px, py) {
    var hs = handles();
    for (var k = 0; k < hs.length; k++) { if (Math.hypot(px - hs[k].px[0], py - hs[k].px[1]) <= HANDLE_HIT_PX) { return hs[k]; } }
    return null;
  }
  function dragHandle(o, h, from, to) {
    var c = centerOf(o);
    if (h.kind === "radius") { o.radius = r3(Math.max(0.05, Math.hypot(to[0] - c[0], to[1] - c[1]))); return; }
    if (h.kind === "axis") {
      var ax = ellipseAxes(o.a);
      if (!ax) { return; }
      // The axis being dragged keeps its identity even when it becomes the longer one.
      var v = h.i === 0 ? h.v || ax.v0 : h.v || ax.v1, other = h.i === 0 ? ax.e1 : ax.e0;
      if (!h.v) { h.v = v; h.other = other; }
      var L = Math.max(0.05, Math.abs((to[0] - c[0]) * h.v[0] + (to[1] - c[1]) * h.v[1]));
      var w = [-h.v[1], h.v[0]];
      o.a = ellipseMatrix({ v0: h.v, e0: L, v1: w, e1: h.other });
      return;
    }
    if (h.kind === "scale") {
      var d0 = Math.hypot(from[0] - c[0], from[1] - c[1]), d1 = Math.hypot(to[0] - c[0], to[1] - c[1]);
      if (d0 > 1e-9 && d1 > 0.05) { scale(o, d1 / d0); }
      return;
    }
    if (h.kind === "rotate") {
      var phi = Math.atan2(to[1] - c[1], to[0] - c[0]) - Math.atan2(from[1] - c[1], from[0] - c[0]);
      if (isFinite(phi) && phi !== 0) { rotate(o, phi); }
    }
  }
  function drawHandles() {
    var hs = handles();
    hs.forEach(function (h) {
      g.lineWidth = 1.5; g.strokeStyle = "#2255cc"; g.fillStyle = "#fff";
      if (h.kind === "rotate") {
        var c = toPx(h.center[0], h.center[1]);
        g.setLineDash([3, 3]); g.beginPath(); g.moveTo(c[0], c[1]); g.lineTo(h.px[0], h.px[1]); g.stroke(); g.setLineDash([]);
        g.beginPath(); g.arc(h.px[0], h.px[1], 6, 0, 2 * Math.PI); g.fill(); g.stroke();
      } else {
        g.fillRect(h.px[0] - 5, h.px[1] - 5, 10, 10); g.strokeRect(h.px[0] - 5, h.px[1] - 5, 10, 10);
      }
    });
  }

  /* ---------- view ---------- */
  function fitView() {
    var f = state.file, b = { x0: Infinity, x1: -Infinity, y0: Infinity, y1: -Infinity };
    function grow(x, y) { b.x0 = Math.min(b.x0, x); b.x1 = Math.max(b.x1, x); b.y0 = Math.min(b.y0, y); b.y1 = Math.max(b.y1, y); }
    f.obstacles.forEach(function (o) { outline(o).forEach(function (p) { grow(p[0], p[1]); }); });
    grow(f.start.x, f.start.y); grow(f.goal.x, f.goal.y);
    var mp = state.map;
    if (mp && f.map) {
      var c = Math.cos(mp.origin[2] || 0), sn = Math.sin(mp.origin[2] || 0), wx = mp.width * mp.resolution, wy = mp.height * mp.resolution;
      [[0, 0], [wx, 0], [0, wy], [wx, wy]].forEach(function (p) { grow(mp.origin[0] + c * p[0] - sn * p[1], mp.origin[1] + sn * p[0] + c * p[1]); });
    }
    var pad = 0.15 * Math.max(b.x1 - b.x0, b.y1 - b.y0, 1) + 1;
    b.x0 -= pad; b.x1 += pad; b.y0 -= pad; b.y1 += pad;
    var s = Math.min(CW / (b.x1 - b.x0), CH / (b.y1 - b.y0));
    var cx = (b.x0 + b.x1) / 2, cy = (b.y0 + b.y1) / 2;
    state.view = { s: s, cx: cx, cy: cy };
  }
  function toPx(x, y) { var v = state.view; return [CW / 2 + (x - v.cx) * v.s, CH / 2 - (y - v.cy) * v.s]; }
  function toWorld(px, py) { var v = state.view; return [v.cx + (px - CW / 2) / v.s, v.cy - (py - CH / 2) / v.s]; }
  state.toPx = toPx;
  state.toWorld = toWorld;

  function draw() {
    var f = state.file;
    if (cv.ratio !== Math.max(1, window.devicePixelRatio || 1)) { sizeEditor(); }
    g.fillStyle = "#fff"; g.fillRect(0, 0, CW, CH);
    if (!f) { return; }
    // Grid every 1, 2 or 5 m.
    var span = CW / state.view.s, step = span > 60 ? 10 : span > 24 ? 5 : span > 10 ? 2 : 1;
    var w0 = toWorld(0, CH), w1 = toWorld(CW, 0), v;
    g.strokeStyle = "#eee"; g.lineWidth = 1; g.font = "11px sans-serif"; g.fillStyle = "#888";
    for (v = Math.ceil(w0[0] / step) * step; v <= w1[0]; v += step) { var px = toPx(v, 0)[0]; g.beginPath(); g.moveTo(px, 0); g.lineTo(px, CH); g.stroke(); g.fillText(String(v), px + 2, CH - 4); }
    for (v = Math.ceil(w0[1] / step) * step; v <= w1[1]; v += step) { var py = toPx(0, v)[1]; g.beginPath(); g.moveTo(0, py); g.lineTo(CW, py); g.stroke(); g.fillText(String(v), 2, py - 2); }
    g.fillText("x, y (m)", CW - 60, 12);
    // The scene's occupancy map (a bundled map scene), under the obstacles.
    if (state.map && f.map) {
      if (!state.mapImage) { state.mapImage = AsgReplay.mapCanvas(state.map); }
      var mo = toPx(state.map.origin[0], state.map.origin[1]);
      if (state.mapImage) { AsgReplay.drawMap(g, state.map, state.mapImage, mo[0], mo[1], state.view.s); }
    }
    f.obstacles.forEach(function (o, k) {
      var pts = outline(o);
      if (pts.length < 3) { return; }
      g.beginPath();
      pts.forEach(function (p, i) { var q = toPx(p[0], p[1]); if (i) { g.lineTo(q[0], q[1]); } else { g.moveTo(q[0], q[1]); } });
      g.closePath();
      g.fillStyle = k === state.sel ? "rgba(70,110,200,0.35)" : "rgba(110,110,110,0.28)"; g.fill();
      g.strokeStyle = k === state.sel ? "#2255cc" : "#555"; g.lineWidth = k === state.sel ? 2.5 : 1.5; g.stroke();
    });
    // Paths of the last run (grey once the scene changed); while a run goes on, each
    // controller's path as soon as it has arrived.
    var paths = state.partial ? state.partial : state.last && state.last.replay ? state.last.replay.runs : null;
    if (paths) {
      paths.forEach(function (r) {
        if (!r) { return; }
        var fr = r.frames, slot = slotOf(r.label);
        g.strokeStyle = state.stale && !state.partial ? "#bbb" : COLORS[slot % COLORS.length]; g.lineWidth = 2;
        g.setLineDash(DASHES[slot % DASHES.length]); g.beginPath();
        for (var i = 0; i < fr.x.length; i++) {
          if (fr.x[i] === null) { continue; }
          var q = toPx(fr.x[i], fr.y[i]);
          if (i) { g.lineTo(q[0], q[1]); } else { g.moveTo(q[0], q[1]); }
        }
        g.stroke(); g.setLineDash([]);
      });
    }
    var gp = toPx(f.goal.x, f.goal.y);
    g.setLineDash([5, 4]); g.strokeStyle = "#2a8a2a"; g.lineWidth = 1.5;
    g.beginPath(); g.arc(gp[0], gp[1], Math.max(3, f.goal.tolerance * state.view.s), 0, 2 * Math.PI); g.stroke(); g.setLineDash([]);
    g.fillStyle = "#2a8a2a"; g.beginPath(); g.arc(gp[0], gp[1], 7, 0, 2 * Math.PI); g.fill();
    var sp = toPx(f.start.x, f.start.y), h = f.start.heading;
    g.fillStyle = "#000"; g.fillRect(sp[0] - 6, sp[1] - 6, 12, 12);
    g.strokeStyle = "#000"; g.lineWidth = 2; g.beginPath(); g.moveTo(sp[0], sp[1]); g.lineTo(sp[0] + 22 * Math.cos(h), sp[1] - 22 * Math.sin(h)); g.stroke();
    drawHandles();
  }

  /* Every edit of the scene: a new generation (a run started on an older one shows
   * its result as stale), and the old result greyed. */
  function changed() {
    state.gen++;
    if (state.last) { state.stale = true; markStale(); }
    syncNumbers();
    draw();
  }
  /* Keeps the scene as it is before an edit, for Undo (at most 100 steps). */
  function remember() {
    state.undo.push(JSON.stringify({ file: state.file, sel: state.sel }));
    if (state.undo.length > 100) { state.undo.shift(); }
    $("undo").disabled = false;
  }
  function undo() {
    var u = state.undo.pop();
    if (!u) { return; }
    var o = JSON.parse(u);
    state.file = o.file; state.sel = o.sel < state.file.obstacles.length ? o.sel : -1;
    $("undo").disabled = !state.undo.length;
    syncFields(); changed();
  }
  state.undoEdit = undo;

  /* ---------- mouse ---------- */
  function hit(px, py) {
    var f = state.file, sp = toPx(f.start.x, f.start.y), gp = toPx(f.goal.x, f.goal.y);
    if (Math.hypot(px - sp[0], py - sp[1]) < 10) { return { what: "start" }; }
    if (Math.hypot(px - gp[0], py - gp[1]) < 10) { return { what: "goal" }; }
    var w = toWorld(px, py);
    for (var k = f.obstacles.length - 1; k >= 0; k--) {
      if (contains(f.obstacles[k], w[0], w[1])) { return { what: "obstacle", k: k }; }
    }
    return null;
  }
  /* The pointer in editor (CSS) pixels, however wide CSS draws the canvas. */
  function evPos(e) {
    var r = cv.getBoundingClientRect(), k = r.width > 0 ? CW / r.width : 1;
    return [(e.clientX - r.left) * k, (e.clientY - r.top) * k];
  }
  // Pointer events: mouse, pen and touch alike (touch-action: none on the canvas).
  cv.addEventListener("pointerdown", function (e) {
    if (!state.file) { return; }
    var p = evPos(e), hd = hitHandle(p[0], p[1]);
    if (cv.setPointerCapture && e.pointerId !== undefined) { try { cv.setPointerCapture(e.pointerId); } catch (err) { /* synthetic */ } }
    if (hd) { state.drag = { h: { what: "handle", k: state.sel, handle: hd }, w: toWorld(p[0], p[1]), fresh: true }; draw(); return; }
    var h = hit(p[0], p[1]);
    if (h && h.what === "obstacle") { state.sel = h.k; }
    state.drag = h ? { h: h, w: toWorld(p[0], p[1]), fresh: true } : null;
    if (!h) { state.sel = -1; }
    syncNumbers(); draw();
  });
  window.addEventListener("pointermove", function (e) {
    if (!state.drag) { return; }
    var p = evPos(e), w = toWorld(p[0], p[1]), d = state.drag, dx = w[0] - d.w[0], dy = w[1] - d.w[1];
    if (d.fresh) { remember(); d.fresh = false; }
    if (d.h.what === "start") { state.file.start.x = r3(w[0]); state.file.start.y = r3(w[1]); }
    else if (d.h.what === "goal") { state.file.goal.x = r3(w[0]); state.file.goal.y = r3(w[1]); }
    else if (d.h.what === "handle") { dragHandle(state.file.obstacles[d.h.k], d.h.handle, d.w, w); }
    else { translate(state.file.obstacles[d.h.k], dx, dy); }
    d.w = w;
    changed();
  });
  window.addEventListener("pointerup", function () { state.drag = null; });
  window.addEventListener("pointercancel", function () { state.drag = null; });
  // The wheel scrolls the page; with Alt it resizes the selected obstacle (Alt+Shift:
  // rotates it).
  cv.addEventListener("wheel", function (e) {
    if (state.sel < 0 || !e.altKey) { return; }
    e.preventDefault();
    remember();
    var o = state.file.obstacles[state.sel];
    if (e.shiftKey) { rotate(o, (e.deltaY > 0 ? -1 : 1) * Math.PI / 36); } else { scale(o, e.deltaY > 0 ? 1 / 1.05 : 1.05); }
    changed();
  }, { passive: false });

  function withSel(f) { return function () { if (state.sel >= 0) { remember(); f(state.file.obstacles[state.sel]); changed(); } }; }
  $("rot-l").onclick = withSel(function (o) { rotate(o, Math.PI / 12); });
  $("rot-r").onclick = withSel(function (o) { rotate(o, -Math.PI / 12); });
  $("grow").onclick = withSel(function (o) { scale(o, 1.1); });
  $("shrink").onclick = withSel(function (o) { scale(o, 1 / 1.1); });
  function deleteSelected() {
    if (state.sel >= 0) { remember(); state.file.obstacles.splice(state.sel, 1); state.sel = -1; changed(); }
  }
  $("delete").onclick = deleteSelected;
  $("undo").onclick = undo;
  function addObstacle(o) { remember(); state.file.obstacles.push(o); state.sel = state.file.obstacles.length - 1; changed(); }

  /* ---------- keyboard editing ----------
   * The editor takes focus (Tab); [ and ] (or n / p) select the next or previous
   * obstacle, the arrows move it by 0.1 m (Shift: 1 m), Delete or Backspace deletes it,
   * + and − resize, r / R rotate by ∓15°, Escape deselects, Ctrl+Z undoes. */
  cv.addEventListener("focus", function () {
    if (state.file && state.sel < 0 && state.file.obstacles.length) { state.sel = 0; syncNumbers(); draw(); }
  });
  cv.addEventListener("keydown", function (e) {
    if (!state.file) { return; }
    var n = state.file.obstacles.length, d = e.shiftKey ? 1 : 0.1, o = state.sel >= 0 ? state.file.obstacles[state.sel] : null;
    var move = { ArrowLeft: [-d, 0], ArrowRight: [d, 0], ArrowUp: [0, d], ArrowDown: [0, -d] }[e.key];
    if ((e.ctrlKey || e.metaKey) && (e.key === "z" || e.key === "Z")) { undo(); }
    else if (move && o) { remember(); translate(o, move[0], move[1]); changed(); }
    else if ((e.key === "]" || e.key === "n") && n) { state.sel = (state.sel + 1) % n; syncNumbers(); draw(); }
    else if ((e.key === "[" || e.key === "p") && n) { state.sel = (state.sel - 1 + n) % n; syncNumbers(); draw(); }
    else if ((e.key === "Delete" || e.key === "Backspace") && o) { deleteSelected(); }
    else if ((e.key === "+" || e.key === "=") && o) { remember(); scale(o, 1.1); changed(); }
    else if (e.key === "-" && o) { remember(); scale(o, 1 / 1.1); changed(); }
    else if (e.key === "r" && o) { remember(); rotate(o, -Math.PI / 12); changed(); }
    else if (e.key === "R" && o) { remember(); rotate(o, Math.PI / 12); changed(); }
    else if (e.key === "Escape") { state.sel = -1; syncNumbers(); draw(); }
    else { return; }
    e.preventDefault();
  });
  document.addEventListener("keydown", function (e) {
    var tg = e.target && e.target.tagName;
    if ((e.ctrlKey || e.metaKey) && (e.key === "z" || e.key === "Z") && tg !== "INPUT" && tg !== "TEXTAREA" && e.target !== cv) { undo(); e.preventDefault(); }
  });

  /* ---------- numeric editing: the selected obstacle's centre, start and goal ---------- */
  function describeSel() {
    if (!state.file || state.sel < 0) { return "no obstacle selected"; }
    var o = state.file.obstacles[state.sel], c = centerOf(o);
    return "obstacle #" + (state.sel + 1) + " of " + state.file.obstacles.length + ", " + o.kind + " at (" + r3(c[0]) + ", " + r3(c[1]) + ") m";
  }
  function syncNumbers() {
    if (!state.file) { return; }
    var f = state.file, o = state.sel >= 0 ? f.obstacles[state.sel] : null, c = o ? centerOf(o) : null;
    [["sel-x", c ? r3(c[0]) : ""], ["sel-y", c ? r3(c[1]) : ""], ["start-x", f.start.x], ["start-y", f.start.y],
      ["goal-x", f.goal.x], ["goal-y", f.goal.y]].forEach(function (p) {
      if (document.activeElement !== $(p[0])) { $(p[0]).value = p[1]; }
    });
    $("sel-x").disabled = $("sel-y").disabled = !o;
    $("selection").textContent = describeSel();
  }
  ["sel-x", "sel-y", "start-x", "start-y", "goal-x", "goal-y"].forEach(function (id) {
    $(id).addEventListener("change", function () {
      var v = parseFloat($(id).value), f = state.file;
      if (!isFinite(v)) { showError(id.replace("-", " ") + ": \"" + $(id).value + "\" is not a number (m)"); syncNumbers(); return; }
      showError(null); remember();
      if (id === "start-x") { f.start.x = v; } else if (id === "start-y") { f.start.y = v; }
      else if (id === "goal-x") { f.goal.x = v; } else if (id === "goal-y") { f.goal.y = v; }
      else if (state.sel >= 0) {
        var o = f.obstacles[state.sel], c = centerOf(o);
        translate(o, id === "sel-x" ? v - c[0] : 0, id === "sel-y" ? v - c[1] : 0);
      }
      changed();
    });
  });
  function here() { return [r3(state.view.cx), r3(state.view.cy)]; }
  var none = { mu: null, eps: null, chi: null, a: null, radius: null, half_planes: null, center: null };
  function obstacle(fields) { return Object.assign({}, none, fields); }
  $("add-ellipse").onclick = function () { addObstacle(obstacle({ kind: "ellipse", center: here(), a: [[0.44, 0], [0, 1.56]] })); };
  $("add-circle").onclick = function () { addObstacle(obstacle({ kind: "circle", center: here(), radius: 1 })); };
  $("add-polygon").onclick = function () {
    var c = here();
    addObstacle(obstacle({ kind: "polygon", half_planes: [[1, 0, c[0] + 1], [-1, 0, -(c[0] - 1)], [0, 1, c[1] + 1], [0, -1, -(c[1] - 1)]] }));
  };

  /* ---------- form fields ---------- */
  function syncFields() {
    var f = state.file;
    // The file's own value; 0 (a point vehicle in the file) runs with asgism compare's
    // default footprint, which the note next to the field says.
    $("footprint").value = f.simulation.footprint_radius;
    footprintNote();
    $("dist-kind").value = f.disturbance.kind;
    $("dist-gain").value = f.disturbance.gain;
    $("duration").value = f.simulation.duration;
    $("heading").value = f.start.heading;
  }
  function footprintNote() {
    var v = parseFloat($("footprint").value);
    $("footprint-note").textContent = v === 0 ? "0: runs with asgism compare's default " + DEFAULT_FOOTPRINT + " m" : "";
  }
  var DEFAULT_FOOTPRINT = 0.2;
  var FIELDS = [["dist-gain", "Disturbance gain", "disturbance", "gain", -Infinity],
    ["duration", "Duration (s)", "simulation", "duration", 0], ["heading", "Start heading (rad)", "start", "heading", -Infinity],
    ["footprint", "Footprint radius (m)", "simulation", "footprint_radius", -1e-300]];
  /* Reads the fields into the file; returns a one-line message naming the first field
   * that is empty or not a number (or out of range), and then changes nothing. */
  function readFields() {
    var f = state.file, vals = [];
    for (var i = 0; i < FIELDS.length; i++) {
      var d = FIELDS[i], text = $(d[0]).value.trim(), v = Number(text);
      if (text === "" || !isFinite(v)) { return d[1] + ": \"" + text + "\" is not a number"; }
      if (!(v > d[4])) { return d[1] + ": " + text + " must be " + (d[4] === 0 ? "> 0" : "≥ 0"); }
      vals.push(v);
    }
    f.disturbance.kind = $("dist-kind").value;
    FIELDS.forEach(function (d, k) { f[d[2]][d[3]] = vals[k]; });
    return null;
  }
  ["footprint", "dist-kind", "dist-gain", "duration", "heading"].forEach(function (id) {
    $(id).addEventListener("change", function () {
      var before = JSON.stringify(state.file), err = readFields();
      showError(err);
      footprintNote();
      if (!err && JSON.stringify(state.file) !== before) { state.undo.push(JSON.stringify({ file: JSON.parse(before), sel: state.sel })); $("undo").disabled = false; changed(); }
    });
  });

  function chosen() {
    return state.names.filter(function (n) { var c = document.querySelector("input[data-controller='" + n + "']"); return c && c.checked; });
  }

  /* ---------- results ---------- */
  var COLS = [
    ["status", "status"], ["reached", "reached"], ["time_to_goal", "time to goal (s)", 2], ["final_distance", "final distance (m)", 3],
    ["min_clearance", "min clearance (m)", 3], ["time_in_obstacles", "time in obstacles (s)", 2], ["collisions", "collisions"],
    ["control_effort", "control effort (N² m² s)", 1], ["max_abs_torque", "peak torque (N m)", 2], ["chattering", "chattering (N m/s)", 1],
    ["mean_update_ns", "mean update (µs)", 2]
  ];
  function cell(m, c) {
    var v = m[c[0]];
    if (c[0] === "reached") { return v ? "yes" : "no"; }
    if (c[0] === "mean_update_ns") { v = v / 1000; }
    if (v === null || v === undefined) { return ""; }
    return typeof v === "number" && c[2] !== undefined ? v.toFixed(c[2]) : String(v);
  }
  function showTable(res) {
    var t = document.createElement("table"), tr = document.createElement("tr");
    ["controller"].concat(COLS.map(function (c) { return c[1]; })).forEach(function (h) { var th = document.createElement("th"); th.textContent = h; tr.appendChild(th); });
    t.appendChild(tr);
    function nameCell(row, name) {
      var td = document.createElement("td");
      AsgReplay.swatch(td, slotOf(name));
      var b = document.createElement("b"); b.textContent = name; td.appendChild(b);
      row.appendChild(td);
    }
    res.runs.forEach(function (r) {
      var row = document.createElement("tr");
      nameCell(row, r.controller);
      COLS.forEach(function (c) { var d = document.createElement("td"); d.textContent = cell(r.summary, c); row.appendChild(d); });
      t.appendChild(row);
    });
    // The controllers that refused the scenario: their message in the row.
    (res.refused || []).forEach(function (r) {
      var row = document.createElement("tr"), d = document.createElement("td");
      row.className = "refused";
      nameCell(row, r.controller);
      d.colSpan = COLS.length; d.textContent = "refused: " + r.error; row.appendChild(d);
      t.appendChild(row);
    });
    var cap = document.createElement("div");
    cap.textContent = res.name + ": " + res.duration + " s at dt = " + res.dt + " s, footprint " + res.footprint + " m; server time " + res.elapsed_ms.toFixed(0) + " ms.";
    $("table").innerHTML = "";
    $("table").appendChild(cap);
    $("table").appendChild(t);
    state.lastTable = t.textContent;
  }
  /* Greys the shown result and says why: the scene changed since its run. */
  function markStale() {
    var t = $("table").querySelector("table");
    if (t) { t.classList.add("stale"); }
    $("stale-note").hidden = !state.last;
    $("viewer").classList.toggle("stale", !!state.last);
  }
  /* The warnings of the scenario (as asgism compare prints them). */
  function showWarnings(list) {
    state.warnings = list || [];
    var w = $("warnings");
    w.innerHTML = "";
    state.warnings.forEach(function (text) { var d = document.createElement("div"); d.textContent = "warning: " + text; w.appendChild(d); });
  }
  var viewer = null;
  function clearResult() {
    if (viewer) { viewer.destroy(); viewer = null; }
    state.viewer = null; state.last = null; state.stale = false;
    $("table").innerHTML = ""; $("status").textContent = ""; $("export-csv").disabled = true;
    $("stale-note").hidden = true; $("viewer").classList.remove("stale");
    showWarnings([]);
  }
  /* Shows a finished run; `stale`: the scene changed while it ran. */
  function showResult(res, stale) {
    state.last = res; state.stale = !!stale; state.runs++; state.partial = null;
    // A scene opened from a link has no map layer yet: the run's replay brings it.
    if (!state.map && res.replay && res.replay.scene && res.replay.scene.map) { state.map = res.replay.scene.map; state.mapImage = null; }
    showTable(res);
    showWarnings(res.warnings);
    if (viewer) { viewer.destroy(); }
    $("viewer").classList.remove("stale"); $("stale-note").hidden = true;
    viewer = AsgReplay.create($("viewer"), res.replay, { keyboard: true, sceneWidth: 560, sceneHeight: 480, panelWidth: 520 });
    state.viewer = viewer;
    $("export-csv").disabled = false;
    if (state.stale) { markStale(); }
    draw();
  }
  function csvText(res) {
    var head = "controller,status,reached,time_to_goal_s,final_distance_m,min_clearance_m,time_in_obstacles_s,collisions,control_effort_N2m2s,peak_torque_Nm,chattering_Nm_per_s,mean_update_us\n";
    return head + res.runs.map(function (r) {
      var m = r.summary, v = function (x) { return x === null || x === undefined ? "" : String(x); };
      return [r.controller, m.status, m.reached, v(m.time_to_goal), v(m.final_distance), v(m.min_clearance), v(m.time_in_obstacles),
        m.collisions, v(m.control_effort), v(m.max_abs_torque), v(m.chattering), v(m.mean_update_ns / 1000)].join(",");
    }).join("\n") + "\n";
  }
  function download(name, text, type) {
    var a = document.createElement("a");
    a.href = URL.createObjectURL(new Blob([text], { type: type }));
    a.download = name; document.body.appendChild(a); a.click();
    setTimeout(function () { URL.revokeObjectURL(a.href); a.remove(); }, 1000);
  }

  /* ---------- actions ---------- */
  function run() {
    if (state.abort) { return; }
    var bad = readFields();
    showError(bad);
    if (bad) { return; }
    var names = chosen();
    if (!names.length) { showError("pick at least one controller"); return; }
    var ctl = new AbortController(), t0 = performance.now(), gen0 = state.gen;
    state.abort = ctl;
    $("run").disabled = true; $("cancel").disabled = false;
    var body = { scenario: state.file, controllers: names };
    // 0 in the file: the server uses asgism compare's default (the note says so).
    if (state.file.simulation.footprint_radius > 0) { body.footprint = state.file.simulation.footprint_radius; }
    state.progress = { done: names.map(function () { return 0; }), steps: null, finished: [], events: 0 };
    state.partial = names.map(function () { return null; }); state.partialDraws = 0;
    var showProgress = function () {
      var pr = state.progress, secs = ((performance.now() - t0) / 1000).toFixed(1), frac = 0;
      if (pr.steps) {
        var tot = 0, dn = 0;
        pr.steps.forEach(function (n, k) { tot += n; dn += pr.finished.indexOf(k) >= 0 ? n : Math.min(n, pr.done[k]); });
        frac = tot > 0 ? dn / tot : 0;
      }
      $("progress").value = frac;
      $("status").textContent = "running " + names.length + " controller(s)… " + Math.round(100 * frac) + " %, " +
        pr.finished.length + " done, " + secs + " s";
    };
    $("progress").hidden = false;
    var timer = setInterval(showProgress, 100);
    // POST /api/compare/stream: NDJSON events (start, progress, run, then done or error).
    return fetch("/api/compare/stream", {
      method: "POST", signal: ctl.signal, headers: { "content-type": "application/json" }, body: JSON.stringify(body)
    }).then(function (r) {
      if (!r.ok) { return r.json().then(function (j) { throw new Error(j.error || ("HTTP " + r.status)); }); }
      var reader = r.body.getReader(), dec = new TextDecoder(), buf = "", result = null;
      var handle = function (ev) {
        var pr = state.progress;
        pr.events++;
        if (ev.event === "start") {
          // Only the controllers that did not refuse run: the run events index them.
          pr.steps = ev.steps; showWarnings(ev.warnings);
          if (ev.controllers) { state.partial = ev.controllers.map(function () { return null; }); pr.done = ev.steps.map(function () { return 0; }); }
        }
        else if (ev.event === "progress") { pr.done = ev.done; pr.steps = ev.steps; }
        else if (ev.event === "run") {
          pr.finished.push(ev.index);
          // Draw this controller's path now (the paths that have arrived, the others
          // still to come).
          // One redraw per frame, however many runs arrived since the last one.
          if (ev.replay_run) {
            state.partial[ev.index] = ev.replay_run; state.partialDraws++;
            if (!state.drawPending) {
              state.drawPending = true;
              requestAnimationFrame(function () { state.drawPending = false; draw(); });
            }
          }
        }
        else if (ev.event === "done") {
          // The paths came with the run events: the answer leaves them out
          // (replay_runs = "in_run_events") and the page puts them back.
          if (ev.replay && ev.replay_runs === "in_run_events") { ev.replay.runs = state.partial.slice(); }
          result = ev; state.lastPhases = { answer_ms: performance.now() - t0 };
        }
        else if (ev.event === "error") { throw new Error(ev.error); }
      };
      var pump = function () {
        return reader.read().then(function (c) {
          if (c.value) { buf += dec.decode(c.value, { stream: true }); }
          var nl;
          while ((nl = buf.indexOf("\n")) >= 0) {
            var ln = buf.slice(0, nl); buf = buf.slice(nl + 1);
            if (ln.trim()) { handle(JSON.parse(ln)); }
          }
          if (c.done) {
            if (!result) { throw new Error("the server ended the stream without a result"); }
            return result;
          }
          showProgress();
          return pump();
        });
      };
      return pump();
    }).then(function (res) {
      showResult(res, state.gen !== gen0);
      if (state.lastPhases) { state.lastPhases.shown_ms = performance.now() - t0; }
      // Time from pressing Run to the drawn result (after the browser painted it).
      return new Promise(function (ok) { requestAnimationFrame(function () { ok(res); }); });
    }).then(function () {
      state.lastRunMs = performance.now() - t0;
      $("status").textContent = "done in " + state.lastRunMs.toFixed(0) + " ms";
    }).catch(function (e) {
      var cancelled = e.name === "AbortError";
      state.cancelled = (state.cancelled || 0) + (cancelled ? 1 : 0);
      $("status").textContent = cancelled ? "cancelled" : "failed";
      if (!cancelled) { showError(e); }
    }).finally(function () {
      clearInterval(timer); state.abort = null;
      if (state.partial) { state.partial = null; draw(); }
      $("progress").hidden = true;
      $("run").disabled = false; $("cancel").disabled = true;
    });
  }
  state.run = run;
  // A pointer click leaves no focus on Run, so that Space then plays the replay (a
  // keyboard user who presses Space on Run runs again, as on any button).
  $("run").onclick = function (e) { if (e && e.detail > 0) { $("run").blur(); } run(); };
  $("cancel").onclick = function () { if (state.abort) { state.abort.abort(); } };
  $("export-toml").onclick = function () {
    var bad = readFields();
    showError(bad);
    if (bad) { return; }
    api("POST", "/api/toml", { scenario: state.file }).then(function (r) { download((r.name || "scenario") + ".toml", r.toml, "application/toml"); }).catch(showError);
  };
  $("export-csv").onclick = function () { if (state.last) { download("comparison.csv", csvText(state.last), "text/csv"); } };

  /* ---------- a link that holds the scene ----------
   * The scene and the ticked controllers go in the URL fragment (#scene=…, base64url of
   * the JSON), which browsers never send to a server; opening the link loads them. */
  function b64url(text) {
    var bytes = new TextEncoder().encode(text), bin = "";
    for (var i = 0; i < bytes.length; i++) { bin += String.fromCharCode(bytes[i]); }
    return btoa(bin).replace(/\+/g, "-").replace(/\//g, "_").replace(/=+$/, "");
  }
  function unb64url(s) {
    var bin = atob(s.replace(/-/g, "+").replace(/_/g, "/")), bytes = new Uint8Array(bin.length);
    for (var i = 0; i < bin.length; i++) { bytes[i] = bin.charCodeAt(i); }
    return new TextDecoder().decode(bytes);
  }
  function shareLink() {
    var bad = readFields();
    if (bad) { showError(bad); return null; }
    var url = location.href.split("#")[0] + "#scene=" + b64url(JSON.stringify({ file: state.file, controllers: chosen() }));
    history.replaceState(null, "", url);
    $("share-url").value = url; $("share-url").hidden = false;
    return url;
  }
  state.shareLink = shareLink;
  $("share").onclick = function () {
    var url = shareLink();
    if (url && navigator.clipboard) { navigator.clipboard.writeText(url).catch(function () { /* shown in the field */ }); }
  };
  /* The scene of the link the page was opened with, or null. */
  function linkedScene() {
    var m = /[#&]scene=([A-Za-z0-9_-]+)/.exec(location.hash);
    if (!m) { return null; }
    try { return JSON.parse(unb64url(m[1])); } catch (e) { showError("the link's scene cannot be read: " + e.message); return null; }
  }

  function loadScene(name) {
    showError(null);
    return api("GET", "/api/scenario/" + encodeURIComponent(name)).then(function (r) {
      if (state.abort) { state.abort.abort(); }
      clearResult();
      state.file = r.file; state.map = r.map || null; state.mapImage = null; state.sel = -1; state.gen++; state.undo = []; $("undo").disabled = true;
      fitView(); syncFields(); syncNumbers(); draw();
      state.ready = true;
    }).catch(showError);
  }
  state.loadScene = loadScene;
  $("load").onclick = function () { loadScene($("scene-select").value); };

  Promise.all([api("GET", "/api/scenarios"), api("GET", "/api/controllers")]).then(function (r) {
    r[0].scenarios.forEach(function (n) { var o = document.createElement("option"); o.value = o.textContent = n; $("scene-select").appendChild(o); });
    $("scene-select").value = r[0].scenarios.indexOf("paper") >= 0 ? "paper" : r[0].scenarios[0];
    state.names = r[1].controllers;
    state.names.forEach(function (n, k) {
      var l = document.createElement("label"), c = document.createElement("input");
      c.type = "checkbox"; c.checked = (r[1].compare_default || state.names).indexOf(n) >= 0; c.dataset.controller = n;
      l.appendChild(c); l.appendChild(document.createTextNode(" " + n));
      $("controllers").appendChild(l);
    });
    var linked = linkedScene();
    if (linked && linked.file) {
      clearResult();
      state.file = linked.file; state.sel = -1;
      if (linked.controllers) { state.names.forEach(function (n) { document.querySelector("input[data-controller='" + n + "']").checked = linked.controllers.indexOf(n) >= 0; }); }
      fitView(); syncFields(); syncNumbers(); draw();
      state.ready = true;
      return null;
    }
    return loadScene($("scene-select").value);
  }).catch(showError);
})();
