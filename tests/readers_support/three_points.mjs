// Opens a .glb (GLTFLoader + AnimationMixer) or a .bvh (BVHLoader + AnimationMixer) with
// three.js, no DOM, plays its first animation and prints the world position of every named
// node at the given times, as JSON on stdout: {"points": {"name": [[x, y, z], ...]}}, in
// the file's axes (metres for Kinema's files). glTF nodes are named by their glTF name (what
// three.js keeps in userData.name), BVH bones by their joint name (End Sites are left out:
// BVHLoader names them all ENDSITE). A glTF's nodes are also given per tree ("trees": one
// map per node at the scene root, its subtree's nodes by name), so that two skeletons'
// joints of one name are each found; a name several nodes have is left out of "points".
// A glTF's skinned meshes are also posed by three.js's skinning: "skins" holds, per skinned
// mesh, the world position of every STRIDE-th vertex at each time ({"stride": s,
// "vertices": [[[x, y, z], ...] per time]}), vertices in the file's order, so weights, joint
// indices and inverse bind matrices are read as three.js reads them.
// Usage: node three_points.mjs FILE TIMES.json   (TIMES.json: [t0, t1, ...] in seconds)
// Exit code 2 when the file cannot be read or parsed.
import fs from 'node:fs';
import path from 'node:path';
import { fileURLToPath, pathToFileURL } from 'node:url';

const here = path.dirname(fileURLToPath(import.meta.url));
const modules = path.join(here, '..', '..', '.ci', 'node_modules', 'three');
const THREE = await import(pathToFileURL(path.join(modules, 'build', 'three.module.js')));
const loaders = path.join(modules, 'examples', 'jsm', 'loaders');

const [file, timesFile] = process.argv.slice(2);
if (!file || !timesFile) {
  console.error('usage: node three_points.mjs FILE.glb|FILE.bvh TIMES.json');
  process.exit(2);
}
const times = JSON.parse(fs.readFileSync(timesFile, 'utf8'));
let bytes;
try {
  bytes = fs.readFileSync(file);
} catch (e) {
  console.error(String(e));
  process.exit(2);
}
let scene;
let clip;
const named = [];
const groups = [];
if (file.toLowerCase().endsWith('.bvh')) {
  const { BVHLoader } = await import(pathToFileURL(path.join(loaders, 'BVHLoader.js')));
  const result = new BVHLoader().parse(bytes.toString('utf8'));
  scene = new THREE.Group();
  scene.add(result.skeleton.bones[0]);
  clip = result.clip;
  for (const b of result.skeleton.bones) {
    if (b.name !== 'ENDSITE') named.push([b.name, b]);
  }
} else {
  const { GLTFLoader } = await import(pathToFileURL(path.join(loaders, 'GLTFLoader.js')));
  const buffer = bytes.buffer.slice(bytes.byteOffset, bytes.byteOffset + bytes.byteLength);
  const gltf = await new Promise((resolve, reject) => {
    new GLTFLoader().parse(buffer, '', resolve, reject);
  }).catch((e) => {
    console.error(`three.js cannot load ${file}: ${e}`);
    process.exit(2);
  });
  scene = gltf.scene;
  clip = gltf.animations[0];
  scene.traverse((o) => {
    if (o.userData && typeof o.userData.name === 'string') named.push([o.userData.name, o]);
  });
  // The named nodes under each node at the scene root, that node included: two skeletons'
  // joints of one name are told apart by the tree they are in.
  for (const top of scene.children) {
    const group = [];
    top.traverse((o) => {
      if (o.userData && typeof o.userData.name === 'string') group.push(o.userData.name);
    });
    groups.push(group);
  }
}
// One skinned mesh per glTF mesh node (its primitives share their vertices).
const skinned = [];
scene.traverse((o) => {
  if (o.isSkinnedMesh && !skinned.some((m) => m.skeleton === o.skeleton)) skinned.push(o);
});
const skins = skinned.map((m) => {
  const count = m.geometry.attributes.position.count;
  return { mesh: m, count, stride: Math.max(1, Math.floor(count / 150)), vertices: [] };
});
let mixer = null;
if (clip) {
  mixer = new THREE.AnimationMixer(scene);
  const action = mixer.clipAction(clip);
  action.setLoop(THREE.LoopOnce, 1);
  action.clampWhenFinished = true;
  action.play();
}
const points = Object.fromEntries(named.map(([n]) => [n, []]));
// A name given to several nodes: each one's positions under "trees" (one map per node at
// the scene root, as `groups`), and no entry in `points`.
const counts = {};
for (const [n] of named) counts[n] = (counts[n] ?? 0) + 1;
const trees = groups.map(() => ({}));
const renamed = Object.fromEntries(named.filter(([n, o]) => n !== o.name).map(([n, o]) => [n, o.name]));
const v = new THREE.Vector3();
for (const t of times) {
  if (mixer) mixer.setTime(t);
  scene.updateMatrixWorld(true);
  for (const [n, o] of named) {
    v.setFromMatrixPosition(o.matrixWorld);
    points[n].push([v.x, v.y, v.z]);
  }
  groups.forEach((group, g) => {
    const top = scene.children[g];
    top.traverse((o) => {
      const n = o.userData && o.userData.name;
      if (typeof n !== 'string') return;
      v.setFromMatrixPosition(o.matrixWorld);
      (trees[g][n] ??= []).push([v.x, v.y, v.z]);
    });
  });
  for (const skin of skins) {
    const row = [];
    for (let i = 0; i < skin.count; i += skin.stride) {
      skin.mesh.getVertexPosition(i, v);
      v.applyMatrix4(skin.mesh.matrixWorld);
      row.push([v.x, v.y, v.z]);
    }
    skin.vertices.push(row);
  }
}
for (const n of Object.keys(counts)) if (counts[n] > 1) delete points[n];
const skinsOut = skins.map(({ stride, vertices }) => ({ stride, vertices }));
console.log(JSON.stringify({ points, trees, renamed, skins: skinsOut }));
