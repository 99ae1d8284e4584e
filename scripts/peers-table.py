#!/usr/bin/env python3
"""Gathers one scene's `penumbra score` JSONs (scripts/peers.sh) into OUT/threejs-<scene>.json:
three.js's shadow types and penumbra's techniques of the same family, one row per light, with
the same metrics on the same aligned pixels, and what three.js was run with (version, browser
renderer, every choice that changes the result); copies the heat maps to OUT/<scene>/ and
prints the table as Markdown. Usage: scripts/peers-table.py WORK_DIR SCENE OUT_DIR"""
import glob, json, os, shutil, sys

work, scene, out = sys.argv[1:4]
meta = json.load(open(os.path.join(work, "three", "meta.json")))
os.makedirs(os.path.join(out, scene), exist_ok=True)
rows = []
header = None
for f in sorted(glob.glob(os.path.join(work, "score-*.json"))):
    j = json.load(open(f))
    header = header or j
    tag = os.path.basename(f)[len("score-"):-len(".json")]
    heat = os.path.join(work, "heat-" + tag, "heatmap.png")
    rel = os.path.join(scene, tag + ".png")
    shutil.copyfile(heat, os.path.join(out, rel))
    for r in j["results"]:
        m = r.get("meta", {})
        three = r["technique"].startswith("outside:three.js")
        rows.append({
            "renderer": "three.js" if three else "penumbra",
            "technique": m.get("type") if three else m.get("technique"),
            "map_size": int(m["map_size"]) if m.get("map_size", "").isdigit() else "default",
            "light": r["light"],
            "light_kind": r["light_kind"],
            "reference": r["reference"],
            "aligned_pct": round(r["aligned_pct"], 3),
            "aligned_px": int(r["aligned_px"]),
            "wrong_pct": r["wrong_pct"],
            "false_shadow_pct": r["false_shadow_pct"],
            "false_light_pct": r["false_light_pct"],
            "mae": r["mae"],
            "penumbra_mae": r["penumbra_mae"],
            "flip_mean": r["flip_mean"],
            "heat_map": rel,
        })
# penumbra's defaults by technique (for the "default" size column): shadow-map/pcf 2048, vsm 1024.
family = {"basic": ["shadow-map", "cube-shadow-map"], "pcf": ["pcf"], "vsm": ["vsm"]}
order = {"basic": 0, "shadow-map": 0, "cube-shadow-map": 0, "pcf": 1, "vsm": 2}
rows.sort(key=lambda r: (r["light"], order.get(r["technique"], 9), r["renderer"] != "three.js",
                         str(r["map_size"])))
runs = meta["runs"]
doc = {
    "scene": scene,
    "width": header["width"], "height": header["height"],
    "truth": {"origin": header["origin"], "samples": header["samples"], "seed": header["seed"]},
    "penumbra_backend": header["backend"], "penumbra_adapter": header["adapter"],
    "three": {
        "version": "0.187.0", "revision": meta["three_revision"],
        "renderer_string": meta["renderer_string"], "browser": meta["browser_version"],
        "puppeteer_core": meta["puppeteer_core_version"], "node": meta["node_version"],
        "material": meta["material"], "renderer_settings": meta.get("renderer_settings"),
        "visibility_definition": meta["visibility_definition"],
        "light_offset": meta.get("light_offset"),
        "runs": [{k: r.get(k) for k in ("type", "map_size", "light", "kind", "bias", "normalBias",
                                         "radius", "blurSamples", "shadow_camera", "shadow_pass_side",
                                         "skipped", "reason")} for r in runs],
    },
    "family": family,
    "rows": rows,
}
tmp = os.path.join(out, f"threejs-{scene}.json.tmp")
with open(tmp, "w") as f:
    json.dump(doc, f, indent=1)
    f.write("\n")
os.replace(tmp, os.path.join(out, f"threejs-{scene}.json"))
print(f"\n{scene} ({header['width']}x{header['height']}, aligned {rows[0]['aligned_pct']:.2f} % of penumbra's surface pixels)")
print("| light | renderer | type | map | truth | wrong % | false shadow % | false light % | MAE | penumbra MAE |")
print("|---|---|---|---|---|---|---|---|---|---|")
for r in rows:
    pm = "-" if r["penumbra_mae"] is None else f"{r['penumbra_mae']:.4f}"
    print(f"| {r['light']} | {r['renderer']} | {r['technique']} | {r['map_size']} | {r['reference']} | "
          f"{r['wrong_pct']:.3f} | {r['false_shadow_pct']:.3f} | {r['false_light_pct']:.3f} | {r['mae']:.4f} | {pm} |")
