// The page of `velum serve`: draws the session's design with three.js and
// sends the designer's edits to the server, which designs again (the same code
// as `velum design --edits`); nothing is computed here but the picture.
import * as THREE from 'three';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';

const $ = (id) => document.getElementById(id);
const view = $('view');

// --- scene
const renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
renderer.setPixelRatio(window.devicePixelRatio);
view.prepend(renderer.domElement);
const scene = new THREE.Scene();
scene.background = new THREE.Color(0xeceef1);
const camera = new THREE.PerspectiveCamera(35, 1, 0.005, 50);
camera.up.set(0, 0, 1);
const controls = new OrbitControls(camera, renderer.domElement);
scene.add(new THREE.HemisphereLight(0xffffff, 0x8890a0, 1.6));
const sun = new THREE.DirectionalLight(0xffffff, 1.4);
sun.position.set(0.3, 0.5, 1);
camera.add(sun);
scene.add(camera);
const layers = new THREE.Group();
scene.add(layers);

const render = () => renderer.render(scene, camera);
controls.addEventListener('change', render);
new ResizeObserver(() => {
  const w = view.clientWidth, h = view.clientHeight;
  renderer.setSize(w, h);
  camera.aspect = w / Math.max(h, 1);
  camera.updateProjectionMatrix();
  render();
}).observe(view);

// --- state from the server
let state = null;       // GET /api/state
let surface = null;     // the membrane mesh (non-indexed: face f is corners 3f..3f+2)
let anchorMesh = null;
let busy = false;
let draft = [];         // the seam being added: vertex indices
let fitted = false;

const ANCHOR_COLOURS = [0xd62728, 0x8c564b, 0x7f7f7f, 0x1f5fbf];  // selected, ground, rigid edge, mast

function message(text, bad = false) {
  const m = $('message');
  m.textContent = text;
  m.className = bad ? 'bad' : '';
}

function setBusy(on) {
  busy = on;
  $('busy').style.display = on ? 'block' : 'none';
  for (const b of document.querySelectorAll('aside button, aside input, aside select')) b.disabled = on;
  if (!on) updateButtons();
}

async function api(method, path, body) {
  const r = await fetch(path, {
    method,
    headers: body === undefined ? {} : { 'Content-Type': 'application/json' },
    body: body === undefined ? undefined : JSON.stringify(body),
  });
  const j = await r.json().catch(() => ({ error: r.statusText }));
  if (!r.ok) throw new Error(j.error || r.statusText);
  return j;
}

async function post(path, body, preview) {
  if (busy) return;
  setBusy(true);
  const before = state;
  try {
    // An anchor edit: first the membrane its anchors hold, at once (the
    // server's preview), then the design, which chooses the anchors again.
    if (preview) {
      try {
        showPreview(await api('POST', '/api/preview', preview));
      } catch (e) {  // no preview (say, no anchor would be left): the design answers
        $('preview-note').textContent = `no preview: ${e.message}`;
      }
    }
    show(await api('POST', path, body));
    message('');
  } catch (e) {
    if (state !== before) show(before);
    message(e.message, true);
  } finally {
    setBusy(false);
  }
}

const edit = (e) => post('/api/edit', e);
// Anchor edits by vertex: the preview takes the same edit.
const anchorEdit = (e) => post('/api/edit', e, e);

// The preview of an anchor edit drawn over the design it edits: the new
// membrane, its deviation and anchors; the patches stay (the layout is kept).
let previewsShown = 0;
function showPreview(p) {
  ++previewsShown;
  const view = { ...state.view, membrane: p.membrane, vertex_error_pct: p.vertex_error_pct,
                 anchor_positions: p.anchor_positions, anchor_kind: p.anchor_kind };
  state = { ...state, view, anchor_vertex: p.anchor_vertex, preview: p };
  draw();
  $('preview-note').textContent = `preview: the membrane on these anchors, max |v − t| ${pct(p.max_vertex_error_pct)}` +
    (p.within_delta ? '' : ` (over delta ${pct(p.delta_pct)})`) + ` in ${(1000 * p.solve_s).toFixed(0)} ms; ` +
    (busy ? 'designing…' : 'release to design');
}

// While an anchor is dragged: previews of the move, one at a time.
let dragPreview = { inFlight: false, vertex: -1, base: null };
async function previewDrag(from, to) {
  if (dragPreview.inFlight || to === dragPreview.vertex) return;
  dragPreview.inFlight = true;
  dragPreview.vertex = to;
  try {
    const p = await api('POST', '/api/preview', { op: 'move_anchor', from_vertex: from, to_vertex: to });
    if (down && down.anchor >= 0) showPreview(p);
  } catch (e) {
    message(e.message, true);
  } finally {
    dragPreview.inFlight = false;
  }
}

// --- drawing
function normalized(p) {
  const c = state.view.center, d = state.view.diagonal;
  return new THREE.Vector3((p[0] - c[0]) / d, (p[1] - c[1]) / d, (p[2] - c[2]) / d);
}

function ramp(t) {  // white to red, the previews' scale
  t = Math.max(0, Math.min(1, t));
  return new THREE.Color(0.97 - 0.13 * t, 0.97 - 0.78 * t, 0.97 - 0.85 * t);
}

function colours() {
  const v = state.view, mode = $('colour').value, nf = v.faces.length / 3;
  const col = new Float32Array(nf * 9);
  const patch = v.patch_colors.map((h) => new THREE.Color(h));
  for (let f = 0; f < nf; ++f)
    for (let k = 0; k < 3; ++k) {
      let c;
      if (mode === 'patch') c = patch[v.face_patch[f]] || new THREE.Color(0xcccccc);
      else if (mode === 'error') c = ramp(v.vertex_error_pct[v.faces[3 * f + k]] / v.error_red_pct);
      else c = v.face_stretch_pct[f] === null ? new THREE.Color(0xbbbbbb) : ramp(v.face_stretch_pct[f] / v.distortion_red_pct);
      col.set([c.r, c.g, c.b], 9 * f + 3 * k);
    }
  const legend = $('legend');
  legend.style.display = mode === 'patch' ? 'none' : 'block';
  legend.textContent = mode === 'error' ? `deviation: white 0, red ≥ ${v.error_red_pct}% of the diagonal`
                                        : `distortion: white 0, red ≥ ${v.distortion_red_pct}%`;
  return new THREE.BufferAttribute(col, 3);
}

function lines(pairs, positions, colour, width = 1) {
  const g = new THREE.BufferGeometry();
  const p = new Float32Array(pairs.length * 3);
  pairs.forEach((v, i) => p.set(positions.slice(3 * v, 3 * v + 3), 3 * i));
  g.setAttribute('position', new THREE.BufferAttribute(p, 3));
  return new THREE.LineSegments(g, new THREE.LineBasicMaterial({ color: colour, linewidth: width }));
}

function spheres(points, radius, colour, opacity = 1) {
  const m = new THREE.InstancedMesh(new THREE.SphereGeometry(radius, 12, 8),
    new THREE.MeshLambertMaterial({ color: colour, transparent: opacity < 1, opacity }), Math.max(points.length, 1));
  m.count = points.length;
  const t = new THREE.Matrix4();
  points.forEach((p, i) => m.setMatrixAt(i, t.makeTranslation(p.x, p.y, p.z)));
  return m;
}

function draw() {
  for (const o of [...layers.children]) {
    layers.remove(o);
    o.geometry?.dispose();
  }
  const v = state.view;
  const indexed = new THREE.BufferGeometry();
  indexed.setAttribute('position', new THREE.BufferAttribute(new Float32Array(v.membrane), 3));
  indexed.setIndex(v.faces);
  indexed.computeVertexNormals();
  const g = indexed.toNonIndexed();
  g.setAttribute('color', colours());
  surface = new THREE.Mesh(g, new THREE.MeshLambertMaterial({ vertexColors: true, side: THREE.DoubleSide }));
  layers.add(surface);
  if ($('show-target').checked) {
    const t = new THREE.BufferGeometry();
    t.setAttribute('position', new THREE.BufferAttribute(new Float32Array(v.target), 3));
    t.setIndex(v.faces);
    layers.add(new THREE.Mesh(t, new THREE.MeshBasicMaterial({ color: 0x556070, wireframe: true, transparent: true, opacity: 0.25 })));
  }
  layers.add(lines(v.seams, v.membrane, 0x1d2330));
  layers.add(lines(v.boundary, v.membrane, 0x404858));
  if (v.cables.length) layers.add(lines(v.cables, v.membrane, 0x9c27b0));
  const r = 0.007;
  const anchors = [];
  for (let i = 0; i < v.anchor_kind.length; ++i)
    anchors.push(new THREE.Vector3(v.anchor_positions[3 * i], v.anchor_positions[3 * i + 1], v.anchor_positions[3 * i + 2]));
  anchorMesh = spheres(anchors, r, 0xffffff);
  anchors.forEach((_, i) => anchorMesh.setColorAt(i, new THREE.Color(ANCHOR_COLOURS[v.anchor_kind[i]] ?? 0xd62728)));
  layers.add(anchorMesh);
  const p = state.params;
  layers.add(spheres(p.pinned_anchors.map(normalized), 1.8 * r, 0xffc107, 0.55));
  layers.add(spheres(p.removed_anchors.map(normalized), 0.8 * r, 0x202020));
  layers.add(spheres(p.added_seams.flat().map(normalized), 1.2 * r, 0x2e7d32));
  layers.add(spheres((p.removed_seams || []).map(normalized), 1.2 * r, 0x8b1a1a));
  layers.add(spheres(draft.map(vertexPoint), 1.2 * r, 0x00a0c0));
  if (!fitted) fit();
  render();
}

function fit() {
  const v = state.view.membrane;
  const box = new THREE.Box3();
  for (let i = 0; i < v.length; i += 3) box.expandByPoint(new THREE.Vector3(v[i], v[i + 1], v[i + 2]));
  const c = box.getCenter(new THREE.Vector3()), size = box.getSize(new THREE.Vector3()).length();
  controls.target.copy(c);
  camera.position.copy(c).add(new THREE.Vector3(0.9, -1.4, 1.0).normalize().multiplyScalar(0.62 * size / Math.tan(Math.PI * 35 / 360)));
  controls.update();
  fitted = true;
}

function vertexPoint(i) {
  const m = state.view.membrane;
  return new THREE.Vector3(m[3 * i], m[3 * i + 1], m[3 * i + 2]);
}

// --- the side panel
const pct = (x) => (x === undefined || x === null ? '–' : `${Number(x).toFixed(2)}%`);

function panel() {
  const s = state.summary;
  $('verdict').innerHTML = state.valid ? '<span class="good">valid</span>'
                                       : `<span class="bad">invalid</span>: ${escapeHtml(state.reason)}`;
  $('summary').innerHTML =
    `<span id="summary-counts">${s.patches} patches, ${s.anchors} anchors</span>` +
    (s.masts ? `, ${s.masts} masts` : '') + `<br>Max E ${pct(s.max_error_pct)} (delta ${pct(s.delta_pct)}), ` +
    `Max D ${pct(s.max_distortion_pct)}, Avg D ${pct(s.avg_distortion_pct)}<br>` +
    `<small>${state.solve_s > 0 ? `designed in ${state.solve_s.toFixed(2)} s` : 'from the undo history'}; ` +
    'a preview without the simulation check, which runs when you save</small>' +
    (state.layout ? `<br><small id="layout-note">${escapeHtml(state.layout)}</small>` : '');
  $('delta').value = (100 * state.params.delta).toFixed(2);
  $('edges').value = state.params.edges;
  $('tension').value = state.params.cable_tension;
  const rows = state.patches.map((p) =>
    `<tr class="${p.valid ? '' : 'bad'}"><td><span class="swatch" style="background:${state.view.patch_colors[p.id] || '#ccc'}"></span>${p.id}</td>` +
    `<td>${p.faces}</td><td>${pct(p.max_distortion_pct)}</td><td>${pct(p.max_vertex_deviation_pct)}</td>` +
    `<td>${p.valid ? 'ok' : escapeHtml(p.message || 'invalid')}</td></tr>`);
  $('patches').innerHTML = '<tr><th>patch</th><th>faces</th><th>Max D</th><th>Max E</th><th>verdict</th></tr>' + rows.join('');
  $('edits').innerHTML = state.edits.map((e) => `<li>${escapeHtml(JSON.stringify(e))}</li>`).join('');
  document.body.dataset.revision = state.revision;
  updateButtons();
}

function updateButtons() {
  if (!state) return;
  $('undo').disabled = busy || !state.can_undo;
  $('redo').disabled = busy || !state.can_redo;
  $('seam-finish').disabled = busy || draft.length < 2;
  $('seam-count').textContent = draft.length ? `${draft.length} points` : '';
}

function escapeHtml(s) {
  return String(s).replace(/[&<>"]/g, (c) => ({ '&': '&amp;', '<': '&lt;', '>': '&gt;', '"': '&quot;' })[c]);
}

function show(s) {
  state = s;
  draw();
  panel();
  $('preview-note').textContent = '';
}

// --- picking
const raycaster = new THREE.Raycaster();

function ndc(ev) {
  const r = renderer.domElement.getBoundingClientRect();
  return new THREE.Vector2(((ev.clientX - r.left) / r.width) * 2 - 1, -((ev.clientY - r.top) / r.height) * 2 + 1);
}

// The vertex of the membrane under the pointer (the hit face's nearest corner) and the hit point.
function pickVertex(ev) {
  raycaster.setFromCamera(ndc(ev), camera);
  const hit = raycaster.intersectObject(surface, false)[0];
  if (!hit) return null;
  const f = hit.faceIndex, faces = state.view.faces;
  let best = -1, bestD = Infinity;
  for (let k = 0; k < 3; ++k) {
    const d = vertexPoint(faces[3 * f + k]).distanceTo(hit.point);
    if (d < bestD) (bestD = d), (best = faces[3 * f + k]);
  }
  return { vertex: best, point: hit.point };
}

function screenOf(p) {
  const r = renderer.domElement.getBoundingClientRect();
  const q = p.clone().project(camera);
  return { x: r.left + (q.x + 1) / 2 * r.width, y: r.top + (1 - q.y) / 2 * r.height };
}

// The anchor drawn within 12 px of the pointer, if any (its index).
function pickAnchor(ev) {
  const v = state.view;
  let best = -1, bestD = 12;
  for (let i = 0; i < v.anchor_kind.length; ++i) {
    const s = screenOf(new THREE.Vector3(v.anchor_positions[3 * i], v.anchor_positions[3 * i + 1], v.anchor_positions[3 * i + 2]));
    const d = Math.hypot(s.x - ev.clientX, s.y - ev.clientY);
    if (d < bestD) (bestD = d), (best = i);
  }
  return best;
}

// The added seam nearest to a point (normalized coordinates), within 3% of the diagonal.
function pickAddedSeam(point) {
  let best = -1, bestD = 0.03;
  state.params.added_seams.forEach((seam, i) => {
    const q = seam.map(normalized);
    for (let k = 0; k + 1 < q.length; ++k) {
      const d = new THREE.Line3(q[k], q[k + 1]).closestPointToPoint(point, true, new THREE.Vector3()).distanceTo(point);
      if (d < bestD) (bestD = d), (best = i);
    }
  });
  return best;
}

// The vertex of a drawn seam nearest to a point (normalized coordinates),
// within 3% of the diagonal: the nearer end of the nearest seam edge.
function pickSeamVertex(point) {
  const v = state.view, s = v.seams;
  let best = -1, bestD = 0.03;
  for (let k = 0; k + 1 < s.length; k += 2) {
    const a = vertexPoint(s[k]), b = vertexPoint(s[k + 1]);
    const d = new THREE.Line3(a, b).closestPointToPoint(point, true, new THREE.Vector3()).distanceTo(point);
    if (d < bestD) (bestD = d), (best = a.distanceTo(point) <= b.distanceTo(point) ? s[k] : s[k + 1]);
  }
  return best;
}

const tool = () => document.querySelector('input[name=tool]:checked').value;
let down = null;  // pointer-down position, and the anchor dragged (move tool)

renderer.domElement.addEventListener('pointerdown', (ev) => {
  if (!state || busy || ev.button !== 0) return;
  down = { x: ev.clientX, y: ev.clientY, anchor: -1 };
  if (tool() === 'move') {
    down.anchor = pickAnchor(ev);
    if (down.anchor >= 0) {
      controls.enabled = false;  // the drag moves the anchor, not the view
      down.from = state.anchor_vertex[down.anchor];
      dragPreview = { inFlight: false, vertex: down.from, base: state };
    }
  }
});

renderer.domElement.addEventListener('pointermove', (ev) => {
  if (!down || down.anchor < 0 || busy) return;
  const to = pickVertex(ev);
  if (to) previewDrag(down.from, to.vertex);
});

renderer.domElement.addEventListener('pointerup', (ev) => {
  if (!down || !state || busy) return;
  const start = down;
  down = null;
  controls.enabled = true;
  const moved = Math.hypot(ev.clientX - start.x, ev.clientY - start.y) > 4;
  const t = tool();
  if (t === 'move') {
    if (start.anchor < 0) return;
    const to = pickVertex(ev);
    const from = start.from;
    if (!to || to.vertex === from) {
      if (dragPreview.base) show(dragPreview.base);  // the drag's previews are dropped
      return message(to ? '' : 'drop the anchor on the surface');
    }
    if (dragPreview.base) state = dragPreview.base;  // the edit is of the design, not of a preview
    return anchorEdit({ op: 'move_anchor', from_vertex: from, to_vertex: to.vertex });
  }
  if (moved) return;  // the view was turned
  if (t === 'pin') {
    const a = pickAnchor(ev);
    if (a >= 0) return anchorEdit({ op: 'remove_anchor', vertex: state.anchor_vertex[a] });
    const hit = pickVertex(ev);
    if (hit) anchorEdit({ op: 'pin_anchor', vertex: hit.vertex });
  } else if (t === 'seam') {
    const hit = pickVertex(ev);
    if (!hit) return;
    draft.push(hit.vertex);
    draw();
    updateButtons();
  } else if (t === 'unseam') {
    const hit = pickVertex(ev);
    if (!hit) return;
    const i = pickAddedSeam(hit.point);
    if (i >= 0) return edit({ op: 'remove_seam', points: state.params.added_seams[i] });
    const v = pickSeamVertex(hit.point);
    if (v < 0) return message('click on a seam');
    edit({ op: 'remove_seam', vertex: v });
  }
});

function hint() {
  const t = tool();
  $('seam-tools').hidden = t !== 'seam';
  $('hint').textContent = {
    pin: 'Click a point to pin an anchor there; click an anchor to remove it. Drag to turn, right-drag to pan, wheel to zoom.',
    move: 'Drag an anchor to another point of the surface.',
    seam: 'Click points from one boundary to another, then Finish seam (Enter). Escape cancels.',
    unseam: 'Click a seam to take it out (the patches beside it merge); a seam you added is taken back.',
  }[t];
}

function finishSeam() {
  if (draft.length < 2) return;
  const vertices = draft;
  draft = [];
  edit({ op: 'add_seam', vertices, trace: $('seam-field').checked ? 'field' : 'straight' });
}

function cancelSeam() {
  draft = [];
  if (state) draw();
  updateButtons();
}

for (const r of document.querySelectorAll('input[name=tool]')) r.addEventListener('change', () => { cancelSeam(); hint(); });
$('seam-finish').addEventListener('click', finishSeam);
$('seam-cancel').addEventListener('click', cancelSeam);
$('undo').addEventListener('click', () => post('/api/undo'));
$('redo').addEventListener('click', () => post('/api/redo'));
$('apply').addEventListener('click', () => {
  const e = { op: 'set' };
  const delta = Number($('delta').value) / 100, tension = Number($('tension').value);
  if (Math.abs(delta - state.params.delta) > 1e-9) e.delta = delta;
  if ($('edges').value !== state.params.edges) e.edges = $('edges').value;
  if (Math.abs(tension - state.params.cable_tension) > 1e-9) e.cable_tension = tension;
  if (Object.keys(e).length === 1) return message('nothing changed');
  edit(e);
});
$('colour').addEventListener('change', () => state && draw());
$('show-target').addEventListener('change', () => state && draw());
$('save').addEventListener('click', async () => {
  if (busy) return;
  setBusy(true);
  message('saving: the cut patterns and their simulation take a while…');
  try {
    const r = await api('POST', '/api/save');
    $('message').innerHTML = `saved ${escapeHtml(r.folder)}: ` +
      (r.valid ? '<span class="good">valid</span>' : `<span class="bad">invalid</span> (${escapeHtml(r.reason)})`) +
      ' — <a href="/files/report.html" target="_blank">report</a>';
  } catch (e) {
    message(e.message, true);
  } finally {
    setBusy(false);
  }
});
document.addEventListener('keydown', (ev) => {
  if (ev.target.tagName === 'INPUT' || ev.target.tagName === 'SELECT') return;
  const key = ev.key.toLowerCase();
  if ((ev.ctrlKey || ev.metaKey) && key === 'z' && !ev.shiftKey) post('/api/undo');
  else if ((ev.ctrlKey || ev.metaKey) && (key === 'y' || (key === 'z' && ev.shiftKey))) post('/api/redo');
  else if (key === 'enter' && tool() === 'seam') finishSeam();
  else if (key === 'escape') cancelSeam();
});

// For scripts and tests: the state, and where a vertex or an anchor is on screen.
window.velumEditor = {
  get state() { return state; },
  get previewsShown() { return previewsShown; },  // anchor-edit previews drawn so far
  screenOfVertex: (i) => screenOf(vertexPoint(i)),
  screenOfAnchor: (i) => screenOf(new THREE.Vector3(...state.view.anchor_positions.slice(3 * i, 3 * i + 3))),
  pickAt: (x, y) => pickVertex({ clientX: x, clientY: y })?.vertex ?? -1,
};

hint();
api('GET', '/api/state').then(show).catch((e) => message(`cannot load the design: ${e.message}`, true));
