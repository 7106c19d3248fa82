/* asgism replay viewer: draws the data of asgism_plot::replay (format
 * "asgism-replay/1") on canvases. No dependencies, no network access.
 * AsgReplay.create(container, data, {keyboard: true}) returns the viewer. */
(function (global) {
  "use strict";
  /* Colour-blind-safe colours (Okabe & Ito 2008, without its yellow, then Tol's muted
   * indigo, olive, wine and teal), one per controller slot (its place in the server's
   * registry, `slot` of a run; else its place on the page), so a controller keeps its
   * colour whichever others are shown. None is the collision red: apf's old #d62728
   * was. Each slot also has a dash pattern, so runs differ by more than colour. */
  var COLORS = ["#0072B2", "#E69F00", "#009E73", "#CC79A7", "#56B4E9",
    "#332288", "#999933", "#882255", "#44AA99", "#D55E00"];
  var DASHES = [[], [9, 4], [2, 3], [10, 3, 2, 3], [5, 5], [14, 4], [2, 7], [7, 2, 2, 2, 2, 2], [12, 3, 4, 3], [3, 3, 9, 3]];
  var SPEEDS = [1, 2, 4, 8, 16];
  var PANELS = [
    { key: "tau_r", title: "right wheel torque τ_R", unit: "N m" },
    { key: "tau_l", title: "left wheel torque τ_L", unit: "N m" },
    { key: "s", title: "sliding variable ‖s‖", unit: "units of s" },
    { key: "cost", title: "cost F(δ_t)", unit: "m + penalties" }
  ];
  /* The panels under the scene: the motion. v and ω of the axle midpoint come from the
   * recorded wheel rates, v = R(φ̇_R + φ̇_L)/2, ω = R(φ̇_R − φ̇_L)/(2L) (the paper's
   * kinematics, eq. (1)), with the drawn vehicle's R and L; the distance to the goal is
   * that of the axle midpoint. */
  var MORE = [
    { key: "v", title: "speed v", unit: "m/s" },
    { key: "omega", title: "turn rate ω", unit: "rad/s" },
    { key: "dphi_r", title: "right wheel rate φ̇_R", unit: "rad/s" },
    { key: "dphi_l", title: "left wheel rate φ̇_L", unit: "rad/s" },
    { key: "dist", title: "distance to goal", unit: "m" }
  ];
  var COLLISION = "#d00000";
  /* The grown obstacles (drawn at 35 % over white) and the plan's path. */
  var GROWN = "#f0b070", PLAN = "#3a3a3a";
  /* Smallest drawn vehicle radius (px): a 0.2 m disc is a few pixels on a 20 m scene. */
  var MIN_VEHICLE_PX = 11;

  function color(i) { return COLORS[i % COLORS.length]; }
  function dash(i) { return DASHES[i % DASHES.length]; }
  /* Device pixels per CSS pixel, at least 1. */
  function dpr() { return Math.max(1, global.devicePixelRatio || 1); }
  /* A canvas of w × h CSS pixels with a backing store of dpr() times as many pixels,
   * its context scaled so that drawing is in CSS pixels. */
  function sized(cv, w, h) {
    var r = dpr();
    cv.width = Math.round(w * r); cv.height = Math.round(h * r);
    cv.style.width = w + "px";
    cv.w = w; cv.h = h; cv.ratio = r;
    var g = cv.getContext("2d");
    g.setTransform(r, 0, 0, r, 0, 0);
    return cv;
  }
  /* Draws the offscreen canvas bg (made by sized()) onto g at CSS size. */
  function blit(g, bg) { g.drawImage(bg, 0, 0, bg.w, bg.h); }
  /* The legend's sample of a run's line: its colour and dash. */
  function swatch(parent, slot) {
    var cv = sized(el("canvas", "sw-line", parent), 26, 10), g = cv.getContext("2d");
    g.strokeStyle = color(slot); g.lineWidth = 2.5; g.setLineDash(dash(slot));
    g.beginPath(); g.moveTo(1, 5); g.lineTo(25, 5); g.stroke();
    cv.setAttribute("aria-hidden", "true");
    return cv;
  }

  function el(tag, cls, parent, text) {
    var e = document.createElement(tag);
    if (cls) { e.className = cls; }
    if (text !== undefined) { e.textContent = text; }
    if (parent) { parent.appendChild(e); }
    return e;
  }

  function finite(v) { return typeof v === "number" && isFinite(v); }

  /* Largest i with a[i] <= x (0 if x < a[0]). */
  function bsearch(a, x) {
    var lo = 0, hi = a.length - 1;
    if (hi < 0) { return -1; }
    if (x >= a[hi]) { return hi; }
    while (hi - lo > 1) {
      var mid = (lo + hi) >> 1;
      if (a[mid] <= x) { lo = mid; } else { hi = mid; }
    }
    return lo;
  }

  function niceStep(range, n) {
    if (!(range > 0)) { return 1; }
    var raw = range / n, p = Math.pow(10, Math.floor(Math.log10(raw))), m = raw / p;
    return (m < 1.5 ? 1 : m < 3 ? 2 : m < 7 ? 5 : 10) * p;
  }

  function fmt(v, digits) {
    if (!finite(v)) { return "–"; }
    var a = Math.abs(v);
    if (a !== 0 && (a >= 1e5 || a < 1e-3)) { return v.toExponential(2); }
    return v.toFixed(digits === undefined ? 2 : digits);
  }

  function tickLabel(v, step) {
    var d = Math.max(0, -Math.floor(Math.log10(step) + 1e-9));
    var a = Math.abs(v);
    if (a !== 0 && (a >= 1e5 || a < 1e-3)) { return v.toExponential(1); }
    return v.toFixed(Math.min(d, 6));
  }

  /* Pose of run `run` at time t, linearly interpolated between frames. */
  function poseAt(run, t) {
    var f = run.frames, n = f.t.length;
    if (n === 0) { return null; }
    var i = bsearch(f.t, t);
    if (i < 0) { i = 0; }
    if (i >= n - 1 || t <= f.t[0]) {
      var k = t <= f.t[0] ? 0 : n - 1;
      return { i: k, a: 0, x: f.x[k], y: f.y[k], th: f.theta[k], ox: f.ox[k], oy: f.oy[k] };
    }
    var dt = f.t[i + 1] - f.t[i], a = dt > 0 ? (t - f.t[i]) / dt : 0;
    function L(c) { return c[i] + a * (c[i + 1] - c[i]); }
    return { i: i, a: a, x: L(f.x), y: L(f.y), th: L(f.theta), ox: L(f.ox), oy: L(f.oy) };
  }

  /* ---------- GIF89a encoder (no dependencies) ----------
   * A fixed palette of 6 × 7 × 6 levels of red, green, blue (252 colours; each pixel
   * takes the nearest level per channel) and LZW as the GIF89a specification gives it
   * (variable code size 9–12 bits, a clear code when the table is full). */
  function gifWriter(w, h) {
    var bytes = [], i;
    function u8(v) { bytes.push(v & 255); }
    function u16(v) { u8(v); u8(v >> 8); }
    function str(t) { for (var k = 0; k < t.length; k++) { u8(t.charCodeAt(k)); } }
    str("GIF89a"); u16(w); u16(h); u8(0xf7); u8(0); u8(0);
    for (i = 0; i < 256; i++) {
      var r = Math.floor(i / 42), g = Math.floor((i % 42) / 6), b = i % 6;
      if (i < 252) { u8(Math.round(r * 255 / 5)); u8(Math.round(g * 255 / 6)); u8(Math.round(b * 255 / 5)); } else { u8(0); u8(0); u8(0); }
    }
    // Loop forever (the NETSCAPE2.0 application extension).
    u8(0x21); u8(0xff); u8(11); str("NETSCAPE2.0"); u8(3); u8(1); u16(0); u8(0);
    var dict = new Int16Array(4096 * 256), idx = new Uint8Array(w * h);
    function frame(rgba, delayCs) {
      for (var p = 0, q = 0; p < idx.length; p++, q += 4) {
        idx[p] = Math.round(rgba[q] * 5 / 255) * 42 + Math.round(rgba[q + 1] * 6 / 255) * 6 + Math.round(rgba[q + 2] * 5 / 255);
      }
      u8(0x21); u8(0xf9); u8(4); u8(0); u16(delayCs); u8(0); u8(0);
      u8(0x2c); u16(0); u16(0); u16(w); u16(h); u8(0);
      u8(8);
      var out = [], cur = 0, nbits = 0, size = 9, next = 258;
      function emit(code) {
        cur |= code << nbits; nbits += size;
        while (nbits >= 8) { out.push(cur & 255); cur >>>= 8; nbits -= 8; }
      }
      dict.fill(0);
      emit(256);
      var prefix = idx[0];
      for (p = 1; p < idx.length; p++) {
        var k = idx[p], key = prefix * 256 + k, c = dict[key];
        if (c) { prefix = c; continue; }
        emit(prefix);
        prefix = k;
        if (next === 4096) { emit(256); next = 258; size = 9; dict.fill(0); } else {
          if (next >= (1 << size)) { size++; }
          dict[key] = next++;
        }
      }
      emit(prefix); emit(257);
      if (nbits > 0) { out.push(cur & 255); }
      for (p = 0; p < out.length; p += 255) {
        var n = Math.min(255, out.length - p);
        u8(n);
        for (var m = 0; m < n; m++) { bytes.push(out[p + m]); }
      }
      u8(0);
    }
    function finish() { u8(0x3b); return new Uint8Array(bytes); }
    return { frame: frame, finish: finish };
  }

  /* A map layer's cells (scene.map of asgism_plot::layers::map_layer) as a canvas,
   * one pixel a cell, top row first: occupied dark, unknown grey (lighter when unknown
   * cells are free), free transparent; null without cells. */
  function mapCanvas(map) {
    if (!map || !(map.width > 0 && map.height > 0)) { return null; }
    var cv = document.createElement("canvas");
    cv.width = map.width; cv.height = map.height;
    var g = cv.getContext("2d"), img = g.createImageData(map.width, map.height), d = img.data;
    var c = map.cells || [], cell = 0, W = map.width, H = map.height;
    var RGBA = [[0, 0, 0, 0], [64, 64, 64, 255], [150, 150, 150, map.unknown === "free" ? 90 : 200]];
    for (var q = 0; q + 1 < c.length; q += 2) {
      var col = RGBA[c[q]] || RGBA[1];
      for (var n = 0; n < c[q + 1] && cell < W * H; n++, cell++) {
        var i = cell % W, j = Math.floor(cell / W), o = 4 * ((H - 1 - j) * W + i);
        d[o] = col[0]; d[o + 1] = col[1]; d[o + 2] = col[2]; d[o + 3] = col[3];
      }
    }
    g.putImageData(img, 0, 0);
    return cv;
  }
  /* Draws mapCanvas(map) on g with the map's origin at pixel (ox, oy), s px per metre,
   * rotated by the origin's yaw. */
  function drawMap(g, map, img, ox, oy, s) {
    g.save();
    g.translate(ox, oy);
    g.rotate(-(map.origin[2] || 0));
    g.scale(s * map.resolution, s * map.resolution);
    g.imageSmoothingEnabled = false;
    g.drawImage(img, 0, -map.height);
    g.restore();
  }

  function valueAt(run, key, t) {
    var f = run.frames, i = bsearch(f.t, t);
    return i < 0 || !f[key] ? NaN : f[key][i];
  }

  /* Adds each run's derived series (v, ω, distance to goal; NaN wheel rates for data
   * without them) to its frames. */
  function derive(runs, sc, veh) {
    var R = veh.wheel_radius, L = veh.half_track;
    runs.forEach(function (r) {
      var f = r.frames, n = f.t.length, i;
      if (!f.dphi_r) { f.dphi_r = f.t.map(function () { return NaN; }); f.dphi_l = f.dphi_r.slice(); }
      f.v = new Array(n); f.omega = new Array(n); f.dist = new Array(n);
      for (i = 0; i < n; i++) {
        var a = f.dphi_r[i], b = f.dphi_l[i];
        f.v[i] = finite(R) && finite(a) && finite(b) ? R * (a + b) / 2 : NaN;
        f.omega[i] = finite(R) && L > 0 && finite(a) && finite(b) ? R * (a - b) / (2 * L) : NaN;
        f.dist[i] = finite(f.x[i]) && finite(f.y[i]) ? Math.hypot(f.x[i] - sc.goal[0], f.y[i] - sc.goal[1]) : NaN;
      }
    });
  }

  function create(container, data, opts) {
    opts = opts || {};
    var runs = data.runs || [], sc = data.scene, veh = data.vehicle || {};
    var tEnd = 0;
    runs.forEach(function (r) {
      var t = r.frames.t;
      if (t.length && finite(t[t.length - 1])) { tEnd = Math.max(tEnd, t[t.length - 1]); }
    });
    derive(runs, sc, veh);
    var state = { t: 0, playing: false, speed: 1, last: null, raf: 0, draws: 0, hidden: runs.map(function () { return false; }), hoverT: null };
    /* The colour/dash slot of run k: its controller's place in the registry when given. */
    function slotOf(k) { var s = runs[k] && runs[k].slot; return typeof s === "number" && s >= 0 ? s : k; }
    function shown(k) { return !state.hidden[k]; }

    container.innerHTML = "";
    container.classList.add("asg-replay");
    var main = el("div", "asg-main", container);
    var sceneCv = sized(el("canvas", "asg-scene", main), opts.sceneWidth || 640, opts.sceneHeight || 560);
    sceneCv.setAttribute("role", "img");
    sceneCv.setAttribute("aria-label", "scene: obstacles, start, goal and each run's path and vehicle at the cursor time");
    var panelsDiv = el("div", "asg-panels", main);
    var panelH = Math.floor(((opts.sceneHeight || 560) - 12) / PANELS.length);
    var moreDiv = el("div", "asg-panels asg-more", container);
    moreDiv.setAttribute("aria-label", "motion panels: v, ω, wheel rates, distance to goal");
    var panels = PANELS.concat(MORE).map(function (p, k) {
      var more = k >= PANELS.length;
      var cv = sized(el("canvas", "asg-panel", more ? moreDiv : panelsDiv), more ? Math.round((opts.panelWidth || 560) * 0.72) : opts.panelWidth || 560, more ? Math.min(panelH, 120) : panelH);
      cv.setAttribute("role", "img");
      cv.setAttribute("aria-label", p.title + " (" + p.unit + ") against time; values at the cursor in the readout below");
      cv.dataset.key = p.key;
      return { spec: p, cv: cv, bg: null, map: null };
    });
    var controls = el("div", "asg-controls", container);
    var playBtn = el("button", "asg-play", controls, "▶ Play");
    playBtn.type = "button";
    var slider = el("input", "asg-slider", controls);
    slider.type = "range";
    slider.min = "0";
    slider.max = String(tEnd);
    slider.step = "0.01";
    slider.value = "0";
    slider.setAttribute("aria-label", "time (s)");
    var speedSel = el("select", "asg-speed", controls);
    SPEEDS.forEach(function (s) {
      var o = el("option", null, speedSel, "×" + s);
      o.value = String(s);
    });
    speedSel.setAttribute("aria-label", "speed");
    var timeLbl = el("span", "asg-time", controls);
    var viewBar = el("span", "asg-viewbar", controls);
    var zoomIn = el("button", "asg-zoom-in", viewBar, "+"), zoomOut = el("button", "asg-zoom-out", viewBar, "−"), fitBtn = el("button", "asg-fit", viewBar, "fit");
    zoomIn.type = zoomOut.type = fitBtn.type = "button";
    zoomIn.setAttribute("aria-label", "zoom in"); zoomOut.setAttribute("aria-label", "zoom out"); fitBtn.setAttribute("aria-label", "fit the scene");
    var followSel = el("select", "asg-follow", viewBar);
    followSel.setAttribute("aria-label", "follow a run");
    el("option", null, followSel, "follow: none").value = "-1";
    runs.forEach(function (r, k) { el("option", null, followSel, "follow " + r.label).value = String(k); });
    var trueLbl = el("label", "asg-true", viewBar), trueCb = el("input", null, trueLbl);
    trueCb.type = "checkbox"; el("span", null, trueLbl, " true-scale vehicle");
    var pngBtn = el("button", "asg-png", controls, "PNG");
    pngBtn.type = "button"; pngBtn.title = "save the scene as drawn now (PNG)";
    var gifBtn = el("button", "asg-gif", controls, "GIF");
    gifBtn.type = "button"; gifBtn.title = "the animation from the start to the end as an animated GIF (at the chosen speed, up to 120 frames, 480 px wide)";
    var webmBtn = el("button", "asg-webm", controls, "WebM");
    webmBtn.type = "button"; webmBtn.title = "record the scene from the start to the end at the chosen speed (WebM video); press again to stop";
    timeLbl.setAttribute("aria-live", "off");
    var legend = el("div", "asg-legend", container);
    var readout = el("table", "asg-readout", container);
    readout.setAttribute("aria-label", "every run's values at the cursor");
    var info = el("div", "asg-runinfo", container);
    el("div", "asg-help", container,
      "Keys: space play/pause · ←/→ −/+1 s (Shift: 0.1 s) · ↑/↓ faster/slower · Home/End. " +
      "Red crosses and ticks: the footprint enters an obstacle; red trail: inside. " +
      "Untick a run to hide it, solo to show it alone (the panels rescale); hover a panel to read every run at that time.");

    /* ---------- scene geometry ---------- */
    var bodyTrue = sc.footprint_radius > 0 ? sc.footprint_radius : 1.25 * (veh.half_track || 0.17);
    var bounds = { x0: Infinity, x1: -Infinity, y0: Infinity, y1: -Infinity };
    function grow(x, y) {
      if (!finite(x) || !finite(y) || Math.abs(x) > 1e6 || Math.abs(y) > 1e6) { return; }
      bounds.x0 = Math.min(bounds.x0, x); bounds.x1 = Math.max(bounds.x1, x);
      bounds.y0 = Math.min(bounds.y0, y); bounds.y1 = Math.max(bounds.y1, y);
    }
    (sc.obstacles || []).forEach(function (o) { o.outline.forEach(function (p) { grow(p[0], p[1]); }); });
    grow(sc.start[0], sc.start[1]);
    grow(sc.goal[0] - sc.goal_tolerance, sc.goal[1] - sc.goal_tolerance);
    grow(sc.goal[0] + sc.goal_tolerance, sc.goal[1] + sc.goal_tolerance);
    runs.forEach(function (r) {
      for (var i = 0; i < r.frames.x.length; i++) { grow(r.frames.x[i], r.frames.y[i]); }
    });
    if (!(bounds.x1 >= bounds.x0)) { bounds = { x0: -1, x1: 1, y0: -1, y1: 1 }; }
    var M = { l: 52, r: 12, t: 12, b: 40 };
    /* The view: centre (cx, cy) (m) and scale s (px/m), equal on both axes. */
    function makeView(cx, cy, s) {
      var w = sceneCv.w - M.l - M.r, h = sceneCv.h - M.t - M.b;
      return {
        s: s, cx: cx, cy: cy,
        X: function (x) { return M.l + w / 2 + (x - cx) * s; },
        Y: function (y) { return M.t + h / 2 - (y - cy) * s; },
        x0: cx - w / 2 / s, x1: cx + w / 2 / s, y0: cy - h / 2 / s, y1: cy + h / 2 / s
      };
    }
    /* The whole scene and every path in view. */
    var fit = (function () {
      var w = sceneCv.w - M.l - M.r, h = sceneCv.h - M.t - M.b;
      var dx = Math.max(bounds.x1 - bounds.x0, 1e-3), dy = Math.max(bounds.y1 - bounds.y0, 1e-3);
      var pad = 0.05 * Math.max(dx, dy) + bodyTrue;
      var x0 = bounds.x0 - pad, x1 = bounds.x1 + pad, y0 = bounds.y0 - pad, y1 = bounds.y1 + pad;
      return { cx: (x0 + x1) / 2, cy: (y0 + y1) / 2, s: Math.min(w / (x1 - x0), h / (y1 - y0)) };
    })();
    var view = makeView(fit.cx, fit.cy, fit.s);
    /* The vehicle is drawn at least MIN_VEHICLE_PX wide unless "true scale" is ticked. */
    var trueScale = false;
    function vehicleScale() { return trueScale ? 1 : Math.max(1, MIN_VEHICLE_PX / (bodyTrue * view.s)); }
    var vehScale = vehicleScale();

    /* ---------- layers: the map, the grown obstacles, the plan ---------- */
    var plan = sc.plan || null, map = sc.map || null;
    var layers = { map: !!map, grown: !!plan, plan: !!plan };
    /* Obstacle k is one of the map's rectangles (drawn as the map instead). */
    function isMapRect(k) { return !!map && layers.map && k >= map.first_obstacle; }
    var mapImage = map ? mapCanvas(map) : null;
    /* Draws the map and the grown obstacles (each obstacle's Minkowski sum with the
     * disc of radius keep_out = body + margin: the polygon filled and stroked with
     * round joins at twice that width, exact for a convex outline). */
    function drawLayersUnder(g) {
      if (mapImage && layers.map) { drawMap(g, map, mapImage, view.X(map.origin[0]), view.Y(map.origin[1]), view.s); }
      if (plan && layers.grown && plan.keep_out > 0) {
        var lay = sized(document.createElement("canvas"), sceneBg.w, sceneBg.h), h = lay.getContext("2d");
        h.fillStyle = h.strokeStyle = GROWN; h.lineJoin = "round"; h.lineCap = "round";
        h.lineWidth = 2 * plan.keep_out * view.s;
        (sc.obstacles || []).forEach(function (o) {
          if (o.outline.length < 3) { return; }
          h.beginPath();
          o.outline.forEach(function (p, i) { if (i === 0) { h.moveTo(view.X(p[0]), view.Y(p[1])); } else { h.lineTo(view.X(p[0]), view.Y(p[1])); } });
          h.closePath(); h.fill(); h.stroke();
        });
        g.save(); g.setTransform(1, 0, 0, 1, 0, 0); g.globalAlpha = 0.35; g.drawImage(lay, 0, 0); g.restore();
      }
    }
    /* The plan's path from the start (the descent of the field the planners follow). */
    function drawPlan(g) {
      if (!plan || !layers.plan || !plan.path || plan.path.length < 2) { return; }
      g.save();
      g.strokeStyle = PLAN; g.lineWidth = 1.75; g.setLineDash([7, 3, 1.5, 3]);
      g.beginPath();
      plan.path.forEach(function (p, i) { if (i === 0) { g.moveTo(view.X(p[0]), view.Y(p[1])); } else { g.lineTo(view.X(p[0]), view.Y(p[1])); } });
      g.stroke(); g.restore();
    }
    /* Shows or hides a layer ("map", "grown", "plan"). */
    function setLayer(name, on) {
      if (!(name in layers)) { return; }
      layers[name] = !!on;
      legend.querySelectorAll("input[data-layer]").forEach(function (cb) { cb.checked = layers[cb.dataset.layer]; });
      drawSceneBg(); render();
    }

    /* Static background of the scene: axes, obstacles, start, goal. */
    var sceneBg = sized(document.createElement("canvas"), sceneCv.w, sceneCv.h);
    function drawSceneBg() {
      var g = sceneBg.getContext("2d"), W = sceneBg.w, H = sceneBg.h;
      g.save();
      g.fillStyle = "#fff"; g.fillRect(0, 0, W, H);
      g.font = "12px sans-serif"; g.strokeStyle = "#eee"; g.fillStyle = "#333"; g.lineWidth = 1;
      var step = niceStep(Math.max(view.x1 - view.x0, view.y1 - view.y0), 8), v;
      g.textAlign = "center"; g.textBaseline = "top";
      for (v = Math.ceil(view.x0 / step) * step; v <= view.x1; v += step) {
        g.beginPath(); g.moveTo(view.X(v), M.t); g.lineTo(view.X(v), H - M.b); g.stroke();
        g.fillText(tickLabel(v, step), view.X(v), H - M.b + 4);
      }
      g.textAlign = "right"; g.textBaseline = "middle";
      for (v = Math.ceil(view.y0 / step) * step; v <= view.y1; v += step) {
        g.beginPath(); g.moveTo(M.l, view.Y(v)); g.lineTo(W - M.r, view.Y(v)); g.stroke();
        g.fillText(tickLabel(v, step), M.l - 4, view.Y(v));
      }
      g.strokeStyle = "#888"; g.strokeRect(M.l, M.t, W - M.l - M.r, H - M.t - M.b);
      g.textAlign = "center"; g.textBaseline = "bottom"; g.fillText("x (m)", M.l + (W - M.l - M.r) / 2, H - 2);
      g.save(); g.translate(12, M.t + (H - M.t - M.b) / 2); g.rotate(-Math.PI / 2);
      g.textBaseline = "middle"; g.fillText("y (m)", 0, 0); g.restore();
      // Everything in the scene is clipped to the plot (zoomed in, it may reach beyond).
      g.save(); g.beginPath(); g.rect(M.l, M.t, W - M.l - M.r, H - M.t - M.b); g.clip();
      drawLayersUnder(g);
      (sc.obstacles || []).forEach(function (o, k) {
        if (o.outline.length < 3 || isMapRect(k)) { return; }
        g.beginPath();
        o.outline.forEach(function (p, i) {
          if (i === 0) { g.moveTo(view.X(p[0]), view.Y(p[1])); } else { g.lineTo(view.X(p[0]), view.Y(p[1])); }
        });
        g.closePath();
        g.fillStyle = "rgba(110,110,110,0.28)"; g.fill();
        g.strokeStyle = "#555"; g.lineWidth = 1.5; g.stroke();
        var cx = 0, cy = 0;
        o.outline.forEach(function (p) { cx += p[0]; cy += p[1]; });
        g.fillStyle = "#444"; g.textAlign = "center"; g.textBaseline = "middle";
        g.fillText("#" + (k + 1), view.X(cx / o.outline.length), view.Y(cy / o.outline.length));
      });
      drawPlan(g);
      // Goal and its tolerance.
      g.setLineDash([5, 4]); g.strokeStyle = "#2a8a2a"; g.lineWidth = 1.5;
      g.beginPath(); g.arc(view.X(sc.goal[0]), view.Y(sc.goal[1]), Math.max(2, sc.goal_tolerance * view.s), 0, 2 * Math.PI); g.stroke();
      g.setLineDash([]);
      g.fillStyle = "#2a8a2a";
      g.beginPath(); g.arc(view.X(sc.goal[0]), view.Y(sc.goal[1]), 4, 0, 2 * Math.PI); g.fill();
      // Start with its heading.
      var sx = view.X(sc.start[0]), sy = view.Y(sc.start[1]), h = sc.start_heading || 0;
      g.strokeStyle = "#000"; g.fillStyle = "#000"; g.lineWidth = 2;
      g.beginPath(); g.rect(sx - 4, sy - 4, 8, 8); g.fill();
      g.beginPath(); g.moveTo(sx, sy); g.lineTo(sx + 18 * Math.cos(h), sy - 18 * Math.sin(h)); g.stroke();
      g.restore(); g.restore();
    }
    drawSceneBg();

    function drawVehicle(g, run, k, p) {
      var c = color(slotOf(k)), X = view.X(p.x), Y = view.Y(p.y);
      var s = view.s * vehScale, R = bodyTrue * s, L = (veh.half_track || bodyTrue * 0.8) * s;
      var wr = Math.max((veh.wheel_radius || bodyTrue * 0.5) * s, 2), ww = Math.max(wr * 0.45, 2);
      g.save();
      g.translate(X, Y); g.rotate(-p.th);
      g.fillStyle = c; g.globalAlpha = 0.35;
      g.beginPath(); g.arc(0, 0, R, 0, 2 * Math.PI); g.fill();
      g.globalAlpha = 1; g.strokeStyle = c; g.lineWidth = 2; g.stroke();
      // Wheels at ±L on the axle (y of the body frame), then the heading.
      g.fillStyle = "#222";
      g.fillRect(-wr, -L - ww / 2, 2 * wr, ww);
      g.fillRect(-wr, L - ww / 2, 2 * wr, ww);
      g.strokeStyle = "#000"; g.lineWidth = 2;
      g.beginPath(); g.moveTo(0, 0); g.lineTo(R * 1.25, 0); g.stroke();
      g.restore();
      if (run.output_point) {
        var ox = view.X(p.ox), oy = view.Y(p.oy);
        g.strokeStyle = c; g.lineWidth = 1;
        g.beginPath(); g.moveTo(X, Y); g.lineTo(ox, oy); g.stroke();
        g.fillStyle = "#fff"; g.beginPath(); g.arc(ox, oy, 3.5, 0, 2 * Math.PI); g.fill();
        g.strokeStyle = c; g.lineWidth = 2; g.stroke();
      }
    }

    function drawCross(g, x, y, r) {
      g.beginPath(); g.moveTo(x - r, y - r); g.lineTo(x + r, y + r);
      g.moveTo(x - r, y + r); g.lineTo(x + r, y - r); g.stroke();
    }

    function drawScene() {
      var g = sceneCv.getContext("2d"), t = state.t;
      if (follow >= 0) {
        var fp = poseAt(runs[follow], t);
        if (fp && finite(fp.x) && finite(fp.y) && (Math.abs(fp.x - view.cx) > 1e-9 || Math.abs(fp.y - view.cy) > 1e-9)) { setView(fp.x, fp.y, view.s, true); }
      }
      blit(g, sceneBg);
      g.save(); g.beginPath(); g.rect(M.l, M.t, sceneCv.w - M.l - M.r, sceneCv.h - M.t - M.b); g.clip();
      runs.forEach(function (run, k) {
        var f = run.frames, p = poseAt(run, t);
        if (!p || !shown(k)) { return; }
        // Trail up to now.
        g.strokeStyle = color(slotOf(k)); g.setLineDash(dash(slotOf(k))); g.lineWidth = 2; g.beginPath();
        var started = false;
        for (var i = 0; i <= p.i; i++) {
          if (!finite(f.x[i]) || !finite(f.y[i])) { started = false; continue; }
          if (!started) { g.moveTo(view.X(f.x[i]), view.Y(f.y[i])); started = true; } else { g.lineTo(view.X(f.x[i]), view.Y(f.y[i])); }
        }
        if (started && finite(p.x)) { g.lineTo(view.X(p.x), view.Y(p.y)); }
        g.stroke(); g.setLineDash([]);
        // Inside an obstacle: red over the trail.
        g.strokeStyle = COLLISION; g.lineWidth = 3.5;
        for (var j = 0; j < p.i; j++) {
          if (f.inside[j] && finite(f.x[j + 1])) {
            g.beginPath(); g.moveTo(view.X(f.x[j]), view.Y(f.y[j])); g.lineTo(view.X(f.x[j + 1]), view.Y(f.y[j + 1])); g.stroke();
          }
        }
        g.lineWidth = 2.5;
        run.collisions.forEach(function (c) {
          if (c.t <= t) { drawCross(g, view.X(c.x), view.Y(c.y), 6); }
        });
        if (finite(p.x) && finite(p.y)) { drawVehicle(g, run, k, p); }
      });
      g.restore();
      g.fillStyle = "#333"; g.font = "13px sans-serif"; g.textAlign = "right"; g.textBaseline = "top";
      g.fillText("t = " + state.t.toFixed(2) + " s", sceneCv.w - M.r - 6, M.t + 4);
    }

    /* ---------- time panels ---------- */
    function panelBackground(P) {
      var cv = sized(document.createElement("canvas"), P.cv.w, P.cv.h), key = P.spec.key;
      var g = cv.getContext("2d"), W = cv.w, H = cv.h;
      var m = { l: 58, r: 10, t: 18, b: 22 };
      var lo = Infinity, hi = -Infinity;
      runs.forEach(function (r, k) {
        if (!shown(k) || (key === "s" && r.n_sliding === 0)) { return; }
        var f = r.frames, a = f[key + "_lo"] || f[key], b = f[key + "_hi"] || f[key];
        for (var i = 0; i < a.length; i++) {
          if (finite(a[i]) && Math.abs(a[i]) < 1e12) { lo = Math.min(lo, a[i]); }
          if (finite(b[i]) && Math.abs(b[i]) < 1e12) { hi = Math.max(hi, b[i]); }
        }
      });
      if (!(hi >= lo)) { lo = -1; hi = 1; }
      if (hi - lo < 1e-12) { lo -= 0.5 + Math.abs(lo) * 0.05; hi += 0.5 + Math.abs(hi) * 0.05; }
      var padv = 0.05 * (hi - lo); lo -= padv; hi += padv;
      var T = tEnd > 0 ? tEnd : 1;
      var map = {
        X: function (t) { return m.l + (W - m.l - m.r) * t / T; },
        T: function (x) { return (x - m.l) / (W - m.l - m.r) * T; },
        Y: function (v) { return m.t + (H - m.t - m.b) * (hi - v) / (hi - lo); },
        m: m, lo: lo, hi: hi
      };
      g.fillStyle = "#fff"; g.fillRect(0, 0, W, H);
      g.font = "11px sans-serif"; g.lineWidth = 1;
      var ys = niceStep(hi - lo, 4), v;
      g.textAlign = "right"; g.textBaseline = "middle";
      for (v = Math.ceil(lo / ys) * ys; v <= hi; v += ys) {
        g.strokeStyle = Math.abs(v) < ys * 1e-6 ? "#bbb" : "#eee";
        g.beginPath(); g.moveTo(m.l, map.Y(v)); g.lineTo(W - m.r, map.Y(v)); g.stroke();
        g.fillStyle = "#333"; g.fillText(tickLabel(v, ys), m.l - 4, map.Y(v));
      }
      var ts = niceStep(T, 8);
      g.textAlign = "center"; g.textBaseline = "top";
      for (v = 0; v <= T + 1e-9; v += ts) {
        g.strokeStyle = "#eee"; g.beginPath(); g.moveTo(map.X(v), m.t); g.lineTo(map.X(v), H - m.b); g.stroke();
        g.fillStyle = "#333"; g.fillText(tickLabel(v, ts), map.X(v), H - m.b + 3);
      }
      g.strokeStyle = "#888"; g.strokeRect(m.l, m.t, W - m.l - m.r, H - m.t - m.b);
      g.textAlign = "left"; g.textBaseline = "top"; g.font = "12px sans-serif"; g.fillStyle = "#222";
      g.fillText(P.spec.title + " (" + P.spec.unit + ")", m.l, 2);
      g.textAlign = "right"; g.fillText("t (s)", W - m.r, 2);
      g.save();
      g.beginPath(); g.rect(m.l, m.t, W - m.l - m.r, H - m.t - m.b); g.clip();
      runs.forEach(function (r, k) {
        var f = r.frames, ys0 = f[key], lo0 = f[key + "_lo"], hi0 = f[key + "_hi"], n = f.t.length, i;
        if (!shown(k) || (key === "s" && r.n_sliding === 0)) { return; }
        var c = color(slotOf(k));
        if (lo0 && hi0) {
          // Bucket extremes as a band: chattering stays visible.
          g.fillStyle = c; g.globalAlpha = 0.25; g.beginPath();
          for (i = 0; i < n; i++) { g.lineTo(map.X(f.t[i]), map.Y(finite(hi0[i]) ? hi0[i] : 0)); }
          for (i = n - 1; i >= 0; i--) { g.lineTo(map.X(f.t[i]), map.Y(finite(lo0[i]) ? lo0[i] : 0)); }
          g.closePath(); g.fill(); g.globalAlpha = 1;
        }
        g.strokeStyle = c; g.setLineDash(dash(slotOf(k))); g.lineWidth = 1.25; g.beginPath();
        var started = false;
        for (i = 0; i < n; i++) {
          if (!finite(ys0[i])) { started = false; continue; }
          if (!started) { g.moveTo(map.X(f.t[i]), map.Y(ys0[i])); started = true; } else { g.lineTo(map.X(f.t[i]), map.Y(ys0[i])); }
        }
        g.stroke(); g.setLineDash([]);
        g.fillStyle = COLLISION;
        r.collisions.forEach(function (c) {
          var x = map.X(c.t);
          g.beginPath(); g.moveTo(x - 4, m.t); g.lineTo(x + 4, m.t); g.lineTo(x, m.t + 7); g.closePath(); g.fill();
          g.fillRect(x - 0.5, m.t, 1, H - m.t - m.b);
        });
      });
      g.restore();
      P.bg = cv; P.map = map;
    }
    panels.forEach(panelBackground);

    function drawPanels() {
      panels.forEach(function (P) {
        var g = P.cv.getContext("2d"), map = P.map, x = map.X(state.t);
        blit(g, P.bg);
        g.strokeStyle = "#000"; g.lineWidth = 1;
        g.beginPath(); g.moveTo(x, map.m.t); g.lineTo(x, P.cv.h - map.m.b); g.stroke();
        if (state.hoverT !== null) {
          var hx = map.X(state.hoverT);
          g.strokeStyle = "#555"; g.setLineDash([3, 3]);
          g.beginPath(); g.moveTo(hx, map.m.t); g.lineTo(hx, P.cv.h - map.m.b); g.stroke(); g.setLineDash([]);
        }
        g.font = "11px sans-serif"; g.textAlign = "right"; g.textBaseline = "top";
        var vis = runs.filter(function (r, k) { return shown(k); }), y = 3;
        if (vis.length === 1) {
          var v = valueAt(vis[0], P.spec.key, state.t);
          g.fillStyle = "#000";
          g.fillText(fmt(v, 3) + " " + P.spec.unit, P.cv.w - map.m.r - 40, y);
        }
      });
    }

    /* ---------- legend ---------- */
    (function buildLegend() {
      runs.forEach(function (r, k) {
        var s = el("span", "asg-run", legend), lab = el("label", null, s);
        var cb = el("input", null, lab);
        cb.type = "checkbox"; cb.checked = true; cb.dataset.run = String(k);
        cb.addEventListener("change", function () { setShown(k, cb.checked); });
        swatch(lab, slotOf(k));
        el("span", null, lab, r.label);
        var solo = el("button", "asg-solo", s, "solo");
        solo.type = "button"; solo.dataset.run = String(k);
        solo.setAttribute("aria-label", "show only " + r.label);
        solo.addEventListener("click", function () { soloRun(k); });
      });
      function item(css, text) {
        var s = el("span", null, legend), sw = el("span", "sw", s);
        Object.keys(css).forEach(function (k) { sw.style[k] = css[k]; });
        el("span", null, s, text);
      }
      item({ background: "rgba(110,110,110,0.28)", borderColor: "#555" }, "obstacle (forbidden area)");
      function layerBox(name, css, text) {
        var s = el("span", "asg-layer", legend), lab = el("label", null, s), cb = el("input", null, lab);
        cb.type = "checkbox"; cb.checked = layers[name]; cb.dataset.layer = name;
        cb.addEventListener("change", function () { setLayer(name, cb.checked); });
        var sw = el("span", "sw", lab);
        Object.keys(css).forEach(function (k) { sw.style[k] = css[k]; });
        el("span", null, lab, text);
      }
      if (map) {
        layerBox("map", { background: "#404040", borderColor: "#404040" },
          "map " + map.width + " × " + map.height + " cells of " + fmt(map.resolution, 3) + " m (dark: occupied, grey: unknown, " +
          (map.unknown === "free" ? "free" : "an obstacle") + ")");
      }
      if (plan) {
        layerBox("grown", { background: "rgba(240,176,112,0.35)", borderColor: "#c08040" },
          "grown obstacles: + body " + fmt(plan.body, 2) + " m + margin " + fmt(plan.margin, 2) + " m (axle midpoint keeps out)");
        layerBox("plan", { background: "#fff", borderColor: PLAN, borderStyle: "dashed", height: "0", borderWidth: "2px 0 0 0" },
          "plan of " + plan.controller + " (descent of its field from the start" + (plan.reached ? "" : "; does not reach the goal") + ")");
      }
      item({ borderRadius: "50%", borderStyle: "dashed", borderColor: "#2a8a2a", background: "#fff" },
        "goal, tolerance " + fmt(sc.goal_tolerance) + " m");
      item({ borderRadius: "50%", background: "#fff", borderColor: "#1f77b4", width: "8px", height: "8px" }, "output (look-ahead) point");
      item({ background: COLLISION, border: "none", height: "4px" }, "inside an obstacle (thick red) / entry ×");
      el("span", null, legend, "vehicle: footprint disc " + fmt(bodyTrue, 3) + " m" +
        (sc.footprint_radius > 0 ? "" : " (drawn; clearances use a point)") +
        ", wheels, heading" + (vehScale > 1.01 ? "; drawn ×" + vehScale.toFixed(1) : ""));
      runs.forEach(function (r, k) {
        var m = r.summary;
        if (!m) { return; }
        var d = el("div", null, info);
        swatch(d, slotOf(k));
        el("span", null, d).textContent = r.label + ": " + m.status + ", reached " + (m.reached ? "yes" : "no") +
          (m.time_to_goal !== null && m.time_to_goal !== undefined ? " at " + fmt(m.time_to_goal) + " s" : "") +
          ", final distance " + fmt(m.final_distance, 3) + " m, min clearance " + fmt(m.min_clearance, 3) +
          " m, collisions " + m.collisions + ", peak |τ| " + fmt(m.max_abs_torque) + " N m";
      });
    })();

    /* ---------- show/hide, solo and the readout ---------- */
    function redrawPanels() { panels.forEach(panelBackground); render(); }
    function syncBoxes() {
      legend.querySelectorAll("input[data-run]").forEach(function (cb) { cb.checked = shown(parseInt(cb.dataset.run, 10)); });
    }
    /* Shows or hides run k; the panels rescale to the runs shown. */
    function setShown(k, on) { state.hidden[k] = !on; syncBoxes(); redrawPanels(); }
    /* Shows run k alone; solo of the only run shown shows every run again. */
    function soloRun(k) {
      var alone = runs.every(function (r, j) { return j === k ? shown(j) : !shown(j); });
      state.hidden = runs.map(function (r, j) { return alone ? false : j !== k; });
      syncBoxes(); redrawPanels();
    }
    var READ = [["x", "x (m)", 3], ["y", "y (m)", 3], ["theta", "θ (rad)", 3]].concat(PANELS.map(function (p) { return [p.key, p.title.split(" ").pop() + " (" + p.unit + ")", 3]; }),
      [["v", "v (m/s)", 3], ["omega", "ω (rad/s)", 3], ["dphi_r", "φ̇_R (rad/s)", 2], ["dphi_l", "φ̇_L (rad/s)", 2], ["dist", "to goal (m)", 3]]);
    /* Every shown run's values at time t: [{label, values: {key: number}}]. */
    function valuesAt(t) {
      var out = [];
      runs.forEach(function (r, k) {
        if (!shown(k)) { return; }
        var p = poseAt(r, t), v = {};
        READ.forEach(function (c) {
          v[c[0]] = c[0] === "x" ? (p ? p.x : NaN) : c[0] === "y" ? (p ? p.y : NaN) : c[0] === "theta" ? (p ? p.th : NaN) :
            (c[0] === "s" && r.n_sliding === 0 ? NaN : valueAt(r, c[0], t));
        });
        out.push({ label: r.label, slot: slotOf(k), values: v });
      });
      return out;
    }
    function drawReadout() {
      var t = state.hoverT !== null ? state.hoverT : state.t, rows = valuesAt(t);
      readout.innerHTML = "";
      var cap = el("caption", null, readout, (state.hoverT !== null ? "at the hovered time " : "at the cursor ") + "t = " + t.toFixed(2) + " s");
      cap.className = "asg-readout-cap";
      var head = el("tr", null, readout);
      el("th", null, head, "run");
      READ.forEach(function (c) { el("th", null, head, c[1]); });
      rows.forEach(function (row) {
        var tr = el("tr", null, readout), td = el("td", null, tr);
        swatch(td, row.slot); el("span", null, td, row.label);
        READ.forEach(function (c) { el("td", null, tr, fmt(row.values[c[0]], c[2])); });
      });
    }
    panels.forEach(function (P) {
      P.cv.addEventListener("mousemove", function (e) {
        var r = P.cv.getBoundingClientRect(), x = (e.clientX - r.left) * P.cv.w / r.width;
        state.hoverT = Math.max(0, Math.min(tEnd, P.map.T(x)));
        render();
      });
      P.cv.addEventListener("mouseleave", function () { state.hoverT = null; render(); });
    });

    /* ---------- pan, zoom, follow ---------- */
    var follow = -1;
    /* Moves the view (centre in m, scale in px/m) and redraws its background. */
    function setView(cx, cy, s, quiet) {
      view = makeView(cx, cy, Math.max(fit.s / 20, Math.min(fit.s * 50, s)));
      vehScale = vehicleScale();
      drawSceneBg();
      if (!quiet) { render(); }
    }
    zoomIn.addEventListener("click", function () { setView(view.cx, view.cy, view.s * 1.5); });
    zoomOut.addEventListener("click", function () { setView(view.cx, view.cy, view.s / 1.5); });
    fitBtn.addEventListener("click", function () { follow = -1; followSel.value = "-1"; setView(fit.cx, fit.cy, fit.s); });
    followSel.addEventListener("change", function () { follow = parseInt(followSel.value, 10); render(); });
    trueCb.addEventListener("change", function () { trueScale = trueCb.checked; vehScale = vehicleScale(); render(); });
    var pan = null;
    sceneCv.addEventListener("pointerdown", function (e) { pan = { x: e.clientX, y: e.clientY }; });
    function onPanMove(e) {
      if (!pan) { return; }
      var r = sceneCv.getBoundingClientRect(), k = r.width > 0 ? sceneCv.w / r.width : 1;
      var dx = (e.clientX - pan.x) * k / view.s, dy = (e.clientY - pan.y) * k / view.s;
      pan = { x: e.clientX, y: e.clientY };
      if (dx || dy) { follow = -1; followSel.value = "-1"; setView(view.cx - dx, view.cy + dy, view.s); }
    }
    function onPanEnd() { pan = null; }
    global.addEventListener("pointermove", onPanMove);
    global.addEventListener("pointerup", onPanEnd);

    /* ---------- export: a still (PNG) and the animation (WebM), in the page ---------- */
    function save(blob, name) {
      var a = document.createElement("a");
      a.href = URL.createObjectURL(blob); a.download = name;
      document.body.appendChild(a); a.click();
      setTimeout(function () { URL.revokeObjectURL(a.href); a.remove(); }, 1000);
    }
    /* The scene canvas as it is drawn now, as a PNG blob (at the backing store's size). */
    function exportPng() {
      render();
      return new Promise(function (ok, fail) {
        sceneCv.toBlob(function (b) { if (b) { ok(b); } else { fail(new Error("the canvas gave no PNG")); } }, "image/png");
      });
    }
    var recorder = null;
    /* Records the scene canvas (MediaRecorder over captureStream) while the replay plays
     * from `from` (default 0) to the end or for `seconds` of page time; resolves with the
     * WebM blob. */
    function recordWebm(seconds, from) {
      if (recorder) { return Promise.reject(new Error("already recording")); }
      if (!global.MediaRecorder || !sceneCv.captureStream) { return Promise.reject(new Error("this browser cannot record a canvas")); }
      var types = ["video/webm;codecs=vp9", "video/webm;codecs=vp8", "video/webm"];
      var type = types.filter(function (t) { return MediaRecorder.isTypeSupported(t); })[0];
      if (!type) { return Promise.reject(new Error("this browser cannot record WebM")); }
      var stream = sceneCv.captureStream(30), chunks = [];
      recorder = new MediaRecorder(stream, { mimeType: type });
      recorder.ondataavailable = function (e) { if (e.data && e.data.size) { chunks.push(e.data); } };
      return new Promise(function (ok, fail) {
        var rec = recorder, timer = 0, watch = 0;
        function stop() { clearTimeout(timer); clearInterval(watch); if (rec.state !== "inactive") { rec.stop(); } }
        rec.onstop = function () {
          recorder = null; webmBtn.textContent = "WebM";
          stream.getTracks().forEach(function (tr) { tr.stop(); });
          var blob = new Blob(chunks, { type: "video/webm" });
          if (blob.size > 0) { ok(blob); } else { fail(new Error("the recording is empty")); }
        };
        rec.onerror = function (e) { stop(); fail(e.error || new Error("recording failed")); };
        rec.start(250);
        webmBtn.textContent = "■ Stop";
        seek(from || 0); play();
        if (seconds) { timer = setTimeout(stop, seconds * 1000); }
        // The end of the replay ends the recording, a moment later so that its last
        // frame is encoded too.
        watch = setInterval(function () { if (!state.playing) { clearInterval(watch); timer = setTimeout(stop, 300); } }, 100);
        recordWebm.stop = stop;
      });
    }
    var gifBusy = false;
    /* The animation as an animated GIF blob: `frames` frames (default up to 120) evenly
     * spaced from t = 0 to the end, the scene scaled to `width` CSS px (default ≤ 480),
     * each frame shown for its share of the replay at the chosen speed. */
    function exportGif(o) {
      o = o || {};
      if (gifBusy) { return Promise.reject(new Error("already making a GIF")); }
      gifBusy = true;
      var n = Math.max(2, Math.min(o.frames || 120, 600)), k = Math.min(1, (o.width || 480) / sceneCv.w);
      var w = Math.max(16, Math.round(sceneCv.w * k)), h = Math.max(16, Math.round(sceneCv.h * k));
      var small = document.createElement("canvas"); small.width = w; small.height = h;
      var sg = small.getContext("2d", { willReadFrequently: true }), enc = gifWriter(w, h), t0 = state.t, wasPlaying = state.playing;
      var delay = Math.max(2, Math.round(100 * tEnd / (n - 1) / state.speed));
      pause();
      gifBtn.textContent = "GIF 0 %";
      return new Promise(function (ok, fail) {
        var f = 0;
        function step() {
          try {
            seek(tEnd * f / (n - 1));
            sg.fillStyle = "#fff"; sg.fillRect(0, 0, w, h);
            sg.drawImage(sceneCv, 0, 0, w, h);
            enc.frame(sg.getImageData(0, 0, w, h).data, delay);
            f++;
            gifBtn.textContent = "GIF " + Math.round(100 * f / n) + " %";
            if (f < n) { setTimeout(step, 0); return; }
            gifBusy = false; gifBtn.textContent = "GIF";
            seek(t0); if (wasPlaying) { play(); }
            ok(new Blob([enc.finish()], { type: "image/gif" }));
          } catch (e) { gifBusy = false; gifBtn.textContent = "GIF"; fail(e); }
        }
        step();
      });
    }
    gifBtn.addEventListener("click", function () {
      exportGif().then(function (b) { save(b, "replay.gif"); }, function (e) { gifBtn.title = String(e.message || e); });
    });
    pngBtn.addEventListener("click", function () {
      exportPng().then(function (b) { save(b, "replay-t" + state.t.toFixed(2) + "s.png"); });
    });
    webmBtn.addEventListener("click", function () {
      if (recorder) { recordWebm.stop(); return; }
      recordWebm().then(function (b) { save(b, "replay.webm"); }, function (e) { webmBtn.title = String(e.message || e); });
    });

    /* ---------- playback ---------- */
    var fromSlider = false;
    function render() {
      state.draws++;
      drawScene();
      drawPanels();
      drawReadout();
      // The thumb follows the time however it moved (keys, play), but for the
      // slider's own input, which must not fight the drag.
      if (!fromSlider) { slider.value = String(state.t); }
      timeLbl.textContent = state.t.toFixed(2) + " / " + tEnd.toFixed(2) + " s";
      playBtn.textContent = state.playing ? "❚❚ Pause" : "▶ Play";
      container.dataset.t = state.t.toFixed(4);
      container.dataset.playing = state.playing ? "1" : "0";
    }
    function tick(now) {
      state.raf = 0;
      if (!state.playing) { return; }
      if (state.last !== null) {
        state.t = Math.min(tEnd, state.t + (now - state.last) / 1000 * state.speed);
      }
      state.last = now;
      if (state.t >= tEnd) { state.playing = false; }
      render();
      if (state.playing) { state.raf = requestAnimationFrame(tick); }
    }
    function play() {
      if (state.t >= tEnd) { state.t = 0; }
      state.playing = true; state.last = null;
      if (!state.raf) { state.raf = requestAnimationFrame(tick); }
      render();
    }
    function pause() {
      state.playing = false;
      if (state.raf) { cancelAnimationFrame(state.raf); state.raf = 0; }
      render();
    }
    function seek(t) { state.t = Math.max(0, Math.min(tEnd, t)); render(); }
    function setSpeed(s) {
      var i = SPEEDS.indexOf(s);
      state.speed = i >= 0 ? s : 1;
      speedSel.value = String(state.speed);
    }
    function stepSpeed(d) {
      var i = SPEEDS.indexOf(state.speed) + d;
      setSpeed(SPEEDS[Math.max(0, Math.min(SPEEDS.length - 1, i))]);
    }
    playBtn.addEventListener("click", function () { if (state.playing) { pause(); } else { play(); } });
    slider.addEventListener("input", function () { fromSlider = true; seek(parseFloat(slider.value)); fromSlider = false; });
    speedSel.addEventListener("change", function () { setSpeed(parseInt(speedSel.value, 10)); });
    function onKey(e) {
      var tg = e.target && e.target.tagName;
      // Keys of form fields, of buttons (Space and Enter press them) and of elements
      // that handle their own keys (data-own-keys, e.g. the playground's editor) are
      // theirs.
      if ((tg === "INPUT" && e.target.type !== "range") || tg === "TEXTAREA" || tg === "SELECT" || tg === "BUTTON" ||
          (e.target.closest && e.target.closest("[data-own-keys]")) || e.ctrlKey || e.metaKey || e.altKey) { return; }
      var d = e.shiftKey ? 0.1 : 1;
      switch (e.key) {
        case " ": if (state.playing) { pause(); } else { play(); } break;
        case "ArrowLeft": seek(state.t - d); break;
        case "ArrowRight": seek(state.t + d); break;
        case "ArrowUp": stepSpeed(1); break;
        case "ArrowDown": stepSpeed(-1); break;
        case "Home": seek(0); break;
        case "End": seek(tEnd); break;
        default: return;
      }
      e.preventDefault();
    }
    if (opts.keyboard) { document.addEventListener("keydown", onKey); }
    render();
    return {
      play: play, pause: pause, seek: seek, setSpeed: setSpeed,
      get t() { return state.t; },
      get playing() { return state.playing; },
      get speed() { return state.speed; },
      get draws() { return state.draws; },
      get hidden() { return state.hidden.slice(); },
      setShown: setShown, solo: soloRun, setLayer: setLayer, get layers() { return Object.assign({}, layers); }, valuesAt: valuesAt, slotOf: slotOf,
      exportPng: exportPng, exportGif: exportGif, recordWebm: recordWebm, setView: setView,
      get view() { return { cx: view.cx, cy: view.cy, s: view.s }; },
      tEnd: tEnd, data: data, sceneCanvas: sceneCv, panels: panels.map(function (p) { return p.cv; }),
      destroy: function () {
        if (recorder) { recordWebm.stop(); }
        global.removeEventListener("pointermove", onPanMove);
        global.removeEventListener("pointerup", onPanEnd);
        pause();
        if (opts.keyboard) { document.removeEventListener("keydown", onKey); }
        container.innerHTML = "";
      }
    };
  }

  global.AsgReplay = { create: create, mapCanvas: mapCanvas, drawMap: drawMap, poseAt: poseAt, COLORS: COLORS, DASHES: DASHES, COLLISION: COLLISION, sized: sized, swatch: swatch };
})(typeof window !== "undefined" ? window : this);
