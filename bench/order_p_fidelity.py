#!/usr/bin/python3
"""Distance of the curved faces to the CAD at P2 and P3 (and P4), and its rate under refinement.

  /usr/bin/python3 bench/order_p_fidelity.py [--bin build/bin/curvemesh] [--threads 2] [--orders 2,3,4]
                                             [--optimize quality --json bench/RESULTS-order-p-fidelity-optimised.json]

1. Ratio: the same linear mesh (default size) of a few files meshed at each order with
   --optimize off (the P2 optimiser moves nodes, which would mix its effect in), the report's
   geometry.max_curved_face_deviation_rel and mean_curved_face_deviation_rel per order.
2. Rate: sphere_revolved.step (one spherical face, r = 5) at relative sizes 0.2 ... 0.05 with the
   curvature refinement off (--segments-per-circle 0: h is the size), the slope of
   log(max deviation) against log(h) between consecutive sizes and by least squares.
--optimize quality measures the default pipeline instead (the optimiser moves boundary nodes along
the CAD). Writes bench/RESULTS-order-p-fidelity.json (--json) and prints a Markdown table.
"""
import argparse
import json
import math
import os
import subprocess
import tempfile

from bench_common import CORPUS, REPO

SAMPLES = os.path.join(REPO, "cad-samples")
RATIO_FILES = [os.path.join(SAMPLES, "torus.step"), os.path.join(SAMPLES, "sphere_in_box.step"),
               os.path.join(SAMPLES, "cylinder_in_box.step"), os.path.join(CORPUS, "sphere_revolved.step"),
               os.path.join(CORPUS, "box_cyl_hole.stp")]
SPHERE = os.path.join(CORPUS, "sphere_revolved.step")
SIZES = [0.2, 0.14, 0.1, 0.07, 0.05]


def run(binary, path, order, threads, extra, optimize="off"):
    with tempfile.TemporaryDirectory() as tmp:
        report = os.path.join(tmp, "r.json")
        cmd = [binary, path, "-o", os.path.join(tmp, "m.msh"), "--order", str(order), "--optimize", optimize,
               "--threads", str(threads), "-q", "--report", report] + extra
        subprocess.run(cmd, check=False, capture_output=True)
        r = json.load(open(report))
    g, q = r.get("geometry", {}), r.get("quality", {})
    return {"order": order, "tets": r.get("mesh", {}).get("tetrahedra"), "size": r.get("mesh", {}).get("size"),
            "max_dev_rel": g.get("max_curved_face_deviation_rel"), "mean_dev_rel": g.get("mean_curved_face_deviation_rel"),
            "straight_max_dev_rel": g.get("max_straight_face_deviation_rel"),
            "invalid": q.get("certified_invalid"), "min_sj": q.get("min_scaled_jacobian"),
            "held_back": r.get("curving", {}).get("relaxed_edges"), "error": r.get("error", {}).get("message")}


def slope(xs, ys):
    lx, ly = [math.log(x) for x in xs], [math.log(y) for y in ys]
    mx, my = sum(lx) / len(lx), sum(ly) / len(ly)
    return sum((a - mx) * (b - my) for a, b in zip(lx, ly)) / sum((a - mx) ** 2 for a in lx)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--bin", default=os.path.join(REPO, "build", "bin", "curvemesh"))
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--orders", default="2,3,4")
    ap.add_argument("--optimize", default="off", choices=["off", "quality"])
    ap.add_argument("--json", default=os.path.join(REPO, "bench", "RESULTS-order-p-fidelity.json"))
    a = ap.parse_args()
    orders = [int(o) for o in a.orders.split(",")]
    results = {"ratio": [], "rate": []}
    print("| file | order | tets | max dev / diag | mean dev / diag | invalid | held back | min S_J |")
    print("|---|---|---|---|---|---|---|---|")
    for path in RATIO_FILES:
        if not os.path.exists(path):
            continue
        for order in orders:
            row = dict(run(a.bin, path, order, a.threads, [], a.optimize), file=os.path.basename(path))
            results["ratio"].append(row)
            print(f"| {row['file']} | {order} | {row['tets']} | {row['max_dev_rel']:.3g} | {row['mean_dev_rel']:.3g} | "
                  f"{row['invalid']} | {row['held_back']} | {row['min_sj']:.3f} |")
    if os.path.exists(SPHERE):
        print("\n| order | relative size | tets | max dev / diag | local slope |")
        print("|---|---|---|---|---|")
        for order in orders:
            rows = [dict(run(a.bin, SPHERE, order, a.threads, ["--relative-size", str(s), "--segments-per-circle", "0"],
                             a.optimize),
                         relative_size=s) for s in SIZES]
            for i, row in enumerate(rows):
                local = "" if i == 0 else f"{slope([rows[i-1]['size'], row['size']], [rows[i-1]['max_dev_rel'], row['max_dev_rel']]):.2f}"
                print(f"| {order} | {row['relative_size']} | {row['tets']} | {row['max_dev_rel']:.3g} | {local} |")
            fit = slope([r["size"] for r in rows], [r["max_dev_rel"] for r in rows])
            fit_mean = slope([r["size"] for r in rows], [r["mean_dev_rel"] for r in rows])
            print(f"| {order} | least squares | | | {fit:.2f} (mean dev: {fit_mean:.2f}) |")
            results["rate"].append({"order": order, "rows": rows, "slope_max": fit, "slope_mean": fit_mean})
    with open(a.json, "w") as f:
        json.dump(results, f, indent=1)


if __name__ == "__main__":
    main()
