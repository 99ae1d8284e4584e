#!/usr/bin/env node
// Writes a small test scene for render.mjs, in the shape penumbra exports: a 10 x 10 ground
// plane and a unit box (its own node matrix: rotated 30 degrees about Y, standing on the
// ground), lights as KHR_lights_punctual nodes and as extras.penumbra.lights, a camera node,
// and the camera JSON beside it (view and WebGPU projection computed here by hand, so that
// render.mjs's matrix check compares against an independent look-at).
//
//   node tools/make-test-scene.mjs OUT_PREFIX [--lights directional,spot,point]
// -> OUT_PREFIX.glb, OUT_PREFIX.camera.json

import fs from 'node:fs';
import { parseArgs } from 'node:util';

const { values, positionals } = parseArgs( {
	allowPositionals: true,
	options: { lights: { type: 'string', default: 'directional' } },
} );
if ( positionals.length !== 1 ) {

	console.error( 'usage: node tools/make-test-scene.mjs OUT_PREFIX [--lights directional,spot,point]' );
	process.exit( 2 );

}

const prefix = positionals[ 0 ];

// --- small vector helpers ---------------------------------------------------------------------
const sub = ( a, b ) => a.map( ( x, i ) => x - b[ i ] );
const dot = ( a, b ) => a[ 0 ] * b[ 0 ] + a[ 1 ] * b[ 1 ] + a[ 2 ] * b[ 2 ];
const cross = ( a, b ) => [ a[ 1 ] * b[ 2 ] - a[ 2 ] * b[ 1 ], a[ 2 ] * b[ 0 ] - a[ 0 ] * b[ 2 ], a[ 0 ] * b[ 1 ] - a[ 1 ] * b[ 0 ] ];
const norm = ( a ) => { const l = Math.hypot( ...a ); return a.map( ( x ) => x / l ); };

/** Quaternion [x,y,z,w] turning (0,0,-1) (a glTF light's axis) onto the unit vector d. */
function quatFromMinusZ( d ) {

	const a = [ 0, 0, - 1 ];
	const c = dot( a, d );
	if ( c < - 0.999999 ) return [ 0, 1, 0, 0 ]; // half-turn about Y
	const axis = cross( a, d );
	const q = [ axis[ 0 ], axis[ 1 ], axis[ 2 ], 1 + c ];
	const l = Math.hypot( ...q );
	return q.map( ( x ) => x / l );

}

// --- geometry ---------------------------------------------------------------------------------
const ground = {
	positions: [ - 5, 0, - 5, - 5, 0, 5, 5, 0, 5, 5, 0, - 5 ],
	normals: [ 0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1, 0 ],
	indices: [ 0, 1, 2, 0, 2, 3 ],
};

function unitBox() {

	// 6 faces x 4 vertices, counter-clockwise seen from outside.
	const faces = [
		{ n: [ 1, 0, 0 ], u: [ 0, 0, - 1 ], v: [ 0, 1, 0 ] },
		{ n: [ - 1, 0, 0 ], u: [ 0, 0, 1 ], v: [ 0, 1, 0 ] },
		{ n: [ 0, 1, 0 ], u: [ 1, 0, 0 ], v: [ 0, 0, - 1 ] },
		{ n: [ 0, - 1, 0 ], u: [ 1, 0, 0 ], v: [ 0, 0, 1 ] },
		{ n: [ 0, 0, 1 ], u: [ 1, 0, 0 ], v: [ 0, 1, 0 ] },
		{ n: [ 0, 0, - 1 ], u: [ - 1, 0, 0 ], v: [ 0, 1, 0 ] },
	];
	const positions = [], normals = [], indices = [];
	for ( const { n, u, v } of faces ) {

		const base = positions.length / 3;
		for ( const [ su, sv ] of [ [ - 1, - 1 ], [ 1, - 1 ], [ 1, 1 ], [ - 1, 1 ] ] ) {

			for ( let k = 0; k < 3; k ++ ) positions.push( 0.5 * ( n[ k ] + su * u[ k ] + sv * v[ k ] ) );
			normals.push( ...n );

		}

		indices.push( base, base + 1, base + 2, base, base + 2, base + 3 );

	}

	return { positions, normals, indices };

}

const box = unitBox();
const boxAngle = Math.PI / 6;
// column-major: rotation about Y by 30 degrees, then up by 0.5 (standing on the ground)
const boxMatrix = [
	Math.cos( boxAngle ), 0, - Math.sin( boxAngle ), 0,
	0, 1, 0, 0,
	Math.sin( boxAngle ), 0, Math.cos( boxAngle ), 0,
	0, 0.5, 0, 1,
];

// --- lights -----------------------------------------------------------------------------------
const ALL_LIGHTS = {
	directional: { kind: 'directional', position: [ 0, 0, 0 ], direction: norm( [ 0.8, - 1, 0.1 ] ), radius: 0, angular_radius_deg: 0.27, cone_angle_deg: 0, intensity: 3, color: [ 1, 0.95, 0.9 ] },
	spot: { kind: 'spot', position: [ 2, 4, 2 ], direction: norm( [ - 2, - 4, - 2 ] ), radius: 0.05, angular_radius_deg: 0, cone_angle_deg: 35, intensity: 50, color: [ 1, 1, 1 ] },
	point: { kind: 'point', position: [ - 1.5, 3, 1.5 ], direction: [ 0, - 1, 0 ], radius: 0.05, angular_radius_deg: 0, cone_angle_deg: 30, intensity: 40, color: [ 1, 1, 1 ] },
};
const lights = values.lights.split( ',' ).map( ( k ) => {

	if ( ! ALL_LIGHTS[ k ] ) throw new Error( `unknown light "${k}"` );
	return ALL_LIGHTS[ k ];

} );

// --- camera -----------------------------------------------------------------------------------
const W = 640, H = 360;
const eye = [ 5, 4, 6 ], target = [ 0, 0.3, 0 ], up = [ 0, 1, 0 ];
const fovY = 45, near = 0.1, far = 40;

// right-handed look-at, column-major (glam's Mat4::look_at_rh)
const f = norm( sub( target, eye ) );
const s = norm( cross( f, up ) );
const u = cross( s, f );
const view = [
	s[ 0 ], u[ 0 ], - f[ 0 ], 0,
	s[ 1 ], u[ 1 ], - f[ 1 ], 0,
	s[ 2 ], u[ 2 ], - f[ 2 ], 0,
	- dot( s, eye ), - dot( u, eye ), dot( f, eye ), 1,
];
// WebGPU-style projection, depth 0..1 (glam's Mat4::perspective_rh)
const fy = 1 / Math.tan( ( fovY * Math.PI / 180 ) / 2 );
const projection = [
	fy / ( W / H ), 0, 0, 0,
	0, fy, 0, 0,
	0, 0, far / ( near - far ), - 1,
	0, 0, near * far / ( near - far ), 0,
];
const bounds = { min: [ - 5, 0, - 5 ], max: [ 5, 1, 5 ] };

// --- glTF -------------------------------------------------------------------------------------
const chunks = [];
let byteLength = 0;
const bufferViews = [], accessors = [];

function addAccessor( array, type, componentType, target, withMinMax ) {

	const TypedArray = componentType === 5126 ? Float32Array : Uint16Array;
	const bytes = Buffer.from( new TypedArray( array ).buffer );
	const pad = ( 4 - ( bytes.length % 4 ) ) % 4;
	bufferViews.push( { buffer: 0, byteOffset: byteLength, byteLength: bytes.length, target } );
	chunks.push( bytes, Buffer.alloc( pad ) );
	byteLength += bytes.length + pad;
	const comps = type === 'VEC3' ? 3 : 1;
	const acc = { bufferView: bufferViews.length - 1, componentType, count: array.length / comps, type };
	if ( withMinMax ) {

		acc.min = [ 0, 1, 2 ].map( ( k ) => Math.min( ...array.filter( ( _, i ) => i % 3 === k ) ) );
		acc.max = [ 0, 1, 2 ].map( ( k ) => Math.max( ...array.filter( ( _, i ) => i % 3 === k ) ) );

	}

	accessors.push( acc );
	return accessors.length - 1;

}

function addMesh( name, g ) {

	const POSITION = addAccessor( g.positions, 'VEC3', 5126, 34962, true );
	const NORMAL = addAccessor( g.normals, 'VEC3', 5126, 34962, false );
	const indices = addAccessor( g.indices, 'SCALAR', 5123, 34963, false );
	return { name, primitives: [ { attributes: { POSITION, NORMAL }, indices, material: 0 } ] };

}

const meshes = [ addMesh( 'ground', ground ), addMesh( 'box', box ) ];
const nodes = [
	{ name: 'ground', mesh: 0 },
	{ name: 'box', mesh: 1, matrix: boxMatrix },
	{ name: 'camera', camera: 0, matrix: ( () => {

		// the camera's world matrix: inverse of the view (rotation transposed)
		return [ s[ 0 ], s[ 1 ], s[ 2 ], 0, u[ 0 ], u[ 1 ], u[ 2 ], 0, - f[ 0 ], - f[ 1 ], - f[ 2 ], 0, ...eye, 1 ];

	} )() },
];
lights.forEach( ( l, i ) => {

	nodes.push( { name: `light${i}`, translation: l.kind === 'directional' ? undefined : l.position, rotation: quatFromMinusZ( l.direction ), extensions: { KHR_lights_punctual: { light: i } } } );

} );

const gltf = {
	asset: { version: '2.0', generator: 'penumbra peers/threejs tools/make-test-scene.mjs' },
	extensionsUsed: [ 'KHR_lights_punctual' ],
	extensions: {
		KHR_lights_punctual: {
			lights: lights.map( ( l ) => ( {
				type: l.kind,
				color: l.color,
				intensity: l.intensity,
				...( l.kind === 'spot' ? { spot: { innerConeAngle: 0.8 * l.cone_angle_deg * Math.PI / 180, outerConeAngle: l.cone_angle_deg * Math.PI / 180 } } : {} ),
			} ) ),
		},
	},
	scene: 0,
	scenes: [ {
		name: 'test',
		nodes: nodes.map( ( _, i ) => i ),
		extras: { penumbra: { version: 1, name: 'threejs-peer-test', ambient: 0, lights, objects: [ 'ground', 'box' ],
			camera: { position: eye, target, up, fov_y_deg: fovY, near, far } } },
	} ],
	nodes,
	meshes,
	materials: [ { name: 'grey', pbrMetallicRoughness: { baseColorFactor: [ 0.8, 0.8, 0.8, 1 ], metallicFactor: 0, roughnessFactor: 1 } } ],
	cameras: [ { type: 'perspective', perspective: { aspectRatio: W / H, yfov: fovY * Math.PI / 180, znear: near, zfar: far } } ],
	accessors,
	bufferViews,
	buffers: [ { byteLength } ],
};

// --- GLB container: header, JSON chunk (space-padded), BIN chunk (zero-padded) ------------------
let jsonBytes = Buffer.from( JSON.stringify( gltf ), 'utf8' );
jsonBytes = Buffer.concat( [ jsonBytes, Buffer.alloc( ( 4 - ( jsonBytes.length % 4 ) ) % 4, 0x20 ) ] );
const bin = Buffer.concat( chunks );
const header = Buffer.alloc( 12 );
header.writeUInt32LE( 0x46546c67, 0 ); // 'glTF'
header.writeUInt32LE( 2, 4 );
header.writeUInt32LE( 12 + 8 + jsonBytes.length + 8 + bin.length, 8 );
const chunkHeader = ( len, type ) => { const b = Buffer.alloc( 8 ); b.writeUInt32LE( len, 0 ); b.writeUInt32LE( type, 4 ); return b; };
fs.writeFileSync( prefix + '.glb', Buffer.concat( [ header, chunkHeader( jsonBytes.length, 0x4e4f534a ), jsonBytes, chunkHeader( bin.length, 0x004e4942 ), bin ] ) );

fs.writeFileSync( prefix + '.camera.json', JSON.stringify( {
	width: W, height: H, position: eye, target, up, fov_y_deg: fovY, near, far, view, projection, scene_bounds: bounds,
}, null, 2 ) + '\n' );
console.log( `wrote ${prefix}.glb (${lights.map( ( l ) => l.kind ).join( ', ' )}) and ${prefix}.camera.json` );
