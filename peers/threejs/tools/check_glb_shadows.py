#!/usr/bin/env python3
"""Independent CPU check of render.mjs's visibility images for any glb with hard lights.

  python3 tools/check_glb_shadows.py SCENE.glb OUTDIR [--run basic-2048]

Reads the glb's triangles (node matrices and hierarchy applied), and for every pixel whose
visibility is defined casts a ray from position.npy's surface point towards the light
(extras.penumbra.lights, as meta.json recorded them), treating radius / angular radius as 0.
Prints how many pixels disagree (|three - ray| > 0.5) per light. Slow-ish (numpy, one
Moller-Trumbore pass per triangle over all pixels): a few seconds per thousand triangles.
"""
import argparse
import json
import struct
from pathlib import Path

import numpy as np

COMPONENT = {5120: np.int8, 5121: np.uint8, 5122: np.int16, 5123: np.uint16, 5125: np.uint32, 5126: np.float32}
NCOMP = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4, "MAT4": 16}


def read_glb(path):
    b = Path(path).read_bytes()
    magic, _, _ = struct.unpack_from("<III", b, 0)
    assert magic == 0x46546C67, "not a glb"
    jlen, _ = struct.unpack_from("<II", b, 12)
    gltf = json.loads(b[20:20 + jlen])
    off = 20 + jlen
    blen, _ = struct.unpack_from("<II", b, off)
    return gltf, b[off + 8: off + 8 + blen]


def accessor(gltf, binchunk, i):
    a = gltf["accessors"][i]
    bv = gltf["bufferViews"][a["bufferView"]]
    dt = np.dtype(COMPONENT[a["componentType"]])
    n = NCOMP[a["type"]]
    start = bv.get("byteOffset", 0) + a.get("byteOffset", 0)
    stride = bv.get("byteStride", dt.itemsize * n)
    raw = np.frombuffer(binchunk, dtype=np.uint8, count=stride * (a["count"] - 1) + dt.itemsize * n, offset=start)
    rows = np.lib.stride_tricks.as_strided(raw, shape=(a["count"], dt.itemsize * n), strides=(stride, 1))
    return np.ascontiguousarray(rows).view(dt).reshape(a["count"], n)


def node_matrix(nd):
    if "matrix" in nd:
        return np.array(nd["matrix"], dtype=np.float64).reshape(4, 4).T
    t = np.array(nd.get("translation", [0, 0, 0]), dtype=np.float64)
    x, y, z, w = nd.get("rotation", [0, 0, 0, 1])
    s = np.array(nd.get("scale", [1, 1, 1]), dtype=np.float64)
    r = np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                  [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                  [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])
    m = np.eye(4)
    m[:3, :3] = r * s
    m[:3, 3] = t
    return m


def triangles(gltf, binchunk):
    tris = []

    def visit(ni, parent):
        nd = gltf["nodes"][ni]
        m = parent @ node_matrix(nd)
        if "mesh" in nd:
            for prim in gltf["meshes"][nd["mesh"]]["primitives"]:
                if prim.get("mode", 4) != 4:
                    continue
                p = accessor(gltf, binchunk, prim["attributes"]["POSITION"]).astype(np.float64)
                p = p @ m[:3, :3].T + m[:3, 3]
                idx = accessor(gltf, binchunk, prim["indices"]).reshape(-1) if "indices" in prim else np.arange(len(p))
                tris.append(p[idx.reshape(-1, 3)])
        for c in nd.get("children", []):
            visit(c, m)

    for ni in gltf["scenes"][gltf.get("scene", 0)]["nodes"]:
        visit(ni, np.eye(4))
    return np.concatenate(tris)


def occluded(orig, dirs, reach, tris):
    """True where the segment orig + t dirs, 0 < t < reach, hits a triangle (Moller-Trumbore)."""
    hit = np.zeros(len(orig), dtype=bool)
    for v0, v1, v2 in tris:
        e1, e2 = v1 - v0, v2 - v0
        pv = np.cross(dirs, e2)
        det = pv @ e1
        ok = np.abs(det) > 1e-12
        inv = np.where(ok, 1.0 / np.where(ok, det, 1.0), 0.0)
        tv = orig - v0
        u = np.einsum("ij,ij->i", tv, pv) * inv
        qv = np.cross(tv, e1)
        v = np.einsum("ij,ij->i", qv, dirs) * inv
        t = (qv @ e2) * inv
        hit |= ok & (u >= 0) & (v >= 0) & (u + v <= 1) & (t > 0) & (t < reach)
    return hit


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("glb")
    ap.add_argument("out")
    ap.add_argument("--run", default="basic-2048")
    args = ap.parse_args()
    gltf, binchunk = read_glb(args.glb)
    tris = triangles(gltf, binchunk)
    out = Path(args.out)
    meta = json.loads((out / "meta.json").read_text())
    pos = np.load(out / "position.npy").astype(np.float64)
    lo, hi = np.array(meta["bounds"]["min"]), np.array(meta["bounds"]["max"])
    eps = 1e-4 * np.linalg.norm(hi - lo)
    print(f"{len(tris)} triangles; ray offset {eps:.2e}")
    for li, light in enumerate(meta["lights"]):
        f = out / args.run / f"light{li}" / "visibility.npy"
        if not f.exists():
            print(f"light{li}: no {f}")
            continue
        vis = np.load(f)
        m = ~np.isnan(vis)
        p = pos[m]
        if light["kind"] == "directional":
            d = np.broadcast_to(-np.array(light["direction"], dtype=np.float64), p.shape).copy()
            reach = np.full(len(p), np.inf)
        else:
            v = np.array(light["position"], dtype=np.float64) - p
            reach = np.linalg.norm(v, axis=1)
            d = v / reach[:, None]
        ray = np.where(occluded(p + eps * d, d, reach - eps, tris), 0.0, 1.0)
        three = vis[m]
        bad = np.abs(three - ray) > 0.5
        print(f"{args.run} light{li} ({light['kind']}): {m.sum()} px; ray-traced shadowed {int((ray == 0).sum())}, "
              f"three shadowed (<0.5) {int((three < 0.5).sum())}; disagree {bad.sum()} ({100 * bad.mean():.3f} %): "
              f"three lit/ray shadowed {int((bad & (ray == 0)).sum())}, three shadowed/ray lit {int((bad & (ray == 1)).sum())}")


if __name__ == "__main__":
    main()
