#!/usr/bin/env python3
"""Builds the fuzz targets' seed corpora under fuzz/corpus/<target>/ (committed: CI's fuzzing
starts from them, scripts/fuzz.sh): the example scenes and the built-in scenes exported (their
OBJ paths pointed at the target's tiny.obj), a glTF scene with embedded buffers (light, camera,
material) and the same as .glb, half-edge soups of a cube and a fin, NPY, PNG and depth files,
and --set lines of every technique's parameters at their defaults.

With --models-only, only small cuts of ../shared/models (never committed; scripts/fuzz.sh adds
them to its scratch corpus). Usage:
  scripts/fuzz-corpus.py [--out DIR] [--models-only] [PENUMBRA_BINARY]"""
import argparse, base64, json, os, re, shutil, struct, subprocess, sys

root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
ap = argparse.ArgumentParser()
ap.add_argument("--out", default=os.path.join(root, "fuzz", "corpus"))
ap.add_argument("--models-only", action="store_true")
ap.add_argument("binary", nargs="?", default=os.path.join(root, "target", "release", "penumbra"))
args = ap.parse_args()
corpus = args.out
binary = args.binary


def put(target, name, data):
    d = os.path.join(corpus, target)
    os.makedirs(d, exist_ok=True)
    with open(os.path.join(d, name), "wb") as f:
        f.write(data if isinstance(data, bytes) else data.encode())


def tiny(src):
    return re.sub(r'mesh\s*=\s*"[^"]*\.(obj|gltf|glb)"', 'mesh = "tiny.obj"', src)


# OBJ: cuts of the shared models (the first 8 KB: faces past the cut point at missing vertices).
models = os.path.join(root, "..", "shared", "models")
if args.models_only:
    if os.path.isdir(models):
        for f in sorted(os.listdir(models)):
            if f.endswith(".obj"):
                data = open(os.path.join(models, f), "rb").read()
                put("obj", f"{f}-head", data[:8192])
                lines = data.split(b"\n")
                verts = [l for l in lines if l.startswith(b"v ")][:60]
                faces = [l for l in lines if l.startswith(b"f ")][:40]
                put("obj", f"{f}-small", b"\n".join(verts + faces) + b"\n")
    sys.exit(0)
if os.path.isdir(corpus):
    shutil.rmtree(corpus)

# TOML scenes: the examples, and the built-ins exported by the binary when it is there.
ex = os.path.join(root, "examples")
for f in sorted(os.listdir(ex)):
    if f.endswith(".toml"):
        put("toml_scene", f, tiny(open(os.path.join(ex, f)).read()))
if os.path.exists(binary):
    names = subprocess.run([binary, "scenes"], capture_output=True, text=True).stdout.split()
    for n in names:
        r = subprocess.run([binary, "scenes", "--export", n], capture_output=True, text=True)
        # A built-in of thousands of objects (many-occluders: 369 KB) would slow every
        # execution it seeds: left out.
        if r.returncode == 0 and r.stdout.strip() and len(r.stdout) <= 64 * 1024:
            put("toml_scene", f"builtin-{n}.toml", r.stdout)
put("toml_scene", "tiny-object.toml", '[[object]]\nmesh = "tiny.obj"\n[[light]]\nkind = "point"\nposition = [0, 3, 0]\n')

put("obj", "tetra.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nvn 0 0 1\nf 1//1 2//1 3//1\nf 1 3 4\nf 1 4 2\nf 2 4 3\n")
put("obj", "quad.obj", "o quad\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nf 1/1 2/1 3/1 4/1\n")

# glTF: a quad, a spot light and a camera; embedded buffer (.gltf) and binary chunk (.glb).
positions = [(-1, 0, -1), (1, 0, -1), (1, 0, 1), (-1, 0, 1)]
binbuf = b"".join(struct.pack("<3f", *p) for p in positions) + struct.pack("<6H", 0, 2, 1, 0, 3, 2)
doc = {
    "asset": {"version": "2.0"},
    "extensionsUsed": ["KHR_lights_punctual"],
    "extensions": {"KHR_lights_punctual": {"lights": [
        {"type": "spot", "color": [1, 0.5, 0.25], "intensity": 100, "spot": {"outerConeAngle": 0.5}},
        {"type": "directional", "intensity": 3}]}},
    "scene": 0,
    "scenes": [{"nodes": [0, 1, 2, 3]}],
    "nodes": [
        {"mesh": 0, "translation": [0, 2, 0], "scale": [2, 1, 2]},
        {"extensions": {"KHR_lights_punctual": {"light": 0}}, "translation": [0, 5, 0],
         "rotation": [-0.7071068, 0, 0, 0.7071068]},
        {"camera": 0, "translation": [0, 1, 6]},
        {"extensions": {"KHR_lights_punctual": {"light": 1}}, "children": [4]},
        {"mesh": 0, "matrix": [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 3, 1]},
    ],
    "cameras": [{"type": "perspective", "perspective": {"yfov": 0.8, "znear": 0.1}}],
    "materials": [{"pbrMetallicRoughness": {"baseColorFactor": [0.9, 0.1, 0.1, 1]}}],
    "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "indices": 1, "material": 0}]}],
    "buffers": [{"uri": "data:application/octet-stream;base64," + base64.b64encode(binbuf).decode(),
                 "byteLength": len(binbuf)}],
    "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 48},
                    {"buffer": 0, "byteOffset": 48, "byteLength": 12}],
    "accessors": [
        {"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3",
         "min": [-1, 0, -1], "max": [1, 0, 1]},
        {"bufferView": 1, "componentType": 5123, "count": 6, "type": "SCALAR"}],
}
put("gltf", "quad.gltf", json.dumps(doc))
glb_doc = dict(doc, buffers=[{"byteLength": len(binbuf)}])
js = json.dumps(glb_doc).encode()
js += b" " * (-len(js) % 4)
bb = binbuf + b"\0" * (-len(binbuf) % 4)
glb = struct.pack("<4sII", b"glTF", 2, 12 + 8 + len(js) + 8 + len(bb))
glb += struct.pack("<I4s", len(js), b"JSON") + js + struct.pack("<I4s", len(bb), b"BIN\0") + bb
put("gltf", "quad.glb", glb)

# Half-edge soups: [count - 1] [x y z as i8 quarters] * count [indices] (see the target).
cube = [(x, y, z) for x in (0, 4) for y in (0, 4) for z in (0, 4)]
faces = [0, 1, 3, 0, 3, 2, 4, 6, 7, 4, 7, 5, 0, 4, 5, 0, 5, 1, 2, 3, 7, 2, 7, 6, 0, 2, 6, 0, 6, 4, 1, 5, 7, 1, 7, 3]
put("halfedge", "cube", bytes([len(cube) - 1]) + bytes(c & 255 for p in cube for c in p) + bytes(faces))
fin = [(0, 0, 0), (4, 0, 0), (0, 4, 0), (0, 0, 4), (0, 0, 252), (0, 0, 0)]
put("halfedge", "fin-and-seam", bytes([len(fin) - 1]) + bytes(c & 255 for p in fin for c in p)
    + bytes([0, 1, 2, 1, 0, 3, 0, 1, 4, 5, 2, 3, 0, 0, 1]))

# The glTF export's round trip starts from the same TOML scenes.
for f in os.listdir(os.path.join(corpus, "toml_scene")):
    put("gltf_export", f, open(os.path.join(corpus, "toml_scene", f), "rb").read())


# score's readers: small NPY arrays (f4, f8, 2-d and 3-d), PNGs (8/16-bit grey, RGB, RGBA),
# and depth files behind their mode byte (bit 0 PNG, bits 1-2 convention, bit 3 reversed).
def npy_bytes(descr, shape, data):
    header = "{'descr': '%s', 'fortran_order': False, 'shape': (%s), }" % (
        descr, "".join(f"{d}, " for d in shape).rstrip(" ") if len(shape) > 1 else f"{shape[0]},")
    header += " " * (-(10 + len(header) + 1) % 64) + "\n"
    return b"\x93NUMPY\x01\x00" + struct.pack("<H", len(header)) + header.encode() + data


def png_bytes(width, height, depth, colour, rows):
    import zlib
    def chunk(kind, body):
        return struct.pack(">I", len(body)) + kind + body + struct.pack(">I", zlib.crc32(kind + body))
    raw = b"".join(b"\0" + r for r in rows)
    ihdr = struct.pack(">IIBBBBB", width, height, depth, colour, 0, 0, 0)
    return b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", ihdr) + chunk(b"IDAT", zlib.compress(raw)) + chunk(b"IEND", b"")


f4 = lambda vals: struct.pack(f"<{len(vals)}f", *vals)
put("npy", "vis-2d.npy", npy_bytes("<f4", (2, 3), f4([0, 0.5, 1, 1, 0.25, 0])))
put("npy", "pos-3d.npy", npy_bytes("<f4", (1, 2, 3), f4([0, 1, 2, float("nan"), 0, 0])))
put("npy", "f8.npy", npy_bytes("<f8", (2, 2), struct.pack("<4d", 0, 1, 0.5, 0.25)))
put("png", "grey8.png", png_bytes(2, 2, 8, 0, [b"\x00\xff", b"\x80\x40"]))
put("png", "grey16.png", png_bytes(2, 1, 16, 0, [b"\x00\x00\xff\xff"]))
put("png", "rgb8.png", png_bytes(1, 2, 8, 2, [b"\xff\x00\x80", b"\x00\x00\x00"]))
put("png", "rgba8.png", png_bytes(1, 1, 8, 6, [b"\x01\x02\x03\x04"]))
depth_npy = npy_bytes("<f4", (2, 2), f4([0.5, 0.99, 1.0, 0.0]))
for mode in (0, 2, 4, 8):
    put("depth", f"npy-mode{mode}", bytes([mode]) + depth_npy)
put("depth", "png16", bytes([1]) + png_bytes(2, 1, 16, 0, [b"\x80\x00\xff\xff"]))
put("depth", "png-f32", bytes([1]) + png_bytes(1, 1, 8, 6, [struct.pack("<f", 0.75)]))

# --set lines: every parameter of every technique at its default, from `penumbra list`.
sets = ["bias=0.002", "map_size=2048", "samples=16", "method=zfail", "radius_scale=1.5"]
if os.path.exists(binary):
    out = subprocess.run([binary, "list"], capture_output=True, text=True).stdout
    sets += sorted({f"{k}={v}" for k, v in re.findall(r"^\s+(\w+)\s+=\s+(\S+)", out, re.M)})
for i in range(0, len(sets), 4):
    put("set_params", f"sets-{i // 4}", "\n".join(sets[i:i + 4]) + "\n")
print(f"fuzz corpora in {corpus}: " + ", ".join(
    f"{t} {len(os.listdir(os.path.join(corpus, t)))}" for t in sorted(os.listdir(corpus))))
