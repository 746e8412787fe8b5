#!/usr/bin/python3
"""The paper's three 2D cases (Abgrall, Dobrzynski, Froehly, RR-8061, sections 4.1-4.3) on
curvemesh's own samples (cad-samples/2d, made by make_samples): per case the triangles, the
triangles certified invalid after boundary-only curving (--curve boundary-only), the elastic
iterations, the share of triangles with S_J > 0.9, min S_J, certification and the distance of the
nodes to the CAD, and for the boundary-layer cases the column angle to the wall normal and the
layer thickness kept (the run's report, `boundary_layer`).

S_J = min det J / max det J over the triangle, det J sampled at the 66 points of the order-10
lattice of the P2 triangle read back from the .msh (meshio). Writes bench/RESULTS-2d.{json,md}.

usage: /usr/bin/python3 bench/planar_2d.py [--curvemesh build/bin/curvemesh] [--threads 2]
"""
import argparse
import json
import os
import subprocess
import sys
import tempfile

import meshio
import numpy as np

from bench_common import REPO, default_binary

SAMPLES = os.path.join(REPO, "cad-samples", "2d")
# name, file, options, the paper's figures (triangles, invalid boundary-only, iterations, S_J > 0.9)
CASES = [
    ("non-convex (4.1)", "notched_plate.step", ["--segments-per-circle", "0", "--size", "4.2"],
     "790 triangles, 10 invalid, 9 iterations"),
    ("trefoil boundary layer (4.2)", "trefoil_in_square.step",
     ["--size", "8", "--segments-per-circle", "16", "--bl-faces", "5", "--bl-layers", "10", "--bl-first", "0.05",
      "--bl-growth", "1.3"],
     "720 triangles, 6 iterations, 704 with S_J > 0.9"),
    ("RAE 2822 (4.3)", "rae2822_in_box.step",
     ["--size", "5", "--segments-per-circle", "64", "--bl-faces", "5", "--bl-layers", "16", "--bl-first", "0.02",
      "--bl-growth", "1.3"],
     "1 iteration, most S_J >= 0.9"),
]


def scaled_jacobians(msh):
    """S_J per triangle6 of the .msh."""
    m = meshio.read(msh)
    tri = np.concatenate([c.data for c in m.cells if c.type == "triangle6"])
    x = m.points[tri][:, :, :2]  # Gmsh order: corners 0..2, mid-nodes (0,1) (1,2) (2,0)
    n = 10
    vals = []
    for i in range(n + 1):
        for j in range(n + 1 - i):
            r, s = i / n, j / n
            t = 1 - r - s
            # derivatives of the 6 quadratic shape functions in (r, s): N0 = t(2t-1), N1 = r(2r-1),
            # N2 = s(2s-1), N3 = 4 t r, N4 = 4 r s, N5 = 4 s t
            dr = np.array([1 - 4 * t, 4 * r - 1, 0, 4 * (t - r), 4 * s, -4 * s])
            ds = np.array([1 - 4 * t, 0, 4 * s - 1, -4 * r, 4 * r, 4 * (t - s)])
            jr, js = np.einsum("k,ekd->ed", dr, x), np.einsum("k,ekd->ed", ds, x)
            vals.append(jr[:, 0] * js[:, 1] - jr[:, 1] * js[:, 0])
    d = np.array(vals)
    return d.min(axis=0) / d.max(axis=0)


def run(binary, path, options, out, report, threads):
    cmd = [binary, path, "-o", out, "-q", "--threads", str(threads), "--report", report] + options
    rc = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True).returncode
    return rc, json.load(open(report))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--curvemesh", default=default_binary("curvemesh"))
    ap.add_argument("--threads", type=int, default=2)
    args = ap.parse_args()
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for name, file, options, paper in CASES:
            path = os.path.join(SAMPLES, file)
            rc0, naive = run(args.curvemesh, path, options + ["--curve", "boundary-only"], os.path.join(tmp, "n.msh"),
                             os.path.join(tmp, "n.json"), args.threads)
            msh = os.path.join(tmp, "e.msh")
            rc, r = run(args.curvemesh, path, options, msh, os.path.join(tmp, "e.json"), args.threads)
            if rc != 0:
                sys.exit(f"{file}: exit {rc}: {r.get('error')}")
            sj = scaled_jacobians(msh)
            row = {"case": name, "file": file, "options": " ".join(options), "paper": paper,
                   "triangles": r["mesh"]["triangles"], "boundary_only_exit": rc0,
                   "boundary_only_invalid": naive["quality"]["certified_invalid"],
                   "iterations": r["curving"]["iterations"], "certified_invalid": r["quality"]["certified_invalid"],
                   "sj_above_0_9": int((sj > 0.9).sum()), "share_sj_above_0_9": float((sj > 0.9).mean()),
                   "min_sj": float(sj.min()), "min_jacobian_ratio": r["quality"]["min_jacobian_ratio"],
                   "max_node_distance_rel": r["geometry"]["max_node_distance_rel"],
                   "seconds": r["timings_s"]["total"]}
            if "boundary_layer" in r:
                row["boundary_layer"] = r["boundary_layer"]
            rows.append(row)
            print(json.dumps(row), flush=True)
    with open(os.path.join(REPO, "bench", "RESULTS-2d.json"), "w") as f:
        json.dump(rows, f, indent=1)
    lines = ["# The paper's 2D cases (bench/planar_2d.py)", "",
             "Options per case in RESULTS-2d.json. S_J = min/max det J sampled at 66 points per triangle; "
             "'invalid' = certified invalid (Bézier coefficients of det J).", "",
             "| case | triangles | invalid, boundary-only | iterations | S_J > 0.9 | min S_J | certified | "
             "nodes to CAD (x diag) | paper |", "|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {r['case']} | {r['triangles']} | {r['boundary_only_invalid']} | {r['iterations']} | "
                     f"{r['sj_above_0_9']} ({100 * r['share_sj_above_0_9']:.1f}%) | {r['min_sj']:.3f} | "
                     f"{'all' if r['certified_invalid'] == 0 else r['certified_invalid']} | "
                     f"{r['max_node_distance_rel']:.1e} | {r['paper']} |")
    lines += ["", "Boundary layers (columns on CAD edges, not in a trailing-edge fan; curved = the P2 column edge's "
              "tangent at the wall, thickness change = |P2 arc length / straight length - 1|):", "",
              "| case | layers | columns (fans) | first-layer aspect min / median | angle straight max | "
              "angle curved median / p95 / max | layer 1 thickness change median / max | all layers max |",
              "|---|---|---|---|---|---|---|---|"]
    for r in rows:
        b = r.get("boundary_layer")
        if not b:
            continue
        lines.append(f"| {r['case']} | {b['layers']} | {b['columns']} ({b['fans']}) | "
                     f"{b['min_first_aspect_ratio']:.0f} / {b['median_first_aspect_ratio']:.0f} | "
                     f"{b['straight_angle_max_deg']:.2f} | {b['angle_median_deg']:.2f} / {b['angle_p95_deg']:.2f} / "
                     f"{b['angle_max_deg']:.2f} | {100 * b['thickness_change_median'][0]:.3f}% / "
                     f"{100 * b['thickness_change_max'][0]:.2f}% | {100 * max(b['thickness_change_max']):.2f}% |")
    with open(os.path.join(REPO, "bench", "RESULTS-2d.md"), "w") as f:
        f.write("\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
