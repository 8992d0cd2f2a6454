// seapkm report viewer: 3D animation (2D canvas, perspective projection) and linked time plots.
// No dependencies, no network access: everything it needs is in the <script id="report-data"> element.
(function () {
  "use strict";
  var D = JSON.parse(document.getElementById("report-data").textContent);
  var A = D.anim, NF = A.t.length;
  var state = { frame: 0, time: A.t[0], playing: false, speed: 1, hidden: {} };
  var reduceMotion = window.matchMedia && window.matchMedia("(prefers-reduced-motion: reduce)").matches;

  // ---- small helpers --------------------------------------------------------------------
  function el(tag, cls, text) {
    var e = document.createElement(tag);
    if (cls) e.className = cls;
    if (text !== undefined) e.textContent = text;
    return e;
  }
  function fmt(v, digits) {
    if (!isFinite(v)) return "–";
    var a = Math.abs(v);
    if (a !== 0 && (a >= 1e5 || a < 1e-3)) return v.toExponential(2).replace("e+", "e");
    var d = digits === undefined ? 4 : digits;
    return Number(v.toPrecision(d)).toString();
  }
  function fixCanvas(c) {
    // backing store in device pixels; drawing in CSS pixels
    var r = c.getBoundingClientRect(), dpr = window.devicePixelRatio || 1;
    var w = Math.max(1, Math.round(r.width)), h = Math.max(1, Math.round(r.height));
    if (c.width !== Math.round(w * dpr) || c.height !== Math.round(h * dpr)) {
      c.width = Math.round(w * dpr); c.height = Math.round(h * dpr);
    }
    var g = c.getContext("2d");
    g.setTransform(dpr, 0, 0, dpr, 0, 0);
    return { g: g, w: w, h: h };
  }
  function lowerIndex(arr, v) {  // largest i with arr[i] <= v
    var lo = 0, hi = arr.length - 1;
    if (v <= arr[0]) return 0;
    if (v >= arr[hi]) return hi;
    while (hi - lo > 1) { var m = (lo + hi) >> 1; if (arr[m] <= v) lo = m; else hi = m; }
    return lo;
  }

  var NA = D.names.length, NL = D.limbs.length;

  // ---- force colour map (blue - yellow - red), one scale per actuator kind (N or N m);
  // symmetric about 0 when the force changes sign --------------------------------------------
  var STOPS = [[44, 123, 182], [116, 189, 216], [255, 240, 160], [253, 154, 80], [215, 35, 35]];
  var KINDS = Object.keys(A.force_ranges), FR = {};
  KINDS.forEach(function (k) {
    var fr = A.force_ranges[k].slice();
    if (fr[0] < 0 && fr[1] > 0) { var m = Math.max(-fr[0], fr[1]); fr = [-m, m]; }
    if (fr[1] - fr[0] < 1e-12) { fr = [fr[0] - 1, fr[1] + 1]; }
    FR[k] = fr;
  });
  function forceColor(f, kind) {
    var fr = FR[kind];
    var s = Math.min(1, Math.max(0, (f - fr[0]) / (fr[1] - fr[0]))) * (STOPS.length - 1);
    var i = Math.min(STOPS.length - 2, Math.floor(s)), k = s - i, a = STOPS[i], b = STOPS[i + 1];
    return "rgb(" + Math.round(a[0] + k * (b[0] - a[0])) + "," + Math.round(a[1] + k * (b[1] - a[1])) + "," +
      Math.round(a[2] + k * (b[2] - a[2])) + ")";
  }
  function unitOf(i) { return A.force_units[A.force_kind[i]]; }

  // ---- header, tiles, tables -------------------------------------------------------------
  var M = D.meta, chips = document.getElementById("chips");
  [[M.limbs, "limbs"], [M.actuators, "actuators"], ["[" + M.task.join(", ") + "]", "task"],
   [fmt(M.duration, 4) + " s", "motion"], [M.samples, "samples"],
   [fmt(M.rate, 4) + " Hz", "rate"]].forEach(function (c) {
    var s = el("span", "chip"); s.appendChild(el("b", null, String(c[0]))); s.appendChild(document.createTextNode(" " + c[1]));
    chips.appendChild(s);
  });
  document.getElementById("generated").textContent = "generated " + M.generated;
  document.getElementById("task-note").textContent = M.task_note;
  var tiles = document.getElementById("tiles");
  D.summary.forEach(function (r) {
    var t = el("div", "tile");
    t.appendChild(el("div", "label", r.label));
    var v = el("div", "value", fmt(r.value, 4)); v.appendChild(el("span", "unit", r.unit)); t.appendChild(v);
    tiles.appendChild(t);
  });
  // per-actuator tables: the peaks of each actuator (the tiles give the overall peaks) and the
  // actuator parameters of the model, each number with its unit
  function actuatorTable(table, spec) {
    var head = el("tr");
    (spec.head || ["actuator", "joint"]).concat(spec.columns).forEach(function (c) { head.appendChild(el("th", null, c)); });
    table.appendChild(head);
    spec.rows.forEach(function (r) {
      var tr = el("tr"), name = el("td", "name"), sw = el("span", r.dash ? "swatch dash" : "swatch");
      if (r.dash) sw.style.borderColor = r.color; else sw.style.background = r.color;
      name.appendChild(sw); name.appendChild(document.createTextNode(r.name));
      if (r.decay_note) tr.title = "decay rate: " + r.decay_note;
      tr.appendChild(name); tr.appendChild(el("td", "joint", r.joint));
      r.cells.forEach(function (c) {  // [value, unit] or [text, unit, note]
        var td = el("td", "v", typeof c[0] === "number" ? fmt(c[0], 4) : c[0]);
        if (c[1]) td.appendChild(el("span", "unit", " " + c[1]));
        if (c[2]) td.appendChild(el("span", "note", c[2]));
        tr.appendChild(td);
      });
      table.appendChild(tr);
    });
  }
  actuatorTable(document.getElementById("per-actuator"), D.per_actuator);
  if (D.model_actuators) actuatorTable(document.getElementById("model-actuators"), D.model_actuators);
  document.getElementById("model-summary").textContent = D.model_summary;

  // live force bars: identity colour per actuator, length |u| on the scale of its kind
  var live = document.getElementById("live"), liveBars = [], FMAX = {};
  KINDS.forEach(function (k) { FMAX[k] = Math.max(Math.abs(A.force_ranges[k][0]), Math.abs(A.force_ranges[k][1]), 1e-12); });
  var signed = KINDS.some(function (k) { return A.force_ranges[k][0] < 0; });
  for (var i = 0; i < NA; i++) {
    var row = el("div", "live-row"), sw = el("span", "swatch");
    sw.style.background = D.colors[i];
    row.appendChild(sw); row.appendChild(el("span", "live-name", D.names[i]));
    var bar = el("div", "bar"), fill = el("div");
    fill.style.background = D.colors[i];
    bar.appendChild(fill);
    if (signed) { var z = el("div", "zero"); z.style.left = "50%"; bar.appendChild(z); }
    row.appendChild(bar);
    var val = el("span", "live-val");
    row.appendChild(val); live.appendChild(row);
    liveBars.push({ fill: fill, val: val });
  }
  function updateLive(f) {
    for (var i = 0; i < NA; i++) {
      var u = A.force[f][i], b = liveBars[i], w = Math.abs(u) / FMAX[A.force_kind[i]];
      if (signed) {
        b.fill.style.left = (u >= 0 ? 50 : 50 - 50 * w) + "%"; b.fill.style.width = (50 * w) + "%";
      } else { b.fill.style.left = "0"; b.fill.style.width = (100 * w) + "%"; }
      b.val.textContent = u.toFixed(Math.abs(u) < 100 ? 1 : 0) + " " + unitOf(i);
    }
  }

  // ---- 3D scene --------------------------------------------------------------------------
  // every limb is the chain of its joint points (A.chains[limb][frame][point]); the platform is
  // the polygon of the limbs' last points; planar models are seen from above (the xy plane)
  var scene = document.getElementById("scene");
  var chains = A.chains, base = chains.map(function (c) { return c[0][0]; });
  var lo = [Infinity, Infinity, Infinity], hi = [-Infinity, -Infinity, -Infinity];
  chains.forEach(function (c) {
    c.forEach(function (frame) {
      frame.forEach(function (p) { for (var k = 0; k < 3; k++) { lo[k] = Math.min(lo[k], p[k]); hi[k] = Math.max(hi[k], p[k]); } });
    });
  });
  var target = [(lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2, (lo[2] + hi[2]) / 2];
  var radius = Math.max(Math.hypot(hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]) / 2, 1e-3);
  function distinct(pts, tol) {  // indices of the points that are not within tol of an earlier one
    var out = [];
    pts.forEach(function (p, i) {
      for (var j = 0; j < out.length; j++) { var q = pts[out[j]]; if (Math.hypot(p[0] - q[0], p[1] - q[1], p[2] - q[2]) < tol) return; }
      out.push(i);
    });
    return out;
  }
  function centroid(pts) {
    var c = [0, 0, 0];
    pts.forEach(function (p) { c[0] += p[0]; c[1] += p[1]; c[2] += p[2]; });
    return [c[0] / pts.length, c[1] / pts.length, c[2] / pts.length];
  }
  // polygon order: by angle about the centroid, in the platform's own x-y axes (home frame)
  function angleOrder(pts, idx, c, R) {
    function ang(p) {
      var d = [p[0] - c[0], p[1] - c[1], p[2] - c[2]];
      return Math.atan2(d[0] * R[1][0] + d[1] * R[1][1] + d[2] * R[1][2], d[0] * R[0][0] + d[1] * R[0][1] + d[2] * R[0][2]);
    }
    return idx.slice().sort(function (a, b) { return ang(pts[a]) - ang(pts[b]); });
  }
  var tol = radius * 1e-3;
  var baseIdx = distinct(base, tol), platIdx = distinct(A.platform[0], tol);
  var W = [[1, 0, 0], [0, 1, 0], [0, 0, 1]];
  var baseOrder = angleOrder(base, baseIdx, centroid(base), W);
  var platOrder = angleOrder(A.platform[0], platIdx, centroid(A.platform[0]), A.axes[0]);
  var TOP = A.view === "top";
  // default view: planar models from above (x right, y up); a mechanism hanging from its base (a
  // Delta) from nearly level, so the arms do not overlap the base; others from a raised corner
  var hanging = centroid(base)[2] > centroid(A.platform[0])[2] + radius * 0.2;
  function bestAzimuth(pref) {
    // near the preferred corner view, the azimuth that keeps the base anchors furthest apart on screen
    var best = pref, score = -1;
    for (var d = -0.6; d <= 0.6 + 1e-9; d += 0.05) {
      var az = pref + d, r = [-Math.sin(az), Math.cos(az)], xs = baseIdx.map(function (i) {
        return (base[i][0] - target[0]) * r[0] + (base[i][1] - target[1]) * r[1];
      }).sort(function (a, b) { return a - b; });
      var sep = Infinity;
      for (var k = 1; k < xs.length; k++) sep = Math.min(sep, xs[k] - xs[k - 1]);
      if (xs.length < 2) sep = 0;
      sep -= 0.02 * radius * Math.abs(d);  // ties: stay near the preferred view
      if (sep > score + 1e-9) { score = sep; best = az; }
    }
    return best;
  }
  var CAM0 = TOP ? { az: -Math.PI / 2, el: Math.PI / 2, dist: 2.9 * radius }
    : { az: bestAzimuth(-0.95), el: hanging ? 0.3 : 0.42, dist: 3.4 * radius };
  var cam = { az: CAM0.az, el: CAM0.el, dist: CAM0.dist };
  var zFloor = lo[2];

  // zoom that makes the mechanism (all frames, seen from the default camera) fill the view;
  // computed once per canvas size, so orbiting does not change it
  var fitCache = { w: 0, h: 0, zoom: 1 }, CY = 0.53;  // CY: the view's centre, a little below the middle
  function fitZoom(w, h) {
    if (fitCache.w === w && fitCache.h === h) return fitCache.zoom;
    var saved = { az: cam.az, el: cam.el, dist: cam.dist };
    cam.az = CAM0.az; cam.el = CAM0.el; cam.dist = CAM0.dist;
    var proj = camera(w, h, 1), dl = 1e-9, dr = 1e-9, up = 1e-9, down = 1e-9, step = Math.max(1, Math.floor(NF / 40));
    for (var fr = 0; fr < NF; fr += step) {
      chains.forEach(function (c) {
        c[fr].forEach(function (p) {
          var q = proj(p);
          dl = Math.max(dl, w / 2 - q[0]); dr = Math.max(dr, q[0] - w / 2);
          up = Math.max(up, h * CY - q[1]); down = Math.max(down, q[1] - h * CY);
        });
      });
    }
    cam.az = saved.az; cam.el = saved.el; cam.dist = saved.dist;
    // all frames inside the panel, clear of the texts at the top (56 px) and of the colour bars at
    // the right (their width), with a margin at the left and the bottom; 12 px more for the rings
    var bars = 72 + 78 * (KINDS.length - 1), side = Math.max(0.1 * w, 24) + 12;
    var zoom = Math.min((w / 2 - side) / dl, (w / 2 - Math.max(side, bars + 12)) / dr, (h * CY - 68) / up,
                        (h * (1 - CY) - 24) / down);
    zoom = Math.max(0.5, Math.min(4, zoom));
    fitCache = { w: w, h: h, zoom: zoom };
    return zoom;
  }
  function camera(w, h, zoom) {
    var ce = Math.cos(cam.el), eye = [target[0] + cam.dist * ce * Math.cos(cam.az),
      target[1] + cam.dist * ce * Math.sin(cam.az), target[2] + cam.dist * Math.sin(cam.el)];
    var f = [target[0] - eye[0], target[1] - eye[1], target[2] - eye[2]], n = Math.hypot(f[0], f[1], f[2]);
    f = [f[0] / n, f[1] / n, f[2] / n];
    var r = [-Math.sin(cam.az), Math.cos(cam.az), 0];  // also defined when looking straight down
    var u = [r[1] * f[2] - r[2] * f[1], r[2] * f[0] - r[0] * f[2], r[0] * f[1] - r[1] * f[0]];
    var focal = 1.25 * Math.min(w, h * 1.15) * (zoom === undefined ? fitZoom(w, h) : zoom);
    return function (p) {
      var d = [p[0] - eye[0], p[1] - eye[1], p[2] - eye[2]];
      var zc = Math.max(1e-6, d[0] * f[0] + d[1] * f[1] + d[2] * f[2]);
      var s = focal / zc;
      return [w / 2 + s * (d[0] * r[0] + d[1] * r[1] + d[2] * r[2]),
              h * CY - s * (d[0] * u[0] + d[1] * u[1] + d[2] * u[2]), zc, s];
    };
  }
  function lerp(a, b, k) { return [a[0] + k * (b[0] - a[0]), a[1] + k * (b[1] - a[1]), a[2] + k * (b[2] - a[2])]; }

  function drawScene() {
    var c = fixCanvas(scene), g = c.g, w = c.w, h = c.h, proj = camera(w, h), f = state.frame;
    var bg = g.createRadialGradient(w * 0.5, h * 0.35, 10, w * 0.5, h * 0.5, Math.max(w, h) * 0.75);
    bg.addColorStop(0, "#232d42"); bg.addColorStop(1, "#0e131d");
    g.fillStyle = bg; g.fillRect(0, 0, w, h);

    // floor grid (the plane of motion of a planar model, seen from above)
    var ext = radius * 1.8, step = niceStep(ext / 5);
    g.lineWidth = 1; g.strokeStyle = "rgba(160,180,215,0.13)";
    for (var k = -Math.ceil(ext / step); k <= Math.ceil(ext / step); k++) {
      var v = k * step;
      line(g, proj([target[0] + v, target[1] - ext, zFloor]), proj([target[0] + v, target[1] + ext, zFloor]));
      line(g, proj([target[0] - ext, target[1] + v, zFloor]), proj([target[0] + ext, target[1] + v, zFloor]));
    }
    // world axes at the origin
    axesTriad(g, proj, [0, 0, zFloor], W, radius * 0.3, 0.55);

    // base: the polygon of the limbs' base anchors (a ground link for two)
    var bp = baseOrder.map(function (i) { return proj(base[i]); });
    if (bp.length >= 3) polygon(g, bp, "rgba(120,135,165,0.45)", "rgba(190,205,230,0.7)");
    else if (bp.length === 2) { g.strokeStyle = "rgba(190,205,230,0.6)"; g.lineWidth = 6; g.lineCap = "round"; line(g, bp[0], bp[1]); }

    // trail of the platform origin, walked part brighter
    g.lineWidth = 1.5;
    g.strokeStyle = "rgba(124,196,255,0.22)"; path(g, A.origin.map(proj));
    g.strokeStyle = "rgba(124,196,255,0.85)"; path(g, A.origin.slice(0, f + 1).map(proj));

    // limbs, far ones first; the platform drawn where it falls in depth
    var limbs = [];
    for (var l = 0; l < NL; l++) {
      var pts = chains[l][f].map(proj);
      limbs.push({ l: l, pts: pts, z: pts.reduce(function (s, p) { return s + p[2]; }, 0) / pts.length });
    }
    limbs.sort(function (x, y) { return y.z - x.z; });
    var P = A.platform[f], platPts = platOrder.map(function (i) { return proj(P[i]); });
    var platZ = platPts.reduce(function (s, p) { return s + p[2]; }, 0) / platPts.length;
    var platformDrawn = false;
    function drawPlatform() {
      if (platPts.length >= 3) polygon(g, platPts, "rgba(185,205,240,0.30)", "rgba(225,235,250,0.95)");
      else if (platPts.length === 2) { g.strokeStyle = "rgba(225,235,250,0.95)"; g.lineWidth = 5; line(g, platPts[0], platPts[1]); }
      axesTriad(g, proj, A.origin[f], A.axes[f], radius * 0.22, 1.0);
      if (platPts.length < 3) dot(g, proj(A.origin[f]), 6, "rgba(235,242,252,0.95)");
      platformDrawn = true;
    }
    var rings = [];
    limbs.forEach(function (lb) {
      if (!platformDrawn && lb.z < platZ - radius * 0.15) drawPlatform();
      var spec = D.limbs[lb.l], pts = lb.pts, width = Math.max(4, Math.min(12, 0.012 * pts[0][3] + 3));
      g.lineCap = "round"; g.lineJoin = "round";
      g.strokeStyle = "rgba(5,8,14,0.85)"; g.lineWidth = width + 3; path(g, pts);
      g.strokeStyle = spec.color; g.lineWidth = width; path(g, pts);
      spec.joints.forEach(function (j) {
        var a = chains[lb.l][f][j.at], b = chains[lb.l][f][Math.min(j.at + 1, pts.length - 1)];
        if (j.type === "P" && j.at + 1 < pts.length) {
          // a slide: its sleeve on the segment it stretches (the lower 40 %), darker and thicker
          var m = proj(lerp(a, b, 0.4));
          g.strokeStyle = "rgba(25,30,42,0.92)"; g.lineWidth = width + 5; line(g, pts[j.at], m);
          g.strokeStyle = spec.color; g.lineWidth = 2; line(g, pts[j.at], m);
        }
        if (j.actuator >= 0) rings.push({ p: proj(lerp(a, b, j.frac)), i: j.actuator, l: lb.l });
      });
      for (var k = 0; k < pts.length; k++) dot(g, pts[k], k === 0 ? 5.5 : 4, spec.color);
    });
    if (!platformDrawn) drawPlatform();
    // actuators: a ring in the force colour (colour bar at the right) around the actuated joint
    rings.forEach(function (r) {
      g.beginPath(); g.arc(r.p[0], r.p[1], 9, 0, 2 * Math.PI);
      g.lineWidth = 6; g.strokeStyle = "rgba(5,8,14,0.9)"; g.stroke();
      g.lineWidth = 3.6; g.strokeStyle = forceColor(A.force[f][r.i], A.force_kind[r.i]); g.stroke();
    });
    // the texts: header and colour bars first, then the limb names placed where they collide with
    // none of them, nor with each other or a base anchor (sceneLabels: their boxes, for the tests)
    sceneLabels = [];
    g.fillStyle = "rgba(235,242,252,0.95)"; g.font = "600 15px system-ui, sans-serif";
    text(g, "t = " + state.time.toFixed(2) + " s", 16, 26, 15, "header");
    g.fillStyle = "rgba(200,212,232,0.7)"; g.font = "12px system-ui, sans-serif";
    text(g, "limbs in their colour · ring: actuator force u" + (TOP ? " · seen from above (xy plane)" : ""), 16, 45, 12, "header");
    KINDS.forEach(function (k, n) { colorBar(g, w, h, k, n); });
    // a base anchor's dot, and its ring when the joint there is actuated: 11 px about it
    var anchors = base.map(function (b, l) {
      var q = proj(b);
      return { text: D.limbs[l].name + " anchor", kind: "anchor", x0: q[0] - 11, y0: q[1] - 11, x1: q[0] + 11, y1: q[1] + 11 };
    });
    var bc = [0, 0];
    anchors.forEach(function (a) { bc[0] += (a.x0 + a.x1) / 2 / NL; bc[1] += (a.y0 + a.y1) / 2 / NL; });
    g.font = "600 12px system-ui, sans-serif";
    for (l = 0; l < NL; l++) placeLabel(g, D.limbs[l].name, proj(base[l]), bc, anchors, w, h);
    sceneLabels = sceneLabels.concat(anchors);
  }
  var sceneLabels = [];
  function overlap(a, b) { return a.x0 < b.x1 && b.x0 < a.x1 && a.y0 < b.y1 && b.y0 < a.y1; }
  function text(g, str, x, y, size, kind) {  // fillText that records its box
    var box = { text: str, kind: kind, x0: x, y0: y - 0.8 * size, x1: x + g.measureText(str).width, y1: y + 0.25 * size };
    g.fillText(str, x, y); sceneLabels.push(box);
    return box;
  }
  function placeLabel(g, str, p, centre, anchors, w, h) {
    // candidates around the anchor, the first one pointing away from the base's centre on screen
    var tw = g.measureText(str).width + 8, th = 16, a0 = Math.atan2(p[1] - centre[1], p[0] - centre[0]);
    if (!isFinite(a0) || (p[0] === centre[0] && p[1] === centre[1])) a0 = Math.PI / 4;
    var best = null;
    [12, 24, 40, 60].some(function (r) {
      return [0, 1, -1, 2, -2, 3, -3, 4].some(function (k) {
        var a = a0 + k * Math.PI / 4, cx = p[0] + Math.cos(a) * (r + tw / 2), cy = p[1] + Math.sin(a) * (r + th / 2);
        var box = { text: str, kind: "limb", x0: cx - tw / 2, y0: cy - th / 2, x1: cx + tw / 2, y1: cy + th / 2 };
        if (!best) best = box;
        if (box.x0 < 2 || box.y0 < 2 || box.x1 > w - 2 || box.y1 > h - 2) return false;
        if (sceneLabels.some(function (o) { return overlap(o, box); })) return false;
        if (anchors.some(function (o) { return overlap(o, box); })) return false;
        best = box; return true;
      });
    });
    g.fillStyle = "rgba(14,19,29,0.72)";
    g.beginPath(); g.roundRect ? g.roundRect(best.x0, best.y0, best.x1 - best.x0, best.y1 - best.y0, 4)
      : g.rect(best.x0, best.y0, best.x1 - best.x0, best.y1 - best.y0); g.fill();
    g.fillStyle = "rgba(230,238,250,0.95)"; g.textBaseline = "middle";
    g.fillText(str, best.x0 + 4, (best.y0 + best.y1) / 2 + 0.5); g.textBaseline = "alphabetic";
    sceneLabels.push(best);
  }
  function niceStep(x) {
    var p = Math.pow(10, Math.floor(Math.log10(x))), r = x / p;
    return (r < 1.5 ? 1 : r < 3.5 ? 2 : r < 7.5 ? 5 : 10) * p;
  }
  function line(g, a, b) { g.beginPath(); g.moveTo(a[0], a[1]); g.lineTo(b[0], b[1]); g.stroke(); }
  function path(g, pts) {
    if (pts.length < 2) return;
    g.beginPath(); g.moveTo(pts[0][0], pts[0][1]);
    for (var i = 1; i < pts.length; i++) g.lineTo(pts[i][0], pts[i][1]);
    g.stroke();
  }
  function polygon(g, pts, fill, stroke) {
    g.beginPath(); g.moveTo(pts[0][0], pts[0][1]);
    for (var i = 1; i < pts.length; i++) g.lineTo(pts[i][0], pts[i][1]);
    g.closePath(); g.fillStyle = fill; g.fill(); g.lineWidth = 1.6; g.strokeStyle = stroke; g.lineJoin = "round"; g.stroke();
  }
  function dot(g, p, r, color) {
    g.beginPath(); g.arc(p[0], p[1], r, 0, 2 * Math.PI); g.fillStyle = color; g.fill();
    g.lineWidth = 1.5; g.strokeStyle = "rgba(255,255,255,0.9)"; g.stroke();
  }
  function axesTriad(g, proj, o, R, len, alpha) {
    var cols = ["rgba(255,95,95,", "rgba(95,220,120,", "rgba(100,160,255,"], po = proj(o);
    for (var k = 0; k < 3; k++) {
      var q = proj([o[0] + len * R[k][0], o[1] + len * R[k][1], o[2] + len * R[k][2]]);
      if (Math.hypot(q[0] - po[0], q[1] - po[1]) < 1) continue;  // seen end-on
      g.strokeStyle = cols[k] + alpha + ")"; g.lineWidth = 2; g.lineCap = "round"; line(g, po, q);
    }
  }
  function colorBar(g, w, h, kind, n) {
    var fr = FR[kind], bw = 12, bh = Math.min(200, h * 0.4), x = w - 64 - 78 * n, y = 20;
    var grad = g.createLinearGradient(0, y + bh, 0, y);
    for (var k = 0; k <= 20; k++) grad.addColorStop(k / 20, forceColor(fr[0] + (fr[1] - fr[0]) * k / 20, kind));
    g.fillStyle = grad; g.fillRect(x, y, bw, bh);
    g.strokeStyle = "rgba(255,255,255,0.5)"; g.lineWidth = 1; g.strokeRect(x + 0.5, y + 0.5, bw - 1, bh - 1);
    sceneLabels.push({ text: "colour bar", kind: "bar", x0: x, y0: y, x1: x + bw, y1: y + bh });
    g.fillStyle = "rgba(225,232,245,0.9)"; g.font = "11px system-ui, sans-serif";
    for (k = 0; k <= 4; k++) {
      var v = fr[0] + (fr[1] - fr[0]) * k / 4, yy = y + bh - bh * k / 4;
      text(g, fmt(v, 3), x + bw + 5, yy + 4, 11, "bar");
    }
    text(g, "u (" + A.force_units[kind] + ")", x - 4, y + bh + 16, 11, "bar");
  }

  // orbit and zoom
  var drag = null;
  scene.addEventListener("pointerdown", function (e) { drag = { x: e.clientX, y: e.clientY, az: cam.az, el: cam.el }; scene.setPointerCapture(e.pointerId); });
  scene.addEventListener("pointermove", function (e) {
    if (!drag) return;
    cam.az = drag.az - (e.clientX - drag.x) * 0.008;
    cam.el = Math.max(-0.2, Math.min(Math.PI / 2, drag.el + (e.clientY - drag.y) * 0.006));
    drawScene();
  });
  scene.addEventListener("pointerup", function () { drag = null; });
  scene.addEventListener("wheel", function (e) {
    e.preventDefault();
    cam.dist = Math.max(1.2 * radius, Math.min(12 * radius, cam.dist * Math.exp(e.deltaY * 0.001)));
    drawScene();
  }, { passive: false });
  scene.addEventListener("dblclick", function () { cam.az = CAM0.az; cam.el = CAM0.el; cam.dist = CAM0.dist; drawScene(); });

  // ---- time plots ------------------------------------------------------------------------
  var T = D.plot_t, plots = [];
  var legend = document.getElementById("legend");
  D.names.forEach(function (name, i) {
    var it = el("span", "item"), ln = el("span", "line");
    ln.style.background = D.colors[i]; it.appendChild(ln); it.appendChild(document.createTextNode(name));
    it.addEventListener("click", function () {
      state.hidden[name] = !state.hidden[name]; it.classList.toggle("off", !!state.hidden[name]);
      plots.forEach(function (p) { p.cache = null; }); drawPlots();
    });
    legend.appendChild(it);
  });
  // a plot's samples: its series' own times (s.t), else the plot's (spec.t), else the trajectory's
  function seriesT(p, s) { return s.t || p.spec.t || T; }
  function plotSpan(p) {
    if (p.spec.t_range) return p.spec.t_range;
    var ts = p.spec.t || T;
    return [ts[0], ts[ts.length - 1]];
  }
  var plotsDiv = document.getElementById("plots");
  // extra cards of plots (e.g. the demo's controller comparison), before the details
  (D.cards || []).forEach(function (card) {
    var sec = el("section", "card plots-card"), head = el("div", "card-head");
    head.appendChild(el("h2", null, card.title));
    if (card.hint) head.appendChild(el("span", "hint", card.hint));
    sec.appendChild(head);
    // one legend for the card's plots (their runs), outside the curves; a click hides a run
    var seen = {}, lg = el("div", "legend static");
    card.plots.forEach(function (spec) {
      spec.series.forEach(function (s) {
        if (seen[s.name]) return;
        seen[s.name] = true;
        var it = el("span", "item"), ln = el("span", s.dash ? "line dash" : "line");
        if (s.dash) ln.style.borderColor = s.color; else ln.style.background = s.color;
        it.appendChild(ln); it.appendChild(document.createTextNode(s.name));
        it.addEventListener("click", function () {
          state.hidden[s.name] = !state.hidden[s.name]; it.classList.toggle("off", !!state.hidden[s.name]);
          plots.forEach(function (p) { p.cache = null; }); drawPlots();
        });
        lg.appendChild(it);
      });
    });
    sec.appendChild(lg);
    var grid = el("div", "plots fit");  // its few plots share the card's width
    sec.appendChild(grid);
    if (card.table) {  // the figures of each run
      var wrap = el("div", "table-wrap"), tab = el("table", "summary runs");
      actuatorTable(tab, card.table); wrap.appendChild(tab); sec.appendChild(wrap);
    }
    if (card.caption) sec.appendChild(el("p", "hint", card.caption));
    document.querySelector("main").insertBefore(sec, document.querySelector("section.details"));
    card.plots.forEach(function (spec) { makePlot(spec, grid, true); });
  });
  D.plots.forEach(function (spec) { makePlot(spec, plotsDiv); });
  function makePlot(spec, container, legendAbove) {
    var box = el("div", "plot"), h3 = el("h3", null, spec.title + " ");
    h3.appendChild(el("span", "u", "(" + spec.unit + ")"));
    var keyed = {};
    spec.series.forEach(function (s) {  // series that are not actuators get their own key (once)
      if (legendAbove || D.names.indexOf(s.name) >= 0 || keyed[s.name]) return;
      keyed[s.name] = true;
      var k = el("span", "key"), ln = el("span", s.dash ? "line dash" : "line");
      ln.style.borderColor = s.color; k.appendChild(ln); k.appendChild(document.createTextNode(s.name));
      h3.appendChild(k);
    });
    var c = el("canvas"), tip = el("div", "tip");
    c.setAttribute("data-plot", spec.id);
    box.appendChild(h3);
    if (spec.note) box.appendChild(el("div", "note", spec.note));
    box.appendChild(c); box.appendChild(tip); container.appendChild(box);
    var p = { spec: spec, canvas: c, tip: tip, cache: null, hover: null };
    plots.push(p);
    c.addEventListener("pointermove", function (e) {
      var r = c.getBoundingClientRect(); p.hover = e.clientX - r.left;
      if (e.buttons & 1) seekFromPlot(p, p.hover);
      drawPlot(p);
    });
    c.addEventListener("pointerleave", function () { p.hover = null; p.tip.style.display = "none"; drawPlot(p); });
    c.addEventListener("pointerdown", function (e) { var r = c.getBoundingClientRect(); seekFromPlot(p, e.clientX - r.left); });
  }
  var PAD = { l: 58, r: 12, t: 8, b: 24 };
  function ticks(lo, hi, n) {
    var s = niceStep((hi - lo) / n), out = [];
    for (var v = Math.ceil(lo / s) * s; v <= hi + 1e-9 * s; v += s) out.push(Math.abs(v) < 1e-12 * s ? 0 : v);
    return out;
  }
  function plotRange(p) {
    var lo = Infinity, hi = -Infinity, log = !!p.spec.log;
    p.spec.series.forEach(function (s) {
      if (state.hidden[s.name]) return;
      s.y.forEach(function (v) {
        if (log && !(v > 0)) return;  // zeros have no place on a log axis
        var q = log ? Math.log10(v) : v; if (q < lo) lo = q; if (q > hi) hi = q;
      });
    });
    if (!isFinite(lo)) { lo = 0; hi = 1; }
    if (hi - lo < 1e-12 * Math.max(1, Math.abs(hi))) { var d = Math.max(Math.abs(hi) * 0.05, log ? 0.1 : 1e-9); lo -= d; hi += d; }
    var pad = (hi - lo) * 0.06;
    return [lo - pad, hi + pad];
  }
  function plotGeom(p, w, h) {
    var yr = plotRange(p), span = plotSpan(p), t0 = span[0], t1 = span[1];
    return {
      yr: yr, X: function (t) { return PAD.l + (t - t0) / (t1 - t0) * (w - PAD.l - PAD.r); },
      Xinv: function (x) { return t0 + (x - PAD.l) / (w - PAD.l - PAD.r) * (t1 - t0); },
      Y: function (v) {
        var q = p.spec.log ? Math.log10(Math.max(v, 1e-300)) : v;
        return PAD.t + (yr[1] - q) / (yr[1] - yr[0]) * (h - PAD.t - PAD.b);
      }
    };
  }
  function renderStatic(p, w, h) {
    var dpr = window.devicePixelRatio || 1, off = document.createElement("canvas");
    off.width = Math.round(w * dpr); off.height = Math.round(h * dpr);
    var g = off.getContext("2d"); g.setTransform(dpr, 0, 0, dpr, 0, 0);
    var G = plotGeom(p, w, h), yr = G.yr;
    g.fillStyle = "#ffffff"; g.fillRect(0, 0, w, h);
    g.font = "11px system-ui, sans-serif"; g.lineWidth = 1;
    // y grid and labels
    var yt;
    if (p.spec.log) {
      yt = [];
      // many decades: every k-th power of ten, labels at least 18 px apart
      var every = Math.max(1, Math.ceil((yr[1] - yr[0]) / Math.max(1, (h - PAD.t - PAD.b) / 18)));
      if (yr[1] - yr[0] >= 2.5) {
        for (var e0 = Math.ceil(yr[0]); e0 <= Math.floor(yr[1]); e0++) if (e0 % every === 0) yt.push(Math.pow(10, e0));
      } else for (var e = Math.floor(yr[0]); e <= Math.ceil(yr[1]); e++)
        [1, 2, 5].forEach(function (mnt) {
          var q = e + Math.log10(mnt);
          if (q >= yr[0] && q <= yr[1] && (yr[1] - yr[0] < 2.5 || mnt === 1)) yt.push(Math.pow(10, q));
        });
      if (yr[1] - yr[0] < 1) {  // less than a decade: 1, 1.5, 2, 3, 5, 7
        for (e = Math.floor(yr[0]); e <= Math.ceil(yr[1]); e++)
          [1.5, 3, 7].forEach(function (mnt) { var q = e + Math.log10(mnt); if (q >= yr[0] && q <= yr[1]) yt.push(Math.pow(10, q)); });
      }
    } else yt = ticks(yr[0], yr[1], 4);
    g.textAlign = "right"; g.textBaseline = "middle";
    yt.forEach(function (v) {
      var y = Math.round(G.Y(v)) + 0.5;
      g.strokeStyle = v === 0 && !p.spec.log ? "#b9c0cc" : "#eceff4"; g.beginPath(); g.moveTo(PAD.l, y); g.lineTo(w - PAD.r, y); g.stroke();
      var label = p.spec.log && Math.abs(Math.log10(v) - Math.round(Math.log10(v))) < 1e-9 && (v < 1e-3 || v >= 1e5)
        ? "1e" + Math.round(Math.log10(v)) : fmt(v, 3);
      g.fillStyle = "#6b7487"; g.fillText(label, PAD.l - 6, y);
    });
    // x grid and labels
    g.textAlign = "center"; g.textBaseline = "top";
    ticks(plotSpan(p)[0], plotSpan(p)[1], Math.max(3, Math.floor(w / 90))).forEach(function (t) {
      var x = Math.round(G.X(t)) + 0.5;
      g.strokeStyle = "#f1f3f7"; g.beginPath(); g.moveTo(x, PAD.t); g.lineTo(x, h - PAD.b); g.stroke();
      if (x < w - PAD.r - 34) { g.fillStyle = "#6b7487"; g.fillText(fmt(t, 3), x, h - PAD.b + 5); }  // not under "t (s)"
    });
    g.textAlign = "right"; g.fillText("t (s)", w - PAD.r, h - PAD.b + 5 + 0);
    g.strokeStyle = "#c9cfda"; g.beginPath(); g.moveTo(PAD.l + 0.5, PAD.t); g.lineTo(PAD.l + 0.5, h - PAD.b + 0.5);
    g.lineTo(w - PAD.r, h - PAD.b + 0.5); g.stroke();
    // series
    g.save(); g.beginPath(); g.rect(PAD.l, PAD.t, w - PAD.l - PAD.r, h - PAD.t - PAD.b); g.clip();
    p.spec.series.forEach(function (s) {
      if (state.hidden[s.name]) return;
      g.strokeStyle = s.color; g.lineWidth = s.dash ? 2 : 1.6; g.setLineDash(s.dash ? [6, 4] : []);
      g.lineJoin = "round"; g.beginPath();
      var ts = seriesT(p, s), started = false;
      for (var i = 0; i < ts.length; i++) {
        if (p.spec.log && !(s.y[i] > 0)) { started = false; continue; }
        var x = G.X(ts[i]), y = G.Y(s.y[i]);
        if (started) g.lineTo(x, y); else { g.moveTo(x, y); started = true; }
      }
      g.stroke();
    });
    g.restore(); g.setLineDash([]);
    return off;
  }
  function valueAt(p, s, t) {  // NaN outside the series' times
    var ts = seriesT(p, s);
    if (t < ts[0] - 1e-12 || t > ts[ts.length - 1] + 1e-12) return NaN;
    var i = lowerIndex(ts, t), j = Math.min(i + 1, ts.length - 1);
    if (j === i) return s.y[i];
    var k = (t - ts[i]) / (ts[j] - ts[i]);
    return s.y[i] + k * (s.y[j] - s.y[i]);
  }
  function drawPlot(p) {
    var c = fixCanvas(p.canvas), g = c.g, w = c.w, h = c.h;
    if (!p.cache || p.cache.w !== w || p.cache.h !== h) p.cache = { img: renderStatic(p, w, h), w: w, h: h };
    g.setTransform(1, 0, 0, 1, 0, 0); g.drawImage(p.cache.img, 0, 0);
    var dpr = window.devicePixelRatio || 1; g.setTransform(dpr, 0, 0, dpr, 0, 0);
    var G = plotGeom(p, w, h), x = G.X(state.time), span = plotSpan(p);
    var inside = state.time >= span[0] - 1e-12 && state.time <= span[1] + 1e-12;
    if (inside) {
      g.strokeStyle = "rgba(11,107,203,0.75)"; g.lineWidth = 1.5;
      g.beginPath(); g.moveTo(x, PAD.t); g.lineTo(x, h - PAD.b); g.stroke();
    }
    p.spec.series.forEach(function (s) {
      var v = valueAt(p, s, state.time);
      if (state.hidden[s.name] || !inside || !isFinite(v) || (p.spec.log && !(v > 0))) return;
      var y = G.Y(v);
      g.beginPath(); g.arc(x, y, 3.2, 0, 2 * Math.PI); g.fillStyle = s.color; g.fill();
      g.strokeStyle = "#fff"; g.lineWidth = 1.2; g.stroke();
    });
    if (p.hover !== null && p.hover >= PAD.l && p.hover <= w - PAD.r) {
      var th = G.Xinv(p.hover);
      g.strokeStyle = "rgba(30,36,51,0.35)"; g.lineWidth = 1; g.setLineDash([3, 3]);
      g.beginPath(); g.moveTo(p.hover, PAD.t); g.lineTo(p.hover, h - PAD.b); g.stroke(); g.setLineDash([]);
      var tip = p.tip;
      tip.textContent = "";
      tip.appendChild(el("div", null, "t = " + th.toFixed(3) + " s"));
      p.spec.series.forEach(function (s) {
        if (state.hidden[s.name]) return;
        var d = el("div"), sq = el("span", "dot"); sq.style.background = s.color;
        d.appendChild(sq); d.appendChild(document.createTextNode(s.name + ": " + fmt(valueAt(p, s, th), 4) + " " + p.spec.unit));
        tip.appendChild(d);
      });
      tip.style.display = "block";
      var left = p.hover + 14;
      if (left + tip.offsetWidth > w) left = p.hover - tip.offsetWidth - 14;
      tip.style.left = left + "px"; tip.style.top = "24px";
    } else p.tip.style.display = "none";
  }
  function drawPlots() { plots.forEach(drawPlot); }
  function seekFromPlot(p, x) {
    var w = p.canvas.getBoundingClientRect().width, G = plotGeom(p, w, 1);
    setPlaying(false); seek(Math.max(A.t[0], Math.min(A.t[NF - 1], G.Xinv(x))));
  }

  // ---- playback --------------------------------------------------------------------------
  var scrub = document.getElementById("scrub"), timeEl = document.getElementById("time");
  var playBtn = document.getElementById("play"), liveTime = document.getElementById("live-time");
  scrub.max = String(NF - 1);
  var tEnd = A.t[NF - 1];
  function show() {
    var f = state.frame;
    scrub.value = String(f);
    timeEl.textContent = "t = " + state.time.toFixed(2) + " s / " + tEnd.toFixed(2) + " s";
    liveTime.textContent = "t = " + state.time.toFixed(2) + " s";
    updateLive(f); drawScene(); drawPlots();
  }
  function seek(t) {
    state.time = t;
    var i = lowerIndex(A.t, t);
    if (i + 1 < NF && A.t[i + 1] - t < t - A.t[i]) i++;
    state.frame = i;
    show();
  }
  function setPlaying(on) {
    state.playing = on;
    playBtn.textContent = on ? "Pause" : "Play";
    playBtn.setAttribute("aria-pressed", on ? "true" : "false");
    if (on) { last = null; requestAnimationFrame(tick); }
  }
  var last = null;
  function tick(now) {
    if (!state.playing) return;
    if (last !== null) {
      var t = state.time + (now - last) / 1000 * state.speed;
      if (t > tEnd) t = A.t[0] + (t - tEnd) % Math.max(tEnd - A.t[0], 1e-9);
      seek(t);
    }
    last = now;
    requestAnimationFrame(tick);
  }
  playBtn.addEventListener("click", function () {
    if (!state.playing && state.time >= tEnd) seek(A.t[0]);
    setPlaying(!state.playing);
  });
  scrub.addEventListener("input", function () { setPlaying(false); var f = +scrub.value; seek(A.t[f]); });
  document.getElementById("speed").addEventListener("change", function (e) { state.speed = +e.target.value; });
  document.addEventListener("keydown", function (e) {
    if (e.target && (e.target.tagName === "INPUT" || e.target.tagName === "SELECT")) return;
    if (e.code === "Space") { e.preventDefault(); playBtn.click(); }
    else if (e.code === "ArrowRight") { setPlaying(false); seek(A.t[Math.min(NF - 1, state.frame + 1)]); }
    else if (e.code === "ArrowLeft") { setPlaying(false); seek(A.t[Math.max(0, state.frame - 1)]); }
  });
  window.addEventListener("resize", function () { plots.forEach(function (p) { p.cache = null; }); show(); });

  // for tests and the curious: the current state
  window.seapkmReport = { state: state, seek: seek, play: setPlaying, camera: cam, view: A.view,
    labels: function () { return sceneLabels.slice(); } };
  seek(A.t[0]);
  setPlaying(!reduceMotion);
})();
