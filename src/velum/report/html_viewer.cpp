// The JavaScript 3D view of report.html: an orthographic z-buffer rasterizer
// into a 2D canvas' ImageData (no WebGL, so it runs in any browser and
// headless; a few tens of ms per frame for 40k triangles), seams and
// supports as depth-tested lines, anchors as dots, orbit/pan/zoom with the
// pointer. Kept under the compilers' string-literal limits (< 60 KB).
#include "velum/report/html_viewer.hpp"

namespace velum::report_detail {

const char* const kReportCss = R"CSS(
:root { --fg: #202428; --muted: #60646a; --bg: #f6f7f9; --line: #d4d8de; --card: #ffffff; }
* { box-sizing: border-box; }
body { margin: 0; font: 14px/1.45 system-ui, -apple-system, "Segoe UI", Roboto, sans-serif; color: var(--fg); background: var(--bg); }
header { padding: 18px 28px 8px; }
header h1 { margin: 0 0 4px; font-size: 22px; }
header .sub { color: var(--muted); }
main { padding: 0 28px 28px; }
section { background: var(--card); border: 1px solid var(--line); border-radius: 6px; padding: 14px 18px; margin: 14px 0; overflow-x: auto; }
section h2 { margin: 0 0 10px; font-size: 16px; }
table { border-collapse: collapse; }
th, td { padding: 3px 10px; border-bottom: 1px solid var(--line); text-align: right; white-space: nowrap; }
th { background: #eef0f3; }
td.l, th.l { text-align: left; }
.badge { display: inline-block; padding: 1px 8px; border-radius: 10px; font-size: 12px; font-weight: 600; }
.ok { background: #d8f2dc; color: #17602a; }
.bad { background: #fbdcdc; color: #8a1c1c; }
.scroll { max-height: 360px; overflow: auto; }
#velum-view { width: 100%; height: 620px; display: block; background: #eceef1; border-radius: 4px; touch-action: none; cursor: grab; }
.controls { display: flex; flex-wrap: wrap; gap: 6px 18px; margin: 8px 0; align-items: center; }
.controls label { user-select: none; }
.legend { display: flex; align-items: center; gap: 8px; color: var(--muted); min-height: 22px; }
.legend .bar { width: 260px; height: 12px; border: 1px solid #888; background: linear-gradient(to right, #ffffff, #ffec96, #fdb450, #f0642d, #d21414); }
figure { margin: 10px 0 18px; }
figure img { max-width: 100%; height: auto; border: 1px solid var(--line); }
figcaption { color: var(--muted); }
.grid2 { display: grid; grid-template-columns: repeat(auto-fit, minmax(320px, 1fr)); gap: 14px; }
footer { color: var(--muted); padding: 0 28px 24px; }
)CSS";

const char* const kViewerJs = R"JS(
(function () {
  "use strict";
  var el = document.getElementById("velum-data");
  var canvas = document.getElementById("velum-view");
  if (!el || !canvas || !canvas.getContext) return;
  var D = JSON.parse(el.textContent);
  var ctx = canvas.getContext("2d");
  var nV = D.target.length / 3, nF = D.faces.length / 3;
  var T = new Float32Array(D.target), M = new Float32Array(D.membrane);
  var FACES = new Int32Array(D.faces);

  function hex(c) { return [parseInt(c.substr(1, 2), 16), parseInt(c.substr(3, 2), 16), parseInt(c.substr(5, 2), 16)]; }
  var STOPS = [[255, 255, 255], [255, 236, 150], [253, 180, 80], [240, 100, 45], [210, 20, 20]];
  function heat(t) {
    if (t === null || t !== t) return [180, 180, 180];
    t = Math.max(0, Math.min(1, t)) * 4;
    var i = Math.min(3, Math.floor(t)), u = t - i, a = STOPS[i], b = STOPS[i + 1];
    return [a[0] + (b[0] - a[0]) * u, a[1] + (b[1] - a[1]) * u, a[2] + (b[2] - a[2]) * u];
  }
  var PATCH = (D.patch_colors || []).map(hex);
  function facePatchColor(f) { var p = D.face_patch[f]; return PATCH[p] || [200, 200, 200]; }

  var state = { membrane: true, target: false, seams: true, boundary: true, anchors: true, supports: true,
                color: "patches", yaw: -60 * Math.PI / 180, pitch: 30 * Math.PI / 180, zoom: 1, panX: 0, panY: 0 };
  var HOME = { yaw: state.yaw, pitch: state.pitch };

  // Per-vertex and per-face colour arrays for each colouring, computed once.
  var faceCol = {}, vertCol = {};
  (function () {
    var f, v, c;
    var fp = new Float32Array(nF * 3), fd = new Float32Array(nF * 3), fg = new Float32Array(nF * 3);
    var tg = new Float32Array(nF * 3);
    for (f = 0; f < nF; f++) {
      c = facePatchColor(f); fp[3 * f] = c[0]; fp[3 * f + 1] = c[1]; fp[3 * f + 2] = c[2];
      c = heat(D.face_stretch_pct[f] === null ? null : D.face_stretch_pct[f] / D.distortion_red_pct);
      fd[3 * f] = c[0]; fd[3 * f + 1] = c[1]; fd[3 * f + 2] = c[2];
      fg[3 * f] = 214; fg[3 * f + 1] = 218; fg[3 * f + 2] = 224;
      tg[3 * f] = 150; tg[3 * f + 1] = 178; tg[3 * f + 2] = 214;
    }
    var ve = new Float32Array(nV * 3);
    for (v = 0; v < nV; v++) {
      c = heat(D.vertex_error_pct[v] / D.error_red_pct); ve[3 * v] = c[0]; ve[3 * v + 1] = c[1]; ve[3 * v + 2] = c[2];
    }
    faceCol.patches = fp; faceCol.distortion = fd; faceCol.plain = fg; faceCol.targetTint = tg;
    vertCol.error = ve;
  })();

  var W = 0, H = 0, img = null, pix = null, depth = null;
  var cam = { r: [1, 0, 0], u: [0, 1, 0], b: [0, 0, 1], s: 1, cx: 0, cy: 0 };
  var PX = new Float32Array(nV), PY = new Float32Array(nV), PZ = new Float32Array(nV);
  var QX = new Float32Array(nV), QY = new Float32Array(nV), QZ = new Float32Array(nV);

  function resize() {
    var dpr = Math.min(window.devicePixelRatio || 1, 2);
    var w = Math.max(64, Math.round(canvas.clientWidth * dpr)), h = Math.max(64, Math.round(canvas.clientHeight * dpr));
    if (w === W && h === H && img) return;
    W = w; H = h; canvas.width = W; canvas.height = H;
    img = ctx.createImageData(W, H);
    pix = new Uint32Array(img.data.buffer);
    depth = new Float32Array(W * H);
  }

  function setCamera() {
    var cp = Math.cos(state.pitch), b = [cp * Math.cos(state.yaw), cp * Math.sin(state.yaw), Math.sin(state.pitch)];
    var r = [-b[1], b[0], 0], rl = Math.hypot(r[0], r[1]) || 1;
    r = [r[0] / rl, r[1] / rl, 0];
    var u = [b[1] * r[2] - b[2] * r[1], b[2] * r[0] - b[0] * r[2], b[0] * r[1] - b[1] * r[0]];
    cam.r = r; cam.u = u; cam.b = b;
    cam.s = 0.95 * Math.min(W, H) * state.zoom;
    cam.cx = W / 2 + state.panX; cam.cy = H / 2 + state.panY;
  }

  function project(P, X, Y, Z) {
    var r = cam.r, u = cam.u, b = cam.b, s = cam.s, cx = cam.cx, cy = cam.cy;
    for (var v = 0; v < nV; v++) {
      var x = P[3 * v], y = P[3 * v + 1], z = P[3 * v + 2];
      X[v] = cx + s * (r[0] * x + r[1] * y + r[2] * z);
      Y[v] = cy - s * (u[0] * x + u[1] * y + u[2] * z);
      Z[v] = b[0] * x + b[1] * y + b[2] * z;
    }
  }

  var LX = -0.35, LY = 0.55, LZ = 1.0, LL = Math.hypot(LX, LY, LZ);
  LX /= LL; LY /= LL; LZ /= LL;

  function packRGB(r, g, b) { return 0xff000000 | (b << 16) | (g << 8) | r; }

  function drawMesh(X, Y, Z, fcol, vcol) {
    var s = cam.s;
    for (var f = 0; f < nF; f++) {
      var i = FACES[3 * f], j = FACES[3 * f + 1], k = FACES[3 * f + 2];
      var x0 = X[i], y0 = Y[i], x1 = X[j], y1 = Y[j], x2 = X[k], y2 = Y[k];
      var area = (x1 - x0) * (y2 - y0) - (x2 - x0) * (y1 - y0);
      if (!(Math.abs(area) > 1e-9)) continue;
      var minx = Math.max(0, Math.floor(Math.min(x0, x1, x2))), maxx = Math.min(W - 1, Math.ceil(Math.max(x0, x1, x2)));
      var miny = Math.max(0, Math.floor(Math.min(y0, y1, y2))), maxy = Math.min(H - 1, Math.ceil(Math.max(y0, y1, y2)));
      if (minx > maxx || miny > maxy) continue;
      // Lambert from the camera-space normal (pixel y points down: flip it back).
      var ax = (x1 - x0) / s, ay = -(y1 - y0) / s, az = Z[j] - Z[i];
      var bx = (x2 - x0) / s, by = -(y2 - y0) / s, bz = Z[k] - Z[i];
      var nx = ay * bz - az * by, ny = az * bx - ax * bz, nz = ax * by - ay * bx;
      var nl = Math.hypot(nx, ny, nz) || 1;
      var lam = 0.32 + 0.68 * Math.abs((nx * LX + ny * LY + nz * LZ) / nl);
      var inv = 1 / area, z0 = Z[i], z1 = Z[j], z2 = Z[k];
      var c0r, c0g, c0b, c1r, c1g, c1b, c2r, c2g, c2b, flat = !vcol, col = 0;
      if (flat) {
        col = packRGB(Math.round(fcol[3 * f] * lam), Math.round(fcol[3 * f + 1] * lam), Math.round(fcol[3 * f + 2] * lam));
      } else {
        c0r = vcol[3 * i] * lam; c0g = vcol[3 * i + 1] * lam; c0b = vcol[3 * i + 2] * lam;
        c1r = vcol[3 * j] * lam; c1g = vcol[3 * j + 1] * lam; c1b = vcol[3 * j + 2] * lam;
        c2r = vcol[3 * k] * lam; c2g = vcol[3 * k + 1] * lam; c2b = vcol[3 * k + 2] * lam;
      }
      for (var py = miny; py <= maxy; py++) {
        var cyy = py + 0.5, row = py * W;
        for (var px = minx; px <= maxx; px++) {
          var cxx = px + 0.5;
          var w0 = ((x2 - x1) * (cyy - y1) - (y2 - y1) * (cxx - x1)) * inv;
          if (w0 < 0) continue;
          var w1 = ((x0 - x2) * (cyy - y2) - (y0 - y2) * (cxx - x2)) * inv;
          if (w1 < 0) continue;
          var w2 = 1 - w0 - w1;
          if (w2 < 0) continue;
          var z = w0 * z0 + w1 * z1 + w2 * z2, idx = row + px;
          if (z <= depth[idx]) continue;
          depth[idx] = z;
          pix[idx] = flat ? col : packRGB(Math.round(w0 * c0r + w1 * c1r + w2 * c2r),
                                          Math.round(w0 * c0g + w1 * c1g + w2 * c2g),
                                          Math.round(w0 * c0b + w1 * c1b + w2 * c2b));
        }
      }
    }
  }

  // Depth-tested thick line in pixel space (does not write depth).
  function line(x0, y0, z0, x1, y1, z1, col, width, tol) {
    var n = Math.ceil(Math.max(Math.abs(x1 - x0), Math.abs(y1 - y0))) + 1, h = Math.floor(width / 2);
    if (n > 20000) return;
    for (var t = 0; t <= n; t++) {
      var a = t / n, x = Math.round(x0 + (x1 - x0) * a), y = Math.round(y0 + (y1 - y0) * a), z = z0 + (z1 - z0) * a;
      for (var dy = -h; dy < width - h; dy++) {
        var yy = y + dy;
        if (yy < 0 || yy >= H) continue;
        for (var dx = -h; dx < width - h; dx++) {
          var xx = x + dx;
          if (xx < 0 || xx >= W) continue;
          var idx = yy * W + xx;
          if (z + tol >= depth[idx]) pix[idx] = col;
        }
      }
    }
  }

  function segments(list, stride, col, width, tol) {
    var s = cam.s, r = cam.r, u = cam.u, b = cam.b;
    function p(x, y, z) { return [cam.cx + s * (r[0] * x + r[1] * y + r[2] * z), cam.cy - s * (u[0] * x + u[1] * y + u[2] * z), b[0] * x + b[1] * y + b[2] * z]; }
    for (var i = 0; i + 5 < list.length; i += stride) {
      var a = p(list[i], list[i + 1], list[i + 2]), c = p(list[i + 3], list[i + 4], list[i + 5]);
      line(a[0], a[1], a[2], c[0], c[1], c[2], col, width, tol);
    }
  }

  function edgeLines(pairs, X, Y, Z, col, width, tol) {
    for (var e = 0; e + 1 < pairs.length; e += 2) {
      var a = pairs[e], b = pairs[e + 1];
      line(X[a], Y[a], Z[a], X[b], Y[b], Z[b], col, width, tol);
    }
  }

  // Zoom and pan so that the membrane and the target fill the canvas.
  function fit() {
    resize();
    state.zoom = 1; state.panX = 0; state.panY = 0;
    setCamera();
    var x0 = Infinity, x1 = -Infinity, y0 = Infinity, y1 = -Infinity;
    [M, T].forEach(function (P) {
      project(P, QX, QY, QZ);
      for (var v = 0; v < nV; v++) {
        x0 = Math.min(x0, QX[v]); x1 = Math.max(x1, QX[v]); y0 = Math.min(y0, QY[v]); y1 = Math.max(y1, QY[v]);
      }
    });
    if (!(x1 > x0) || !(y1 > y0)) return;
    var z = 0.9 * Math.min(W / (x1 - x0), H / (y1 - y0));
    state.zoom = z;
    state.panX = (W / 2 - 0.5 * (x0 + x1)) * z;
    state.panY = (H / 2 - 0.5 * (y0 + y1)) * z;
  }
  function home() { state.yaw = HOME.yaw; state.pitch = HOME.pitch; fit(); request(); }

  function draw() {
    resize();
    setCamera();
    pix.fill(packRGB(236, 238, 241));
    depth.fill(-Infinity);
    var dpr = Math.min(window.devicePixelRatio || 1, 2), tol = 0.01;
    var both = state.membrane && state.target;
    var fcol = faceCol[state.color] || faceCol.plain, vcol = state.color === "error" ? vertCol.error : null;
    if (state.membrane) { project(M, PX, PY, PZ); drawMesh(PX, PY, PZ, fcol, vcol); }
    if (state.target) {
      project(T, QX, QY, QZ);
      if (both) drawMesh(QX, QY, QZ, faceCol.targetTint, null); else drawMesh(QX, QY, QZ, fcol, vcol);
    }
    var X = state.membrane ? PX : QX, Y = state.membrane ? PY : QY, Z = state.membrane ? PZ : QZ;
    if (state.membrane || state.target) {
      if (state.boundary) edgeLines(D.boundary, X, Y, Z, packRGB(80, 84, 88), Math.max(1, Math.round(dpr)), tol);
      if (state.seams) edgeLines(D.seams, X, Y, Z, packRGB(30, 30, 30), Math.max(2, Math.round(2 * dpr)), tol);
      if (state.seams && D.cables) edgeLines(D.cables, X, Y, Z, packRGB(155, 27, 48), Math.max(3, Math.round(4 * dpr)), tol);
    }
    // Mirror planes (red, never hidden).
    if (D.planes) segments(D.planes, 6, packRGB(192, 57, 43), Math.max(1, Math.round(1.5 * dpr)), 1e9);
    if (state.supports) {
      segments(D.poles, 6, packRGB(58, 58, 58), Math.max(3, Math.round(3 * dpr)), tol);
      segments(D.ropes, 6, packRGB(31, 78, 154), Math.max(1, Math.round(1.5 * dpr)), tol);
    }
    ctx.putImageData(img, 0, 0);
    if (state.anchors) {
      var s = cam.s, r = cam.r, u = cam.u, b = cam.b, A = D.anchor_positions, rad = 5 * dpr;
      for (var a = 0; 3 * a + 2 < A.length; a++) {
        var x = A[3 * a], y = A[3 * a + 1], z = A[3 * a + 2];
        var px = cam.cx + s * (r[0] * x + r[1] * y + r[2] * z), py = cam.cy - s * (u[0] * x + u[1] * y + u[2] * z);
        var pz = b[0] * x + b[1] * y + b[2] * z;
        var ix = Math.round(px), iy = Math.round(py), vis = true;
        if (ix >= 0 && iy >= 0 && ix < W && iy < H) vis = pz + tol >= depth[iy * W + ix];
        var kind = D.anchor_kind[a];
        ctx.beginPath();
        if (kind === 2) {  // a vertex of a rigid edge or mast ring: a small blue dot
          ctx.arc(px, py, 0.45 * rad, 0, 2 * Math.PI);
          ctx.fillStyle = vis ? "#1f4e9a" : "rgba(31,78,154,0.45)";
          ctx.fill();
          continue;
        }
        if (kind === 1) ctx.rect(px - rad, py - rad, 2 * rad, 2 * rad);
        else if (kind === 3) { ctx.moveTo(px, py - 1.3 * rad); ctx.lineTo(px + 1.2 * rad, py + 0.8 * rad); ctx.lineTo(px - 1.2 * rad, py + 0.8 * rad); ctx.closePath(); }
        else ctx.arc(px, py, rad, 0, 2 * Math.PI);
        ctx.fillStyle = vis ? (kind === 3 ? "#6e4b1f" : "#101010") : "rgba(255,255,255,0.7)";
        ctx.fill();
        ctx.lineWidth = 1.5 * dpr;
        ctx.strokeStyle = vis ? "#ffffff" : "#101010";
        ctx.stroke();
      }
    }
    canvas.setAttribute("data-frames", String((parseInt(canvas.getAttribute("data-frames") || "0", 10) + 1)));
  }

  var pending = false;
  function request() {
    if (pending) return;
    pending = true;
    window.requestAnimationFrame(function () { pending = false; draw(); });
  }

  // Controls.
  function bindCheck(id, key) {
    var c = document.getElementById(id);
    if (!c) return;
    c.checked = state[key];
    c.addEventListener("change", function () { state[key] = c.checked; request(); });
  }
  bindCheck("velum-layer-membrane", "membrane");
  bindCheck("velum-layer-target", "target");
  bindCheck("velum-layer-seams", "seams");
  bindCheck("velum-layer-boundary", "boundary");
  bindCheck("velum-layer-anchors", "anchors");
  bindCheck("velum-layer-supports", "supports");
  var legend = document.getElementById("velum-legend");
  function updateLegend() {
    if (!legend) return;
    if (state.color === "error")
      legend.innerHTML = "<span>0%</span><span class=\"bar\"></span><span>" + D.error_red_pct +
        "% of the bbox diagonal: |membrane &minus; target| per vertex</span>";
    else if (state.color === "distortion")
      legend.innerHTML = "<span>0%</span><span class=\"bar\"></span><span>" + D.distortion_red_pct +
        "% edge stretch of the flat patterns (grey: no flat map)</span>";
    else if (state.color === "patches")
      legend.innerHTML = "<span>" + PATCH.length + " patches in their layout colours</span>";
    else legend.innerHTML = "";
  }
  ["patches", "error", "distortion", "plain"].forEach(function (name) {
    var c = document.getElementById("velum-color-" + name);
    if (!c) return;
    c.checked = state.color === name;
    c.addEventListener("change", function () { if (c.checked) { state.color = name; updateLegend(); request(); } });
  });
  updateLegend();
  var reset = document.getElementById("velum-reset");
  if (reset) reset.addEventListener("click", home);

  // Pointer: left drag orbits, right/shift drag pans, wheel zooms, double click resets.
  var drag = null;
  canvas.addEventListener("contextmenu", function (e) { e.preventDefault(); });
  canvas.addEventListener("pointerdown", function (e) {
    drag = { x: e.clientX, y: e.clientY, pan: e.button === 2 || e.shiftKey };
    canvas.setPointerCapture(e.pointerId);
  });
  canvas.addEventListener("pointermove", function (e) {
    if (!drag) return;
    var dx = e.clientX - drag.x, dy = e.clientY - drag.y, dpr = Math.min(window.devicePixelRatio || 1, 2);
    drag.x = e.clientX; drag.y = e.clientY;
    if (drag.pan) { state.panX += dx * dpr; state.panY += dy * dpr; }
    else {
      state.yaw -= dx * 0.01;
      state.pitch = Math.max(-1.55, Math.min(1.55, state.pitch + dy * 0.01));
    }
    request();
  });
  function end(e) { drag = null; try { canvas.releasePointerCapture(e.pointerId); } catch (err) { /* ignore */ } }
  canvas.addEventListener("pointerup", end);
  canvas.addEventListener("pointercancel", end);
  canvas.addEventListener("wheel", function (e) {
    e.preventDefault();
    state.zoom = Math.max(0.05, Math.min(50, state.zoom * Math.exp(-e.deltaY * 0.0015)));
    request();
  }, { passive: false });
  canvas.addEventListener("dblclick", home);
  window.addEventListener("resize", request);
  fit();
  draw();
})();
)JS";

}  // namespace velum::report_detail
