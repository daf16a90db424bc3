/*
 * The peer for toonshade's animation clips: three.js r187's GLTFLoader and
 * AnimationMixer play a glTF's clip, and the posed scene is drawn flat white
 * on black from exactly the camera toonshade used (view and projection
 * passed in; toonshade's posed meshes are in world space, three.js's scene
 * carries its own node transforms), so the white pixels are three.js's
 * coverage of the model at that time.
 *
 * window.clipApp.render({glb (base64), clip (name), times [s], view,
 * projection (16 numbers each, column-major), width, height}) ->
 * {ok, images: [base64 RGBA from readPixels, row 0 = bottom], revision}.
 * tests/clip_reference.py drives it.
 */
import * as THREE from 'three';
import { base64, bytes, cameraFrom } from './common.js';
import { GLTFLoader } from 'three/addons/loaders/GLTFLoader.js';

const renderer = new THREE.WebGLRenderer({ antialias: false, preserveDrawingBuffer: true });
renderer.setPixelRatio(1);
document.body.appendChild(renderer.domElement);

window.clipApp = {
	ready: true,
	revision: THREE.REVISION,
	async render(o) {
		try {
			renderer.setSize(o.width, o.height, false);
			const gltf = await new GLTFLoader().parseAsync(bytes(o.glb), '');
			const scene = new THREE.Scene();                 // (the loader's scene is a Group)
			scene.add(gltf.scene);
			gltf.scene.traverse((obj) => { obj.frustumCulled = false; });
			scene.overrideMaterial = new THREE.MeshBasicMaterial({ color: 0xffffff })   // one-sided, as glTF says without doubleSided;
			scene.background = new THREE.Color(0x000000);
			const clip = gltf.animations.find((c) => c.name === o.clip) || gltf.animations[o.index];
			const mixer = new THREE.AnimationMixer(gltf.scene);
			const action = mixer.clipAction(clip);
			action.setLoop(THREE.LoopOnce, 1);           // a time past the end holds the last pose, as toonshade's
			action.clampWhenFinished = true;
			action.play();
			const camera = cameraFrom(o.view, o.projection);
			const gl = renderer.getContext();
			const images = [];
			for (const t of o.times) {
				action.reset();                                  // (a finished action holds: times may go back)
				action.play();
				mixer.setTime(t);
				scene.updateMatrixWorld(true);
				renderer.render(scene, camera);
				const pixels = new Uint8Array(o.width * o.height * 4);
				gl.readPixels(0, 0, o.width, o.height, gl.RGBA, gl.UNSIGNED_BYTE, pixels);
				images.push(base64(pixels));
			}
			return { ok: true, images, revision: THREE.REVISION };
		} catch (e) {
			return { ok: false, error: String(e && e.stack || e) };
		}
	},
};
