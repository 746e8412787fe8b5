#!/usr/bin/python3
"""Scaling of curvemesh with mesh size on cad-samples/sphere_in_box.step (a box with a spherical void).

Run from the repository root:

    /usr/bin/python3 bench/scaling.py [--targets 10000 100000 1000000] [--out bench/RESULTS-scaling.md]
        [--curvemesh BIN] [--timeout 900] [--input cad-samples/sphere_in_box.step] [--order 3]

For each target tet count the size is found with linear runs (--order 1, same tet count as the
curved mesh): starting from the default size, size *= (count/target)^(1/3) until the count is
within --tolerance (default 15%) or --search-steps runs were made. Then one full curved run
(--order 2, or --order P; the linear count is the same at any order) at that size gives, from its JSON report, the time per stage (cad, surface, volume,
curving, optimize, quality, write, total; "optimize adds" = optimize / (total - optimize)), and from /usr/bin/time -v the peak memory ("Maximum resident
set size") and bytes per tet. A run that fails is recorded with its exit code and message; after
a run that exceeds --timeout (or a failed size search) the larger targets are skipped. Finally the exponent b of total time ~ tets^b is fitted by least
squares on log-log over the successful runs. Writes --out (markdown) and the same name .json.
"""
import argparse
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from bench_common import (REPO, default_binary, last_line, machine_info, machine_markdown, read_json,  # noqa: E402
                          run_timed, write_results)

STAGES = ["cad", "surface", "volume", "curving", "optimize", "quality", "write", "total"]


def parse_args():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--input", default=os.path.join(REPO, "cad-samples", "sphere_in_box.step"))
    p.add_argument("--targets", type=int, nargs="*", default=[10000, 100000, 1000000])
    p.add_argument("--order", type=int, default=2, help="order of the curved runs (2, 3, 4)")
    p.add_argument("--out", help="default bench/RESULTS-scaling.md, at order P > 2 bench/RESULTS-scaling-pP.md")
    p.add_argument("--curvemesh", default=default_binary("curvemesh"))
    p.add_argument("--timeout", type=float, default=900.0, help="seconds per curved run")
    p.add_argument("--tolerance", type=float, default=0.15)
    p.add_argument("--search-steps", type=int, default=4)
    p.add_argument("--commit", help="git commit the binary was built from (default: the repository HEAD)")
    p.add_argument("--work", default="/tmp/curvemesh-bench-scaling")
    return p.parse_args()


def run_curvemesh(args, size, order, tag, timeout):
    """One curvemesh run; returns (run dict, report dict or None)."""
    out = os.path.join(args.work, "%s.msh" % tag)
    report = os.path.join(args.work, "%s.json" % tag)
    for stale in (out, report):
        if os.path.exists(stale):
            os.remove(stale)
    cmd = [args.curvemesh, args.input, "-o", out, "--report", report, "-q", "--order", str(order)]
    if size:
        cmd += ["--size", "%.6g" % size]
    run = run_timed(cmd, timeout)
    data = read_json(report)
    if os.path.exists(out):
        os.remove(out)
    return run, data


def tet_count(args, size):
    """(size used, linear tet count or None) of a linear run at size (None = default size)."""
    run, data = run_curvemesh(args, size, 1, "search", args.timeout)
    if not data:
        return size, None
    return data["mesh"]["size"], data["mesh"]["tetrahedra"]


def find_size(args, target, known):
    """Size whose linear tet count is within tolerance of target; known = [(size, count)] so far."""
    size, count = min(known, key=lambda sc: abs(math.log(sc[1] / target)))
    history = []
    for _ in range(args.search_steps):
        if abs(count / target - 1) <= args.tolerance:
            break
        size, count = tet_count(args, size * (count / target) ** (1.0 / 3.0))
        history.append({"size": size, "tets": count})
        if count is None:
            return {"size": size, "tets": None, "history": history}
        known.append((size, count))
    return {"size": size, "tets": count, "history": history}


def curved_run(args, size, target):
    run, data = run_curvemesh(args, size, args.order, "curved-%d" % target, args.timeout)
    result = {"size": size, "rc": run["rc"], "timed_out": run["timed_out"], "wall_s": run["wall_s"],
              "max_rss_kb": run["max_rss_kb"], "error": None}
    if run["timed_out"]:
        result["error"] = "timeout after %.0f s" % args.timeout
    elif run["rc"] != 0:
        result["error"] = "exit %s: %s" % (run["rc"], last_line(run["output"])[:300])
    if data:
        result["tets"] = data["mesh"]["tetrahedra"]
        result["timings_s"] = data.get("timings_s", {})
        result["iterations"] = data.get("curving", {}).get("iterations")
        result["invalid"] = data.get("quality", {}).get("certified_invalid")
        result["min_sj"] = data.get("quality", {}).get("min_scaled_jacobian")
        if result["max_rss_kb"]:
            result["bytes_per_tet"] = result["max_rss_kb"] * 1024.0 / result["tets"]
    return result


def fit_exponent(points):
    """Least-squares slope b of log(y) = a + b log(x) over points [(x, y)], or None if < 2 points."""
    if len(points) < 2:
        return None
    xs = [math.log(x) for x, _ in points]
    ys = [math.log(y) for _, y in points]
    mx, my = sum(xs) / len(xs), sum(ys) / len(ys)
    sxx = sum((x - mx) ** 2 for x in xs)
    return sum((x - mx) * (y - my) for x, y in zip(xs, ys)) / sxx if sxx > 0 else None


def markdown(rows, fits, info, args):
    head = ["target", "size", "tets", "iter", "invalid", "min S_J"] + ["%s s" % s for s in STAGES] + \
           ["optimize adds", "wall s", "peak RSS MB", "bytes/tet"]
    lines = ["# curvemesh scaling on %s%s" % (os.path.basename(args.input), "" if args.order == 2 else ", order %d" % args.order), "",
             "Produced by `/usr/bin/python3 bench/scaling.py%s` (see bench/README.md). Stage times from the " % (
                 "" if args.order == 2 else " --order %d" % args.order) +
             "JSON report; wall time and peak memory of the whole process from /usr/bin/time -v; one run per size.",
             "", machine_markdown(info), "", "| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    notes = []
    for row in rows:
        t = row.get("timings_s") or {}
        cells = [str(row["target"]), "%.5g" % row["size"], str(row.get("tets", "–")), str(row.get("iterations", "–")),
                 str(row.get("invalid", "–")), "%.3f" % row["min_sj"] if row.get("min_sj") is not None else "–"]
        cells += ["%.2f" % t[s] if s in t else "–" for s in STAGES]
        rest = t.get("total", 0) - t.get("optimize", 0)
        cells.append("%.1f%%" % (100 * t["optimize"] / rest) if "optimize" in t and rest > 0 else "–")
        cells += ["%.1f" % row["wall_s"], "%.0f" % (row["max_rss_kb"] / 1024.0) if row.get("max_rss_kb") else "–",
                  "%.0f" % row["bytes_per_tet"] if row.get("bytes_per_tet") else "–"]
        lines.append("| " + " | ".join(cells) + " |")
        if row.get("error"):
            notes.append("- target %d: %s" % (row["target"], row["error"]))
    lines += [""] + notes + [""] if notes else [""]
    lines.append("Fitted exponent b in time ~ tets^b (least squares on log-log, successful runs): " +
                 ", ".join("%s %s" % (k, "%.2f" % v if v is not None else "–") for k, v in fits.items()))
    return "\n".join(lines) + "\n"


def main():
    args = parse_args()
    if not args.out:
        args.out = os.path.join("bench", "RESULTS-scaling.md" if args.order == 2 else "RESULTS-scaling-p%d.md" % args.order)
    os.makedirs(args.work, exist_ok=True)
    info = machine_info(args.curvemesh, args.commit)
    default_size, default_count = tet_count(args, None)
    if default_count is None:
        sys.exit("scaling: curvemesh failed at the default size on %s" % args.input)
    known = [(default_size, default_count)]
    rows = []
    json_path = os.path.splitext(args.out)[0] + ".json"
    for target in args.targets:
        found = find_size(args, target, known)
        print("target %d: size %.5g -> %s linear tets" % (target, found["size"], found["tets"]), flush=True)
        row = {"target": target, "search": found}
        if found["tets"] is None:
            row.update({"size": found["size"], "wall_s": 0.0, "error": "linear run failed during the size search"})
        else:
            row.update(curved_run(args, found["size"], target))
        print("  %s" % {k: row.get(k) for k in ("tets", "wall_s", "max_rss_kb", "error")}, flush=True)
        rows.append(row)
        ok = [r for r in rows if not r.get("error") and r.get("timings_s")]
        fits = {s: fit_exponent([(r["tets"], r["timings_s"][s]) for r in ok if r["timings_s"].get(s, 0) > 0])
                for s in ("total", "surface", "volume", "curving")}
        write_results(args.out, markdown(rows, fits, info, args),
                      {"machine": info, "input": os.path.relpath(os.path.abspath(args.input), REPO), "rows": rows, "fits": fits})
        if row.get("timed_out") or found["tets"] is None:
            print("  stopping: larger targets skipped", flush=True)
            break
    print("wrote %s and %s" % (args.out, json_path))


if __name__ == "__main__":
    main()
