#!/usr/bin/env python3
"""Issue 28's acceptance table from scripts/peers.sh's JSONs: per scene and light, at 2048² on
both sides (per face for cubes), penumbra's shadow-map against three.js's BasicShadowMap, pcf
against PCFShadowMap, cube-shadow-map against the point light's BasicShadowMap (point and spot
lights), vsm against VSMShadowMap (sun and spot lights): wrong % on the same aligned pixels,
"ok" where penumbra's is at most three.js's + 0.005 pp (a tie). Prints Markdown; exits 1 when a
pair loses. Usage: scripts/peers-acceptance.py [DIR (docs/peers)] [SCENE ...]"""
import glob, json, os, sys

TIE = 0.005
PAIRS = [  # (penumbra technique, three.js type, light kinds it is judged on)
    ("shadow-map", "basic", ("point", "spot", "directional")),
    ("pcf", "pcf", ("point", "spot", "directional")),
    ("cube-shadow-map", "basic", ("point", "spot")),
    ("vsm", "vsm", ("spot", "directional")),
]

out = sys.argv[1] if len(sys.argv) > 1 else "docs/peers"
scenes = sys.argv[2:] or sorted(
    os.path.basename(f)[len("threejs-"):-len(".json")]
    for f in glob.glob(os.path.join(out, "threejs-*.json")))
print("| scene | light | pair | three.js wrong % | penumbra wrong % | |")
print("|---|---|---|---|---|---|")
lost = 0
for scene in scenes:
    doc = json.load(open(os.path.join(out, f"threejs-{scene}.json")))
    rows = doc["rows"]
    for light in sorted({r["light"] for r in rows}):
        at = [r for r in rows if r["light"] == light and r["map_size"] == 2048]
        kind = next(r["light_kind"] for r in rows if r["light"] == light)
        for pen, three, kinds in PAIRS:
            if kind not in kinds:
                continue
            t = next((r for r in at if r["renderer"] == "three.js" and r["technique"] == three), None)
            p = next((r for r in at if r["renderer"] == "penumbra" and r["technique"] == pen), None)
            if t is None or p is None:
                print(f"| {scene} | {light} ({kind}) | {pen} / {three} | {'-' if t is None else round(t['wrong_pct'], 3)} | "
                      f"{'-' if p is None else round(p['wrong_pct'], 3)} | missing |")
                continue
            ok = p["wrong_pct"] <= t["wrong_pct"] + TIE
            lost += not ok
            print(f"| {scene} | {light} ({kind}) | {pen} / {three} | {t['wrong_pct']:.3f} | "
                  f"{p['wrong_pct']:.3f} | {'ok' if ok else 'LOSES'} |")
sys.exit(1 if lost else 0)
