/*
 * The thesis application's rendering pipeline, reproduced with three.js r73
 * (three@0.73.0), so that toonshade's images can be checked against what the
 * original application showed.  ../shared/docs/thesis.md section 3 is the
 * specification; this file follows it line by line:
 *
 *   - WebGLRenderer: antialias off, preserveDrawingBuffer on, a canvas without
 *     an alpha channel (r73's default), clear colour #eeeefa;
 *   - the scene camera: a 45 degree PerspectiveCamera, near 1, far 10000, at
 *     (0, 1, 2.5) looking at the origin;
 *   - the model: new THREE.JSONLoader().parse(json) in a THREE.Mesh, as stored
 *     (no re-centring), turned `yaw` radians about its own vertical axis;
 *   - one ShaderMaterial with the user's two shaders and the uniforms pass,
 *     tNormal, tToon, aspect; tNormal/tToon are 1x1 dummies in passes 1-2;
 *   - passes 1 and 2 draw the model into RGBA8 WebGLRenderTargets of the
 *     canvas size (linear filtering, clamp to edge);
 *   - pass 3 draws, with the same material, a PlaneGeometry of the canvas size
 *     (uv 0..1 across it) through an OrthographicCamera (left/right -+w/2,
 *     top/bottom +-h/2, near 1, far 10000, at z = 1) onto the canvas.
 *
 * The page exposes window.r73app; tests/r73_reference.py drives it with
 * Playwright and reads the pixels back.
 */
(function () {
	'use strict';

	var app = {
		ready: false,
		revision: THREE.REVISION,
		log: [],          // console warnings/errors three.js printed (shader errors land here)
		renderer: null,
		width: 0,
		height: 0
	};
	window.r73app = app;

	// three.js r73 reports shader compile/link errors only on the console:
	// keep them, so that a failed program cannot pass for a rendered image.
	['warn', 'error'].forEach(function (level) {
		var original = console[level].bind(console);
		console[level] = function () {
			var parts = Array.prototype.slice.call(arguments).map(function (a) {
				return (a instanceof Error) ? a.message : String(a);
			});
			app.log.push(level + ': ' + parts.join(' '));
			original.apply(null, arguments);
		};
	});

	var CLEAR_COLOR = 0xeeeefa;

	function ensureRenderer(width, height) {
		if (app.renderer === null) {
			// r73's defaults: alpha false (the canvas has no alpha channel),
			// depth true, stencil true, premultipliedAlpha true.
			app.renderer = new THREE.WebGLRenderer({ antialias: false, preserveDrawingBuffer: true });
			app.renderer.setClearColor(CLEAR_COLOR);      // alpha 1 (r73: undefined alpha means 1)
			document.body.appendChild(app.renderer.domElement);
		}
		if (width !== app.width || height !== app.height) {
			app.renderer.setPixelRatio(1);
			app.renderer.setSize(width, height);
			app.width = width;
			app.height = height;
		}
		return app.renderer;
	}

	function toBase64(bytes) {
		var chunk = 0x8000, text = '';
		for (var i = 0; i < bytes.length; i += chunk) {
			text += String.fromCharCode.apply(null, bytes.subarray(i, i + chunk));
		}
		return btoa(text);
	}

	function makeTarget(width, height) {
		return new THREE.WebGLRenderTarget(width, height, {
			wrapS: THREE.ClampToEdgeWrapping,
			wrapT: THREE.ClampToEdgeWrapping,
			magFilter: THREE.LinearFilter,
			minFilter: THREE.LinearFilter,
			format: THREE.RGBAFormat,
			type: THREE.UnsignedByteType
		});
	}

	function makeDummy() {
		var texture = new THREE.DataTexture(new Uint8Array([0, 0, 0, 255]), 1, 1, THREE.RGBAFormat,
			THREE.UnsignedByteType, undefined, THREE.ClampToEdgeWrapping, THREE.ClampToEdgeWrapping,
			THREE.LinearFilter, THREE.LinearFilter);
		texture.needsUpdate = true;
		return texture;
	}

	/*
	 * opts: {model: JSON text or object, vertexShader, fragmentShader,
	 *        width, height, yaw (radians, default 0), passes (bool: also read
	 *        back the pass-1 and pass-2 render targets)}
	 * returns {ok, error, width, height, image (base64 RGBA, row 0 = bottom),
	 *          pass1, pass2 (same, when asked), gl: {...}, info: {...}, log: [...]}
	 */
	app.render = function (opts) {
		var logStart = app.log.length;
		var result = { ok: false, error: null, width: opts.width, height: opts.height };
		var disposables = [];
		try {
			var width = opts.width, height = opts.height;
			var renderer = ensureRenderer(width, height);
			var gl = renderer.getContext();
			var debugInfo = gl.getExtension('WEBGL_debug_renderer_info');
			result.gl = {
				version: gl.getParameter(gl.VERSION),
				renderer: debugInfo ? gl.getParameter(debugInfo.UNMASKED_RENDERER_WEBGL) : gl.getParameter(gl.RENDERER),
				contextAlpha: gl.getContextAttributes().alpha,
				antialias: gl.getContextAttributes().antialias,
				drawingBufferWidth: gl.drawingBufferWidth,
				drawingBufferHeight: gl.drawingBufferHeight,
				alphaBits: gl.getParameter(gl.ALPHA_BITS)
			};

			var json = (typeof opts.model === 'string') ? JSON.parse(opts.model) : opts.model;
			var parsed = new THREE.JSONLoader().parse(json);
			disposables.push(parsed.geometry);

			var dummy = makeDummy();
			disposables.push(dummy);
			var uniforms = {
				pass: { type: 'i', value: 1 },
				tNormal: { type: 't', value: dummy },
				tToon: { type: 't', value: dummy },
				aspect: { type: 'v2', value: new THREE.Vector2(width, height) }
			};
			var material = new THREE.ShaderMaterial({
				uniforms: uniforms,
				vertexShader: opts.vertexShader,
				fragmentShader: opts.fragmentShader
			});
			disposables.push(material);

			var scene = new THREE.Scene();
			var camera = new THREE.PerspectiveCamera(45, width / height, 1, 10000);
			camera.position.set(0, 1, 2.5);
			camera.lookAt(new THREE.Vector3(0, 0, 0));
			var mesh = new THREE.Mesh(parsed.geometry, material);
			mesh.rotation.y = opts.yaw || 0;
			scene.add(mesh);

			var depthTarget = makeTarget(width, height);
			var toonTarget = makeTarget(width, height);
			disposables.push(depthTarget, toonTarget);

			// pass 1: depth into a texture
			uniforms.pass.value = 1;
			renderer.render(scene, camera, depthTarget, true);
			var faces1 = renderer.info.render.faces;

			// pass 2: the shading into a texture
			uniforms.pass.value = 2;
			renderer.render(scene, camera, toonTarget, true);

			// pass 3: a plane of the canvas's size through an orthographic camera
			uniforms.pass.value = 3;
			uniforms.tNormal.value = depthTarget.texture;
			uniforms.tToon.value = toonTarget.texture;
			var planeGeometry = new THREE.PlaneGeometry(width, height);
			disposables.push(planeGeometry);
			var planeScene = new THREE.Scene();
			planeScene.add(new THREE.Mesh(planeGeometry, material));
			var ortho = new THREE.OrthographicCamera(-width / 2, width / 2, height / 2, -height / 2, 1, 10000);
			ortho.position.z = 1;
			renderer.render(planeScene, ortho);
			var faces3 = renderer.info.render.faces;

			var pixels = new Uint8Array(width * height * 4);
			gl.readPixels(0, 0, width, height, gl.RGBA, gl.UNSIGNED_BYTE, pixels);
			result.image = toBase64(pixels);

			if (opts.passes) {
				var buffer = new Uint8Array(width * height * 4);
				renderer.readRenderTargetPixels(depthTarget, 0, 0, width, height, buffer);
				result.pass1 = toBase64(buffer);
				renderer.readRenderTargetPixels(toonTarget, 0, 0, width, height, buffer);
				result.pass2 = toBase64(buffer);
			}

			// the program pass 3 ran with is still current: was it linked?
			var program = gl.getParameter(gl.CURRENT_PROGRAM);
			result.info = {
				revision: THREE.REVISION,
				vertices: parsed.geometry.vertices.length,
				faces: parsed.geometry.faces.length,
				facesDrawnPass1: faces1,
				facesDrawnPass3: faces3,
				programLinked: !!(program && gl.getProgramParameter(program, gl.LINK_STATUS)),
				glError: gl.getError()
			};
			result.ok = true;
		} catch (e) {
			result.error = (e && e.stack) ? e.stack : String(e);
		} finally {
			disposables.forEach(function (d) { d.dispose(); });
		}
		result.log = app.log.slice(logStart);
		return result;
	};

	app.ready = true;
})();
