// The in-page half of the penumbra three.js peer: loads the scene with three's GLTFLoader and
// renders, with THREE.WebGLRenderer, what render.mjs asks for:
//
// - positions(): the world position of the surface seen through every pixel;
// - visibility(light, type, mapSize): the fraction of one light that reaches every pixel's
//   surface, as three's shadow map of that type and size says, measured as
//       lit with the light's shadow on / lit with it off
//   (red channel, both renders otherwise identical: one light, white Lambert, no ambient, no
//   tone mapping, linear output into a float render target), so that the light's intensity,
//   colour and units drop out of the ratio;
// - screenshot(...): one shaded frame on the page's canvas, for a person to look at.
//
// Every image goes back to node as base64 of a Float32Array, row 0 = the TOP of the image
// (penumbra's convention; WebGL's readPixels returns the bottom row first, so rows are flipped
// here). Everything a run chose (shadow cameras, biases, sides) is returned for meta.json.

import * as THREE from 'three';
import { GLTFLoader } from 'three/addons/loaders/GLTFLoader.js';

/** Which three.js constant each CLI shadow type names. */
const SHADOW_TYPES = {
	basic: THREE.BasicShadowMap,
	pcf: THREE.PCFShadowMap, // PCFSoftShadowMap is only an alias of it since r182
	vsm: THREE.VSMShadowMap,
};

/** The side every replaced material draws (and so what the camera and the shadow passes see). */
const MATERIAL_SIDE = THREE.FrontSide;

/** Spot cones as penumbra's: full intensity inside 0.8 of the half-angle. */
const SPOT_PENUMBRA = 0.2;

/** Where the unshadowed render is this dark or darker the ratio is undefined (NaN). */
const MIN_UNSHADOWED = 1e-6;

const S = {
	renderer: null,
	gl: null,
	scene: null,
	camera: null,
	width: 0,
	height: 0,
	target: null,       // the W x H float render target every measurement renders into
	targetType: null,   // THREE.FloatType, or HalfFloatType where float targets are unavailable
	bounds: null,       // THREE.Box3 the shadow cameras are fitted to
	lights: [],         // light specs, penumbra's extras format
	unshadowed: new Map(), // light index -> Float32Array (H*W) of the unshadowed red channel
	positionMaterial: null,
};

// ---------------------------------------------------------------------------------------------
// Set-up
// ---------------------------------------------------------------------------------------------

/**
 * Creates the renderer, loads the scene and builds the camera.
 * @param {object} cfg {width, height, camera (penumbra's camera JSON), glbUrl}
 * @returns {Promise<object>} what meta.json records about the set-up
 */
export async function init( cfg ) {

	const { width, height, camera: camJson, glbUrl, lightOffset } = cfg;
	S.width = width;
	S.height = height;
	const warnings = [];

	// --- renderer -------------------------------------------------------------------------
	const canvas = document.getElementById( 'view' );
	canvas.width = width;
	canvas.height = height;
	canvas.style.width = width + 'px';
	canvas.style.height = height + 'px';

	let renderer;
	try {

		renderer = new THREE.WebGLRenderer( { canvas, antialias: false, alpha: true, preserveDrawingBuffer: true } );

	} catch ( e ) {

		throw new Error( 'WebGL2 context creation failed: ' + ( e && e.message ? e.message : e ) );

	}

	renderer.setPixelRatio( 1 );
	renderer.setSize( width, height, false );
	renderer.outputColorSpace = THREE.LinearSRGBColorSpace;
	renderer.toneMapping = THREE.NoToneMapping;
	renderer.setClearColor( 0x000000, 0 ); // background: colour 0, alpha 0 (-> NaN everywhere)
	renderer.shadowMap.enabled = true;
	renderer.shadowMap.autoUpdate = true;
	S.renderer = renderer;
	S.gl = renderer.getContext();

	const gl = S.gl;
	const dbg = gl.getExtension( 'WEBGL_debug_renderer_info' );
	const rendererString = dbg ? gl.getParameter( dbg.UNMASKED_RENDERER_WEBGL ) : gl.getParameter( gl.RENDERER );
	const vendorString = dbg ? gl.getParameter( dbg.UNMASKED_VENDOR_WEBGL ) : gl.getParameter( gl.VENDOR );

	// --- float render target --------------------------------------------------------------
	const caps = renderer.capabilities;
	if ( renderer.extensions.has( 'EXT_color_buffer_float' ) && caps.textureTypeReadable( THREE.FloatType ) ) {

		S.targetType = THREE.FloatType;

	} else if ( caps.textureTypeReadable( THREE.HalfFloatType ) ) {

		S.targetType = THREE.HalfFloatType;
		warnings.push( 'FLOAT RENDER TARGETS UNAVAILABLE (no EXT_color_buffer_float): using HalfFloatType, visibility and positions carry only 11 significant bits' );

	} else {

		throw new Error( 'neither float nor half-float render targets are renderable/readable on this WebGL context' );

	}

	S.target = new THREE.WebGLRenderTarget( width, height, {
		type: S.targetType,
		format: THREE.RGBAFormat,
		minFilter: THREE.NearestFilter,
		magFilter: THREE.NearestFilter,
		generateMipmaps: false,
		depthBuffer: true,
		samples: 0,
	} );

	// --- scene ----------------------------------------------------------------------------
	let gltf;
	try {

		gltf = await new GLTFLoader().loadAsync( glbUrl );

	} catch ( e ) {

		throw new Error( 'GLTFLoader could not load the glb: ' + ( e && e.message ? e.message : e ) );

	}

	const json = gltf.parser.json;
	const sceneDef = json.scenes ? json.scenes[ json.scene || 0 ] : undefined;
	const extras = sceneDef && sceneDef.extras && sceneDef.extras.penumbra;

	// gltf.scene is a THREE.Group: put it in a THREE.Scene (overrideMaterial and the background
	// only apply to a Scene).
	const scene = new THREE.Scene();
	scene.background = null;
	scene.add( gltf.scene );
	scene.updateMatrixWorld( true );

	// The lights GLTFLoader made (KHR_lights_punctual): read as a fallback, then removed; every
	// measurement adds the one light it measures.
	const loaderLights = [];
	scene.traverse( ( o ) => { if ( o.isLight ) loaderLights.push( o ); } );

	if ( extras && Array.isArray( extras.lights ) && extras.lights.length > 0 ) {

		S.lights = extras.lights.map( ( l ) => ( { ...l } ) );
		S.lightSource = 'extras.penumbra.lights';

	} else {

		S.lights = loaderLights.map( specOfLoaderLight );
		S.lightSource = 'KHR_lights_punctual (GLTFLoader)';
		warnings.push( 'the glb has no extras.penumbra.lights: using the lights GLTFLoader created' );

	}

	for ( const l of loaderLights ) {

		if ( l.target && l.target.parent ) l.target.parent.remove( l.target );
		l.parent.remove( l );

	}

	if ( S.lights.length === 0 ) throw new Error( 'the scene has no lights' );

	// --light-offset: point and spot lights moved by a fixed vector (the work-around below).
	if ( lightOffset ) {

		for ( const l of S.lights ) {

			if ( l.kind === 'point' || l.kind === 'spot' ) {

				l.position_exported = l.position.slice();
				l.position = l.position.map( ( x, k ) => x + lightOffset[ k ] );

			}

		}

	}

	// Every drawable mesh: white Lambert, front faces only, casting and receiving shadows.
	let meshCount = 0, triangleCount = 0;
	const dropped = [];
	scene.traverse( ( o ) => {

		if ( o.isMesh ) {

			const flat = ! o.geometry.attributes.normal; // as GLTFLoader does for normal-less meshes
			const old = Array.isArray( o.material ) ? o.material : [ o.material ];
			old.forEach( ( m ) => m && m.dispose() );
			o.material = new THREE.MeshLambertMaterial( { color: 0xffffff, side: MATERIAL_SIDE, flatShading: flat } );
			o.castShadow = true;
			o.receiveShadow = true;
			meshCount ++;
			const g = o.geometry;
			triangleCount += ( g.index ? g.index.count : g.attributes.position.count ) / 3;

		} else if ( o.isLine || o.isPoints ) {

			o.visible = false;
			dropped.push( o.type );

		}

	} );
	if ( meshCount === 0 ) throw new Error( 'the scene has no meshes' );
	if ( dropped.length ) warnings.push( `hid ${dropped.length} non-mesh drawables (${[ ...new Set( dropped ) ].join( ', ' )})` );
	S.scene = scene;

	// World-space vertex positions, for the w = 0 check in lightPlaneVertices().
	const verts = [];
	scene.traverse( ( o ) => {

		if ( ! o.isMesh || ! o.visible ) return;
		const a = o.geometry.attributes.position, v = new THREE.Vector3();
		for ( let i = 0; i < a.count; i ++ ) verts.push( ...v.fromBufferAttribute( a, i ).applyMatrix4( o.matrixWorld ).toArray() );

	} );
	S.vertices = new Float64Array( verts );

	// The box the shadow cameras are fitted to: penumbra's, else the meshes'.
	if ( camJson.scene_bounds && camJson.scene_bounds.min && camJson.scene_bounds.max ) {

		S.bounds = new THREE.Box3( new THREE.Vector3( ...camJson.scene_bounds.min ), new THREE.Vector3( ...camJson.scene_bounds.max ) );
		S.boundsSource = 'camera.scene_bounds';

	} else {

		S.bounds = new THREE.Box3().setFromObject( scene, true );
		S.boundsSource = 'Box3.setFromObject(scene)';
		warnings.push( 'the camera JSON has no scene_bounds: fitting shadow cameras to the meshes\' box' );

	}

	const planeHits = S.lights.map( ( l ) => lightPlaneVertices( l ) );
	planeHits.forEach( ( n, i ) => {

		if ( n > 0 ) warnings.push( `light ${i} (${S.lights[ i ].kind}): ${n} mesh vertices lie on a plane through the light where its shadow camera has w = 0 ` +
			'(for a point light: the same x, y or z as the light); this GL implementation (ANGLE on SwiftShader) mis-clips the triangles around such vertices in the shadow pass and casts false shadows ' +
			'(e.g. on a ceiling right above the light); --light-offset 0.0013,0,0.0017 moves point and spot lights off those planes' );

	} );

	// --- camera ---------------------------------------------------------------------------
	const camera = new THREE.PerspectiveCamera( camJson.fov_y_deg, width / height, camJson.near, camJson.far );
	camera.position.fromArray( camJson.position );
	camera.up.fromArray( camJson.up );
	camera.lookAt( new THREE.Vector3().fromArray( camJson.target ) ); // a right-handed look-at
	camera.updateMatrixWorld( true );
	camera.updateProjectionMatrix();
	S.camera = camera;

	const check = { view_max_abs_diff: null, projection_max_abs_diff: null };
	if ( Array.isArray( camJson.view ) && camJson.view.length === 16 ) {

		check.view_max_abs_diff = maxAbsDiff( camera.matrixWorldInverse.elements, camJson.view );
		if ( ! ( check.view_max_abs_diff <= 1e-5 ) ) warnings.push( `camera view matrix differs from the camera JSON's "view" by ${check.view_max_abs_diff.toExponential( 3 )} (> 1e-5)` );

	} else {

		warnings.push( 'the camera JSON has no 16-float "view": the view matrix is not checked' );

	}
	if ( Array.isArray( camJson.projection ) && camJson.projection.length === 16 ) {

		// penumbra's projection maps depth to 0..1 (WebGPU), three's WebGL one to -1..1:
		// z_gl = 2 z_wgpu - w, i.e. row 2 becomes 2 * row 2 - row 3 (column-major elements).
		const p = camJson.projection.slice();
		for ( let c = 0; c < 4; c ++ ) p[ c * 4 + 2 ] = 2 * p[ c * 4 + 2 ] - p[ c * 4 + 3 ];
		check.projection_max_abs_diff = maxAbsDiff( camera.projectionMatrix.elements, p );
		const sameAspect = Math.abs( width / height - camJson.width / camJson.height ) < 1e-6;
		if ( sameAspect && ! ( check.projection_max_abs_diff <= 1e-4 ) ) warnings.push( `camera projection differs from the camera JSON's "projection" (converted to -1..1 depth) by ${check.projection_max_abs_diff.toExponential( 3 )}` );

	}

	return {
		three_revision: THREE.REVISION,
		renderer_string: rendererString,
		vendor_string: vendorString,
		webgl_version: gl.getParameter( gl.VERSION ),
		max_texture_size: caps.maxTextureSize,
		render_target_type: S.targetType === THREE.FloatType ? 'FloatType' : 'HalfFloatType',
		light_source: S.lightSource,
		lights: S.lights,
		light_offset: lightOffset || null,
		light_plane_vertices: planeHits,
		mesh_count: meshCount,
		triangle_count: triangleCount,
		bounds: { source: S.boundsSource, min: S.bounds.min.toArray(), max: S.bounds.max.toArray() },
		camera: {
			fov_y_deg: camera.fov, aspect: camera.aspect, near: camera.near, far: camera.far,
			position: camera.position.toArray(), up: camera.up.toArray(), target: camJson.target,
			...check,
		},
		warnings,
	};

}

/** A light GLTFLoader made, as a penumbra light spec (world position and travel direction). */
function specOfLoaderLight( l ) {

	const position = new THREE.Vector3().setFromMatrixPosition( l.matrixWorld );
	const direction = new THREE.Vector3( 0, 0, - 1 ); // glTF lights shine down their -Z
	if ( l.target ) {

		direction.setFromMatrixPosition( l.target.matrixWorld ).sub( position ).normalize();

	}

	const kind = l.isDirectionalLight ? 'directional' : l.isSpotLight ? 'spot' : 'point';
	return {
		kind,
		position: position.toArray(),
		direction: direction.toArray(),
		radius: 0,
		angular_radius_deg: 0,
		cone_angle_deg: l.isSpotLight ? THREE.MathUtils.radToDeg( l.angle ) : 0,
		intensity: l.intensity,
		color: l.color.toArray(),
	};

}

/**
 * How many mesh vertices lie (within 1e-6 of the bounds diagonal) on a plane through light `l`
 * on which one of its perspective shadow cameras has clip w = 0: the three axis planes through a
 * point light (its cube faces look down the axes), the plane through a spot light normal to its
 * direction. Triangles with such a vertex are clipped wrongly by SwiftShader (see init()).
 */
function lightPlaneVertices( l ) {

	if ( l.kind !== 'point' && l.kind !== 'spot' ) return 0;
	const eps = 1e-6 * Math.max( S.bounds.getSize( new THREE.Vector3() ).length(), 1e-3 );
	const [ px, py, pz ] = l.position;
	const d = new THREE.Vector3().fromArray( l.direction ).normalize();
	const V = S.vertices;
	let n = 0;
	for ( let i = 0; i < V.length; i += 3 ) {

		const x = V[ i ] - px, y = V[ i + 1 ] - py, z = V[ i + 2 ] - pz;
		if ( l.kind === 'point' ? ( Math.abs( x ) < eps || Math.abs( y ) < eps || Math.abs( z ) < eps ) : Math.abs( x * d.x + y * d.y + z * d.z ) < eps ) n ++;

	}

	return n;

}

function maxAbsDiff( a, b ) {

	let m = 0;
	for ( let i = 0; i < 16; i ++ ) m = Math.max( m, Math.abs( a[ i ] - b[ i ] ) );
	return m;

}

// ---------------------------------------------------------------------------------------------
// Lights and their shadow cameras
// ---------------------------------------------------------------------------------------------

/** The 8 corners of the fitting box. */
function boundsCorners() {

	const { min, max } = S.bounds;
	const out = [];
	for ( let i = 0; i < 8; i ++ ) {

		out.push( new THREE.Vector3( i & 1 ? max.x : min.x, i & 2 ? max.y : min.y, i & 4 ? max.z : min.z ) );

	}

	return out;

}

/**
 * A fresh three.js light for spec number `index`, added to the scene, its shadow camera fitted
 * to the scene bounds. White, intensity 1 (the visibility is a ratio), no distance falloff.
 * @returns {{light: THREE.Light, shadowCamera: object}}
 */
function addLight( index, mapSize ) {

	const spec = S.lights[ index ];
	const dir = new THREE.Vector3().fromArray( spec.direction ).normalize();
	const centre = S.bounds.getCenter( new THREE.Vector3() );
	const diag = Math.max( S.bounds.getSize( new THREE.Vector3() ).length(), 1e-3 );
	const corners = boundsCorners();
	let light, shadowCamera;

	if ( spec.kind === 'directional' ) {

		// A point one bounds-diagonal back along the light from the scene's centre: every corner
		// lies in front of it. Target at the centre.
		light = new THREE.DirectionalLight( 0xffffff, 1 );
		light.position.copy( centre ).addScaledVector( dir, - diag );
		light.target.position.copy( centre );

	} else if ( spec.kind === 'spot' ) {

		light = new THREE.SpotLight( 0xffffff, 1, 0, THREE.MathUtils.degToRad( spec.cone_angle_deg ), SPOT_PENUMBRA, 0 );
		light.position.fromArray( spec.position );
		light.target.position.copy( light.position ).add( dir );

	} else if ( spec.kind === 'point' ) {

		light = new THREE.PointLight( 0xffffff, 1, 0, 0 );
		light.position.fromArray( spec.position );

	} else {

		throw new Error( `light ${index}: unknown kind "${spec.kind}"` );

	}

	light.name = `light${index}`;
	light.shadow.mapSize.set( mapSize, mapSize );
	S.scene.add( light );
	if ( light.target ) S.scene.add( light.target );
	light.updateMatrixWorld( true );
	if ( light.target ) light.target.updateMatrixWorld( true );

	if ( spec.kind === 'directional' ) {

		// Orthographic box around the 8 bounds corners in the light camera's space (+1 % margin).
		const cam = light.shadow.camera;
		light.shadow.updateMatrices( light ); // places the camera at the light, looking at the target
		const lo = new THREE.Vector3( Infinity, Infinity, Infinity ), hi = new THREE.Vector3( - Infinity, - Infinity, - Infinity );
		for ( const c of corners ) {

			const v = c.clone().applyMatrix4( cam.matrixWorldInverse );
			lo.min( v );
			hi.max( v );

		}

		const m = hi.clone().sub( lo ).multiplyScalar( 0.01 );
		cam.left = lo.x - m.x;
		cam.right = hi.x + m.x;
		cam.bottom = lo.y - m.y;
		cam.top = hi.y + m.y;
		cam.near = - hi.z - m.z; // the camera looks down its -Z
		cam.far = - lo.z + m.z;
		cam.updateProjectionMatrix();
		shadowCamera = { kind: 'orthographic', left: cam.left, right: cam.right, top: cam.top, bottom: cam.bottom, near: cam.near, far: cam.far,
			light_position: light.position.toArray(), light_target: light.target.position.toArray() };

	} else {

		// Perspective (spot) or cube (point): far just past the farthest bounds corner, near 1 % of it.
		let farthest = 0;
		for ( const c of corners ) farthest = Math.max( farthest, c.distanceTo( light.position ) );
		const cam = light.shadow.camera;
		cam.far = farthest * 1.01;
		cam.near = cam.far * 0.01;
		cam.updateProjectionMatrix();
		if ( spec.kind === 'spot' ) light.shadow.updateMatrices( light ); // sets fov = 2 x angle, aspect
		shadowCamera = { kind: spec.kind === 'spot' ? 'perspective' : 'cube', fov_deg: cam.fov, aspect: cam.aspect, near: cam.near, far: cam.far,
			focus: spec.kind === 'spot' ? light.shadow.focus : undefined,
			light_position: light.position.toArray(), light_target: light.target ? light.target.position.toArray() : undefined };

	}

	return { light, shadowCamera };

}

function removeLight( light ) {

	if ( light.target ) S.scene.remove( light.target );
	S.scene.remove( light );
	light.dispose(); // frees the shadow map
	// a fresh light next time: make every material re-fetch its program for the new light state
	S.scene.traverse( ( o ) => { if ( o.isMesh ) o.material.needsUpdate = true; } );

}

// ---------------------------------------------------------------------------------------------
// Rendering and read-back
// ---------------------------------------------------------------------------------------------

/** Renders the scene into the float target and reads it back (RGBA, bottom row first). */
function renderToTarget() {

	S.renderer.setRenderTarget( S.target );
	S.renderer.clear( true, true, true );
	S.renderer.render( S.scene, S.camera );
	const n = S.width * S.height * 4;
	let rgba;
	if ( S.targetType === THREE.FloatType ) {

		rgba = new Float32Array( n );
		S.renderer.readRenderTargetPixels( S.target, 0, 0, S.width, S.height, rgba );

	} else {

		const half = new Uint16Array( n );
		S.renderer.readRenderTargetPixels( S.target, 0, 0, S.width, S.height, half );
		rgba = new Float32Array( n );
		for ( let i = 0; i < n; i ++ ) rgba[ i ] = THREE.DataUtils.fromHalfFloat( half[ i ] );

	}

	S.renderer.setRenderTarget( null );
	const err = S.gl.getError();
	if ( err !== S.gl.NO_ERROR ) throw new Error( `WebGL error 0x${err.toString( 16 )} while rendering/reading the float target` );
	return rgba;

}

/** Channel `c` of bottom-first RGBA pixels, as an H*W image with row 0 = top. */
function channelTopFirst( rgba, c ) {

	const { width: W, height: H } = S;
	const out = new Float32Array( W * H );
	for ( let y = 0; y < H; y ++ ) {

		const src = ( H - 1 - y ) * W * 4, dst = y * W;
		for ( let x = 0; x < W; x ++ ) out[ dst + x ] = rgba[ src + x * 4 + c ];

	}

	return out;

}

function toBase64( typed ) {

	const bytes = new Uint8Array( typed.buffer, typed.byteOffset, typed.byteLength );
	if ( typeof bytes.toBase64 === 'function' ) return bytes.toBase64();
	let s = '';
	for ( let i = 0; i < bytes.length; i += 0x8000 ) s += String.fromCharCode.apply( null, bytes.subarray( i, i + 0x8000 ) );
	return btoa( s );

}

/**
 * World positions of the visible surfaces: H x W x 3 float32, row 0 = top, NaN where the
 * background shows.
 */
export function positions() {

	if ( ! S.positionMaterial ) {

		S.positionMaterial = new THREE.ShaderMaterial( {
			side: MATERIAL_SIDE, // the same surfaces the shaded renders see
			vertexShader: /* glsl */`
				varying vec3 vWorld;
				void main() {
					vWorld = ( modelMatrix * vec4( position, 1.0 ) ).xyz;
					gl_Position = projectionMatrix * modelViewMatrix * vec4( position, 1.0 );
				}`,
			fragmentShader: /* glsl */`
				varying vec3 vWorld;
				void main() { gl_FragColor = vec4( vWorld, 1.0 ); }`,
		} );

	}

	const t0 = performance.now();
	S.scene.overrideMaterial = S.positionMaterial;
	let rgba;
	try {

		rgba = renderToTarget();

	} finally {

		S.scene.overrideMaterial = null;

	}

	const { width: W, height: H } = S;
	const out = new Float32Array( W * H * 3 );
	let covered = 0;
	for ( let y = 0; y < H; y ++ ) {

		const src = ( H - 1 - y ) * W * 4;
		for ( let x = 0; x < W; x ++ ) {

			const s = src + x * 4, d = ( y * W + x ) * 3;
			if ( rgba[ s + 3 ] > 0.5 ) {

				out[ d ] = rgba[ s ]; out[ d + 1 ] = rgba[ s + 1 ]; out[ d + 2 ] = rgba[ s + 2 ];
				covered ++;

			} else {

				out[ d ] = out[ d + 1 ] = out[ d + 2 ] = NaN;

			}

		}

	}

	return { b64: toBase64( out ), covered, ms: performance.now() - t0 };

}

/** The red channel of light `index`'s unshadowed render (H*W, top first), cached per light. */
function unshadowed( index ) {

	if ( S.unshadowed.has( index ) ) return { img: S.unshadowed.get( index ), ms: 0 };
	const t0 = performance.now();
	const { light } = addLight( index, 512 );
	light.castShadow = false;
	let img;
	try {

		img = channelTopFirst( renderToTarget(), 0 );

	} finally {

		removeLight( light );

	}

	S.unshadowed.set( index, img );
	return { img, ms: performance.now() - t0 };

}

/**
 * Visibility of light `index` under three's `type` shadow map of `mapSize`^2 texels.
 * @returns {object} {skipped, reason} or {b64, stats, shadow parameters, timings}
 */
export function visibility( index, type, mapSize ) {

	const spec = S.lights[ index ];
	if ( ! ( type in SHADOW_TYPES ) ) throw new Error( `unknown shadow type "${type}" (basic, pcf or vsm)` );
	if ( type === 'vsm' && spec.kind === 'point' ) {

		// WebGLShadowMap: "VSM shadow maps are not supported for PointLights".
		return { skipped: true, reason: 'three.js r' + THREE.REVISION + ' has no VSM shadow maps for point lights' };

	}

	const base = unshadowed( index );

	S.renderer.shadowMap.type = SHADOW_TYPES[ type ];
	const { light, shadowCamera } = addLight( index, mapSize );
	light.castShadow = true;
	const shadow = light.shadow;
	let rgba, ms;
	try {

		S.scene.traverse( ( o ) => { if ( o.isMesh ) o.material.needsUpdate = true; } );
		const t0 = performance.now();
		rgba = renderToTarget();
		ms = performance.now() - t0;

	} catch ( e ) {

		removeLight( light );
		throw e;

	}

	const params = {
		bias: shadow.bias,
		normalBias: shadow.normalBias,
		radius: shadow.radius,
		blurSamples: shadow.blurSamples,
		intensity: shadow.intensity,
		map_size: [ shadow.mapSize.x, shadow.mapSize.y ], // three may shrink it to MAX_TEXTURE_SIZE
		shadow_camera: shadowCamera,
		// the faces the depth pass draws: WebGLShadowMap flips FrontSide to BackSide except for VSM
		shadow_pass_side: type === 'vsm' ? sideName( MATERIAL_SIDE ) : sideName( { [ THREE.FrontSide ]: THREE.BackSide, [ THREE.BackSide ]: THREE.FrontSide, [ THREE.DoubleSide ]: THREE.DoubleSide }[ MATERIAL_SIDE ] ),
		light: {
			type: light.type,
			...( light.isSpotLight ? { angle_rad: light.angle, penumbra: light.penumbra } : {} ),
			...( light.isSpotLight || light.isPointLight ? { decay: light.decay, distance: light.distance } : {} ),
		},
	};
	removeLight( light );

	// visibility = shadowed / unshadowed, NaN where the unshadowed render is (near) black
	const lit = channelTopFirst( rgba, 0 );
	const vis = new Float32Array( lit.length );
	let defined = 0, ones = 0, zeros = 0, sum = 0;
	for ( let i = 0; i < vis.length; i ++ ) {

		const u = base.img[ i ];
		if ( u > MIN_UNSHADOWED ) {

			const v = lit[ i ] / u;
			vis[ i ] = v;
			defined ++;
			sum += v;
			if ( v === 1 ) ones ++;
			else if ( v === 0 ) zeros ++;

		} else {

			vis[ i ] = NaN;

		}

	}

	return {
		skipped: false,
		b64: toBase64( vis ),
		stats: { defined, exactly_one: ones, exactly_zero: zeros, mean: defined ? sum / defined : null },
		params,
		render_ms: ms,
		unshadowed_ms: base.ms,
	};

}

function sideName( s ) {

	return s === THREE.FrontSide ? 'FrontSide' : s === THREE.BackSide ? 'BackSide' : 'DoubleSide';

}

/**
 * Draws one shaded frame of light `index` (shadow `type`, `mapSize`) onto the page's canvas, for
 * a screenshot: intensity pi so that a lit white surface facing the light reads 1.
 */
export function screenshot( index, type, mapSize ) {

	const spec = S.lights[ index ];
	S.renderer.shadowMap.type = SHADOW_TYPES[ type === 'vsm' && spec.kind === 'point' ? 'pcf' : type ];
	const { light } = addLight( index, mapSize );
	light.intensity = Math.PI;
	light.castShadow = true;
	try {

		S.scene.traverse( ( o ) => { if ( o.isMesh ) o.material.needsUpdate = true; } );
		S.renderer.setRenderTarget( null );
		S.renderer.setClearColor( 0x202020, 1 );
		S.renderer.clear( true, true, true );
		S.renderer.render( S.scene, S.camera );

	} finally {

		S.renderer.setClearColor( 0x000000, 0 );
		removeLight( light );

	}

	return true;

}
