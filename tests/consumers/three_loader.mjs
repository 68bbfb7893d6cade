// Loads a Facet .glb with three.js's GLTFLoader in Node and checks that the face mesh exposes
// every morph target by name (mesh.extras.targetNames -> morphTargetDictionary), that the
// material is unlit, the textures have the sizes the extension declares, and both cameras exist.
// usage: node three_loader.mjs ASSET.glb
import { readFile } from 'node:fs/promises';

let THREE, GLTFLoader;
try {
  THREE = await import('three');
  ({ GLTFLoader } = await import('three/examples/jsm/loaders/GLTFLoader.js'));
} catch (e) {
  console.log('SKIP: three is not installed (run: cd tests/consumers && npm install)');
  process.exit(77);
}

// Node has no image decoder. GLTFLoader's ImageBitmapLoader fetches each embedded image (a blob:
// URL, which Node's fetch serves) and calls createImageBitmap(blob). This minimal
// createImageBitmap reads the PNG/JPEG header for the size, which is all three.js needs from an
// image to build a Texture; pixels are not decoded (nothing is rendered here).
function imageSize(bytes) {
  const dv = new DataView(bytes.buffer, bytes.byteOffset, bytes.byteLength);
  if (bytes[0] === 0x89 && bytes[1] === 0x50) return { width: dv.getUint32(16), height: dv.getUint32(20) };
  if (bytes[0] === 0xff && bytes[1] === 0xd8) {
    for (let i = 2; i + 9 < bytes.length;) {
      const marker = bytes[i + 1];
      const len = dv.getUint16(i + 2);
      if (marker >= 0xc0 && marker <= 0xc3) return { width: dv.getUint16(i + 7), height: dv.getUint16(i + 5) };
      i += 2 + len;
    }
  }
  throw new Error('not a PNG or JPEG');
}
if (typeof globalThis.createImageBitmap === 'undefined') {
  globalThis.createImageBitmap = async (blob) => {
    const bytes = new Uint8Array(await blob.arrayBuffer());
    return { ...imageSize(bytes), close() {} };
  };
}

// GLTFLoader reaches URL.createObjectURL through the browser global `self`; Node has the same
// URL class on globalThis.
if (typeof globalThis.self === 'undefined') globalThis.self = globalThis;

const path = process.argv[2];
if (!path) { console.error('usage: node three_loader.mjs ASSET.glb'); process.exit(2); }
const file = await readFile(path);
const arrayBuffer = file.buffer.slice(file.byteOffset, file.byteOffset + file.byteLength);

const loader = new GLTFLoader();
const gltf = await new Promise((resolve, reject) => loader.parse(arrayBuffer, '', resolve, reject));

const failures = [];
const check = (ok, what) => { if (!ok) failures.push(what); };
const ext = gltf.parser.json.extensions?.FACET_talking_head;
check(ext !== undefined, 'the FACET_talking_head extension is in the parsed JSON');
const modeCount = ext?.shape?.modeCount ?? -1;
const expectedNames = Array.from({ length: modeCount }, (_, k) => `mode_${k}`);

let face = null;
gltf.scene.traverse((o) => { if (o.isMesh && o.name === 'face') face = o; });
check(face !== null, 'a mesh named "face" in the scene');
if (face) {
  const dict = face.morphTargetDictionary ?? {};
  console.log(`face: ${face.geometry.attributes.position.count} vertices, morph targets ${JSON.stringify(dict)}`);
  check(Object.keys(dict).length === modeCount, `${modeCount} morph targets by name`);
  for (const name of expectedNames) check(name in dict, `morph target "${name}"`);
  check(face.geometry.morphAttributes.position?.length === modeCount, 'one POSITION morph attribute per mode');
  check(face.morphTargetInfluences?.length === modeCount, 'morphTargetInfluences per mode');
  check(face.geometry.attributes.position.count === ext.shape.vertexCount, 'vertex count matches shape.vertexCount');
  check(face.geometry.attributes.uv !== undefined && face.geometry.attributes.uv1 !== undefined, 'two UV sets');
  check(face.material.isMeshBasicMaterial === true, 'unlit material (KHR_materials_unlit -> MeshBasicMaterial)');
  const map = face.material.map;
  check(map && map.image && map.image.width === ext.views[0].size[0] && map.image.height === ext.views[0].size[1],
        'base colour texture has the frontal layout size');
}
check(gltf.cameras.length === 2, 'two cameras');
if (failures.length) {
  for (const f of failures) console.error(`FAIL: expected ${f}`);
  process.exit(1);
}
console.log(`three.js ${THREE.REVISION}: loaded ${path}, ${modeCount} morph targets by name, ${gltf.cameras.length} cameras`);
