#!/usr/bin/env python3
"""Turns render.mjs's .npy images into PNGs for a person to look at.

  python3 tools/npy_to_png.py IN.npy OUT.png

(H, W) visibility: grey level = visibility (0 black, 1 white), NaN shown dark blue.
(H, W, 3) positions: each channel normalised to its own min..max, NaN shown black.
Row 0 of the array is the top row of the picture.
"""
import sys

import numpy as np
from PIL import Image


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    a = np.load(sys.argv[1])
    if a.ndim == 2:
        nan = np.isnan(a)
        g = (np.clip(np.nan_to_num(a, nan=0.0), 0.0, 1.0) * 255 + 0.5).astype(np.uint8)
        rgb = np.stack([g, g, g], axis=-1)
        rgb[nan] = (20, 30, 90)
    elif a.ndim == 3 and a.shape[2] == 3:
        nan = np.isnan(a).any(axis=-1)
        lo = np.nanmin(a, axis=(0, 1))
        hi = np.nanmax(a, axis=(0, 1))
        n = (a - lo) / np.where(hi > lo, hi - lo, 1.0)
        rgb = (np.clip(np.nan_to_num(n, nan=0.0), 0.0, 1.0) * 255 + 0.5).astype(np.uint8)
        rgb[nan] = 0
    else:
        sys.exit(f"unexpected shape {a.shape}")
    Image.fromarray(rgb, "RGB").save(sys.argv[2])


if __name__ == "__main__":
    main()
