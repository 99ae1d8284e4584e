#!/usr/bin/env python3
"""Checks a scripts/peers.sh result (CI): three.js's basic and pcf types are there, and every
row aligned at least 95 % of penumbra's surface pixels. Usage: scripts/peers-check.py FILE.json"""
import json, sys

doc = json.load(open(sys.argv[1]))
rows = doc["rows"]
three = {r["technique"] for r in rows if r["renderer"] == "three.js"}
missing = {"basic", "pcf"} - three
if missing:
    sys.exit(f"peers-check: {sys.argv[1]}: no three.js rows for {sorted(missing)}")
low = [r for r in rows if r["aligned_pct"] < 95]
if low:
    sys.exit(f"peers-check: {sys.argv[1]}: {len(low)} rows aligned below 95 %: {low[0]}")
print(f"peers-check: {doc['scene']}: {len(rows)} rows, three.js {sorted(three)}, "
      f"aligned >= {min(r['aligned_pct'] for r in rows):.2f} %")
