/*
 * What the three.js r187 peers share: base64 in and out, and a camera made from the
 * view and projection matrices toonshade used (16 numbers each, column-major).
 */
import * as THREE from 'three';

export function bytes(b64) {
	const s = atob(b64);
	const out = new Uint8Array(s.length);
	for (let i = 0; i < s.length; i++) out[i] = s.charCodeAt(i);
	return out.buffer;
}

export function base64(u8) {
	let s = '';
	const step = 0x8000;
	for (let i = 0; i < u8.length; i += step) s += String.fromCharCode.apply(null, u8.subarray(i, i + step));
	return btoa(s);
}

export function cameraFrom(view, projection) {
	const camera = new THREE.PerspectiveCamera();
	camera.matrixAutoUpdate = false;
	camera.matrixWorldAutoUpdate = false;
	camera.matrixWorldInverse.fromArray(view);
	camera.matrixWorld.copy(camera.matrixWorldInverse).invert();
	camera.matrix.copy(camera.matrixWorld);
	camera.projectionMatrix.fromArray(projection);
	camera.projectionMatrixInverse.copy(camera.projectionMatrix).invert();
	return camera;
}
