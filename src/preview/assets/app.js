// Kinema preview: draws the served .glb (the bytes `kinema run -o x.glb` writes) with
// three.js, poses it from /api/state, and reloads both when /events says the script changed.
// Lengths in metres, times in seconds. `window.kinema` is a small hook for tests.
import * as THREE from 'three';
import { GLTFLoader } from 'three/addons/loaders/GLTFLoader.js';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';

const $ = (id) => document.getElementById(id);
const renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
renderer.setPixelRatio(window.devicePixelRatio);
$('view').appendChild(renderer.domElement);
const scene = new THREE.Scene();
scene.background = new THREE.Color(0x1e2228);
scene.add(new THREE.HemisphereLight(0xffffff, 0x404050, 2.0));
const sun = new THREE.DirectionalLight(0xffffff, 1.5);
sun.position.set(2, 4, 3);
scene.add(sun);
scene.add(new THREE.GridHelper(10, 20, 0x888888, 0x444444));
const camera = new THREE.PerspectiveCamera(45, 1, 0.01, 100);
camera.position.set(2.5, 1.6, 3.0);
const controls = new OrbitControls(camera, renderer.domElement);
controls.target.set(0, 0.9, 0);
controls.update();
// Frames are drawn only when something changed (software renderers and laptops thank us).
let dirty = true;
controls.addEventListener('change', () => { dirty = true; });

// What is shown: `choice` is "anim:NAME", "pose:NAME" or "rest:SKELETON".
const view = { root: null, gltf: null, mixer: null, actions: {}, doc: null, markers: [],
  choice: '', time: 0, playing: false, modelVersion: -1, version: -1, helper: null };

function resize() {
  const w = window.innerWidth, h = window.innerHeight;
  renderer.setSize(w, h);
  camera.aspect = w / h;
  camera.updateProjectionMatrix();
}
window.addEventListener('resize', () => { resize(); dirty = true; });
resize();

const animation = () => view.choice.startsWith('anim:')
  ? view.doc.scene.animations.find((a) => 'anim:' + a.name === view.choice) : null;

// The node of each joint and effector of skeleton `s`, looked up under its root node (the
// one child of its rig node at the scene root), by the name in the file: GLTFLoader renames
// a second node of one name (two skeletons' `hips`: `hips_1`) and keeps the file's name in
// userData.name.
const fileName = (o) => o.userData.name ?? o.name;
function nodesOf(s) {
  const root = view.root.children.flatMap((c) => c.children).find((c) => fileName(c) === s.root);
  const out = {};
  if (!root) return out;
  root.traverse((o) => { if (fileName(o)) out[fileName(o)] = o; });
  return out;
}

function applyPose(s, joints) {
  const nodes = nodesOf(s);
  for (const [name, trs] of Object.entries(joints)) {
    const n = nodes[name];
    if (!n) continue;
    n.position.fromArray(trs.t);
    n.quaternion.fromArray(trs.r);
  }
}

function marker(color, radius) {
  const m = new THREE.Mesh(new THREE.SphereGeometry(radius, 12, 8),
    new THREE.MeshBasicMaterial({ color, depthTest: false }));
  m.renderOrder = 2;
  return m;
}

// Effectors as small markers on their nodes; the current animation's pins (fixed, at the
// pinned spot) and IK goals (on their effector) shown while their range holds.
function buildMarkers() {
  for (const m of view.markers) m.obj.removeFromParent();
  view.markers = [];
  for (const s of view.doc.scene.skeletons) {
    const nodes = nodesOf(s);
    for (const e of s.effectors) {
      if (!nodes[e]) continue;
      const m = marker(0x4fc3f7, 0.012);
      nodes[e].add(m);
      view.markers.push({ obj: m });
    }
  }
  const a = animation();
  if (!a) return;
  const nodes = nodesOf(view.doc.scene.skeletons.find((s) => s.name === a.skeleton));
  for (const p of a.pins) {
    if (!p.position) continue;
    const m = marker(0xff9800, 0.025);
    m.position.fromArray(p.position);
    scene.add(m);
    view.markers.push({ obj: m, range: p.range });
  }
  for (const g of a.goals) {
    if (!nodes[g.effector]) continue;
    const m = marker(0x66bb6a, 0.03);
    nodes[g.effector].add(m);
    view.markers.push({ obj: m, range: g.range });
  }
}

function fillPicker() {
  const sel = $('picker');
  const doc = view.doc.scene;
  const items = [...doc.animations.map((a) => ['anim:' + a.name, 'animation ' + a.name]),
    ...doc.poses.map((p) => ['pose:' + p.name, 'pose ' + p.name]),
    ...doc.skeletons.map((s) => ['rest:' + s.name, 'rest ' + s.name])];
  sel.replaceChildren(...items.map(([v, label]) => new Option(label, v)));
  if (!items.some(([v]) => v === view.choice)) view.choice = items.length ? items[0][0] : '';
  sel.value = view.choice;
}

// Shows `view.choice` at `view.time`.
function show() {
  if (!view.root) return;
  const a = animation();
  const clock = $('clock'), scrub = $('scrub');
  view.mixer.stopAllAction();
  if (a) {
    view.time = Math.min(Math.max(view.time, a.start), a.end);
    const action = view.actions[a.name];
    action.play();
    action.paused = true;
    action.time = view.time;
    view.mixer.update(0);
    scrub.min = a.start; scrub.max = a.end; scrub.step = 1 / a.fps;
    scrub.value = view.time;
    scrub.disabled = false;
    clock.textContent = `t = ${view.time.toFixed(3)} s, frame ${Math.round((view.time - a.start) * a.fps)} / ${a.frames - 1}`;
  } else {
    const [kind, name] = [view.choice.slice(0, 5), view.choice.slice(5)];
    const doc = view.doc.scene;
    for (const s of doc.skeletons) applyPose(s, s.rest);
    if (kind === 'pose:') {
      const p = doc.poses.find((q) => q.name === name);
      if (p) applyPose(doc.skeletons.find((s) => s.name === p.skeleton), p.joints);
    }
    scrub.disabled = true;
    clock.textContent = 'static pose';
  }
  for (const m of view.markers) {
    m.obj.visible = !m.range || (a && view.time >= m.range[0] && view.time <= m.range[1]);
  }
  view.root.updateMatrixWorld(true);
  dirty = true;
}

function showDiagnostics(state) {
  const item = (d) => {
    const li = document.createElement('li');
    li.className = d.severity;
    const code = document.createElement('span');
    code.className = 'code';
    code.textContent = `${d.code} `;
    li.append(code, `${d.file}:${d.line}:${d.col}: ${d.message}`);
    return li;
  };
  const list = state.diagnostics.map(item);
  if (state.export_error) list.push(item({ severity: 'error', code: 'export', file: state.file, line: 0, col: 0, message: state.export_error }));
  $('diagnostics').replaceChildren(...(list.length ? list : [Object.assign(document.createElement('li'), { className: 'none', textContent: 'none' })]));
  const errors = state.diagnostics.filter((d) => d.severity === 'error').map(item);
  if (state.export_error) errors.push(item({ severity: 'error', code: 'export', file: state.file, line: 0, col: 0, message: state.export_error }));
  $('overlay-list').replaceChildren(...errors);
  $('overlay').hidden = state.ok;
  $('status').textContent = `${state.file}: ${state.ok ? 'ok' : 'errors'}, built in ${state.build_ms.toFixed(1)} ms`;
}

async function loadModel(state) {
  const bytes = await (await fetch('/model.glb?v=' + state.model_version)).arrayBuffer();
  const gltf = await new GLTFLoader().parseAsync(bytes, '');
  if (view.root) { view.root.removeFromParent(); view.helper.removeFromParent(); }
  view.root = gltf.scene;
  view.gltf = gltf;
  scene.add(view.root);
  view.helper = new THREE.SkeletonHelper(view.root);
  scene.add(view.helper);
  view.mixer = new THREE.AnimationMixer(view.root);
  view.actions = {};
  for (const clip of gltf.animations) {
    const action = view.mixer.clipAction(clip);
    action.setLoop(THREE.LoopOnce);
    action.clampWhenFinished = true;
    view.actions[clip.name] = action;
  }
  view.modelVersion = state.model_version;
  view.swappedAt = Date.now();
}

// Fetches the state and swaps the model in, keeping the camera, the choice and the time.
let loading = Promise.resolve();
function refresh() {
  loading = loading.then(async () => {
    const state = await (await fetch('/api/state')).json();
    if (state.model_version > 0 && state.model_version !== view.modelVersion) {
      await loadModel(state);
      view.doc = state;
      fillPicker();
      buildMarkers();
    }
    showDiagnostics(state);
    $('file').textContent = state.file;
    view.version = state.version;
    show();
  }).catch((e) => { $('status').textContent = 'cannot load: ' + e; });
  return loading;
}

$('picker').addEventListener('change', (e) => { view.choice = e.target.value; buildMarkers(); show(); });
$('scrub').addEventListener('input', (e) => { view.time = Number(e.target.value); view.playing = false; show(); });
$('play').addEventListener('click', () => { view.playing = !view.playing; $('play').textContent = view.playing ? '\u23F8' : '\u25B6'; });
const step = (k) => { const a = animation(); if (a) { view.playing = false; view.time = Math.round(view.time * a.fps + k) / a.fps; show(); } };
$('prev').addEventListener('click', () => step(-1));
$('next').addEventListener('click', () => step(1));

let last = performance.now();
renderer.setAnimationLoop((now) => {
  const dt = (now - last) / 1000;
  last = now;
  const a = view.root && animation();
  if (view.playing && a) {
    view.time += dt;
    if (view.time > a.end) {
      if ($('loop').checked) view.time = a.start + ((view.time - a.start) % Math.max(a.end - a.start, 1e-9));
      else { view.time = a.end; view.playing = false; }
    }
    show();
  }
  controls.update();
  if (dirty) { dirty = false; renderer.render(scene, camera); }
});

new EventSource('/events').onmessage = () => refresh();

window.kinema = {
  view,
  refresh,
  // World positions (m) of every joint and effector of the shown animation's skeleton at
  // time `t` (s): {name: [x, y, z]}.
  jointWorldPositions(t) {
    view.playing = false;
    if (t !== undefined) view.time = t;
    show();
    const a = animation();
    const s = view.doc.scene.skeletons.find((k) => !a || k.name === a.skeleton);
    const out = {};
    const v = new THREE.Vector3();
    for (const [name, n] of Object.entries(nodesOf(s))) {
      if (n.isMesh) continue;
      out[name] = n.getWorldPosition(v).toArray();
    }
    return out;
  },
  overlay: () => ($('overlay').hidden ? null : $('overlay').textContent),
};
