// rrtformer viewer: plan on a map by clicking, follow a planning session.
// Plain ES module, no dependencies; every request goes to this page's origin.
"use strict";

const $ = (id) => document.getElementById(id);
const canvas = $("canvas");
const ctx = canvas.getContext("2d");

// ---------------------------------------------------------------- state
let apiKey = ""; // memory only, never stored
const S = {
  mode: "plan",
  tool: "point",
  request: null, // the loaded request (PlanRequest JSON) the page edits
  map: null, // decoded map, see decodeMap
  start: null,
  goal: null,
  next: "start",
  z: 0, // slice index (3D)
  path: [], // the path drawn now
  tree: [], // the tree edges drawn now
  lastResponse: null,
  planCount: 0,
  planners: [],
  view: { s: 10, cx: 0, cy: 0 },
  hover: null,
  // session
  session: null, // {id, ws, seq, robot, goal, mapVersion, pushed, latencies, lastSent}
  box: null, // moving box {cells:Set, timer}
  timings: {},
  mapTransfer: null, // how the last plan sent its map (stored id or inline)
  examples: [], // GET /viewer/examples entries
  scenario: null, // the TurtleBot scenario while it runs, see startScenario
  errors: [],
  lastMove: 0,
  treeFull: true,
};

// ------------------------------------------------------------- helpers
function headers(json) {
  const h = {};
  if (json) h["content-type"] = "application/json";
  if (apiKey) h["authorization"] = "Bearer " + apiKey;
  return h;
}

async function api(method, path, body) {
  const init = { method, headers: headers(body !== undefined) };
  if (body !== undefined) init.body = typeof body === "string" ? body : JSON.stringify(body);
  const r = await fetch(path, init);
  const text = await r.text();
  let data = null;
  try { data = text ? JSON.parse(text) : null; } catch { data = { detail: text }; }
  if (!r.ok) {
    const e = new Error((data && data.detail) || r.statusText);
    e.problem = Object.assign({ status: r.status, code: "HTTP_" + r.status, title: r.statusText }, data || {});
    throw e;
  }
  return data;
}

function showError(p) {
  const el = $("error");
  if (!p) { el.hidden = true; el.textContent = ""; return; }
  el.hidden = false;
  el.innerHTML = "";
  const c = document.createElement("span");
  c.className = "code";
  c.textContent = p.code || "ERROR";
  el.append(c, document.createTextNode(
    (p.status ? " (" + p.status + ")" : "") + (p.title ? " " + p.title : "") + "\n" + (p.detail || "")));
  S.errors.push({ code: p.code, detail: p.detail, status: p.status });
}

function status(text) { $("status").textContent = text; }

function log(text) {
  const li = document.createElement("li");
  li.textContent = new Date().toISOString().slice(11, 23) + " " + text;
  const l = $("log");
  l.prepend(li);
  while (l.children.length > 200) l.lastChild.remove();
}

function b64bytes(s) {
  const bin = atob(s.replace(/\s+/g, ""));
  const out = new Uint8Array(bin.length);
  for (let i = 0; i < bin.length; i++) out[i] = bin.charCodeAt(i);
  return out;
}

function bytesB64(bytes) {
  let s = "";
  for (let i = 0; i < bytes.length; i += 0x8000) s += String.fromCharCode.apply(null, bytes.subarray(i, i + 0x8000));
  return btoa(s);
}

const fmt = (v, d = 3) => (typeof v === "number" ? (Number.isInteger(v) ? String(v) : v.toFixed(d)) : v == null ? "–" : String(v));

function point(p) {
  // an array, or a geometry_msgs/PoseStamped
  if (Array.isArray(p)) return p.slice();
  if (p && p.pose && p.pose.position) {
    const q = p.pose.position;
    return [q.x || 0, q.y || 0, q.z || 0];
  }
  return null;
}

// --------------------------------------------------------- map decoding
// Every map becomes {dim, w, h, d, res, ox, oy, oz, cls, base, format, units}:
// cls per cell (x fastest, then y up, then z): 0 free, 1–252 cost (Nav2
// scale), 253 obstacle, 254 drawn/patched obstacle, 255 unknown.
const FREE = 0, OCC = 253, DRAWN = 254, UNK = 255;

function rosToCls(v, thr) {
  if (v < 0) return UNK;
  if (v >= thr) return OCC;
  if (v === 0) return FREE;
  if (v > 98) return 252;
  return Math.max(1, Math.min(252, Math.round(1 + (251 * (v - 1)) / 97)));
}
function clsToRos(c) {
  if (c === UNK) return -1;
  if (c >= OCC) return 100;
  if (c === FREE) return 0;
  return Math.max(1, Math.min(98, Math.round(1 + ((c - 1) * 97) / 251)));
}

function parseYaml(text) {
  const o = {};
  for (const raw of text.split(/\r?\n/)) {
    const line = raw.replace(/#.*$/, "").trim();
    const m = /^([A-Za-z_]+)\s*:\s*(.*)$/.exec(line);
    if (!m) continue;
    let v = m[2].trim().replace(/^["']|["']$/g, "");
    if (/^\[.*\]$/.test(v)) o[m[1]] = v.slice(1, -1).split(",").map(Number);
    else if (v === "true" || v === "false") o[m[1]] = v === "true";
    else if (v !== "" && !isNaN(Number(v))) o[m[1]] = Number(v);
    else o[m[1]] = v;
  }
  return o;
}

function parsePgm(bytes) {
  let pos = 0;
  const tok = () => {
    for (;;) {
      while (pos < bytes.length && /\s/.test(String.fromCharCode(bytes[pos]))) pos++;
      if (bytes[pos] === 35) { while (pos < bytes.length && bytes[pos] !== 10) pos++; continue; }
      break;
    }
    let s = "";
    while (pos < bytes.length && !/\s/.test(String.fromCharCode(bytes[pos]))) s += String.fromCharCode(bytes[pos++]);
    return s;
  };
  const magic = tok();
  if (magic !== "P5" && magic !== "P2") throw new Error("not a PGM (P5/P2) image");
  const w = +tok(), h = +tok(), max = +tok();
  const grey = new Float32Array(w * h); // 0..1, image row 0 = top
  if (magic === "P5") {
    pos++; // the single whitespace after maxval
    const two = max > 255;
    for (let i = 0; i < w * h; i++) grey[i] = (two ? (bytes[pos + 2 * i] << 8) | bytes[pos + 2 * i + 1] : bytes[pos + i]) / max;
  } else {
    for (let i = 0; i < w * h; i++) grey[i] = +tok() / max;
  }
  return { w, h, grey, alpha: null, raw: null };
}

async function decodePng(bytes) {
  const bmp = await createImageBitmap(new Blob([bytes], { type: "image/png" }));
  const c = document.createElement("canvas");
  c.width = bmp.width; c.height = bmp.height;
  const g = c.getContext("2d", { willReadFrequently: true });
  g.drawImage(bmp, 0, 0);
  const px = g.getImageData(0, 0, bmp.width, bmp.height).data;
  const n = bmp.width * bmp.height;
  const grey = new Float32Array(n), alpha = new Uint8Array(n), raw = new Uint8Array(n);
  for (let i = 0; i < n; i++) {
    const v = (px[4 * i] + px[4 * i + 1] + px[4 * i + 2]) / 3;
    grey[i] = v / 255; raw[i] = Math.round(v); alpha[i] = px[4 * i + 3];
  }
  return { w: bmp.width, h: bmp.height, grey, alpha, raw };
}

async function decodeMap(m, params) {
  params = params || {};
  const thr = params.occupied_threshold ?? 65;
  const units = m.format === "grid" || m.format === "obstacles" ? "" : " m";
  if (m.format === "grid") {
    const size = m.size, dim = size.length;
    const [w, h, d] = [size[0], size[1], dim === 3 ? size[2] : 1];
    const res = m.resolution ?? 1, o = m.origin || [0, 0, 0];
    let vals;
    if (m.cells_base64 != null) vals = new Int8Array(b64bytes(m.cells_base64).buffer);
    else vals = m.cells;
    const cls = new Uint8Array(w * h * d);
    for (let i = 0; i < cls.length; i++) cls[i] = rosToCls(vals[i] ?? 0, thr);
    return mk({ dim, w, h, d, res, ox: o[0] || 0, oy: o[1] || 0, oz: o[2] || 0, cls, format: "grid", units });
  }
  if (m.format === "occupancy_grid") {
    const info = m.info, p = (info.origin && info.origin.position) || {};
    const vals = typeof m.data === "string" ? new Int8Array(b64bytes(m.data).buffer) : m.data;
    const n = info.width * info.height, cls = new Uint8Array(n);
    for (let i = 0; i < n; i++) cls[i] = rosToCls(vals[i], thr);
    return mk({ dim: 2, w: info.width, h: info.height, d: 1, res: info.resolution, ox: p.x || 0, oy: p.y || 0, oz: 0, cls, format: m.format, units });
  }
  if (m.format === "costmap") {
    const md = m.metadata, p = (md.origin && md.origin.position) || {};
    const lethal = params.lethal_threshold ?? 253;
    const vals = typeof m.data === "string" ? b64bytes(m.data) : m.data;
    const n = md.size_x * md.size_y, cls = new Uint8Array(n);
    for (let i = 0; i < n; i++) {
      const v = vals[i];
      cls[i] = v === 255 ? UNK : v >= lethal ? OCC : Math.min(v, 252);
    }
    return mk({ dim: 2, w: md.size_x, h: md.size_y, d: 1, res: md.resolution, ox: p.x || 0, oy: p.y || 0, oz: 0, cls, format: m.format, units });
  }
  if (m.format === "image") {
    const y = Object.assign({}, m.yaml ? parseYaml(m.yaml) : {});
    for (const k of ["resolution", "origin", "negate", "occupied_thresh", "free_thresh", "mode"]) if (m[k] != null) y[k] = m[k];
    const bytes = b64bytes(m.image_base64);
    const img = bytes[0] === 0x89 && bytes[1] === 0x50 ? await decodePng(bytes) : parsePgm(bytes);
    const negate = y.negate === true || y.negate === 1;
    const occT = y.occupied_thresh ?? 0.65, freeT = y.free_thresh ?? 0.196, mode = y.mode || "trinary";
    const { w, h } = img, cls = new Uint8Array(w * h);
    for (let r = 0; r < h; r++) {
      for (let i = 0; i < w; i++) {
        const k = r * w + i, shade = img.grey[k], occ = negate ? shade : 1 - shade;
        let v;
        if (mode === "raw") { const g = img.raw ? img.raw[k] : Math.round(shade * 255); v = g <= 100 ? g : -1; }
        else if (mode === "scale" && img.alpha && img.alpha[k] !== 255) v = -1;
        else if (occT < occ) v = 100;
        else if (occ < freeT) v = 0;
        else v = mode === "scale" ? Math.round(((occ - freeT) / (occT - freeT)) * 100) : -1;
        cls[(h - 1 - r) * w + i] = rosToCls(v, thr); // image row 0 is the top
      }
    }
    const o = y.origin || [0, 0, 0];
    return mk({ dim: 2, w, h, d: 1, res: y.resolution ?? 1, ox: o[0], oy: o[1], oz: 0, cls, format: "image", units });
  }
  if (m.format === "obstacles") {
    const [lo, hi] = m.bounds, dim = lo.length, res = m.resolution ?? 1;
    const w = Math.max(1, Math.round((hi[0] - lo[0]) / res)), h = Math.max(1, Math.round((hi[1] - lo[1]) / res));
    const d = dim === 3 ? Math.max(1, Math.round((hi[2] - lo[2]) / res)) : 1;
    const cls = new Uint8Array(w * h * d);
    const oz = dim === 3 ? lo[2] : 0;
    const fill = (x0, y0, z0, x1, y1, z1, inside) => {
      const i0 = Math.max(0, Math.floor((x0 - lo[0]) / res)), i1 = Math.min(w - 1, Math.ceil((x1 - lo[0]) / res));
      const j0 = Math.max(0, Math.floor((y0 - lo[1]) / res)), j1 = Math.min(h - 1, Math.ceil((y1 - lo[1]) / res));
      const k0 = dim === 3 ? Math.max(0, Math.floor((z0 - oz) / res)) : 0, k1 = dim === 3 ? Math.min(d - 1, Math.ceil((z1 - oz) / res)) : 0;
      for (let k = k0; k <= k1; k++) for (let j = j0; j <= j1; j++) for (let i = i0; i <= i1; i++) {
        const x = lo[0] + (i + 0.5) * res, yy = lo[1] + (j + 0.5) * res, z = oz + (k + 0.5) * res;
        if (inside(x, yy, z)) cls[(k * h + j) * w + i] = OCC;
      }
    };
    for (const [x, y, r] of m.circles || []) fill(x - r, y - r, 0, x + r, y + r, 0, (a, b) => (a - x) ** 2 + (b - y) ** 2 <= r * r);
    for (const [x, y, rw, rh] of m.rectangles || []) fill(x, y, 0, x + rw, y + rh, 0, (a, b) => a >= x && a <= x + rw && b >= y && b <= y + rh);
    for (const [x, y, z, r] of m.spheres || []) fill(x - r, y - r, z - r, x + r, y + r, z + r, (a, b, c) => (a - x) ** 2 + (b - y) ** 2 + (c - z) ** 2 <= r * r);
    for (const [x, y, z, bw, bh, bd] of m.boxes || []) fill(x, y, z, x + bw, y + bh, z + bd, (a, b, c) => a >= x && a <= x + bw && b >= y && b <= y + bh && c >= z && c <= z + bd);
    return mk({ dim, w, h, d, res, ox: lo[0], oy: lo[1], oz, cls, format: "obstacles", units });
  }
  throw new Error("cannot draw a map of format " + JSON.stringify(m.format));
}

function mk(map) {
  map.base = map.cls.slice();
  map.edited = false;
  map.version = 0; // bumped by each local edit (plan mode)
  map.wire = null; // its stored form, see mapWire
  map.image = document.createElement("canvas");
  map.image.width = map.w; map.image.height = map.h;
  return map;
}

// The map as a grid request (sent after local edits in plan mode).
function mapAsGrid(map) {
  const bytes = new Uint8Array(map.cls.length);
  for (let i = 0; i < bytes.length; i++) bytes[i] = clsToRos(map.cls[i]) & 0xff;
  const size = map.dim === 3 ? [map.w, map.h, map.d] : [map.w, map.h];
  const origin = map.dim === 3 ? [map.ox, map.oy, map.oz] : [map.ox, map.oy];
  return { format: "grid", size, resolution: map.res, origin, cells_base64: bytesB64(bytes) };
}

// ------------------------------------------------------------ rendering
const LUT = new Uint8Array(256 * 3);
(function () {
  for (let c = 0; c < 256; c++) {
    let rgb;
    if (c === FREE) rgb = [255, 255, 255];
    else if (c <= 252) { const t = (c - 1) / 251; rgb = [253 - 73 * t, 231 - 148 * t, 200 - 191 * t]; }
    else if (c === OCC) rgb = [17, 24, 39];
    else if (c === DRAWN) rgb = [124, 45, 18];
    else rgb = [184, 196, 217];
    LUT.set(rgb.map(Math.round), 3 * c);
  }
})();

function renderMapImage() {
  const m = S.map;
  if (!m) return;
  const g = m.image.getContext("2d");
  const img = g.createImageData(m.w, m.h);
  const px = img.data, off = S.z * m.w * m.h;
  for (let j = 0; j < m.h; j++) {
    const row = (m.h - 1 - j) * m.w;
    for (let i = 0; i < m.w; i++) {
      const c = m.cls[off + j * m.w + i], p = 4 * (row + i), l = 3 * c;
      const r = LUT[l], gg = LUT[l + 1], b = LUT[l + 2];
      px[p] = r; px[p + 1] = gg; px[p + 2] = b; px[p + 3] = 255;
    }
  }
  g.putImageData(img, 0, 0);
}

function resize() {
  const r = canvas.getBoundingClientRect(), dpr = window.devicePixelRatio || 1;
  canvas.width = Math.max(1, Math.round(r.width * dpr));
  canvas.height = Math.max(1, Math.round(r.height * dpr));
  ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
  requestDraw();
}

function cssSize() { const r = canvas.getBoundingClientRect(); return [r.width, r.height]; }
function w2s(x, y) { const [W, H] = cssSize(), v = S.view; return [W / 2 + (x - v.cx) * v.s, H / 2 - (y - v.cy) * v.s]; }
function s2w(px, py) { const [W, H] = cssSize(), v = S.view; return [v.cx + (px - W / 2) / v.s, v.cy - (py - H / 2) / v.s]; }

function fit() {
  const m = S.map;
  if (!m) return;
  const [W, H] = cssSize();
  // the mapped (known) area, with a margin, like plan --svg's crop
  let i0 = m.w, i1 = -1, j0 = m.h, j1 = -1;
  for (let j = 0; j < m.h; j++) for (let i = 0; i < m.w; i++) {
    if (m.base[j * m.w + i] === UNK && m.dim === 2) continue;
    if (i < i0) i0 = i; if (i > i1) i1 = i; if (j < j0) j0 = j; if (j > j1) j1 = j;
  }
  if (i1 < 0) { i0 = 0; i1 = m.w - 1; j0 = 0; j1 = m.h - 1; }
  const pad = Math.round(0.04 * Math.max(i1 - i0, j1 - j0));
  i0 = Math.max(0, i0 - pad); j0 = Math.max(0, j0 - pad); i1 = Math.min(m.w - 1, i1 + pad); j1 = Math.min(m.h - 1, j1 + pad);
  const ww = (i1 - i0 + 1) * m.res, hh = (j1 - j0 + 1) * m.res;
  S.view.s = Math.min((W - 70) / ww, (H - 50) / hh);
  S.view.cx = m.ox + i0 * m.res + ww / 2 - 25 / S.view.s; // leave room for the axes (left, bottom)
  S.view.cy = m.oy + j0 * m.res + hh / 2 - 15 / S.view.s;
  requestDraw();
}

let drawPending = false;
const TREE_QUICK = 15000;
function requestDraw() { if (!drawPending) { drawPending = true; requestAnimationFrame(draw); } }

function niceStep(raw) {
  const p = Math.pow(10, Math.floor(Math.log10(raw))), f = raw / p;
  return (f < 1.5 ? 1 : f < 3.5 ? 2 : f < 7.5 ? 5 : 10) * p;
}

function draw() {
  drawPending = false;
  const [W, H] = cssSize();
  ctx.clearRect(0, 0, W, H);
  const m = S.map;
  if (!m) { ctx.fillStyle = "#6b7280"; ctx.font = "14px system-ui"; ctx.fillText("Choose an example or load a file.", 20, 30); return; }
  ctx.imageSmoothingEnabled = false;
  const [x0, y0] = w2s(m.ox, m.oy + m.h * m.res);
  ctx.drawImage(m.image, x0, y0, m.w * m.res * S.view.s, m.h * m.res * S.view.s);
  ctx.strokeStyle = "#6b7280"; ctx.lineWidth = 1;
  ctx.strokeRect(x0, y0, m.w * m.res * S.view.s, m.h * m.res * S.view.s);

  if ($("showTree").checked && S.tree && S.tree.length) {
    // Large trees: a subsample while the view moves (and for the first frame), the whole tree once idle.
    const n = S.tree.length, busy = performance.now() - S.lastMove < 200 || S.treeFull === false;
    const every = busy && n > TREE_QUICK ? Math.ceil(n / TREE_QUICK) : 1;
    ctx.beginPath();
    for (let e = 0; e < n; e += every) { const [a, b] = S.tree[e], p = w2s(a[0], a[1]), q = w2s(b[0], b[1]); ctx.moveTo(p[0], p[1]); ctx.lineTo(q[0], q[1]); }
    ctx.strokeStyle = n > 4000 ? "#a9cbf7" : "#60a5fa"; ctx.lineWidth = 1; ctx.stroke(); // opaque: denser trees in a lighter blue
    if (every > 1) { clearTimeout(S.treeTimer); S.treeTimer = setTimeout(() => { S.treeFull = true; requestDraw(); }, S.treeFull === false ? 0 : 220); }
  }
  if (S.path && S.path.length) {
    ctx.beginPath();
    S.path.forEach((p, i) => { const q = w2s(p[0], p[1]); i ? ctx.lineTo(q[0], q[1]) : ctx.moveTo(q[0], q[1]); });
    ctx.strokeStyle = "#dc2626"; ctx.lineWidth = 2.5; ctx.lineJoin = "round"; ctx.stroke();
  }
  if (S.scenario || S.lastScenario) drawScenario(S.scenario || S.lastScenario);
  if (S.box && S.box.rect) {
    const [bx, by, bw, bh] = S.box.rect, p = w2s(bx, by + bh);
    ctx.strokeStyle = "#f59e0b"; ctx.lineWidth = 2; ctx.strokeRect(p[0], p[1], bw * S.view.s, bh * S.view.s);
  }
  const dot = (p, color, r) => {
    if (!p) return;
    const q = w2s(p[0], p[1]);
    let a = 1;
    if (m.dim === 3 && p.length > 2) a = Math.abs(p[2] - (m.oz + (S.z + 0.5) * m.res)) <= m.res ? 1 : 0.45;
    ctx.globalAlpha = a; ctx.beginPath(); ctx.arc(q[0], q[1], r, 0, 2 * Math.PI);
    ctx.fillStyle = color; ctx.fill(); ctx.strokeStyle = "#111"; ctx.lineWidth = 1; ctx.stroke(); ctx.globalAlpha = 1;
  };
  if (S.session) { dot(S.session.goal || S.goal, "#f97316", 6); dot(S.session.robot, "#7c3aed", 7); }
  else { dot(S.start, "#16a34a", 6); dot(S.goal, "#f97316", 6); }
  drawAxes(W, H, m);
}

function drawAxes(W, H, m) {
  const s = S.view.s, step = niceStep(80 / s), dec = Math.max(0, -Math.floor(Math.log10(step) + 1e-9));
  ctx.fillStyle = "rgba(255,255,255,0.88)";
  ctx.fillRect(0, H - 22, W, 22); ctx.fillRect(0, 0, 46, H - 22);
  ctx.fillStyle = "#374151"; ctx.strokeStyle = "#374151"; ctx.font = "11px system-ui"; ctx.lineWidth = 1;
  const [wx0, wy1] = s2w(46, 0), [wx1, wy0] = s2w(W, H - 22);
  ctx.textAlign = "center"; ctx.textBaseline = "top";
  for (let x = Math.ceil(wx0 / step) * step; x <= wx1; x += step) {
    const px = w2s(x, 0)[0];
    ctx.beginPath(); ctx.moveTo(px, H - 22); ctx.lineTo(px, H - 17); ctx.stroke();
    ctx.fillText(x.toFixed(dec), px, H - 15);
  }
  ctx.textAlign = "right"; ctx.textBaseline = "middle";
  for (let y = Math.ceil(wy0 / step) * step; y <= wy1; y += step) {
    const py = w2s(0, y)[1];
    ctx.beginPath(); ctx.moveTo(46, py); ctx.lineTo(41, py); ctx.stroke();
    ctx.fillText(y.toFixed(dec), 39, py);
  }
  ctx.textAlign = "left"; ctx.textBaseline = "top";
  ctx.fillText("x, y" + (m.units ? " [m]" : ""), 3, H - 15);
  // scale bar
  const len = niceStep(110 / s), px = len * s, bx = W - px - 20, by = H - 34;
  ctx.fillStyle = "rgba(255,255,255,0.85)"; ctx.fillRect(bx - 6, by - 16, px + 12, 24);
  ctx.fillStyle = "#111"; ctx.fillRect(bx, by, px, 4);
  ctx.textAlign = "center"; ctx.textBaseline = "bottom";
  ctx.fillText(len.toFixed(Math.max(0, -Math.floor(Math.log10(len) + 1e-9))) + (m.units || " units"), bx + px / 2, by - 1);
  if (S.hover) {
    ctx.textAlign = "left"; ctx.textBaseline = "top"; ctx.fillStyle = "rgba(255,255,255,0.85)"; ctx.fillRect(50, 4, 200, 16);
    ctx.fillStyle = "#111";
    const z = m.dim === 3 ? ", z " + (m.oz + (S.z + 0.5) * m.res).toFixed(3) : "";
    ctx.fillText("x " + S.hover[0].toFixed(3) + ", y " + S.hover[1].toFixed(3) + z, 54, 6);
  }
}

// ---------------------------------------------------------- statistics
function showStats(resp, extra) {
  const st = resp.stats || {};
  const rows = [
    ["status", resp.status], ["planner", resp.planner], ["model", resp.model && resp.model.name], ["seed", resp.seed],
    ["stop_reason", st.stop_reason], ["time to first solution (ms)", st.time_to_first_solution_ms],
    ["iterations to first solution", st.iterations_to_first_solution], ["nodes at first solution", st.nodes_at_first_solution],
    ["iterations", st.iterations], ["nodes", st.nodes], ["initial cost", st.initial_cost], ["final cost", st.final_cost],
    ["cost", resp.cost], ["length", resp.length], ["max cell cost", resp.max_cell_cost], ["planning time (ms)", st.planning_time_ms],
  ];
  for (const k of ["inference_calls", "inference_time_ms", "encoder_time_ms", "engaged_at_iteration", "learned_samples", "uniform_samples", "reused_nodes", "smoothed_cost"])
    if (st[k] != null) rows.push([k.replace(/_/g, " "), st[k]]);
  rows.push(["path points", (resp.path || []).length]);
  if (resp.tree) rows.push(["tree edges", resp.tree.length]);
  for (const [k, v] of extra || []) rows.push([k, v]);
  const t = $("stats");
  t.innerHTML = "";
  for (const [k, v] of rows) {
    if (v === undefined) continue;
    const tr = t.insertRow();
    tr.insertCell().textContent = k;
    tr.insertCell().textContent = fmt(v);
  }
  chart(st.cost_history || [], st.planning_time_ms);
}

function chart(hist, tmax) {
  const svg = $("chart"), W = 300, H = 170, L = 46, R = 8, T = 10, B = 28;
  if (!hist.length) { svg.innerHTML = `<text x="150" y="85" text-anchor="middle" font-size="12" fill="#6b7280">no cost history</text>`; return; }
  const t1 = Math.max(tmax || 0, hist[hist.length - 1][0]) || 1;
  let c0 = Math.min(...hist.map((h) => h[1])), c1 = Math.max(...hist.map((h) => h[1]));
  if (c1 - c0 < 1e-9) { c0 -= 0.5; c1 += 0.5; }
  const X = (t) => L + (t / t1) * (W - L - R), Y = (c) => T + (1 - (c - c0) / (c1 - c0)) * (H - T - B);
  let d = "";
  hist.forEach(([t, c], i) => { d += (i ? `H${X(t).toFixed(1)}V${Y(c).toFixed(1)}` : `M${X(t).toFixed(1)},${Y(c).toFixed(1)}`); });
  d += `H${X(t1).toFixed(1)}`;
  const e = (n) => Number(n.toPrecision(4));
  svg.innerHTML =
    `<line x1="${L}" y1="${H - B}" x2="${W - R}" y2="${H - B}" stroke="#9ca3af"/><line x1="${L}" y1="${T}" x2="${L}" y2="${H - B}" stroke="#9ca3af"/>` +
    `<path d="${d}" fill="none" stroke="#dc2626" stroke-width="1.8"/>` +
    `<text x="${L - 3}" y="${T + 8}" text-anchor="end" font-size="10">${e(c1)}</text><text x="${L - 3}" y="${H - B}" text-anchor="end" font-size="10">${e(c0)}</text>` +
    `<text x="${L}" y="${H - B + 12}" font-size="10">0</text><text x="${W - R}" y="${H - B + 12}" text-anchor="end" font-size="10">${e(t1)} ms</text>` +
    `<text x="${(L + W) / 2}" y="${H - 4}" text-anchor="middle" font-size="10" fill="#4b5563">planning time (ms) → cost (${hist.length} improvements)</text>`;
}

// ------------------------------------------------------------ loading
async function loadExamples() {
  try {
    const r = await api("GET", "/viewer/examples");
    S.examples = r.examples || [];
    const sel = $("example");
    for (const e of r.examples || []) {
      const o = document.createElement("option");
      o.value = e.name; o.textContent = `${e.name} (${e.dimension}D)`; o.title = e.summary || "";
      sel.append(o);
    }
  } catch (e) { showError(e.problem || { code: "FETCH", detail: String(e) }); }
}

async function loadPlanners() {
  try {
    const r = await api("GET", "/v1/planners");
    S.planners = r.planners || [];
    const sel = $("planner");
    sel.innerHTML = "";
    for (const p of S.planners) {
      const o = document.createElement("option");
      o.value = p.name; o.textContent = p.name + (p.default_for && p.default_for.length ? " (default)" : "");
      sel.append(o);
    }
    sel.value = defaultPlanner(2);
    plannerChanged();
  } catch (e) { showError(e.problem || { code: "FETCH", detail: String(e) }); }
}

// The service's default planner for maps of `dim` dimensions (the learned
// one when its model is loaded), as GET /v1/planners says.
function defaultPlanner(dim) {
  const p = (S.planners || []).find((q) => (q.default_for || []).includes(dim));
  return p ? p.name : "rrt_star";
}

function plannerChanged() { $("p_uniform_ratio").disabled = $("planner").value !== "rrt_star_former"; }

const PARAMS = ["max_time_ms", "step_size", "robot_radius", "uniform_ratio", "cost_weight", "inflation_radius", "max_iterations", "seed"];

async function loadRequest(req, label) {
  const t0 = performance.now();
  showError(null);
  let mapJson = req.map;
  if (mapJson && mapJson.id && !mapJson.format) {
    const stored = await api("GET", "/v1/maps/" + encodeURIComponent(mapJson.id) + "?include=map");
    mapJson = stored.map;
  }
  const map = await decodeMap(mapJson, req.params);
  S.lastScenario = null;
  S.request = req;
  S.map = map;
  S.z = 0;
  S.start = point(req.start);
  S.goal = point(req.goal);
  if (S.start && map.dim === 2) S.start = S.start.slice(0, 2);
  if (S.goal && map.dim === 2) S.goal = S.goal.slice(0, 2);
  if (map.dim === 3 && S.start) S.z = Math.max(0, Math.min(map.d - 1, Math.floor((S.start[2] - map.oz) / map.res)));
  S.path = []; S.tree = []; S.next = "start";
  const p = req.params || {};
  for (const k of PARAMS) $("p_" + k).value = p[k] ?? "";
  $("p_allow_unknown").checked = !!p.allow_unknown;
  let pl = req.planner ?? req.planner_id ?? "";
  if (pl === "" || pl === "GridBased") pl = defaultPlanner(map.dim);
  if ([...$("planner").options].some((o) => o.value === pl)) $("planner").value = pl;
  plannerChanged();
  $("zRow").hidden = map.dim !== 3;
  $("z").max = String(map.d - 1); $("z").value = String(S.z);
  $("brush").value = String(Math.max(1, Math.round(Math.min(map.w, map.h) / 150)));
  renderMapImage();
  fit();
  updateZ();
  S.timings.load_ms = performance.now() - t0;
  $("mapInfo").textContent = `${label}: ${map.format}, ${map.w} × ${map.h}${map.dim === 3 ? " × " + map.d : ""} cells at ${map.res}${map.units}, origin (${map.ox}, ${map.oy}${map.dim === 3 ? ", " + map.oz : ""}); decoded in ${S.timings.load_ms.toFixed(0)} ms`;
  showPoints();
  S.loads = (S.loads || 0) + 1;
  status("map loaded; click a start and a goal, then Plan");
  log("loaded " + label);
}

async function chooseExample(name) {
  if (!name) return;
  try {
    status("loading " + name + " …");
    const req = await api("GET", "/viewer/examples/" + encodeURIComponent(name));
    await loadRequest(req, name);
  } catch (e) { showError(e.problem || { code: "LOAD_FAILED", detail: String(e.message || e) }); }
}

async function loadFiles(files) {
  try {
    const list = [...files];
    const json = list.find((f) => /\.json$/i.test(f.name));
    if (json) {
      const d = JSON.parse(await json.text());
      const req = d.map ? d : { map: d, start: null, goal: null, params: {} };
      await loadRequest(req, json.name);
      return;
    }
    const img = list.find((f) => /\.(pgm|png)$/i.test(f.name));
    const yml = list.find((f) => /\.ya?ml$/i.test(f.name));
    if (!img) throw new Error("choose a .json, or a .pgm/.png image (with its .yaml)");
    const bytes = new Uint8Array(await img.arrayBuffer());
    const map = { format: "image", image_base64: bytesB64(bytes) };
    if (yml) map.yaml = await yml.text();
    else { map.resolution = 0.05; map.origin = [0, 0, 0]; }
    await loadRequest({ map, start: null, goal: null, params: {} }, img.name + (yml ? " + " + yml.name : " (no YAML: 0.05 m, origin 0)"));
  } catch (e) { showError(e.problem || { code: "LOAD_FAILED", detail: String(e.message || e) }); }
}

function showPoints() {
  const f = (p) => (p ? "(" + p.map((v) => v.toFixed(3)).join(", ") + ")" : "–");
  $("points").textContent = `start ${f(S.start)}, goal ${f(S.goal)}; next click: ${S.session ? "goal (sent as an update)" : S.next}`;
}

function updateZ() {
  const m = S.map;
  if (!m || m.dim !== 3) return;
  $("zVal").textContent = `k = ${S.z}, z = ${(m.oz + (S.z + 0.5) * m.res).toFixed(3)}`;
}

// ----------------------------------------------------------- stored maps
// The page stores the map once (PUT /v1/maps/{id}, the id derived from the
// map's JSON) and plans by {"id", "digest"}: a 2 MB map travels once, not
// with every plan. It uploads again when the map changes (a drawn edit, another
// file), and when the service answers MAP_NOT_FOUND (evicted, restarted) or
// MAP_CHANGED (replaced), then retries once; a refused PUT (e.g. 413) falls back
// to sending the map inline.

const hex = (bytes) => Array.from(bytes, (b) => b.toString(16).padStart(2, "0")).join("");

// The map id of a map's JSON text: SHA-256 where the page is a secure context
// (localhost is one), else a 64-bit FNV-1a. The digest sent with each plan
// makes even a weak id safe: a map stored over ours answers MAP_CHANGED.
async function mapId(text) {
  if (globalThis.crypto && crypto.subtle) {
    const d = await crypto.subtle.digest("SHA-256", new TextEncoder().encode(text));
    return { id: "viewer-" + hex(new Uint8Array(d).subarray(0, 16)), strong: true };
  }
  let a = 0x811c9dc5, b = 0x050c5d1f;
  for (let i = 0; i < text.length; i++) {
    const c = text.charCodeAt(i);
    a = Math.imul(a ^ c, 0x01000193); b = Math.imul(b ^ c, 0x01000193) ^ (a >>> 15);
  }
  return { id: "viewer-" + (a >>> 0).toString(16).padStart(8, "0") + (b >>> 0).toString(16).padStart(8, "0"), strong: false };
}

// The wire form of the current map (recomputed only when the map changed).
async function mapWire() {
  const m = S.map;
  if (m.wire && m.wire.version === m.version) return m.wire;
  const json = m.edited ? mapAsGrid(m) : S.request.map;
  const text = JSON.stringify(json);
  m.wire = Object.assign({ version: m.version, json, text, digest: null, inline: false, refusal: null }, await mapId(text));
  return m.wire;
}

// Stores the map unless it is there; returns the bytes uploaded. With a
// SHA-256 id, a map stored under it earlier (another visit, another tab) is
// taken as is.
async function storeMap(w, force) {
  if (w.strong && !force) {
    try {
      const info = await api("GET", "/v1/maps/" + encodeURIComponent(w.id));
      w.digest = info.digest;
      return 0;
    } catch (e) { if (!e.problem || e.problem.status !== 404) throw e; }
  }
  const info = await api("PUT", "/v1/maps/" + encodeURIComponent(w.id), w.text);
  w.digest = info.digest;
  log(`stored the map as ${w.id} (${(w.text.length / 1024).toFixed(0)} KB)`);
  return w.text.length;
}

// What goes in the request's "map", and how it went (for the statistics).
async function mapForRequest(force) {
  const src = S.request.map;
  if (!S.map.edited && src && src.id && !src.format) return { map: src, how: { mode: "stored", id: src.id, from: "the request", bytes: 0 } };
  const w = await mapWire();
  const inline = () => ({ map: w.json, how: { mode: "inline", refusal: w.refusal, bytes: w.text.length } });
  if (w.inline) return inline();
  let uploaded = 0;
  if (!w.digest || force) {
    try { uploaded = await storeMap(w, force); } catch (e) {
      const p = e.problem;
      if (p && p.status === 401) throw e; // the key is wrong: an inline plan would fail the same way
      w.inline = true;
      w.refusal = p ? `${p.code} (${p.status})` : String(e.message || e);
      log("PUT /v1/maps refused: " + w.refusal + "; sending the map inline");
      return inline();
    }
  }
  return { map: { id: w.id, digest: w.digest }, how: { mode: "stored", id: w.id, uploaded: uploaded > 0, bytes: uploaded } };
}

// POSTs req (to /v1/plan or /v1/sessions) with the map by id where it can.
async function sendWithMap(req, path) {
  let sent = await mapForRequest(false);
  const post = async () => {
    req.map = sent.map;
    const body = JSON.stringify(req);
    return { resp: await api("POST", path, body), body, how: sent.how };
  };
  try { return await post(); } catch (e) {
    const code = e.problem && e.problem.code;
    const retry = (code === "MAP_NOT_FOUND" || code === "MAP_CHANGED") && sent.how.mode === "stored" && !sent.how.from;
    if (!retry) throw e;
    log(code + ": uploading the map again and retrying");
    sent = await mapForRequest(true);
    sent.how.retried = code;
    return await post();
  }
}

function describeMap(how) {
  if (how.mode === "inline") return `inline, ${(how.bytes / 1024).toFixed(0)} KB` + (how.refusal ? ` (PUT refused: ${how.refusal})` : "");
  if (how.from) return `stored id ${how.id} (from ${how.from})`;
  return `stored id ${how.id}, ` + (how.uploaded ? `uploaded now (${(how.bytes / 1024).toFixed(0)} KB)` : "already stored (0 KB)") +
    (how.retried ? `, after ${how.retried}` : "");
}

function mapRows(how) {
  S.mapTransfer = how;
  return [["map sent", describeMap(how)], ["map bytes sent (KB)", how.bytes / 1024]];
}

// -------------------------------------------------------------- planning
// The request from the page's fields; its map is set by sendWithMap.
function buildRequest() {
  const req = Object.assign({}, S.request);
  delete req.map;
  delete req.planner_id;
  req.planner = $("planner").value || defaultPlanner(S.map ? S.map.dim : 2);
  req.start = S.start.slice();
  req.goal = S.goal.slice();
  const p = Object.assign({}, req.params || {});
  for (const k of PARAMS) {
    const v = $("p_" + k).value.trim();
    if (v === "") delete p[k]; else p[k] = Number(v);
  }
  if (req.planner !== "rrt_star_former") {
    for (const k of ["uniform_ratio", "engage_after", "inference_lag", "guided_draws", "engage_on_stall"]) delete p[k];
  }
  if ($("p_allow_unknown").checked) p.allow_unknown = true; else delete p.allow_unknown;
  req.params = p;
  return req;
}

async function plan() {
  if (!S.map) return status("load a map first");
  if (!S.start || !S.goal) return status("click a start and a goal first");
  showError(null);
  const req = buildRequest();
  if ($("showTree").checked) req.include_tree = true;
  const t0 = performance.now();
  status("planning …");
  $("planBtn").disabled = true;
  try {
    const { resp, body, how } = await sendWithMap(req, "/v1/plan");
    const t1 = performance.now();
    S.lastResponse = resp;
    S.path = resp.path || [];
    S.tree = resp.tree || [];
    S.planCount++;
    S.treeFull = S.tree.length <= TREE_QUICK; // first frame: path and a subsample of a large tree
    draw();
    const t2 = performance.now();
    S.timings.request_ms = t1 - t0; S.timings.draw_ms = t2 - t1; S.timings.body_bytes = body.length;
    S.timings.map_bytes = how.bytes;
    showStats(resp, [["round trip (ms)", t1 - t0], ["request body (KB)", body.length / 1024]].concat(mapRows(how)));
    status(`${resp.status}${resp.status !== "solved" ? " (nav2 error code " + resp.nav2_error_code + ")" : ""}: ${S.path.length} path points, round trip ${(t1 - t0).toFixed(0)} ms`);
    log(`plan ${resp.status} cost ${fmt(resp.cost)} in ${(t1 - t0).toFixed(0)} ms`);
  } catch (e) {
    showError(e.problem || { code: "FETCH", detail: String(e.message || e) });
    status("the service refused the request");
    log("error " + (e.problem ? e.problem.code : e));
  } finally { $("planBtn").disabled = false; }
}

// ------------------------------------------------------------- sessions
function wsUrl(id) {
  // A browser WebSocket cannot send Authorization: the stream route takes the key as access_token.
  const auth = apiKey ? "?access_token=" + encodeURIComponent(apiKey) : "";
  return (location.protocol === "https:" ? "wss://" : "ws://") + location.host + "/v1/sessions/" + encodeURIComponent(id) + "/stream" + auth;
}

async function createSession() {
  if (!S.map || !S.start || !S.goal) return status("load a map and set a start and a goal first");
  showError(null);
  const req = buildRequest();
  delete req.output;
  const rt = $("replanMs").value.trim();
  if (rt) req.params.replan_time_ms = Number(rt);
  try {
    status("creating a session …");
    const { resp: r, how } = await sendWithMap(req, "/v1/sessions");
    log("session map: " + describeMap(how));
    $("sessionId").value = r.id;
    follow(r.id, { robot: req.start, goal: req.goal, plan: r.plan, map_version: r.map_version }, S.map.format === "obstacles");
    return true;
  } catch (e) { showError(e.problem || { code: "FETCH", detail: String(e.message || e) }); status("session not created"); return false; }
}

async function openSession() {
  const id = $("sessionId").value.trim();
  if (!id) return;
  showError(null);
  try {
    // ?include=map: the session's current map (after every client's
    // updates), drawn instead of whatever this page had loaded.
    const info = await api("GET", "/v1/sessions/" + encodeURIComponent(id) + "?include=map");
    if (info.map) await showSessionMap(info, id);
    follow(id, info);
  } catch (e) { showError(e.problem || { code: "FETCH", detail: String(e.message || e) }); }
}

// The map a session returned (a grid: 100 blocked, inflated by the session's
// robot_radius; 1–98 costs) as the page's map; values read with threshold 99
// so that costs stay costs.
async function showSessionMap(info, id) {
  const params = { occupied_threshold: 99 };
  const map = await decodeMap(info.map, params);
  S.lastScenario = null;
  S.request = { map: info.map, start: point(info.robot), goal: point(info.goal), params };
  S.map = map;
  S.start = point(info.robot); S.goal = point(info.goal);
  S.z = map.dim === 3 && S.start ? Math.max(0, Math.min(map.d - 1, Math.floor((S.start[2] - map.oz) / map.res))) : 0;
  $("zRow").hidden = map.dim !== 3;
  $("z").max = String(map.d - 1); $("z").value = String(S.z);
  renderMapImage();
  fit();
  updateZ();
  $("example").value = "";
  $("mapInfo").textContent = `session ${id.slice(0, 8)}…: its map at version ${info.map_version}, ${map.w} × ${map.h}${map.dim === 3 ? " × " + map.d : ""} cells at ${map.res}, obstacles as the planner sees them (inflated by the session's robot_radius)`;
  log(`drew session ${id}'s map (version ${info.map_version})`);
}

// Draws the session's current map again (see onStream): one fetch at a time,
// a change seen meanwhile fetches once more; the view is kept.
async function refreshSessionMap(ses) {
  if (ses.refreshing) { ses.refreshAgain = true; return; }
  ses.refreshing = true;
  try {
    do {
      ses.refreshAgain = false;
      const info = await api("GET", "/v1/sessions/" + encodeURIComponent(ses.id) + "?include=map");
      if (S.session !== ses || !info.map) return;
      S.map = await decodeMap(info.map, { occupied_threshold: 99 });
      ses.knownVersion = Math.max(ses.knownVersion, info.map_version);
      renderMapImage();
      requestDraw();
      log(`map v${info.map_version} drawn again (changed by another client)`);
    } while (ses.refreshAgain);
  } catch (e) {
    log("map refresh failed: " + String((e.problem && e.problem.code) || e.message || e));
  } finally {
    ses.refreshing = false;
  }
}

function closeWs() {
  stopBox();
  stopScenario();
  if (S.session && S.session.ws) { S.session.closing = true; S.session.ws.close(); }
  S.session = null;
}

// geom: the session takes obstacles updates (an obstacles map); a session
// opened by id is found out when the service refuses a patch.
function follow(id, info, geom) {
  closeWs();
  const ses = { id, seq: 0, robot: point(info.robot), goal: point(info.goal), mapVersion: info.map_version, knownVersion: info.map_version ?? 0, pushed: 0, latencies: [], lastSent: null, ws: null, plans: [], geom: !!geom, waiter: null };
  S.session = ses;
  if (info.plan) { S.path = info.plan.path || []; S.tree = []; showStats(info.plan); }
  const ws = new WebSocket(wsUrl(id));
  ses.ws = ws;
  ws.onopen = () => { log("stream open " + id); status("following session " + id); };
  ws.onmessage = (ev) => onStream(ses, JSON.parse(ev.data));
  ws.onclose = (ev) => {
    log(`stream closed (${ev.code}${ev.reason ? " " + ev.reason : ""})`);
    if (S.session === ses && !ses.closing) { status(`stream closed with code ${ev.code}` + (apiKey ? " (is the API key right?)" : "")); }
  };
  ws.onerror = () => log("stream error");
  showPoints();
  sessionStats();
  requestDraw();
}

function onStream(ses, msg) {
  if (S.session !== ses) return;
  const now = performance.now();
  if (msg.type === "plan") {
    ses.pushed++;
    ses.mapVersion = msg.map_version;
    // A plan on a map version this page did not cause (its own updates are
    // acked first): another client changed the map. The stream carries
    // plans, not patches, so the page fetches the session's map again.
    if (msg.map_version > ses.knownVersion && !S.scenario) refreshSessionMap(ses);
    const p = msg.plan || {};
    let lat = null;
    if (msg.reason && msg.reason !== "improved" && ses.lastSent && !ses.lastSent.done) {
      lat = now - ses.lastSent.t0; ses.lastSent.done = true; ses.latencies.push(lat);
    }
    S.path = p.path || [];
    S.tree = p.tree || [];
    if (S.path.length && !S.scenario) ses.robot = S.path[0].slice();
    S.lastResponse = p;
    if (S.scenario) scenarioPlan(S.scenario, msg, now);
    ses.plans.push({ reason: msg.reason, map_version: msg.map_version, path: S.path, latency_ms: lat });
    if (ses.plans.length > 50) ses.plans.shift();
    showStats(p, [["reason", msg.reason ?? "(stream opened)"], ["map version", msg.map_version]].concat(lat != null ? [["re-plan latency (ms)", lat]] : []));
    log(`plan v${msg.map_version} ${msg.reason ?? "initial"} ${p.status}${lat != null ? " " + lat.toFixed(1) + " ms" : ""}`);
    status(`session plan: ${msg.reason ?? "initial"}, ${p.status}, map version ${msg.map_version}`);
    sessionStats();
    requestDraw();
  } else if (msg.type === "ack") {
    if (!msg.replanned && ses.lastSent && ses.lastSent.seq === msg.seq) ses.lastSent.done = true;
    ses.mapVersion = msg.map_version;
    ses.knownVersion = Math.max(ses.knownVersion, msg.map_version);
    if (!S.scenario) log(`ack ${msg.seq} v${msg.map_version}${msg.replanned ? " re-planning" : " (plan kept)"}`);
    if (ses.waiter && ses.waiter.seq === msg.seq) { ses.waiter.ack = msg; ses.waiter.check(); }
  } else if (msg.type === "error") {
    if (ses.lastSent && ses.lastSent.seq === msg.seq) ses.lastSent.done = true;
    log(`error ${msg.seq} ${msg.code}`);
    if (ses.waiter && ses.waiter.seq === msg.seq) { ses.waiter.fail(msg); return; } // the scenario decides
    if (msg.code === "INVALID_UPDATE" && /geometric/.test(msg.detail || "") && !ses.geom) {
      // opened by id on an obstacles map: draw with shapes from now on
      ses.geom = true;
      status("this session's map is geometric: drawing now sends obstacles updates; draw again");
      return;
    }
    showError({ code: msg.code, detail: msg.detail, title: "stream update refused (seq " + msg.seq + ")" });
  }
}

function sessionStats() {
  const ses = S.session, el = $("sessionStats");
  if (!ses) { el.innerHTML = ""; $("sessionInfo").textContent = "no session"; return; }
  const l = ses.latencies.slice().sort((a, b) => a - b);
  const med = l.length ? l[Math.floor((l.length - 1) / 2)] : null;
  const last = ses.latencies.length ? ses.latencies[ses.latencies.length - 1] : null;
  el.innerHTML = `<h2>Session</h2>re-plan latency (update sent → plan drawn): last <b>${fmt(last, 1)}</b> ms, median <b>${fmt(med, 1)}</b> ms, max <b>${fmt(l[l.length - 1], 1)}</b> ms over ${l.length}; plans pushed ${ses.pushed}; map version ${ses.mapVersion}`;
  const sc = S.scenario || S.lastScenario;
  if (sc) {
    const reasons = Object.entries(sc.reasons).map(([k, v]) => `${k} ${v}`).join(", ") || "none yet";
    const p = document.createElement("p");
    p.id = "scenarioStats";
    p.textContent = `TurtleBot: tick ${sc.tick} (${(sc.tick * sc.spec.dt).toFixed(1)} s simulated), travelled ${sc.travelled.toFixed(2)} m, ` +
      `${(Math.hypot(sc.goal[0] - sc.robot[0], sc.goal[1] - sc.robot[1])).toFixed(2)} m to the goal; re-plans by reason: ${reasons}; stale plans ${sc.stale}` + (sc.done ? `; ${sc.done}` : "");
    el.append(p);
  }
  $("sessionInfo").textContent = "session " + ses.id;
}

// Sends updates (256 a message at most); returns the last message's seq.
function send(ses, updates) {
  if (!ses || !ses.ws || ses.ws.readyState !== 1 || !updates.length) return null;
  let seq = null;
  for (let i = 0; i < updates.length; i += 256) {
    seq = ++ses.seq;
    ses.lastSent = { seq, t0: performance.now(), done: false };
    ses.ws.send(JSON.stringify({ seq, updates: updates.slice(i, i + 256) }));
  }
  return seq;
}

// Cells (index → ROS value) as map_patch rectangles: row runs of one value,
// merged across consecutive rows.
function patches(cells) {
  const m = S.map, runs = new Map();
  const keys = [...cells.keys()].sort((a, b) => a - b);
  let cur = null;
  const flush = () => { if (cur) { const k = `${cur.k},${cur.i0},${cur.i1},${cur.v}`; (runs.get(k) || runs.set(k, []).get(k)).push(cur.j); cur = null; } };
  for (const idx of keys) {
    const i = idx % m.w, j = Math.floor(idx / m.w) % m.h, k = Math.floor(idx / (m.w * m.h)), v = cells.get(idx);
    if (cur && cur.j === j && cur.k === k && cur.v === v && cur.i1 === i - 1) cur.i1 = i;
    else { flush(); cur = { i0: i, i1: i, j, k, v }; }
  }
  flush();
  const out = [];
  for (const [key, js] of runs) {
    const [k, i0, i1, v] = key.split(",").map(Number);
    js.sort((a, b) => a - b);
    let a = js[0];
    for (let n = 1; n <= js.length; n++) {
      if (n < js.length && js[n] === js[n - 1] + 1) continue;
      const b = js[n - 1], width = i1 - i0 + 1, height = b - a + 1;
      const u = { type: "map_patch", x: i0, y: a, width, height, data: new Array(width * height).fill(v) };
      if (m.dim === 3) { u.z = k; u.depth = 1; }
      out.push(u);
      a = js[n];
    }
  }
  return out;
}

// Geometric sessions take obstacle shapes instead of patches.
let shapeN = 0;
function shapesFor(cells) {
  const m = S.map, out = [];
  for (const u of patches(cells)) {
    if (u.data[0] !== 100) continue;
    const x = m.ox + u.x * m.res, y = m.oy + u.y * m.res;
    const id = "viewer-" + ++shapeN;
    if (m.dim === 3) out.push({ id, box: [x, y, m.oz + u.z * m.res, u.width * m.res, u.height * m.res, m.res] });
    else out.push({ id, rectangle: [x, y, u.width * m.res, u.height * m.res] });
  }
  return out.length ? [{ type: "obstacles", remove: [], add: out }] : [];
}

function sendCells(cells) {
  if (!cells.size) return;
  const ses = S.session;
  if (ses && ses.geom) send(ses, shapesFor(cells));
  else send(ses, patches(cells));
}

// The moving box: a square of cells that crosses the current path, one
// cell per step, each step one atomic batch (clear the old cells, block the new).
function startBox() {
  if (!S.session || !S.map) return status("open a session first");
  if (S.box) return stopBox();
  if (S.scenario) return status("the TurtleBot scenario moves its own box");
  const m = S.map, path = S.path;
  if (!path.length) return status("no path to cross");
  let mid = path[Math.floor(path.length / 2)];
  if (path.length >= 2) {
    const a = path[Math.floor((path.length - 1) / 2)], b = path[Math.floor((path.length - 1) / 2) + 1];
    mid = [(a[0] + b[0]) / 2, (a[1] + b[1]) / 2];
    var dir = [b[0] - a[0], b[1] - a[1]];
  } else var dir = [1, 0];
  const dl = Math.hypot(dir[0], dir[1]) || 1, nrm = [-dir[1] / dl, dir[0] / dl];
  const B = Math.max(2, Math.min(20, Math.round(Math.min(m.w, m.h) / 10)));
  const span = 3 * B * m.res, steps = 6 * B;
  const k = S.z;
  const box = { cells: new Set(), step: 0, rect: null, timer: null, geom: S.session.geom };
  S.box = box;
  $("movingBox").classList.add("active");
  const tick = () => {
    if (S.box !== box || !S.session) return;
    if (box.step > steps) return stopBox();
    const t = -span + (2 * span * box.step) / steps;
    const cx = mid[0] + nrm[0] * t, cy = mid[1] + nrm[1] * t;
    const half = (B * m.res) / 2;
    const i0 = Math.floor((cx - half - m.ox) / m.res), j0 = Math.floor((cy - half - m.oy) / m.res);
    box.rect = box.geom ? [cx - half, cy - half, B * m.res, B * m.res] : [m.ox + i0 * m.res, m.oy + j0 * m.res, B * m.res, B * m.res];
    if (box.geom) {
      const u = { type: "obstacles", remove: box.step ? ["viewer-box"] : [], add: [m.dim === 3 ? { id: "viewer-box", box: [cx - half, cy - half, m.oz + k * m.res, B * m.res, B * m.res, m.res] } : { id: "viewer-box", rectangle: box.rect }] };
      send(S.session, [u]);
    } else {
      const now = new Set();
      for (let j = j0; j < j0 + B; j++) for (let i = i0; i < i0 + B; i++) {
        if (i < 0 || j < 0 || i >= m.w || j >= m.h) continue;
        const idx = (k * m.h + j) * m.w + i;
        if (m.base[idx] < OCC && (m.cls[idx] !== DRAWN || box.cells.has(idx))) now.add(idx); // not over drawn strokes
      }
      const cells = new Map();
      for (const idx of box.cells) if (!now.has(idx)) { cells.set(idx, clsToRos(m.base[idx])); m.cls[idx] = m.base[idx]; }
      for (const idx of now) if (!box.cells.has(idx)) { cells.set(idx, 100); m.cls[idx] = DRAWN; }
      box.cells = now;
      sendCells(cells);
      renderMapImage();
    }
    box.step++;
    requestDraw();
    box.timer = setTimeout(tick, 200);
  };
  tick();
}

function stopBox() {
  if (!S.box) return;
  clearTimeout(S.box.timer);
  S.box = null;
  $("movingBox").classList.remove("active");
  requestDraw();
}

// ---------------------------------------------------- TurtleBot scenario
// `rrtformer sim --scenario turtlebot` from the page: the world the sim
// builds (the `turtlebot` example: map with the box at tick 0, start, goal,
// the sim's planner and budgets; its list entry has the box's motion, the
// robot's speed and the tick), a session on it, and the sim's tick
// (src/sim/mod.rs): (1) move the box (it bounces off walls and the map's
// border and waits for the robot, src/sim/world.rs); (2) send its changed
// cells and the robot's position in one message; (3) wait for the ack and,
// when it says replanned, for the plan it promises; (4) move the robot
// speed·dt along the newest plan that starts where it was last reported.
// One tick per dt of real time (× the speed-up), until the goal.
const SAME_POINT = 1e-6; // as src/sim/episode.rs
const MAX_WAIT_TICKS = 10; // as src/sim/world.rs: then the box turns round

function shapeHalf(mv) { return mv.shape === "box" ? mv.half : [mv.radius, mv.radius]; }
function shapeDistance(mv, c, p) {
  if (mv.shape === "box") return Math.hypot(Math.max(Math.abs(p[0] - c[0]) - mv.half[0], 0), Math.max(Math.abs(p[1] - c[1]) - mv.half[1], 0));
  return Math.max(Math.hypot(p[0] - c[0], p[1] - c[1]) - mv.radius, 0);
}
// The cells whose centre lies inside or on the shape at c (flat indices).
function rasterise(m, mv, c) {
  const h = shapeHalf(mv), out = [];
  const i0 = Math.max(0, Math.ceil((c[0] - h[0] - m.ox) / m.res - 0.5)), i1 = Math.min(m.w - 1, Math.floor((c[0] + h[0] - m.ox) / m.res - 0.5));
  const j0 = Math.max(0, Math.ceil((c[1] - h[1] - m.oy) / m.res - 0.5)), j1 = Math.min(m.h - 1, Math.floor((c[1] + h[1] - m.oy) / m.res - 0.5));
  for (let j = j0; j <= j1; j++) for (let i = i0; i <= i1; i++) {
    if (shapeDistance(mv, c, [m.ox + (i + 0.5) * m.res, m.oy + (j + 0.5) * m.res]) <= 0) out.push(j * m.w + i);
  }
  return out;
}
function fits(sc, mv, c) {
  const m = S.map, h = shapeHalf(mv);
  if (c[0] - h[0] < m.ox || c[1] - h[1] < m.oy || c[0] + h[0] > m.ox + m.w * m.res || c[1] + h[1] > m.oy + m.h * m.res) return false;
  return rasterise(m, mv, c).every((i) => !sc.wall[i]);
}
// Moves every box one tick; returns the changed cells (index → ROS value).
function stepMovers(sc) {
  const m = S.map, dt = sc.spec.dt, margin = sc.spec.robot_radius + 2 * m.res;
  for (const mv of sc.movers) {
    const [vx, vy] = mv.velocity;
    const choice = [[vx, vy], [-vx, vy], [vx, -vy], [-vx, -vy]].map((v) => [v, [mv.centre[0] + v[0] * dt, mv.centre[1] + v[1] * dt]]).find(([, c]) => fits(sc, mv, c));
    if (!choice) continue; // boxed in: stay
    const [v, next] = choice;
    mv.velocity = v;
    if (shapeDistance(mv, next, sc.robot) > margin) { mv.centre = next; mv.waited = 0; }
    else if (++mv.waited >= MAX_WAIT_TICKS) { mv.velocity = [-v[0], -v[1]]; mv.waited = 0; }
  }
  const now = new Set();
  for (const mv of sc.movers) for (const i of rasterise(m, mv, mv.centre)) now.add(i);
  const cells = new Map();
  for (const i of sc.cells) if (!now.has(i)) { cells.set(i, 0); m.cls[i] = m.base[i]; }
  for (const i of now) if (!sc.cells.has(i)) { cells.set(i, 100); m.cls[i] = DRAWN; }
  sc.cells = now;
  return cells;
}

// Walks len along path from the point of it nearest `from` (src/sim/episode.rs
// advance and rest_of): the new position, and the rest of the path from it.
function advanceAlong(path, from, len) {
  let best = [Infinity, 0, from];
  for (let i = 0; i + 1 < path.length; i++) {
    const a = path[i], b = path[i + 1], d = [b[0] - a[0], b[1] - a[1]], l2 = d[0] * d[0] + d[1] * d[1];
    const t = l2 > 0 ? Math.min(1, Math.max(0, ((from[0] - a[0]) * d[0] + (from[1] - a[1]) * d[1]) / l2)) : 0;
    const q = [a[0] + t * d[0], a[1] + t * d[1]], dq = Math.hypot(q[0] - from[0], q[1] - from[1]);
    if (dq < best[0]) best = [dq, i, q];
  }
  const ways = (best[0] > SAME_POINT ? [best[2]] : []).concat(path.slice(best[1] + 1));
  let cur = from, left = len, k = 0;
  for (; k < ways.length; k++) {
    const w = ways[k], l = Math.hypot(w[0] - cur[0], w[1] - cur[1]);
    if (l <= left) { left -= l; cur = w; continue; }
    const t = left / l;
    cur = [cur[0] + t * (w[0] - cur[0]), cur[1] + t * (w[1] - cur[1])];
    break;
  }
  const rest = [cur].concat(ways.slice(k).filter((p) => Math.hypot(p[0] - cur[0], p[1] - cur[1]) > SAME_POINT));
  return { robot: cur, rest, travelled: Math.hypot(cur[0] - from[0], cur[1] - from[1]) };
}

const startsAt = (path, p) => path.length > 0 && Math.hypot(path[0][0] - p[0], path[0][1] - p[1]) <= SAME_POINT;

// A pushed plan while the scenario runs: the newest one that starts where
// the robot was last reported is the one to follow (a late plan for an
// earlier position is stale, as in the sim).
function scenarioPlan(sc, msg, now) {
  const p = msg.plan || {}, path = p.path || [];
  const fresh = p.status !== "solved" || startsAt(path, sc.reported);
  if (fresh) { sc.follow = p.status === "solved" ? path.map((q) => q.slice(0, 2)) : []; sc.followVersion = msg.map_version; }
  else sc.stale++;
  if (msg.reason) sc.reasons[msg.reason] = (sc.reasons[msg.reason] || 0) + 1;
  const w = S.session && S.session.waiter;
  if (w && fresh) { w.fresh.push({ v: msg.map_version, t: now }); w.check(); }
}

// Sends one tick's message and waits for its answer (the sim's step 3).
function tickAnswer(ses, updates) {
  return new Promise((resolve) => {
    const seq = send(ses, updates);
    if (seq == null) return resolve({ error: { code: "STREAM_CLOSED", detail: "the session's stream is not open" } });
    const t0 = performance.now();
    const w = { seq, ack: null, fresh: [], done: false };
    const finish = (r) => { if (w.done) return; w.done = true; clearTimeout(w.timer); if (ses.waiter === w) ses.waiter = null; resolve(r); };
    w.check = () => {
      if (!w.ack) return;
      if (!w.ack.replanned) return finish({ replanned: false, ms: performance.now() - t0 });
      const f = w.fresh.find((x) => x.v >= w.ack.map_version);
      if (f) finish({ replanned: true, ms: f.t - t0 });
    };
    w.fail = (msg) => finish({ error: msg });
    w.timer = setTimeout(() => finish({ error: { code: "TIMEOUT", detail: `no answer to tick ${seq} in 10 s` } }), 10000);
    ses.waiter = w;
  });
}

async function startScenario() {
  if (S.scenario) return stopScenario("stopped");
  const ex = S.examples.find((e) => e.name === "turtlebot" && e.scenario);
  if (!ex) return status("the service offers no turtlebot scenario (GET /viewer/examples)");
  stopBox();
  $("example").value = "turtlebot";
  await chooseExample("turtlebot");
  if (!S.map || S.map.format !== "grid") return;
  const m = S.map, spec = ex.scenario;
  const sc = {
    spec, movers: spec.movers.map((mv) => Object.assign({}, mv, { centre: mv.centre.slice(), velocity: mv.velocity.slice(), waited: 0 })),
    wall: null, cells: new Set(), robot: S.start.slice(), start: S.start.slice(), goal: S.goal.slice(), reported: S.start.slice(),
    follow: [], followVersion: 0, tick: 0, travelled: 0, trail: [S.start.slice()], reasons: {}, stale: 0, reached: false, running: true, timer: null, latencies: [],
  };
  // The example's map holds the box at tick 0: the static map is the rest.
  const boxCells = new Set();
  for (const mv of sc.movers) for (const i of rasterise(m, mv, mv.centre)) boxCells.add(i);
  sc.wall = new Uint8Array(m.w * m.h);
  for (let i = 0; i < sc.wall.length; i++) sc.wall[i] = m.base[i] >= OCC && !boxCells.has(i) ? 1 : 0;
  for (const i of boxCells) { m.base[i] = FREE; m.cls[i] = DRAWN; }
  sc.cells = boxCells;
  renderMapImage();
  if (!(await createSession())) return;
  const ses = S.session;
  // The ticks go over the stream: wait for it to open and send the plan.
  for (let t = 0; !(ses.ws && ses.ws.readyState === 1 && ses.pushed >= 1); t += 20) {
    if (S.session !== ses || t > 10000) return status("TurtleBot scenario: the session's stream did not open");
    await new Promise((r) => setTimeout(r, 20));
  }
  sc.follow = S.path.map((q) => q.slice(0, 2));
  S.scenario = sc;
  $("turtlebot").classList.add("active");
  log(`TurtleBot scenario (seed ${spec.seed}): robot ${spec.speed} m/s, tick ${spec.dt} s`);
  const tick = async () => {
    if (S.scenario !== sc || S.session !== ses || !sc.running) return;
    const t0 = performance.now();
    const cells = stepMovers(sc); // (1)
    const updates = patches(cells).concat([{ type: "robot", position: sc.robot.slice() }]); // (2)
    sc.reported = sc.robot.slice();
    let ans = await tickAnswer(ses, updates); // (3)
    for (let retry = 1; ans.error && (ans.error.code === "RATE_LIMITED" || ans.error.code === "OVERLOADED") && retry <= 20; retry++) {
      await new Promise((r) => setTimeout(r, 20 * retry)); // nothing was applied: send it again
      ans = await tickAnswer(ses, updates);
    }
    if (S.scenario !== sc) return;
    if (ans.error) { showError({ code: ans.error.code, detail: ans.error.detail, title: "TurtleBot scenario stopped" }); return stopScenario("stopped by an error"); }
    if (ans.replanned) sc.latencies.push(ans.ms);
    if (sc.follow.length >= 2 || (sc.follow.length === 1 && !startsAt(sc.follow, sc.robot))) { // (4)
      const a = advanceAlong(sc.follow, sc.robot, spec.speed * spec.dt);
      sc.robot = a.robot; sc.follow = a.rest; sc.travelled += a.travelled;
      sc.trail.push(sc.robot.slice());
      S.path = sc.follow;
    }
    ses.robot = sc.robot.slice();
    sc.tick++;
    sc.reached = Math.hypot(sc.robot[0] - sc.goal[0], sc.robot[1] - sc.goal[1]) <= SAME_POINT;
    renderMapImage();
    sessionStats();
    requestDraw();
    if (sc.reached) return stopScenario(`reached the goal in ${sc.tick} ticks (${(sc.tick * spec.dt).toFixed(1)} s simulated), ${sc.travelled.toFixed(2)} m`);
    if (sc.tick >= spec.max_ticks) return stopScenario(`gave up after ${sc.tick} ticks`);
    const scale = Math.max(1, Math.min(4, Number($("simScale").value) || 1));
    sc.timer = setTimeout(tick, Math.max(0, (spec.dt * 1000) / scale - (performance.now() - t0)));
  };
  tick();
}

function stopScenario(why) {
  const sc = S.scenario;
  if (!sc) return;
  sc.running = false;
  clearTimeout(sc.timer);
  $("turtlebot").classList.remove("active");
  if (why) { status("TurtleBot scenario: " + why); log("TurtleBot scenario: " + why); }
  sc.done = why || "stopped";
  S.lastScenario = sc;
  S.scenario = null;
  requestDraw();
}

function drawScenario(sc) {
  if (sc.trail.length > 1) {
    ctx.beginPath();
    sc.trail.forEach((p, i) => { const q = w2s(p[0], p[1]); i ? ctx.lineTo(q[0], q[1]) : ctx.moveTo(q[0], q[1]); });
    ctx.strokeStyle = "#7c3aed"; ctx.lineWidth = 1.5; ctx.setLineDash([4, 3]); ctx.stroke(); ctx.setLineDash([]);
  }
  ctx.strokeStyle = "#f59e0b"; ctx.lineWidth = 2;
  for (const mv of sc.movers) {
    const h = shapeHalf(mv), p = w2s(mv.centre[0] - h[0], mv.centre[1] + h[1]);
    if (mv.shape === "box") ctx.strokeRect(p[0], p[1], 2 * h[0] * S.view.s, 2 * h[1] * S.view.s);
    else { const c = w2s(mv.centre[0], mv.centre[1]); ctx.beginPath(); ctx.arc(c[0], c[1], mv.radius * S.view.s, 0, 2 * Math.PI); ctx.stroke(); }
  }
}

// ---------------------------------------------------------- interaction
let drag = null;

function cellAt(x, y) {
  const m = S.map;
  const i = Math.floor((x - m.ox) / m.res), j = Math.floor((y - m.oy) / m.res);
  if (i < 0 || j < 0 || i >= m.w || j >= m.h) return null;
  return [i, j];
}

function paint(wx, wy, stroke) {
  const m = S.map, r = Math.max(1, Number($("brush").value) || 1), c = cellAt(wx, wy);
  if (!c) return;
  const v = stroke.erase ? 0 : 100, h0 = Math.floor((r - 1) / 2);
  for (let j = c[1] - h0; j < c[1] - h0 + r; j++) for (let i = c[0] - h0; i < c[0] - h0 + r; i++) {
    if (i < 0 || j < 0 || i >= m.w || j >= m.h) continue;
    const idx = (S.z * m.h + j) * m.w + i;
    if (stroke.seen.has(idx)) continue;
    stroke.seen.add(idx);
    const nv = stroke.erase ? (m.base[idx] >= OCC ? FREE : m.base[idx]) : DRAWN;
    if (m.cls[idx] === nv) continue;
    m.cls[idx] = nv;
    stroke.pending.set(idx, v);
    stroke.changed = true;
  }
}

function paintLine(a, b, stroke) {
  const d = Math.hypot(b[0] - a[0], b[1] - a[1]), n = Math.max(1, Math.ceil(d / (S.map.res * 0.5)));
  for (let t = 0; t <= n; t++) paint(a[0] + ((b[0] - a[0]) * t) / n, a[1] + ((b[1] - a[1]) * t) / n, stroke);
}

function flushStroke(stroke) {
  if (!stroke.changed) return;
  stroke.changed = false;
  renderMapImage();
  requestDraw();
  if (S.session) sendCells(stroke.pending);
  else { S.map.edited = true; S.map.version++; } // a new map to store
  stroke.pending = new Map();
}

function local(ev) { const r = canvas.getBoundingClientRect(); return [ev.clientX - r.left, ev.clientY - r.top]; }

canvas.addEventListener("contextmenu", (e) => e.preventDefault());
canvas.addEventListener("pointerdown", (ev) => {
  if (!S.map) return;
  canvas.setPointerCapture(ev.pointerId);
  const p = local(ev), w = s2w(p[0], p[1]);
  const pan = ev.button !== 0 || ev.shiftKey || S.tool === "pan";
  if (!pan && (S.tool === "draw" || S.tool === "erase")) {
    const stroke = { erase: S.tool === "erase", seen: new Set(), pending: new Map(), changed: false, last: w };
    paint(w[0], w[1], stroke);
    stroke.timer = setInterval(() => flushStroke(stroke), 100);
    drag = { kind: "stroke", stroke };
    requestDraw();
  } else {
    drag = { kind: pan ? "pan" : "point", p0: p, last: p, moved: false };
  }
});
canvas.addEventListener("pointermove", (ev) => {
  if (!S.map) return;
  const p = local(ev), w = s2w(p[0], p[1]);
  S.hover = w;
  if (drag && drag.kind === "stroke") {
    paintLine(drag.stroke.last, w, drag.stroke);
    drag.stroke.last = w;
    renderMapImage();
  } else if (drag) {
    if (Math.hypot(p[0] - drag.p0[0], p[1] - drag.p0[1]) > 4) drag.moved = true;
    if (drag.moved) {
      S.lastMove = performance.now();
      S.view.cx -= (p[0] - drag.last[0]) / S.view.s;
      S.view.cy += (p[1] - drag.last[1]) / S.view.s;
    }
    drag.last = p;
  }
  requestDraw();
});
canvas.addEventListener("pointerup", (ev) => {
  if (!drag || !S.map) return;
  const d = drag;
  drag = null;
  if (d.kind === "stroke") { clearInterval(d.stroke.timer); flushStroke(d.stroke); return; }
  if (d.kind === "point" && !d.moved) {
    const p = local(ev), w = s2w(p[0], p[1]);
    const pt = S.map.dim === 3 ? [w[0], w[1], S.map.oz + (S.z + 0.5) * S.map.res] : [w[0], w[1]];
    if (S.session) {
      S.session.goal = pt;
      if (S.scenario) S.scenario.goal = pt.slice(0, 2);
      send(S.session, [{ type: "goal", position: pt }]);
    } else if (S.next === "start") { S.start = pt; S.next = "goal"; }
    else { S.goal = pt; S.next = "start"; }
    showPoints();
    requestDraw();
  }
});
canvas.addEventListener("pointerleave", () => { S.hover = null; requestDraw(); });
canvas.addEventListener("wheel", (ev) => {
  if (!S.map) return;
  ev.preventDefault();
  const p = local(ev), before = s2w(p[0], p[1]);
  S.view.s *= Math.exp(-ev.deltaY * 0.0015);
  S.lastMove = performance.now();
  const after = s2w(p[0], p[1]);
  S.view.cx += before[0] - after[0];
  S.view.cy += before[1] - after[1];
  requestDraw();
}, { passive: false });
canvas.addEventListener("dblclick", () => fit());

$("apiKey").addEventListener("input", (e) => { apiKey = e.target.value.trim(); });
$("example").addEventListener("change", (e) => chooseExample(e.target.value));
$("file").addEventListener("change", (e) => loadFiles(e.target.files));
$("planner").addEventListener("change", plannerChanged);
$("planBtn").addEventListener("click", plan);
$("showTree").addEventListener("change", requestDraw);
$("z").addEventListener("input", (e) => { S.z = Number(e.target.value); updateZ(); renderMapImage(); requestDraw(); });
$("createSession").addEventListener("click", createSession);
$("openSession").addEventListener("click", openSession);
$("movingBox").addEventListener("click", startBox);
$("turtlebot").addEventListener("click", startScenario);
$("closeSession").addEventListener("click", async () => {
  const ses = S.session;
  if (!ses) return;
  closeWs();
  try { await api("DELETE", "/v1/sessions/" + encodeURIComponent(ses.id)); log("deleted " + ses.id); } catch (e) { showError(e.problem); }
  sessionStats(); showPoints(); requestDraw();
});
for (const r of document.querySelectorAll("input[name=tool]")) r.addEventListener("change", (e) => { S.tool = e.target.value; });
for (const r of document.querySelectorAll("input[name=mode]")) r.addEventListener("change", (e) => {
  S.mode = e.target.value;
  $("sessionBox").hidden = S.mode !== "session";
  if (S.mode === "session" && S.tool === "point") { document.querySelector("input[name=tool][value=draw]").checked = true; S.tool = "draw"; }
  if (S.mode === "plan") { closeWs(); sessionStats(); }
  showPoints(); requestDraw();
});
new ResizeObserver(resize).observe(canvas);

// For the end-to-end test and for the curious: the page's state.
window.__viewer = {
  get lastResponse() { return S.lastResponse; },
  get drawnPath() { return S.path; },
  get drawnTree() { return S.tree; },
  get planCount() { return S.planCount; },
  /** Maps loaded so far (an example chosen again counts again). */
  get loads() { return S.loads || 0; },
  get session() { return S.session && { id: S.session.id, pushed: S.session.pushed, plans: S.session.plans, latencies: S.session.latencies, mapVersion: S.session.mapVersion, open: S.session.ws && S.session.ws.readyState === 1 }; },
  get map() { return S.map && { dim: S.map.dim, w: S.map.w, h: S.map.h, d: S.map.d, res: S.map.res, origin: [S.map.ox, S.map.oy, S.map.oz], format: S.map.format }; },
  get start() { return S.start; },
  get goal() { return S.goal; },
  get timings() { return S.timings; },
  get mapTransfer() { return S.mapTransfer; },
  get scenario() {
    const sc = S.scenario || S.lastScenario;
    return sc && { running: !!S.scenario, tick: sc.tick, robot: sc.robot, start: sc.start, goal: sc.goal, travelled: sc.travelled, reasons: sc.reasons, reached: sc.reached, stale: sc.stale, latencies: sc.latencies, movers: sc.movers.map((m) => m.centre), done: sc.done || null };
  },
  get errors() { return S.errors; },
  cellAt(x, y) {
    const m = S.map, c = m && cellAt(x, y);
    if (!c) return null;
    const v = m.cls[(S.z * m.h + c[1]) * m.w + c[0]];
    return v === FREE ? "free" : v <= 252 ? "cost" : v === UNK ? "unknown" : "obstacle";
  },
  worldToClient(x, y) { const r = canvas.getBoundingClientRect(), p = w2s(x, y); return [r.left + p[0], r.top + p[1]]; },
  chooseExample,
  ready: false,
};

resize();
Promise.all([loadPlanners(), loadExamples()]).then(() => {
  window.__viewer.ready = true;
  const q = new URLSearchParams(location.search).get("example");
  if (q) { $("example").value = q; chooseExample(q); }
});
