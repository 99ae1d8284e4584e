#!/usr/bin/env node
// penumbra's three.js peer: renders a penumbra glTF export with three.js's WebGLRenderer in
// headless Chromium (WebGL2 on SwiftShader) and writes, per light and per shadow-map type and
// size, the fraction of the light that reaches the surface seen through every pixel.
//
//   node peers/threejs/render.mjs --glb SCENE.glb --camera CAMERA.json --out DIR
//        [--types basic,pcf,vsm] [--map-sizes 512,2048] [--width W --height H]
//        [--light-offset X,Y,Z] [--screenshot]
//
// Writes
//   DIR/position.npy                            (H, W, 3) float32: world position, NaN = background
//   DIR/<type>-<size>/light<i>/visibility.npy   (H, W) float32: shadowed / unshadowed, NaN where
//                                               the light does not reach the surface at all
//   DIR/meta.json                               every choice and parameter, and the timings
//   DIR/screenshot-light<i>.png                 (with --screenshot) a shaded frame per light
// Row 0 of every image is the top of the picture (penumbra's convention).
//
// The page (page/index.html, page/peer.mjs), three's modules and the scene are served from a
// local HTTP server on 127.0.0.1; nothing is fetched from anywhere else.

import fs from 'node:fs';
import http from 'node:http';
import os from 'node:os';
import path from 'node:path';
import { fileURLToPath } from 'node:url';
import { parseArgs } from 'node:util';
import puppeteer from 'puppeteer-core';
import { writeNpyFloat32 } from './lib/npy.mjs';

const HERE = path.dirname( fileURLToPath( import.meta.url ) );
const THREE_DIR = path.join( HERE, 'node_modules', 'three' );
const PAGE_DIR = path.join( HERE, 'page' );
const CHROMIUM = '/usr/bin/chromium';

const USAGE = 'usage: node render.mjs --glb SCENE.glb --camera CAMERA.json --out DIR [--types basic,pcf,vsm] [--map-sizes 512,2048] [--width W --height H] [--light-offset X,Y,Z] [--screenshot]';

/** A failure with a one-line message for the user. */
class Fail extends Error {}

// ---------------------------------------------------------------------------------------------
// Command line
// ---------------------------------------------------------------------------------------------

function parseCli( argv ) {

	let values;
	try {

		( { values } = parseArgs( {
			args: argv,
			options: {
				glb: { type: 'string' },
				camera: { type: 'string' },
				out: { type: 'string' },
				types: { type: 'string', default: 'basic,pcf,vsm' },
				'map-sizes': { type: 'string', default: '512,2048' },
				width: { type: 'string' },
				height: { type: 'string' },
				'light-offset': { type: 'string' },
				screenshot: { type: 'boolean', default: false },
				help: { type: 'boolean', short: 'h', default: false },
			},
			strict: true,
		} ) );

	} catch ( e ) {

		throw new Fail( `${e.message}; ${USAGE}` );

	}

	if ( values.help ) {

		console.log( USAGE );
		process.exit( 0 );

	}

	for ( const k of [ 'glb', 'camera', 'out' ] ) if ( ! values[ k ] ) throw new Fail( `--${k} is required; ${USAGE}` );
	for ( const k of [ 'glb', 'camera' ] ) {

		if ( ! fs.existsSync( values[ k ] ) || ! fs.statSync( values[ k ] ).isFile() ) throw new Fail( `--${k}: no such file: ${values[ k ]}` );

	}

	const types = values.types.split( ',' ).map( ( s ) => s.trim().toLowerCase() ).filter( Boolean );
	for ( const t of types ) if ( ! [ 'basic', 'pcf', 'vsm' ].includes( t ) ) throw new Fail( `--types: unknown shadow type "${t}" (basic, pcf, vsm)` );
	if ( types.length === 0 ) throw new Fail( '--types: no shadow type given' );

	const mapSizes = values[ 'map-sizes' ].split( ',' ).map( ( s ) => s.trim() ).filter( Boolean ).map( Number );
	for ( const s of mapSizes ) if ( ! Number.isInteger( s ) || s < 1 || s > 16384 ) throw new Fail( `--map-sizes: not a map size: ${s}` );
	if ( mapSizes.length === 0 ) throw new Fail( '--map-sizes: no size given' );

	let lightOffset = null;
	if ( values[ 'light-offset' ] !== undefined ) {

		lightOffset = values[ 'light-offset' ].split( ',' ).map( Number );
		if ( lightOffset.length !== 3 || ! lightOffset.every( Number.isFinite ) ) throw new Fail( `--light-offset: not 3 numbers: ${values[ 'light-offset' ]}` );

	}

	return { ...values, types, mapSizes, lightOffset };

}

function readCamera( file ) {

	let cam;
	try {

		cam = JSON.parse( fs.readFileSync( file, 'utf8' ) );

	} catch ( e ) {

		throw new Fail( `--camera: cannot read ${file} as JSON: ${e.message}` );

	}

	const vec3 = ( k ) => Array.isArray( cam[ k ] ) && cam[ k ].length === 3 && cam[ k ].every( Number.isFinite );
	for ( const k of [ 'position', 'target', 'up' ] ) if ( ! vec3( k ) ) throw new Fail( `--camera: "${k}" must be 3 numbers` );
	for ( const k of [ 'fov_y_deg', 'near', 'far' ] ) if ( ! ( Number.isFinite( cam[ k ] ) && cam[ k ] > 0 ) ) throw new Fail( `--camera: "${k}" must be a positive number` );
	return cam;

}

function imageSize( opts, cam ) {

	const w = opts.width !== undefined ? Number( opts.width ) : cam.width;
	const h = opts.height !== undefined ? Number( opts.height ) : cam.height;
	if ( ! Number.isInteger( w ) || ! Number.isInteger( h ) || w < 1 || h < 1 || w > 8192 || h > 8192 ) {

		throw new Fail( `image size ${w}x${h} is not valid (give --width/--height or "width"/"height" in the camera JSON)` );

	}

	return [ w, h ];

}

// ---------------------------------------------------------------------------------------------
// Local static server: the page, three's modules, the scene
// ---------------------------------------------------------------------------------------------

const MIME = { '.html': 'text/html; charset=utf-8', '.js': 'text/javascript', '.mjs': 'text/javascript', '.json': 'application/json', '.glb': 'model/gltf-binary' };

/** Serves `routes` (URL path -> file) and `dirs` (URL prefix -> folder) on 127.0.0.1:random. */
function startServer( routes, dirs ) {

	const server = http.createServer( ( req, res ) => {

		const url = decodeURIComponent( new URL( req.url, 'http://x' ).pathname );
		let file = routes[ url ];
		if ( ! file ) {

			for ( const [ prefix, dir ] of Object.entries( dirs ) ) {

				if ( url.startsWith( prefix ) ) {

					const f = path.resolve( dir, '.' + url.slice( prefix.length - 1 ) );
					if ( f.startsWith( dir + path.sep ) ) file = f; // no escaping the folder
					break;

				}

			}

		}

		if ( ! file || ! fs.existsSync( file ) || ! fs.statSync( file ).isFile() ) {

			res.writeHead( 404 ).end( 'not found' );
			return;

		}

		res.writeHead( 200, { 'Content-Type': MIME[ path.extname( file ) ] || 'application/octet-stream', 'Cache-Control': 'no-store' } );
		fs.createReadStream( file ).pipe( res );

	} );

	return new Promise( ( resolve, reject ) => {

		server.once( 'error', reject );
		server.listen( 0, '127.0.0.1', () => resolve( server ) );

	} );

}

// ---------------------------------------------------------------------------------------------
// Browser
// ---------------------------------------------------------------------------------------------

/** Chromium as root in a container: headless, no sandbox, no network chatter, SwiftShader GL. */
const CHROMIUM_ARGS = [
	'--headless=new',
	'--no-sandbox',
	'--disable-background-networking',
	'--disable-component-update',
	'--disable-sync',
	'--no-first-run',
	'--disable-quic',
	'--use-angle=swiftshader',
	'--enable-unsafe-swiftshader',
	'--ignore-gpu-blocklist',
];

async function launchBrowser( userDataDir, width, height ) {

	if ( ! fs.existsSync( CHROMIUM ) ) throw new Fail( `no Chromium at ${CHROMIUM} (apt-get install chromium)` );
	try {

		return await puppeteer.launch( {
			executablePath: CHROMIUM,
			headless: true,
			args: CHROMIUM_ARGS,
			userDataDir,
			defaultViewport: { width, height, deviceScaleFactor: 1 },
			protocolTimeout: 600_000,
		} );

	} catch ( e ) {

		throw new Fail( `cannot launch ${CHROMIUM}: ${String( e.message ).split( '\n' )[ 0 ]}` );

	}

}

/** Calls `penumbraPeer[fn](...args)` in the page; page console errors raised meanwhile fail it. */
async function call( page, pageErrors, fn, ...args ) {

	const before = pageErrors.length;
	let result;
	try {

		result = await page.evaluate( ( f, a ) => window.penumbraPeer[ f ]( ...a ), fn, args );

	} catch ( e ) {

		throw new Fail( `${fn}() failed in the page: ${String( e.message ).split( '\n' )[ 0 ]}` );

	}

	if ( pageErrors.length > before ) throw new Fail( `${fn}() logged an error in the page: ${pageErrors[ before ].split( '\n' )[ 0 ]}` );
	return result;

}

function fromBase64F32( b64, expected ) {

	const buf = Buffer.from( b64, 'base64' );
	const f = new Float32Array( buf.buffer, buf.byteOffset, buf.byteLength / 4 );
	if ( f.length !== expected ) throw new Fail( `the page returned ${f.length} floats, expected ${expected}` );
	return new Float32Array( f ); // aligned copy

}

// ---------------------------------------------------------------------------------------------
// Main
// ---------------------------------------------------------------------------------------------

async function main() {

	const opts = parseCli( process.argv.slice( 2 ) );
	const cam = readCamera( opts.camera );
	const [ W, H ] = imageSize( opts, cam );
	if ( ! fs.existsSync( path.join( THREE_DIR, 'build', 'three.module.js' ) ) ) throw new Fail( `three is not installed in ${HERE} (run npm install there)` );
	const outDir = path.resolve( opts.out );
	fs.mkdirSync( outDir, { recursive: true } );

	const tStart = performance.now();
	const server = await startServer(
		{ '/': path.join( PAGE_DIR, 'index.html' ), '/peer.mjs': path.join( PAGE_DIR, 'peer.mjs' ), '/scene.glb': path.resolve( opts.glb ) },
		{ '/three/': THREE_DIR },
	);
	const origin = `http://127.0.0.1:${server.address().port}`;
	const userDataDir = fs.mkdtempSync( path.join( os.tmpdir(), 'penumbra-threejs-chromium-' ) );
	let browser;

	try {

		browser = await launchBrowser( userDataDir, W, H );
		const page = await browser.newPage();
		const pageErrors = [];
		page.on( 'console', ( m ) => {

			const type = m.type();
			if ( type === 'error' ) pageErrors.push( m.text() );
			if ( type === 'error' || type === 'warn' || type === 'warning' ) console.error( `[page ${type}] ${m.text().split( '\n' )[ 0 ]}` );

		} );
		page.on( 'pageerror', ( e ) => pageErrors.push( String( e.message || e ) ) );

		await page.goto( origin + '/', { waitUntil: 'load' } );
		await page.waitForFunction( () => window.penumbraReady || window.penumbraLoadError, { timeout: 60_000 } )
			.catch( () => { throw new Fail( 'the page did not load its modules within 60 s' ); } );
		const loadError = await page.evaluate( () => window.penumbraLoadError || null );
		if ( loadError ) throw new Fail( `the page failed to load: ${loadError}` );

		const info = await call( page, pageErrors, 'init', { width: W, height: H, camera: cam, glbUrl: '/scene.glb', lightOffset: opts.lightOffset } );
		for ( const w of info.warnings ) console.error( `render.mjs: warning: ${w}` );
		console.log( `three r${info.three_revision} on ${info.renderer_string}; ${W}x${H}, ${info.mesh_count} meshes, ${info.triangle_count} triangles, ${info.lights.length} lights (${info.light_source}), ${info.render_target_type} target` );

		// World positions (once).
		const pos = await call( page, pageErrors, 'positions' );
		writeNpyFloat32( path.join( outDir, 'position.npy' ), [ H, W, 3 ], fromBase64F32( pos.b64, H * W * 3 ) );
		console.log( `position: ${pos.covered} of ${W * H} px covered, ${pos.ms.toFixed( 0 )} ms -> position.npy` );

		// Visibility per shadow type, map size and light.
		const runs = [];
		const total = opts.types.length * opts.mapSizes.length * info.lights.length;
		let n = 0;
		for ( const type of opts.types ) {

			for ( const size of opts.mapSizes ) {

				for ( let li = 0; li < info.lights.length; li ++ ) {

					n ++;
					const kind = info.lights[ li ].kind;
					const rel = path.join( `${type}-${size}`, `light${li}`, 'visibility.npy' );
					const t0 = performance.now();
					const r = await call( page, pageErrors, 'visibility', li, type, size );
					const label = `[${n}/${total}] ${type}-${size} light${li} (${kind})`;
					if ( r.skipped ) {

						console.log( `${label}: skipped: ${r.reason}` );
						runs.push( { type, map_size: size, light: li, kind, skipped: true, reason: r.reason } );
						continue;

					}

					fs.mkdirSync( path.dirname( path.join( outDir, rel ) ), { recursive: true } );
					writeNpyFloat32( path.join( outDir, rel ), [ H, W ], fromBase64F32( r.b64, H * W ) );
					const wall = performance.now() - t0;
					const s = r.stats;
					console.log( `${label}: ${r.render_ms.toFixed( 0 )} ms render (+${r.unshadowed_ms.toFixed( 0 )} ms unshadowed), ${wall.toFixed( 0 )} ms wall; ` +
						`${s.defined} px reached, ${s.exactly_one} at 1, ${s.exactly_zero} at 0, mean ${s.mean === null ? '-' : s.mean.toFixed( 4 )} -> ${rel}` );
					runs.push( {
						type, map_size: size, light: li, kind, file: rel,
						bias: r.params.bias, normalBias: r.params.normalBias, radius: r.params.radius, blurSamples: r.params.blurSamples,
						shadow_intensity: r.params.intensity, effective_map_size: r.params.map_size,
						shadow_camera: r.params.shadow_camera, three_light: r.params.light,
						material_side: 'FrontSide', shadow_pass_side: r.params.shadow_pass_side,
						stats: s, render_ms: r.render_ms, unshadowed_render_ms: r.unshadowed_ms, wall_ms: wall,
					} );

				}

			}

		}

		// Optional screenshots, for a person to check orientation and shading.
		const screenshots = [];
		if ( opts.screenshot ) {

			const size = Math.max( ...opts.mapSizes );
			for ( let li = 0; li < info.lights.length; li ++ ) {

				await call( page, pageErrors, 'screenshot', li, opts.types[ 0 ], size );
				const file = `screenshot-light${li}.png`;
				await ( await page.$( '#view' ) ).screenshot( { path: path.join( outDir, file ) } );
				screenshots.push( { light: li, type: opts.types[ 0 ], map_size: size, file } );
				console.log( `screenshot light${li} (${opts.types[ 0 ]}-${size}) -> ${file}` );

			}

		}

		const meta = {
			tool: 'penumbra three.js peer (peers/threejs/render.mjs)',
			three_revision: info.three_revision,
			renderer_string: info.renderer_string,
			vendor_string: info.vendor_string,
			webgl_version: info.webgl_version,
			browser_version: await browser.version(),
			chromium_args: CHROMIUM_ARGS,
			puppeteer_core_version: JSON.parse( fs.readFileSync( path.join( HERE, 'node_modules', 'puppeteer-core', 'package.json' ), 'utf8' ) ).version,
			node_version: process.version,
			glb: path.resolve( opts.glb ),
			camera_json: path.resolve( opts.camera ),
			width: W,
			height: H,
			row_order: 'row 0 = top of the image',
			render_target_type: info.render_target_type,
			max_texture_size: info.max_texture_size,
			visibility_definition: 'red of (render with the light\'s shadow on) / red of (same render with light.castShadow = false), one light at a time; NaN where the latter <= 1e-6 (surface faces away, outside the spot cone, or background)',
			position_definition: 'modelMatrix * position interpolated over the visible front faces; NaN where the background shows',
			material: { type: 'MeshLambertMaterial', color: [ 1, 1, 1 ], side: 'FrontSide', castShadow: true, receiveShadow: true, replaces: 'every mesh material of the glb' },
			renderer_settings: { antialias: false, pixel_ratio: 1, outputColorSpace: 'LinearSRGBColorSpace', toneMapping: 'NoToneMapping', ambient: 'none', clear: [ 0, 0, 0, 0 ] },
			lights_three: 'created from the light list (white, intensity 1: the visibility is a ratio); DirectionalLight one bounds diagonal back from the bounds centre along -direction, target at the centre; SpotLight angle = cone_angle_deg, penumbra 0.2, decay 0, distance 0; PointLight decay 0, distance 0; radius and angular_radius_deg are not used (three has no area lights with shadows)',
			shadow_camera_fit: 'directional: orthographic box around the 8 bounds corners in the light camera\'s space, +1 % of each extent on each side; spot and point: far = 1.01 x distance to the farthest bounds corner, near = 0.01 x far; spot fov = 2 x angle (shadow.focus 1)',
			light_source: info.light_source,
			lights: info.lights,
			light_offset: info.light_offset,
			light_plane_vertices: info.light_plane_vertices,
			bounds: info.bounds,
			camera: info.camera,
			warnings: info.warnings,
			position: { file: 'position.npy', covered_px: pos.covered, render_ms: pos.ms },
			runs,
			screenshots,
			total_ms: performance.now() - tStart,
		};
		fs.writeFileSync( path.join( outDir, 'meta.json' ), JSON.stringify( meta, null, 2 ) + '\n' );
		console.log( `done: ${runs.filter( ( r ) => ! r.skipped ).length} visibility images, ${( meta.total_ms / 1000 ).toFixed( 1 )} s -> ${outDir}` );

	} finally {

		if ( browser ) await browser.close().catch( () => {} );
		server.close();
		fs.rmSync( userDataDir, { recursive: true, force: true } );

	}

}

main().catch( ( e ) => {

	const msg = e instanceof Fail ? e.message : ( e && e.stack ? e.stack.split( '\n' ).slice( 0, 2 ).join( ' ' ) : String( e ) );
	console.error( `render.mjs: error: ${msg}` );
	process.exit( 1 );

} );
