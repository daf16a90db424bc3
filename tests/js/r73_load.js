// Load three.js JSON format 3 models with three.js r73's own JSONLoader and
// dump what r73 renders, per triangle corner, for tests/test_threejs_r73.py.
//
//   node r73_load.js INPUT.json OUTPUT.json
//
// INPUT is a JSON list of {"path": file} or {"model": {...format 3...}}.
// OUTPUT is a list, one entry per input: {"triangles", "position", "normal",
// "color", "uv": [layer...], "material": [...]} (flat arrays, corner order =
// triangle order), or {"error": message}.
//
//   node r73_load.js --scene INPUT.json OUTPUT.json
//
// Format 4: for each input model, builds a scene with r73 (nested transforms,
// Euler orders, a mirror, a hidden subtree; the model as Geometry, as
// non-indexed and as indexed BufferGeometry), exports it with r73's
// Object3D.toJSON, loads that back with r73's ObjectLoader and dumps the
// visible meshes' world-space corners: {"object_json", "position", "normal",
// "triangles", "mirrored": [per triangle]}.
'use strict';
const fs = require('fs');
const path = require('path');
// three.js r73 itself, evaluated with `self` = the global object: the bundle
// starts with `var self = self || {}`, and BufferGeometryLoader finds typed
// array constructors as self[type].
const THREE = (() => {
  const file = path.join(__dirname, 'node_modules', 'three', 'three.js');
  const module = { exports: {} };
  new Function('self', 'module', 'exports', fs.readFileSync(file, 'utf8'))(globalThis, module, module.exports);
  return module.exports.REVISION ? module.exports : globalThis.THREE;
})();
if (THREE.REVISION !== '73') throw new Error('expected three.js r73, got ' + THREE.REVISION);

console.warn = () => {};   // r73 warns about missing UVs per face; not an error here

function dump(json) {
  const geometry = new THREE.JSONLoader().parse(json, '').geometry;
  const buffer = new THREE.BufferGeometry().fromGeometry(geometry);
  const out = {
    triangles: geometry.faces.length,
    position: Array.from(buffer.attributes.position.array),
    normal: Array.from(buffer.attributes.normal.array),
    color: Array.from(buffer.attributes.color.array),
    material: geometry.faces.map((f) => f.materialIndex),
    uv: [],
  };
  // Layers 0 and 1 as the BufferGeometry has them ('uv', 'uv2'); further
  // layers straight from geometry.faceVertexUvs (missing faces -> 0, 0 as
  // DirectGeometry does for the first two).
  const layers = geometry.faceVertexUvs;
  for (let i = 0; i < layers.length; i++) {
    if (!layers[i] || layers[i].length === 0) continue;
    if (i === 0 && buffer.attributes.uv) { out.uv.push(Array.from(buffer.attributes.uv.array)); continue; }
    if (i === 1 && buffer.attributes.uv2) { out.uv.push(Array.from(buffer.attributes.uv2.array)); continue; }
    const flat = new Float32Array(geometry.faces.length * 6);
    for (let f = 0; f < geometry.faces.length; f++) {
      const uvs = layers[i][f];
      if (uvs === undefined) continue;
      for (let k = 0; k < 3; k++) { flat[f * 6 + k * 2] = uvs[k].x; flat[f * 6 + k * 2 + 1] = uvs[k].y; }
    }
    out.uv.push(Array.from(flat));
  }
  return out;
}

function buildScene(json) {
  const loaded = new THREE.JSONLoader().parse(json, '');
  const geometry = loaded.geometry;
  const material = loaded.materials && loaded.materials.length > 1
    ? new THREE.MultiMaterial(loaded.materials)
    : new THREE.MeshLambertMaterial({ color: 0x336699, name: 'single' });
  const flat = new THREE.BufferGeometry().fromGeometry(geometry);
  const indexed = new THREE.BufferGeometry();
  const pos = new Float32Array(geometry.vertices.length * 3);
  geometry.vertices.forEach((v, i) => { pos[i * 3] = v.x; pos[i * 3 + 1] = v.y; pos[i * 3 + 2] = v.z; });
  const idx = new Uint32Array(geometry.faces.length * 3);
  geometry.faces.forEach((f, i) => { idx[i * 3] = f.a; idx[i * 3 + 1] = f.b; idx[i * 3 + 2] = f.c; });
  indexed.addAttribute('position', new THREE.BufferAttribute(pos, 3));
  indexed.setIndex(new THREE.BufferAttribute(idx, 1));
  indexed.computeVertexNormals();

  const scene = new THREE.Scene();
  scene.rotation.set(0.2, -0.4, 0.1);
  const group = new THREE.Group();
  group.position.set(1, 2, 3);
  group.rotation.set(0.3, 0.5, 0.1, 'YXZ');
  group.scale.set(1, 2, 0.5);
  scene.add(group);
  const m1 = new THREE.Mesh(geometry, material);
  group.add(m1);
  const m2 = new THREE.Mesh(flat, new THREE.MeshLambertMaterial({ color: 0xff8000, name: 'orange' }));
  m2.scale.set(-1, 1, 1);              // mirror
  m2.position.set(0, -1, 0);
  group.add(m2);
  const m3 = new THREE.Mesh(indexed, new THREE.MeshLambertMaterial({ color: 0x00ff00, name: 'green' }));
  m3.position.set(-2, 0, 1);
  m3.rotation.set(1.0, 0.2, -0.7, 'ZYX');
  scene.add(m3);
  const hidden = new THREE.Group();
  hidden.visible = false;
  hidden.add(new THREE.Mesh(flat, new THREE.MeshLambertMaterial()));
  scene.add(hidden);
  return scene;
}

function dumpScene(objectJson) {
  const scene = new THREE.ObjectLoader().parse(objectJson);
  scene.updateMatrixWorld(true);
  const position = [], normal = [], mirrored = [], material = [];
  let triangles = 0;
  const visit = (object) => {
    if (object.visible === false) return;
    if (object instanceof THREE.Mesh) {
      let g = object.geometry;
      const faceMaterials = g instanceof THREE.Geometry ? g.faces.map((f) => f.materialIndex) : null;
      if (g instanceof THREE.Geometry) g = new THREE.BufferGeometry().fromGeometry(g);
      const nm = new THREE.Matrix3().getNormalMatrix(object.matrixWorld);
      const mirror = object.matrixWorld.determinant() < 0;
      const p = g.attributes.position, n = g.attributes.normal;
      const count = g.index ? g.index.count : p.count;
      const names = object.material.materials ? object.material.materials.map((m) => m.name) : null;
      for (let t = 0; t < count / 3; t++) {
        const order = mirror ? [0, 2, 1] : [0, 1, 2];
        for (const k of order) {
          const i = g.index ? g.index.array[t * 3 + k] : t * 3 + k;
          const v = new THREE.Vector3(p.array[i * 3], p.array[i * 3 + 1], p.array[i * 3 + 2]).applyMatrix4(object.matrixWorld);
          const w = new THREE.Vector3(n.array[i * 3], n.array[i * 3 + 1], n.array[i * 3 + 2]).applyMatrix3(nm).normalize();
          position.push(v.x, v.y, v.z);
          normal.push(w.x, w.y, w.z);
        }
        mirrored.push(mirror);
        material.push(names ? names[faceMaterials ? faceMaterials[t] : 0] : object.material.name);
        triangles++;
      }
    }
    object.children.forEach(visit);
  };
  visit(scene);
  return { position, normal, mirrored, material, triangles };
}

let args = process.argv.slice(2);
const sceneMode = args[0] === '--scene';
if (sceneMode) args = args.slice(1);
const [input, output] = args;
const items = JSON.parse(fs.readFileSync(input, 'utf8'));
const results = items.map((item) => {
  try {
    const json = item.path !== undefined ? JSON.parse(fs.readFileSync(item.path, 'utf8')) : item.model;
    if (!sceneMode) return dump(json);
    const objectJson = JSON.parse(JSON.stringify(buildScene(json).toJSON()));
    return Object.assign({ object_json: objectJson }, dumpScene(objectJson));
  } catch (e) {
    return { error: String(e && e.stack || e) };
  }
});
fs.writeFileSync(output, JSON.stringify(results));
