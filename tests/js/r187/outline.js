/*
 * The peer for toonshade's line engine: three.js r187's OutlineEffect (the
 * inverted-hull outline of examples/jsm/effects/OutlineEffect.js) drawing a
 * mesh in flat white on white, from exactly the camera toonshade used (its
 * model, view and projection matrices are passed in), so that every dark pixel
 * of the canvas is a line pixel of three.js.
 *
 * window.outlineApp.render({positions, normals, indices (base64 little-endian
 * float32 / float32 / uint32), model, view, projection (16 numbers each,
 * column-major), width, height, thickness}) -> {ok, image (base64 RGBA from
 * readPixels, row 0 = bottom), revision}. tests/outline_reference.py drives it.
 */
import * as THREE from 'three';
import { base64, bytes, cameraFrom } from './common.js';
import { OutlineEffect } from 'three/addons/effects/OutlineEffect.js';

const renderer = new THREE.WebGLRenderer({ antialias: false, preserveDrawingBuffer: true });
renderer.setPixelRatio(1);
renderer.setClearColor(0xffffff, 1);
document.body.appendChild(renderer.domElement);

window.outlineApp = {
	ready: true,
	revision: THREE.REVISION,
	render(o) {
		try {
			renderer.setSize(o.width, o.height, false);
			const geometry = new THREE.BufferGeometry();
			geometry.setAttribute('position', new THREE.BufferAttribute(new Float32Array(bytes(o.positions)), 3));
			geometry.setAttribute('normal', new THREE.BufferAttribute(new Float32Array(bytes(o.normals)), 3));
			geometry.setIndex(new THREE.BufferAttribute(new Uint32Array(bytes(o.indices)), 1));
			const material = new THREE.MeshBasicMaterial({ color: 0xffffff });
			const mesh = new THREE.Mesh(geometry, material);
			mesh.matrixAutoUpdate = false;
			mesh.matrix.fromArray(o.model);
			const scene = new THREE.Scene();
			scene.background = new THREE.Color(0xffffff);
			scene.add(mesh);
			scene.updateMatrixWorld(true);
			const camera = cameraFrom(o.view, o.projection);
			const effect = new OutlineEffect(renderer, { defaultThickness: o.thickness, defaultColor: [0, 0, 0] });
			effect.render(scene, camera);
			const gl = renderer.getContext();
			const pixels = new Uint8Array(o.width * o.height * 4);
			gl.readPixels(0, 0, o.width, o.height, gl.RGBA, gl.UNSIGNED_BYTE, pixels);
			geometry.dispose();
			material.dispose();
			return { ok: true, image: base64(pixels), revision: THREE.REVISION };
		} catch (e) {
			return { ok: false, error: String(e && e.stack || e) };
		}
	},
};
