// Plays facet-talk's portable animation (--gltf) with three.js, the way a plain glTF viewer would:
// GLTFLoader turns the morph-weight channel into a clip, an AnimationMixer drives the face mesh's
// morphTargetInfluences. Checks, at several times, that the influences equal the keyframes stored
// in the file (read here straight from the accessors, linearly interpolated), that the mouth moves,
// and that the texture weights in the animation's FACET_talking_head extension have one row of
// prototypeCount weights summing to 1 per keyframe.
// usage: node animation_three.mjs ANIMATED.glb   (three from tests/consumers/node_modules)
import { readFile } from 'node:fs/promises';
import { createRequire } from 'node:module';
import { fileURLToPath, pathToFileURL } from 'node:url';
import path from 'node:path';

const consumers = path.join(path.dirname(fileURLToPath(import.meta.url)), '..', 'consumers');
let THREE, GLTFLoader;
try {
  const require = createRequire(path.join(consumers, 'package.json'));
  const threeMain = require.resolve('three');
  const threeDir = threeMain.slice(0, threeMain.lastIndexOf(`${path.sep}build${path.sep}`));
  THREE = await import(pathToFileURL(path.join(threeDir, 'build', 'three.module.js')).href);
  ({ GLTFLoader } = await import(pathToFileURL(path.join(threeDir, 'examples', 'jsm', 'loaders', 'GLTFLoader.js')).href));
} catch (e) {
  console.log(`SKIP: three is not installed (cd tests/consumers && npm install): ${e.message}`);
  process.exit(77);
}

// Node has no image decoder; three only needs the size of each embedded image to make a Texture.
function imageSize(bytes) {
  const dv = new DataView(bytes.buffer, bytes.byteOffset, bytes.byteLength);
  if (bytes[0] === 0x89 && bytes[1] === 0x50) return { width: dv.getUint32(16), height: dv.getUint32(20) };
  for (let i = 2; i + 9 < bytes.length;) {
    const marker = bytes[i + 1];
    if (marker >= 0xc0 && marker <= 0xc3) return { width: dv.getUint16(i + 7), height: dv.getUint16(i + 5) };
    i += 2 + dv.getUint16(i + 2);
  }
  throw new Error('not a PNG or JPEG');
}
if (typeof globalThis.createImageBitmap === 'undefined') {
  globalThis.createImageBitmap = async (blob) => ({ ...imageSize(new Uint8Array(await blob.arrayBuffer())), close() {} });
}
if (typeof globalThis.self === 'undefined') globalThis.self = globalThis;

const file = await readFile(process.argv[2]);
const ab = file.buffer.slice(file.byteOffset, file.byteOffset + file.byteLength);

// The file's own JSON and BIN chunk, to read the keyframes independently of three.js.
const dv = new DataView(ab);
const jsonLen = dv.getUint32(12, true);
const json = JSON.parse(new TextDecoder().decode(new Uint8Array(ab, 20, jsonLen)));
const binOffset = 20 + jsonLen + 8;
const floats = (accessor) => {
  const a = json.accessors[accessor];
  const v = json.bufferViews[a.bufferView];
  const n = a.count * ({ SCALAR: 1, VEC2: 2, VEC3: 3 }[a.type]);
  return new Float32Array(ab.slice(binOffset + (v.byteOffset ?? 0) + (a.byteOffset ?? 0), binOffset + (v.byteOffset ?? 0) + (a.byteOffset ?? 0) + 4 * n));
};

const failures = [];
const check = (ok, what) => { if (!ok) failures.push(what); };
check(Array.isArray(json.animations) && json.animations.length === 1, 'one animation in the file');
const anim = json.animations[0];
const times = floats(anim.samplers[0].input);
const weights = floats(anim.samplers[0].output);
const F = times.length;
const K = weights.length / F;
const ext = anim.extensions?.FACET_talking_head;
check(ext !== undefined, 'the animation carries the FACET_talking_head extension');
const N = ext?.prototypeCount ?? 0;
const tex = ext ? floats(ext.textureWeights) : new Float32Array();
check(tex.length === F * N && N > 0, `F x N texture weights (${tex.length} = ${F} x ${N})`);
for (let f = 0; f < F && tex.length === F * N; ++f) {
  let s = 0;
  for (let n = 0; n < N; ++n) { check(tex[f * N + n] >= 0, 'texture weight >= 0'); s += tex[f * N + n]; }
  check(Math.abs(s - 1) < 1e-4, `texture weights of keyframe ${f} sum to 1 (${s})`);
}

const gltf = await new Promise((resolve, reject) => new GLTFLoader().parse(ab, '', resolve, reject));
check(gltf.animations.length === 1, 'GLTFLoader made one AnimationClip');
let face = null;
gltf.scene.traverse((o) => { if (o.isMesh && o.name === 'face') face = o; });
check(face !== null && face.morphTargetInfluences?.length === K, `a face mesh with ${K} morph targets`);
if (face && gltf.animations.length === 1) {
  const clip = gltf.animations[0];
  check(Math.abs(clip.duration - times[F - 1]) < 1e-5, `clip duration ${clip.duration} = last keyframe ${times[F - 1]}`);
  const mixer = new THREE.AnimationMixer(gltf.scene);
  // Played once and held at the end (a repeating action wraps to the start at t = duration).
  const action = mixer.clipAction(clip);
  action.setLoop(THREE.LoopOnce, 1);
  action.clampWhenFinished = true;
  action.play();
  let maxErr = 0, minW = Infinity, maxW = -Infinity;
  const samples = 50;
  for (let i = 0; i <= samples; ++i) {
    const t = (times[F - 1] * i) / samples;
    mixer.setTime(t);
    let j = 0;
    while (j + 1 < F - 1 && times[j + 1] <= t) ++j;
    const u = F > 1 ? Math.min(1, Math.max(0, (t - times[j]) / (times[j + 1] - times[j]))) : 0;
    for (let k = 0; k < K; ++k) {
      const want = F > 1 ? weights[j * K + k] * (1 - u) + weights[(j + 1) * K + k] * u : weights[k];
      maxErr = Math.max(maxErr, Math.abs(face.morphTargetInfluences[k] - want));
      if (k === 0) { minW = Math.min(minW, face.morphTargetInfluences[0]); maxW = Math.max(maxW, face.morphTargetInfluences[0]); }
    }
  }
  console.log(`three.js AnimationMixer: ${F} keyframes, ${K} morph targets, ${clip.duration.toFixed(3)} s; ` +
              `max |influence - keyframe| = ${maxErr.toExponential(2)}, mode 0 ranges ${minW.toFixed(3)}..${maxW.toFixed(3)}`);
  check(maxErr < 1e-4, `three.js plays the stored weights (max error ${maxErr})`);
  check(maxW - minW > 0.1, `the mouth moves (mode 0 range ${maxW - minW})`);
}
if (failures.length) {
  for (const f of failures) console.error(`FAIL: expected ${f}`);
  process.exit(1);
}
console.log('OK');
