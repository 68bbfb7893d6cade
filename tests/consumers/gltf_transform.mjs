// Reads a Facet .glb with glTF-Transform (@gltf-transform/core) and checks the document it sees:
// two meshes, the face primitive with one morph target per mode and the declared targetNames,
// 2 x N prototypes + 2 masks + 2 reference frames as images, two cameras.
// usage: node gltf_transform.mjs ASSET.glb
import { readFile } from 'node:fs/promises';

let core;
try {
  core = await import('@gltf-transform/core');
} catch (e) {
  console.log('SKIP: @gltf-transform/core is not installed (run: cd tests/consumers && npm install)');
  process.exit(77);
}
const path = process.argv[2];
if (!path) { console.error('usage: node gltf_transform.mjs ASSET.glb'); process.exit(2); }
const bytes = new Uint8Array(await readFile(path));
// Our own extension is unknown to glTF-Transform; it is reported through the logger, not an error.
const io = new core.NodeIO().setLogger(new core.Logger(core.Logger.Verbosity.ERROR));
const json = JSON.parse(new TextDecoder().decode(bytes.subarray(20, 20 + new DataView(bytes.buffer).getUint32(12, true))));
const ext = json.extensions.FACET_talking_head;
const doc = await io.readBinary(bytes);
const root = doc.getRoot();
const failures = [];
const check = (ok, what) => { if (!ok) failures.push(what); };
const meshes = root.listMeshes();
check(meshes.length === 2, 'two meshes (face, rigid)');
const face = meshes.find((m) => m.getName() === 'face');
check(face !== undefined, 'a mesh named face');
if (face) {
  const prim = face.listPrimitives()[0];
  check(prim.listTargets().length === ext.shape.modeCount, `${ext.shape.modeCount} morph targets`);
  check(prim.getAttribute('POSITION').getCount() === ext.shape.vertexCount, 'vertex count');
  check(prim.getAttribute('TEXCOORD_1') !== null, 'TEXCOORD_1');
  const names = face.getExtras().targetNames ?? [];
  check(names.length === ext.shape.modeCount, 'mesh.extras.targetNames per mode');
  for (const t of prim.listTargets()) {
    const mn = t.getAttribute('POSITION').getMin([]);
    check(mn.every(Number.isFinite), 'finite morph target min');
  }
}
const n = ext.prototypes.count;
check(root.listTextures().length === 2 * n + 4, `${2 * n + 4} images`);
for (const tex of root.listTextures()) {
  const size = tex.getSize();
  check(size !== null && size[0] > 0 && size[1] > 0, `image ${tex.getName()} has a readable size`);
}
check(root.listCameras().length === 2, 'two cameras');
if (failures.length) {
  for (const f of failures) console.error(`FAIL: expected ${f}`);
  process.exit(1);
}
console.log(`glTF-Transform ${core.VERSION}: ${meshes.length} meshes, ${root.listTextures().length} images, ${root.listCameras().length} cameras`);
