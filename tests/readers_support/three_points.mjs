// Opens a .glb (GLTFLoader + AnimationMixer) or a .bvh (BVHLoader + AnimationMixer) with
// three.js, no DOM, plays its first animation and prints the world position of every named
// node at the given times, as JSON on stdout: {"points": {"name": [[x, y, z], ...]}}, in
// the file's axes (metres for Kinema's files). glTF nodes are named by their glTF name (what
// three.js keeps in userData.name), BVH bones by their joint name (End Sites are left out:
// BVHLoader names them all ENDSITE).
// A glTF's first skinned mesh is also posed by three.js's skinning: "skin" holds the world
// position of every STRIDE-th vertex at each time ({"stride": s, "vertices": [[[x, y, z],
// ...] per time]}), vertices in the file's order, so weights, joint indices and inverse bind
// matrices are read as three.js reads them.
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
}
let skinned = null;
scene.traverse((o) => {
  if (!skinned && o.isSkinnedMesh) skinned = o;
});
const count = skinned ? skinned.geometry.attributes.position.count : 0;
const stride = Math.max(1, Math.floor(count / 150));
const skin = { stride, vertices: [] };
let mixer = null;
if (clip) {
  mixer = new THREE.AnimationMixer(scene);
  const action = mixer.clipAction(clip);
  action.setLoop(THREE.LoopOnce, 1);
  action.clampWhenFinished = true;
  action.play();
}
const points = Object.fromEntries(named.map(([n]) => [n, []]));
const renamed = Object.fromEntries(named.filter(([n, o]) => n !== o.name).map(([n, o]) => [n, o.name]));
const v = new THREE.Vector3();
for (const t of times) {
  if (mixer) mixer.setTime(t);
  scene.updateMatrixWorld(true);
  for (const [n, o] of named) {
    v.setFromMatrixPosition(o.matrixWorld);
    points[n].push([v.x, v.y, v.z]);
  }
  if (skinned) {
    const row = [];
    for (let i = 0; i < count; i += stride) {
      skinned.getVertexPosition(i, v);
      v.applyMatrix4(skinned.matrixWorld);
      row.push([v.x, v.y, v.z]);
    }
    skin.vertices.push(row);
  }
}
console.log(JSON.stringify({ points, renamed, skin }));
