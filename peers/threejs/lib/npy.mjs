// A minimal NumPy .npy writer (format version 1.0) for little-endian float32 arrays.
//
// Layout: the magic "\x93NUMPY", version bytes 1 0, a little-endian uint16 header length, then
// an ASCII header dict padded with spaces to make magic + length + header a multiple of 64
// bytes, ending in '\n', then the C-order data.

import fs from 'node:fs';
import os from 'node:os';

const MAGIC = Buffer.from( [ 0x93, 0x4e, 0x55, 0x4d, 0x50, 0x59 ] ); // \x93NUMPY

/** The .npy bytes of `data` (a Float32Array) with the given C-order `shape`. */
export function npyFloat32( shape, data ) {

	if ( ! ( data instanceof Float32Array ) ) throw new TypeError( 'npyFloat32: data must be a Float32Array' );
	const count = shape.reduce( ( a, b ) => a * b, 1 );
	if ( count !== data.length ) throw new Error( `npyFloat32: shape (${shape}) holds ${count} values, data has ${data.length}` );

	const shapeText = shape.length === 1 ? `(${shape[ 0 ]},)` : `(${shape.join( ', ' )})`;
	let header = `{'descr': '<f4', 'fortran_order': False, 'shape': ${shapeText}, }`;
	const fixed = MAGIC.length + 2 + 2; // magic, version, header length
	const total = Math.ceil( ( fixed + header.length + 1 ) / 64 ) * 64;
	header = header + ' '.repeat( total - fixed - header.length - 1 ) + '\n';
	if ( header.length > 0xffff ) throw new Error( 'npyFloat32: header too long for format 1.0' );

	const pre = Buffer.alloc( fixed );
	MAGIC.copy( pre, 0 );
	pre[ 6 ] = 1; // major version
	pre[ 7 ] = 0; // minor version
	pre.writeUInt16LE( header.length, 8 );

	let body = Buffer.from( data.buffer, data.byteOffset, data.byteLength );
	if ( os.endianness() !== 'LE' ) {

		body = Buffer.from( body ); // copy, then swap to little-endian
		body.swap32();

	}

	return Buffer.concat( [ pre, Buffer.from( header, 'latin1' ), body ] );

}

/** Writes `data` (Float32Array, C order) with `shape` to `path` as .npy. */
export function writeNpyFloat32( path, shape, data ) {

	fs.writeFileSync( path, npyFloat32( shape, data ) );

}
