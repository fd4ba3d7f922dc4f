// LensCraft viewer: a trajectory in a world view and through its own camera.
// The page embeds everything (three.js via the import map, the data as JSON); nothing is
// fetched. Conventions match LensCraft's (DESIGN.md §1): +Y up, metres, the camera looks
// down its local -Z with +Y up, rotations world_from_camera quaternions [x, y, z, w],
// subject yaw about +Y with its front on local +Z. three.js uses the same axes, so poses
// go in unchanged.
import * as THREE from 'three';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';

const D = JSON.parse(document.getElementById('lenscraft-data').textContent);
const T = D.n_frames;
const C = D.colors;
const LAYER_WORLD = 1; // seen by the world view only (path, pyramids, camera)
const $ = (id) => document.getElementById(id);

function text() {
  $('title').textContent = D.title;
  $('scd').textContent = D.scd_line || 'no shot description';
  $('facts').textContent = D.facts;
  if (D.shot) $('scd-json').textContent = JSON.stringify(D.shot, null, 2);
  else $('scd-details').hidden = true;
  const stops = [];
  for (let k = 0; k <= 16; k++) stops.push(D.time_colors[Math.round((k / 16) * (T - 1))]);
  $('ramp').style.background = `linear-gradient(to right, ${stops.join(', ')})`;
  const ramp = `linear-gradient(to right, ${stops[0]}, ${stops[8]}, ${stops[16]})`;
  const world = [[{ background: ramp }, 'camera path (time)'], [{ background: C.text }, 'camera now'],
    [{ background: ramp, opacity: 0.6 }, 'view pyramids at sampled frames']];
  let shot = [[{ background: C.guides, opacity: 0.7 }, 'rule of thirds'],
    [{ borderTop: `1px dotted ${C.guides}`, height: '0' }, `action-safe ${Math.round(D.safe_area * 100)}%`],
    [null, `ground grid every ${D.ground_step_label}`]];
  if (D.subject) {
    const subj = [[{ background: C.vbox }, `subject box (${D.subject.class}), front face shaded`],
      [{ background: C.abox }, 'attention box']];
    world.push(...subj, [{ background: C.trail }, 'subject path']);
    shot = [...subj, [{ background: C.abox }, '+ its centre'], ...shot];
  }
  if ((D.segments || []).some((x) => x.cut)) world.push([{ background: C.cut }, 'cut (a jump, not travel)']);
  legend($('world-legend'), world);
  legend($('shot-legend'), shot);
  segmentBands();
}

// The timeline's segments: a band a segment in its colour, labelled with its movement (the
// whole row in the tooltip), a red bar where a cut starts. Clicking a band goes to its start.
function segmentBands() {
  const S = D.segments || [];
  const el = $('segments');
  if (S.length < 2) return; // one segment: the ramp alone, as for any one-move shot
  const at = (f) => (T > 1 ? (100 * f) / (T - 1) : 0);
  S.forEach((s, k) => {
    const end = k + 1 < S.length ? S[k + 1].first : T - 1;
    const band = document.createElement('div');
    band.className = 'band';
    band.dataset.segment = String(s.number);
    band.style.left = `${at(s.first)}%`;
    band.style.width = `${Math.max(at(end) - at(s.first), 0.4)}%`;
    band.style.background = `${s.color}66`; // the segment colour, 40% opaque
    band.style.borderColor = s.color;
    band.textContent = `${s.number} ${s.label}`;
    band.title = `segment ${s.number}/${S.length}: ${s.label}${s.cut ? ' (starts with a cut)' : ''}\n` +
      `frames ${s.first}–${s.last} · ${s.start_s.toFixed(2)}–${s.end_s.toFixed(2)} s`;
    el.appendChild(band);
    if (s.cut) {
      const cut = document.createElement('div');
      cut.className = 'cut';
      cut.title = `cut at frame ${s.first}`;
      cut.style.left = `${at(s.first)}%`;
      el.appendChild(cut);
    }
  });
}

// The segment (index into D.segments) that frame i belongs to.
function segmentAt(i) {
  const S = D.segments || [];
  let k = 0;
  while (k + 1 < S.length && S[k + 1].first <= i) k++;
  return k;
}

// Legend entries [(swatch style | null, label)], built as DOM nodes (labels are text).
function legend(el, items) {
  for (const [style, label] of items) {
    const span = document.createElement('span');
    if (style) {
      const swatch = document.createElement('i');
      Object.assign(swatch.style, style);
      span.appendChild(swatch);
    }
    span.appendChild(document.createTextNode(label));
    el.appendChild(span);
  }
}

function lineSegments(points, color, opacity = 1) {
  const g = new THREE.BufferGeometry().setFromPoints(points);
  const m = new THREE.LineBasicMaterial({ color, transparent: opacity < 1, opacity });
  return new THREE.LineSegments(g, m);
}

// The 16 endpoints of a view pyramid cut at `depth`, in the camera's own frame.
function pyramidPoints(focal, depth, out = []) {
  const hw = (D.sensor_mm[0] / (2 * focal)) * depth, hh = (D.sensor_mm[1] / (2 * focal)) * depth;
  const o = new THREE.Vector3(0, 0, 0);
  const c = [[-hw, -hh], [hw, -hh], [hw, hh], [-hw, hh]].map(([x, y]) => new THREE.Vector3(x, y, -depth));
  out.length = 0;
  for (let k = 0; k < 4; k++) out.push(o, c[k], c[k], c[(k + 1) % 4]);
  // a small triangle above the top edge marks the camera's up
  const up = new THREE.Vector3(0, hh * 1.35, -depth);
  out.push(new THREE.Vector3(-hw * 0.3, hh * 1.05, -depth), up, up, new THREE.Vector3(hw * 0.3, hh * 1.05, -depth));
  return out;
}

function pose(obj, i) {
  obj.position.fromArray(D.position[i]);
  obj.quaternion.fromArray(D.rotation[i]); // [x, y, z, w], as three.js stores it
}

function buildScene() {
  const scene = new THREE.Scene();
  scene.background = new THREE.Color(C.sky);
  const R = D.scene.radius, step = D.ground_step;
  const ground = new THREE.Mesh(
    new THREE.PlaneGeometry(1, 1),
    new THREE.MeshBasicMaterial({ color: C.ground, depthWrite: false }));
  ground.rotation.x = -Math.PI / 2;
  ground.scale.setScalar(2e4 * Math.max(R, D.scale));
  ground.renderOrder = -2; // drawn first, never hides anything: all else stands above it
  scene.add(ground);
  // Ground grid every `step` metres round the scene, fading with distance in the camera
  // view. Lines are cut into one-cell pieces: some software rasterizers (SwiftShader, as in
  // headless Chromium) drop a whole line that crosses the camera plane instead of clipping it.
  const n = Math.min(100, Math.ceil(D.grid_reach / step));
  const cx = Math.round(D.scene.center[0] / step) * step, cz = Math.round(D.scene.center[2] / step) * step;
  const pts = [];
  for (let k = -n; k <= n; k++) {
    for (let j = -n; j < n; j++) {
      pts.push(new THREE.Vector3(cx + k * step, 0, cz + j * step), new THREE.Vector3(cx + k * step, 0, cz + (j + 1) * step));
      pts.push(new THREE.Vector3(cx + j * step, 0, cz + k * step), new THREE.Vector3(cx + (j + 1) * step, 0, cz + k * step));
    }
  }
  const grid = lineSegments(pts, C.ground_grid);
  grid.material.depthWrite = false;
  grid.renderOrder = -1;
  scene.add(grid);

  // Camera path coloured by time, view pyramids at the sampled frames. A cut breaks the
  // path: the camera jumps there, it does not travel, so each run between cuts is one tube.
  const breaks = (D.segments || []).filter((s) => s.cut && s.first > 0).map((s) => s.first);
  const starts = [0, ...breaks], ends = [...breaks.map((f) => f - 1), T - 1];
  starts.forEach((a, r) => {
    const b = ends[r], n = b - a + 1;
    if (n < 2) return;
    const curve = new THREE.CatmullRomCurve3(D.position.slice(a, b + 1).map((p) => new THREE.Vector3(...p)));
    const segs = Math.min(4 * n, 2000), radial = 8;
    const tube = new THREE.TubeGeometry(curve, segs, 0.006 * R, radial, false);
    const rgb = [];
    for (let k = 0; k <= segs; k++) {
      const c = new THREE.Color(D.time_colors[a + Math.round((k / segs) * (n - 1))]);
      for (let j = 0; j <= radial; j++) rgb.push(c.r, c.g, c.b);
    }
    tube.setAttribute('color', new THREE.Float32BufferAttribute(rgb, 3));
    const path = new THREE.Mesh(tube, new THREE.MeshBasicMaterial({ vertexColors: true }));
    path.layers.set(LAYER_WORLD);
    scene.add(path);
  });
  for (const f of breaks) { // the jump itself: a thin line in the cut colour
    const jump = lineSegments([new THREE.Vector3(...D.position[f - 1]), new THREE.Vector3(...D.position[f])], C.cut, 0.8);
    jump.layers.set(LAYER_WORLD);
    scene.add(jump);
  }
  const dot = new THREE.SphereGeometry(1, 12, 8);
  for (const i of D.sampled_frames) {
    const m = new THREE.Mesh(dot, new THREE.MeshBasicMaterial({ color: D.time_colors[i] }));
    m.position.fromArray(D.position[i]);
    m.scale.setScalar(0.014 * R);
    m.layers.set(LAYER_WORLD);
    scene.add(m);
  }
  for (const i of D.sampled_frames) {
    const pyr = lineSegments(pyramidPoints(D.focal_length_mm[i], D.frustum_depth[i]), D.time_colors[i], 0.75);
    pose(pyr, i);
    pyr.layers.set(LAYER_WORLD);
    scene.add(pyr);
  }
  const now = lineSegments(pyramidPoints(D.focal_length_mm[0], D.frustum_depth[0]), C.text);
  now.material.depthTest = false; // the camera now is drawn over everything else
  now.renderOrder = 10;
  now.layers.set(LAYER_WORLD);
  scene.add(now);
  const eye = new THREE.Mesh(new THREE.SphereGeometry(1, 16, 12), new THREE.MeshBasicMaterial({ color: C.text }));
  eye.scale.setScalar(0.02 * R);
  eye.layers.set(LAYER_WORLD);
  scene.add(eye);

  let subject = null;
  if (D.subject) subject = buildSubject(scene);
  return { scene, now, eye, subject };
}

function buildSubject(scene) {
  const S = D.subject;
  const group = new THREE.Group();
  const vbox = new THREE.Group();
  const unit = new THREE.BoxGeometry(1, 1, 1);
  vbox.add(new THREE.Mesh(unit, new THREE.MeshBasicMaterial(
    { color: C.vbox, transparent: true, opacity: 0.22, depthWrite: false })));
  vbox.add(new THREE.LineSegments(new THREE.EdgesGeometry(unit), new THREE.LineBasicMaterial({ color: C.vbox })));
  const front = new THREE.Mesh(new THREE.PlaneGeometry(1, 1), new THREE.MeshBasicMaterial(
    { color: C.vbox, transparent: true, opacity: 0.45, depthWrite: false, side: THREE.DoubleSide }));
  front.position.z = 0.5; // the subject's front faces its local +Z
  vbox.add(front);
  group.add(vbox);
  const abox = new THREE.LineSegments(new THREE.EdgesGeometry(unit), new THREE.LineBasicMaterial({ color: C.abox }));
  abox.position.fromArray(S.abox_center);
  abox.scale.fromArray(S.abox_size);
  group.add(abox);
  scene.add(group);
  const trail = new THREE.Line(new THREE.BufferGeometry().setFromPoints(
    S.center.map((c) => new THREE.Vector3(c[0], 0, c[2]))), new THREE.LineBasicMaterial({ color: C.trail }));
  trail.layers.set(LAYER_WORLD);
  scene.add(trail);
  return { group, vbox };
}

function guides() {
  const svg = $('guides');
  const ns = 'http://www.w3.org/2000/svg'; // an XML namespace name, not a fetch
  const add = (tag, attrs) => {
    const el = document.createElementNS(ns, tag);
    for (const [k, v] of Object.entries(attrs)) el.setAttribute(k, v);
    el.setAttribute('vector-effect', 'non-scaling-stroke');
    svg.appendChild(el);
    return el;
  };
  const s = { stroke: C.guides, 'stroke-opacity': 0.6, 'stroke-width': 1, 'stroke-dasharray': '6 5', fill: 'none' };
  for (const v of [-1 / 3, 1 / 3]) {
    add('line', { x1: v, y1: -1, x2: v, y2: 1, ...s });
    add('line', { x1: -1, y1: v, x2: 1, y2: v, ...s });
  }
  const a = D.safe_area;
  add('rect', { x: -a, y: -a, width: 2 * a, height: 2 * a, ...s, 'stroke-dasharray': '2 3' });
  const cross = [add('line', { stroke: C.abox, 'stroke-width': 2 }), add('line', { stroke: C.abox, 'stroke-width': 2 })];
  return cross;
}

function main() {
  text();
  const { scene, now, eye, subject } = buildScene();
  const cross = guides();
  const R = D.scene.radius;
  const worldStage = $('world-stage'), shotStage = $('shot-stage'), shotFrame = $('shot-frame');
  const worldR = new THREE.WebGLRenderer({ antialias: true, logarithmicDepthBuffer: true });
  const shotR = new THREE.WebGLRenderer({ antialias: true, logarithmicDepthBuffer: true });
  for (const r of [worldR, shotR]) r.setPixelRatio(Math.min(window.devicePixelRatio || 1, 2));
  worldStage.appendChild(worldR.domElement);
  shotFrame.insertBefore(shotR.domElement, shotFrame.firstChild);

  const worldCam = new THREE.PerspectiveCamera(45, 1, R * 1e-3, R * 1e4);
  worldCam.layers.enable(LAYER_WORLD);
  const c = new THREE.Vector3().fromArray(D.scene.center);
  worldCam.position.copy(c).add(new THREE.Vector3(0.8, 1.3, 1.4).normalize().multiplyScalar(2.5 * R));
  const controls = new OrbitControls(worldCam, worldR.domElement);
  controls.target.copy(c);
  controls.update();
  const aspect = D.sensor_mm[0] / D.sensor_mm[1];
  const shotCam = new THREE.PerspectiveCamera(30, aspect, 1e-3, 1e4);
  const fog = new THREE.Fog(C.ground, D.ground_step * 2, D.fog_reach);
  const scratch = [];
  let frame = 0, playing = false, pending = false, t0 = 0, f0 = 0;

  function layout() {
    const w = worldStage.clientWidth, h = worldStage.clientHeight;
    worldR.setSize(w, h, false);
    worldCam.aspect = w / Math.max(h, 1);
    worldCam.updateProjectionMatrix();
    const sw = shotStage.clientWidth, sh = shotStage.clientHeight;
    const fw = Math.max(1, Math.min(sw, sh * aspect)), fh = fw / aspect;
    shotFrame.style.width = `${fw}px`;
    shotFrame.style.height = `${fh}px`;
    shotR.setSize(fw, fh, false);
    request();
  }

  function update(i) {
    const f = D.focal_length_mm[i];
    pose(shotCam, i);
    shotCam.fov = THREE.MathUtils.radToDeg(2 * Math.atan(D.sensor_mm[1] / (2 * f)));
    shotCam.near = 1e-3 * Math.min(D.scale, D.frustum_depth[i]);
    shotCam.far = 1e4 * Math.max(R, D.scale) + shotCam.position.length();
    shotCam.updateProjectionMatrix();
    pose(now, i);
    now.geometry.setFromPoints(pyramidPoints(f, D.frustum_depth[i], scratch));
    eye.position.fromArray(D.position[i]);
    if (subject) {
      subject.group.position.fromArray(D.subject.center[i]);
      subject.group.rotation.set(0, D.subject.yaw[i], 0);
      subject.vbox.scale.fromArray(D.subject.size[i]);
      subject.group.updateMatrixWorld(true);
      const roi = new THREE.Vector3().fromArray(D.subject.abox_center).applyMatrix4(subject.group.matrixWorld);
      shotCam.updateMatrixWorld(true);
      const depth = -roi.clone().applyMatrix4(shotCam.matrixWorldInverse).z;
      const p = roi.project(shotCam);
      const show = depth > shotCam.near && Math.abs(p.x) < 1.2 && Math.abs(p.y) < 1.2;
      const dx = 0.035 / aspect, dy = 0.035;
      cross[0].setAttribute('x1', p.x - dx); cross[0].setAttribute('x2', p.x + dx);
      cross[0].setAttribute('y1', -p.y); cross[0].setAttribute('y2', -p.y);
      cross[1].setAttribute('x1', p.x); cross[1].setAttribute('x2', p.x);
      cross[1].setAttribute('y1', -p.y - dy); cross[1].setAttribute('y2', -p.y + dy);
      for (const el of cross) el.style.display = show ? '' : 'none';
    }
    const hfov = THREE.MathUtils.radToDeg(2 * Math.atan(D.sensor_mm[0] / (2 * f)));
    const time = (i / D.fps).toFixed(2);
    $('hud-left').textContent = `frame ${i} / ${T - 1} · ${time} s`;
    $('hud-right').textContent = `${f.toFixed(1)} mm · ${hfov.toFixed(0)}° h`;
    $('lens-label').textContent = `${D.sensor_mm[0]} × ${D.sensor_mm[1]} mm sensor`;
    let seg = '';
    if ((D.segments || []).length > 1) {
      const k = segmentAt(i);
      seg = ` · segment ${k + 1}/${D.segments.length}`;
      document.querySelectorAll('#segments .band').forEach((b, j) => b.classList.toggle('now', j === k));
    }
    $('frame-label').textContent = `frame ${i} / ${T - 1} · ${time} s · ${f.toFixed(1)} mm${seg}`;
    $('scrub').value = String(i);
  }

  function render() {
    pending = false;
    if (playing) {
      frame = (f0 + Math.floor(((performance.now() - t0) / 1000) * D.fps)) % T;
      request();
    }
    update(frame);
    scene.fog = null;
    worldR.render(scene, worldCam);
    scene.fog = fog; // fades the ground grid towards the horizon, in the camera view only
    shotR.render(scene, shotCam);
    scene.fog = null;
  }
  function request() { if (!pending) { pending = true; requestAnimationFrame(render); } }

  function setFrame(i) {
    frame = Math.max(0, Math.min(T - 1, Math.round(i)));
    if (playing) { f0 = frame; t0 = performance.now(); }
    request();
  }
  function setPlaying(on) {
    playing = on && T > 1;
    f0 = frame; t0 = performance.now();
    $('play').innerHTML = playing ? '&#10074;&#10074;' : '&#9654;';
    $('play').setAttribute('aria-label', playing ? 'Pause' : 'Play');
    request();
  }

  const scrub = $('scrub');
  scrub.max = String(T - 1);
  scrub.addEventListener('input', () => { setPlaying(false); setFrame(Number(scrub.value)); });
  $('play').addEventListener('click', () => setPlaying(!playing));
  $('segments').addEventListener('click', (e) => {
    const band = e.target.closest('.band');
    if (band) { setPlaying(false); setFrame(D.segments[Number(band.dataset.segment) - 1].first); }
  });
  window.addEventListener('keydown', (e) => {
    if (e.target instanceof HTMLInputElement && e.key !== ' ') return;
    if (e.key === ' ') { e.preventDefault(); setPlaying(!playing); }
    else if (e.key === 'ArrowRight') { setPlaying(false); setFrame(frame + 1); }
    else if (e.key === 'ArrowLeft') { setPlaying(false); setFrame(frame - 1); }
    else if (e.key === 'Home') { setPlaying(false); setFrame(0); }
    else if (e.key === 'End') { setPlaying(false); setFrame(T - 1); }
  });
  controls.addEventListener('change', request);
  new ResizeObserver(layout).observe(document.body);
  layout();
  render();
  // For scripts and tests: drive the page and know when it has drawn.
  window.lenscraft = {
    nFrames: T,
    segments: (D.segments || []).length,
    get frame() { return frame; },
    get playing() { return playing; },
    setFrame(i) { setPlaying(false); setFrame(i); render(); },
    play: () => setPlaying(true),
    pause: () => setPlaying(false),
    ready: true,
  };
  document.body.dataset.ready = '1';
}

try {
  main();
} catch (err) {
  document.body.insertAdjacentHTML('afterbegin', '<div class="error" id="viewer-error"></div>');
  $('viewer-error').textContent = `The viewer could not start: ${err && err.message ? err.message : err}`;
  throw err;
}
