// Load three.js JSON format 3 models with three.js r73's own JSONLoader and
// dump what r73 renders, per triangle corner, for tests/test_threejs_r73.py.
//
//   node r73_load.js INPUT.json OUTPUT.json
//
// INPUT is a JSON list of {"path": file} or {"model": {...format 3...}}.
// OUTPUT is a list, one entry per input: {"triangles", "position", "normal",
// "color", "uv": [layer...], "material": [...]} (flat arrays, corner order =
// triangle order), or {"error": message}.
'use strict';
const fs = require('fs');
const path = require('path');
const THREE = require(path.join(__dirname, 'node_modules', 'three', 'three.js'));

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

const [input, output] = process.argv.slice(2);
const items = JSON.parse(fs.readFileSync(input, 'utf8'));
const results = items.map((item) => {
  try {
    const json = item.path !== undefined ? JSON.parse(fs.readFileSync(item.path, 'utf8')) : item.model;
    return dump(json);
  } catch (e) {
    return { error: String(e && e.stack || e) };
  }
});
fs.writeFileSync(output, JSON.stringify(results));
