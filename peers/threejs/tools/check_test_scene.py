#!/usr/bin/env python3
"""Checks render.mjs's output for the test scene of tools/make-test-scene.mjs (any of its lights).

  python3 tools/check_test_scene.py OUTDIR CAMERA.json

1. Orientation and pixel centres: every covered pixel's world position (position.npy), projected
   with the camera JSON's own view and projection, lands on that pixel (row 0 = top).
2. Visibility: a ray from each pixel's surface point towards each light, tested against the box
   analytically, says lit (1) or shadowed (0); every <type>-<size>/light<i> image is compared,
   and 'basic' must agree on all but 0.5 % of the pixels, with values exactly 0 or 1.
"""
import json
import math
import sys
from pathlib import Path

import numpy as np


def main():
    out, cam_path = Path(sys.argv[1]), Path(sys.argv[2])
    cam = json.loads(cam_path.read_text())
    meta = json.loads((out / "meta.json").read_text())
    pos = np.load(out / "position.npy")
    H, W, _ = pos.shape
    covered = ~np.isnan(pos).any(axis=-1)

    # 1. projection of the positions back to pixels
    view = np.array(cam["view"], dtype=np.float64).reshape(4, 4).T  # column-major -> matrix
    proj = np.array(cam["projection"], dtype=np.float64).reshape(4, 4).T
    rows, cols = np.nonzero(covered)
    p = np.concatenate([pos[covered].astype(np.float64), np.ones((len(rows), 1))], axis=1)
    clip = p @ (proj @ view).T
    ndc = clip[:, :3] / clip[:, 3:4]
    col_f = (ndc[:, 0] + 1) / 2 * W - 0.5
    row_f = (1 - ndc[:, 1]) / 2 * H - 0.5
    err = np.hypot(col_f - cols, row_f - rows)
    print(f"positions: {covered.sum()} px covered; reprojection error max {err.max():.4f} px, mean {err.mean():.4f} px")
    ok = err.max() < 0.05

    # 2. analytic shadows of the unit box (rotated 30 deg about Y, centre (0, 0.5, 0))
    a = math.pi / 6
    R = np.array([[math.cos(a), 0, math.sin(a)], [0, 1, 0], [-math.sin(a), 0, math.cos(a)]])
    surf = pos[covered].astype(np.float64)
    o = (surf - [0, 0.5, 0]) @ R  # into the box's frame (R^T x)
    expected = []
    for light in meta["lights"]:
        if light["kind"] == "directional":
            to_light = np.broadcast_to(-np.array(light["direction"], dtype=np.float64), surf.shape)
            reach = np.full(len(surf), np.inf)
        else:
            v = np.array(light["position"], dtype=np.float64) - surf
            reach = np.linalg.norm(v, axis=1)
            to_light = v / reach[:, None]
        d = to_light @ R
        with np.errstate(divide="ignore", invalid="ignore"):
            t1 = (-0.5 - o) / d
            t2 = (0.5 - o) / d
        tmin = np.nanmax(np.minimum(t1, t2), axis=1)
        tmax = np.nanmin(np.maximum(t1, t2), axis=1)
        hit = (tmax >= np.maximum(tmin, 1e-3)) & (tmin < reach)
        expected.append(np.where(hit, 0.0, 1.0))

    for run in meta["runs"]:
        if run.get("skipped"):
            continue
        vis = np.load(out / run["file"])[covered]
        exp = expected[run["light"]]
        defined = ~np.isnan(vis)
        diff = np.abs(vis[defined] - exp[defined])
        bad = (diff > 0.5).sum()
        frac = bad / max(defined.sum(), 1)
        print(f"{run['type']}-{run['map_size']} light{run['light']} ({run['kind']}): {defined.sum()} px defined, "
              f"{bad} disagree with the analytic shadow ({100 * frac:.3f} %), analytic shadowed "
              f"{int((exp[defined] == 0).sum())} px, {np.unique(vis[defined]).size} distinct values")
        if run["type"] == "basic":
            ok = ok and frac < 0.005 and set(np.unique(vis[defined])) <= {0.0, 1.0}
    print("OK" if ok else "FAILED")
    sys.exit(0 if ok else 1)


if __name__ == "__main__":
    main()
