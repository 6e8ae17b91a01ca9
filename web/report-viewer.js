// The 3D view of report.html, with three.js (WebGL): the target and the
// membrane, in patch, deviation or distortion colours, smooth shading, seams,
// cables, boundary, anchors, poles and ropes, mirror planes; orbit, pan and
// zoom with the pointer, a double click goes home. scripts/web.sh fetches
// three.js from the npm registry; the build bundles this file with it
// (esbuild, one minified script) into the report stage, so report.html stays
// one file that works offline. It reads the JSON of <script id="velum-data">
// (report/html.cpp viewer_data) and draws into <canvas id="velum-view">;
// the controls are the inputs velum-layer-* and velum-color-*.
import * as THREE from 'three';
import { OrbitControls } from 'three/examples/jsm/controls/OrbitControls.js';
import { LineSegments2 } from 'three/examples/jsm/lines/LineSegments2.js';
import { LineSegmentsGeometry } from 'three/examples/jsm/lines/LineSegmentsGeometry.js';
import { LineMaterial } from 'three/examples/jsm/lines/LineMaterial.js';

const data = document.getElementById('velum-data');
const canvas = document.getElementById('velum-view');
if (data && canvas) view(JSON.parse(data.textContent), canvas);

function view(D, canvas) {
  // Colours as given, lit linearly: a pixel is its colour times the light
  // (0.32 ambient + 0.68 Lambert), as the previews shade.
  THREE.ColorManagement.enabled = false;
  const renderer = new THREE.WebGLRenderer({ canvas, antialias: true, preserveDrawingBuffer: true });
  renderer.outputColorSpace = THREE.LinearSRGBColorSpace;
  renderer.setPixelRatio(Math.min(window.devicePixelRatio || 1, 2));
  renderer.setClearColor(0xeceef1);
  const scene = new THREE.Scene();
  const camera = new THREE.PerspectiveCamera(30, 2, 0.01, 100);
  camera.up.set(0, 0, 1);
  scene.add(camera);
  // three.js divides the diffuse light by pi: intensities times pi give the shares.
  scene.add(new THREE.AmbientLight(0xffffff, 0.32 * Math.PI));
  const sun = new THREE.DirectionalLight(0xffffff, 0.68 * Math.PI);
  sun.position.set(-0.35, 0.55, 1);  // from the camera, a little up and left
  camera.add(sun, sun.target);
  const controls = new OrbitControls(camera, canvas);
  controls.mouseButtons = { LEFT: THREE.MOUSE.ROTATE, MIDDLE: THREE.MOUSE.DOLLY, RIGHT: THREE.MOUSE.PAN };

  const nF = D.faces.length / 3;
  const hex = (c) => new THREE.Color(c);
  const STOPS = [[255, 255, 255], [255, 236, 150], [253, 180, 80], [240, 100, 45], [210, 20, 20]];
  function heat(t) {  // the previews' scale, white to red
    if (t === null || t !== t) return [180, 180, 180];
    t = Math.max(0, Math.min(1, t)) * 4;
    const i = Math.min(3, Math.floor(t)), u = t - i, a = STOPS[i], b = STOPS[i + 1];
    return [a[0] + (b[0] - a[0]) * u, a[1] + (b[1] - a[1]) * u, a[2] + (b[2] - a[2]) * u];
  }
  const patch = (D.patch_colors || []).map(hex);
  const colourings = {
    patches: (f) => patch[D.face_patch[f]] || new THREE.Color(0xc8c8c8),
    distortion: (f) => rgb(heat(D.face_stretch_pct[f] === null ? null : D.face_stretch_pct[f] / D.distortion_red_pct)),
    plain: () => rgb([214, 218, 224]),
    tint: () => rgb([150, 178, 214]),  // the target under the membrane
  };
  function rgb(c) { return new THREE.Color(c[0] / 255, c[1] / 255, c[2] / 255); }
  const errorColour = (v) => rgb(heat(D.vertex_error_pct[v] / D.error_red_pct));

  // A surface: smooth normals, then one colour per corner (faces, or vertices for the error).
  function surface(positions) {
    const indexed = new THREE.BufferGeometry();
    indexed.setAttribute('position', new THREE.BufferAttribute(new Float32Array(positions), 3));
    indexed.setIndex(D.faces);
    indexed.computeVertexNormals();
    const g = indexed.toNonIndexed();
    g.setAttribute('color', new THREE.BufferAttribute(new Float32Array(9 * nF), 3));
    const material = new THREE.MeshLambertMaterial({ vertexColors: true, side: THREE.DoubleSide,
      polygonOffset: true, polygonOffsetFactor: 1, polygonOffsetUnits: 1 });
    return new THREE.Mesh(g, material);
  }
  function paint(mesh, name) {
    const col = mesh.geometry.getAttribute('color');
    for (let f = 0; f < nF; ++f)
      for (let k = 0; k < 3; ++k) {
        const c = name === 'error' ? errorColour(D.faces[3 * f + k]) : colourings[name](f);
        col.setXYZ(3 * f + k, c.r, c.g, c.b);
      }
    col.needsUpdate = true;
  }
  const membrane = surface(D.membrane), target = surface(D.target);

  // Lines of a given width in pixels: vertex pairs on a surface, or 6 numbers a segment.
  const lineMaterials = [];
  function lines(flat, colour, width, onTop = false) {
    const g = new LineSegmentsGeometry();
    g.setPositions(flat.length ? flat : [0, 0, 0, 0, 0, 0]);
    const m = new LineMaterial({ color: colour, linewidth: width, depthTest: !onTop });
    lineMaterials.push(m);
    const l = new LineSegments2(g, m);
    l.visible = flat.length > 0;
    if (onTop) l.renderOrder = 2;
    return l;
  }
  function pairs(list, positions) {
    const out = [];
    for (const v of list) out.push(positions[3 * v], positions[3 * v + 1], positions[3 * v + 2]);
    return out;
  }
  const edgeLayers = (positions) => ({
    boundary: lines(pairs(D.boundary, positions), 0x505458, 1.2),
    seams: lines(pairs(D.seams, positions), 0x1e1e1e, 2),
    cables: lines(pairs(D.cables || [], positions), 0x9b1b30, 4),
  });
  const onMembrane = edgeLayers(D.membrane), onTarget = edgeLayers(D.target);
  const supports = new THREE.Group();
  supports.add(lines(D.poles || [], 0x3a3a3a, 3), lines(D.ropes || [], 0x1f4e9a, 1.5));
  const planes = lines(D.planes || [], 0xc0392b, 1.5, true);

  // Anchors by kind: selected (black spheres), ground (boxes), rigid-edge
  // vertices (small blue spheres), masts (cones).
  const anchors = new THREE.Group();
  const r = 0.0055;
  const shapes = [
    [new THREE.SphereGeometry(r, 16, 12), 0x101010],
    [new THREE.BoxGeometry(1.6 * r, 1.6 * r, 1.6 * r), 0x101010],
    [new THREE.SphereGeometry(0.45 * r, 10, 8), 0x1f4e9a],
    [new THREE.ConeGeometry(1.1 * r, 2.4 * r, 16).rotateX(Math.PI / 2), 0x6e4b1f],
  ];
  shapes.forEach(([geometry, colour], kind) => {
    const at = [];
    D.anchor_kind.forEach((k, i) => { if (k === kind) at.push(i); });
    if (!at.length) return;
    const m = new THREE.InstancedMesh(geometry, new THREE.MeshLambertMaterial({ color: colour }), at.length);
    const t = new THREE.Matrix4();
    at.forEach((i, j) => m.setMatrixAt(j, t.makeTranslation(D.anchor_positions[3 * i], D.anchor_positions[3 * i + 1],
                                                           D.anchor_positions[3 * i + 2])));
    anchors.add(m);
  });
  scene.add(membrane, target, supports, planes, anchors);
  for (const set of [onMembrane, onTarget]) for (const l of Object.values(set)) scene.add(l);

  const state = { membrane: true, target: false, seams: true, boundary: true, anchors: true, supports: true, color: 'patches' };
  function apply() {
    membrane.visible = state.membrane;
    target.visible = state.target;
    paint(membrane, state.color);
    paint(target, state.membrane && state.target ? 'tint' : state.color);
    const on = state.membrane ? onMembrane : onTarget, off = state.membrane ? onTarget : onMembrane;
    const any = state.membrane || state.target;
    for (const l of Object.values(off)) l.visible = false;
    on.boundary.visible = any && state.boundary && D.boundary.length > 0;
    on.seams.visible = any && state.seams && D.seams.length > 0;
    on.cables.visible = any && state.seams && (D.cables || []).length > 0;
    anchors.visible = state.anchors;
    supports.visible = state.supports;
  }

  // Home: the three-quarter view of the previews, the surfaces filling 90% of
  // the canvas (a few steps: centre the projected box, scale the distance).
  const points = [];
  for (const P of [D.membrane, D.target]) {
    const step = 3 * Math.max(1, Math.floor(P.length / 3 / 20000));
    for (let i = 0; i + 2 < P.length; i += step) points.push(new THREE.Vector3(P[i], P[i + 1], P[i + 2]));
  }
  const sphere = new THREE.Box3().setFromPoints(points).getBoundingSphere(new THREE.Sphere());
  function home() {
    const yaw = -60 * Math.PI / 180, pitch = 30 * Math.PI / 180;
    const dir = new THREE.Vector3(Math.cos(pitch) * Math.cos(yaw), Math.cos(pitch) * Math.sin(yaw), Math.sin(pitch));
    const centre = sphere.center.clone();
    let distance = 1.1 * Math.max(sphere.radius, 1e-3) / Math.sin(camera.fov * Math.PI / 360);
    const q = new THREE.Vector3(), right = new THREE.Vector3(), up = new THREE.Vector3();
    for (let step = 0; step < 4; ++step) {
      camera.position.copy(centre).addScaledVector(dir, distance);
      camera.near = distance / 100;
      camera.far = distance * 10;
      camera.lookAt(centre);
      camera.updateMatrixWorld();
      camera.updateProjectionMatrix();
      let x0 = Infinity, x1 = -Infinity, y0 = Infinity, y1 = -Infinity;
      for (const p of points) {
        q.copy(p).project(camera);
        x0 = Math.min(x0, q.x), x1 = Math.max(x1, q.x), y0 = Math.min(y0, q.y), y1 = Math.max(y1, q.y);
      }
      if (!(x1 > x0) || !(y1 > y0)) break;
      // Half the view's height and width at the centre's depth, in model units.
      const h = distance * Math.tan(camera.fov * Math.PI / 360), w = h * camera.aspect;
      right.setFromMatrixColumn(camera.matrixWorld, 0);
      up.setFromMatrixColumn(camera.matrixWorld, 1);
      centre.addScaledVector(right, 0.5 * (x0 + x1) * w).addScaledVector(up, 0.5 * (y0 + y1) * h);
      distance *= Math.max(0.5 * (x1 - x0), 0.5 * (y1 - y0)) / 0.9;
    }
    controls.target.copy(centre);
    controls.update();
    request();
  }

  let pending = false, frames = 0;
  function draw() {
    pending = false;
    renderer.render(scene, camera);
    canvas.setAttribute('data-frames', String(++frames));
  }
  function request() {
    if (pending) return;
    pending = true;
    window.requestAnimationFrame(draw);
  }
  function resize() {
    const w = Math.max(64, canvas.clientWidth), h = Math.max(64, canvas.clientHeight);
    renderer.setSize(w, h, false);
    camera.aspect = w / h;
    camera.updateProjectionMatrix();
    const size = renderer.getDrawingBufferSize(new THREE.Vector2());
    for (const m of lineMaterials) m.resolution.copy(size);
  }
  controls.addEventListener('change', request);

  // Controls.
  function bindCheck(id, key) {
    const c = document.getElementById(id);
    if (!c) return;
    c.checked = state[key];
    c.addEventListener('change', () => { state[key] = c.checked; apply(); request(); });
  }
  for (const key of ['membrane', 'target', 'seams', 'boundary', 'anchors', 'supports']) bindCheck('velum-layer-' + key, key);
  const legend = document.getElementById('velum-legend');
  function updateLegend() {
    if (!legend) return;
    if (state.color === 'error')
      legend.innerHTML = '<span>0%</span><span class="bar"></span><span>' + D.error_red_pct +
        '% of the bbox diagonal: |membrane &minus; target| per vertex</span>';
    else if (state.color === 'distortion')
      legend.innerHTML = '<span>0%</span><span class="bar"></span><span>' + D.distortion_red_pct +
        '% edge stretch of the flat patterns (grey: no flat map)</span>';
    else if (state.color === 'patches') legend.innerHTML = '<span>' + patch.length + ' patches in their layout colours</span>';
    else legend.innerHTML = '';
  }
  for (const name of ['patches', 'error', 'distortion', 'plain']) {
    const c = document.getElementById('velum-color-' + name);
    if (!c) continue;
    c.checked = state.color === name;
    c.addEventListener('change', () => { if (c.checked) { state.color = name; updateLegend(); apply(); request(); } });
  }
  updateLegend();
  const reset = document.getElementById('velum-reset');
  if (reset) reset.addEventListener('click', home);
  canvas.addEventListener('dblclick', home);
  new ResizeObserver(() => { resize(); request(); }).observe(canvas);

  apply();
  resize();
  home();
}
