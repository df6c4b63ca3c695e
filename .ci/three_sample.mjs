// Plays the first animation of a .glb with three.js (GLTFLoader + AnimationMixer, no DOM)
// and prints the world positions of named nodes at a fixed rate, as JSON on stdout:
// {"times": [s...], "points": {"name": [[x, y, z], ...]}} in glTF's axes (metres).
// Usage: node .ci/three_sample.mjs FILE.glb FPS NAME[,NAME...]
// Exit code 2 when the file cannot be read or parsed, or a name is not a node.
import fs from 'node:fs';
import * as THREE from 'three';
import { GLTFLoader } from 'three/examples/jsm/loaders/GLTFLoader.js';

const [file, fpsText, namesText] = process.argv.slice(2);
const fps = Number(fpsText);
if (!file || !(fps > 0) || !namesText) {
  console.error('usage: node .ci/three_sample.mjs FILE.glb FPS NAME[,NAME...]');
  process.exit(2);
}
let bytes;
try {
  bytes = fs.readFileSync(file);
} catch (e) {
  console.error(String(e));
  process.exit(2);
}
const buffer = bytes.buffer.slice(bytes.byteOffset, bytes.byteOffset + bytes.byteLength);
const gltf = await new Promise((resolve, reject) => {
  new GLTFLoader().parse(buffer, '', resolve, reject);
}).catch((e) => {
  console.error(`three.js cannot load ${file}: ${e}`);
  process.exit(2);
});
const clip = gltf.animations[0];
if (!clip) {
  console.error(`${file} has no animation`);
  process.exit(2);
}
const scene = gltf.scene;
const names = namesText.split(',');
const nodes = names.map((n) => scene.getObjectByName(n));
const missing = names.filter((n, i) => !nodes[i]);
if (missing.length > 0) {
  console.error(`no node named ${missing.join(', ')}`);
  process.exit(2);
}
const mixer = new THREE.AnimationMixer(scene);
const action = mixer.clipAction(clip);
action.setLoop(THREE.LoopOnce, 1);
action.clampWhenFinished = true;
action.play();
const frames = Math.round(clip.duration * fps);
const times = [];
const points = Object.fromEntries(names.map((n) => [n, []]));
const v = new THREE.Vector3();
for (let k = 0; k <= frames; k++) {
  const t = Math.min(k / fps, clip.duration);
  mixer.setTime(t);
  scene.updateMatrixWorld(true);
  times.push(t);
  names.forEach((n, i) => {
    v.setFromMatrixPosition(nodes[i].matrixWorld);
    points[n].push([v.x, v.y, v.z]);
  });
}
console.log(JSON.stringify({ times, points }));
