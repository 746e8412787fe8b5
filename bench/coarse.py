#!/usr/bin/python3
"""Coarse meshes: where the naive boundary-only curving inverts elements, does the elastic loop not?

Run from the repository root:

    /usr/bin/python3 bench/coarse.py [--corpus ../shared/cad-real] [--samples cad-samples]
        [--files F ...] [--fractions 0.1 0.15 0.2 0.3] [--timeout 900]

For each file (every STEP/IGES file of --corpus but bad_*, then of --samples):
1. The coarse size: the first fraction f of --fractions (of the bounding-box diagonal; the default
   size is 0.05) at which `curvemesh --curve boundary-only --relative-size f --curvature-retries 0`
   leaves at least one element certified invalid (its JSON report, written also on failure).
   When no fraction inverts an element, the coarsest one is used and the row says so.
2. The elastic loop with default options at that size: exit code, curving iterations, surface
   attempts, certified valid/invalid/undecided, min scaled Jacobian, distance of the boundary nodes
   to the CAD, boundary edges held back at folded face corners, wall time.
Per-file options (the sewing tolerance of hammer_45f.iges) come from tests/regression_expected.tsv.
Output: bench/RESULTS-coarse.md (--out) and the raw figures in RESULTS-coarse.json, rewritten after
every file.
"""
import argparse
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from bench_common import (CORPUS, REPO, corpus_files, curvemesh_file_options, default_binary, last_line,  # noqa: E402
                          machine_info, machine_markdown, read_json, resumed_rows, run_timed, write_results)


def parse_args():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--corpus", default=CORPUS)
    p.add_argument("--samples", default=os.path.join(REPO, "cad-samples"))
    p.add_argument("--files", nargs="*", help="file names in --corpus (or paths); default: corpus and samples")
    p.add_argument("--fractions", nargs="*", type=float, default=[0.1, 0.15, 0.2, 0.3])
    p.add_argument("--timeout", type=float, default=900.0, help="seconds per run")
    p.add_argument("--out", default=os.path.join("bench", "RESULTS-coarse.md"))
    p.add_argument("--curvemesh", default=default_binary("curvemesh"))
    p.add_argument("--commit", help="git commit the binary was built from (default: the repository HEAD)")
    p.add_argument("--work", default="/tmp/curvemesh-bench-coarse", help="scratch folder for meshes")
    p.add_argument("--resume", action="store_true",
                   help="keep the rows of the .json next to --out; run only the files not in it, and --files again")
    return p.parse_args()


def run_curvemesh(args, path, fraction, extra, tag):
    """One curvemesh run at --relative-size fraction; (run, report or {})."""
    out = os.path.join(args.work, tag + ".msh")
    report = os.path.join(args.work, tag + ".json")
    for stale in (out, report):
        if os.path.exists(stale):
            os.remove(stale)
    cmd = [args.curvemesh, path, "-o", out, "--report", report, "-q", "--relative-size", "%g" % fraction]
    run = run_timed(cmd + curvemesh_file_options(path) + list(extra), args.timeout)
    return run, read_json(report) or {}


def invalid_count(report):
    return report.get("quality", {}).get("certified_invalid")


def bench_file(args, path):
    name = os.path.basename(path)
    row = {"file": name, "search": []}
    fraction = None
    for f in args.fractions:
        run, report = run_curvemesh(args, path, f, ["--curve", "boundary-only", "--curvature-retries", "0"],
                                    "naive")
        invalid = invalid_count(report)
        row["search"].append({"fraction": f, "rc": run["rc"], "invalid": invalid,
                              "tets": report.get("mesh", {}).get("tetrahedra")})
        fraction = f
        if invalid:
            break
    naive = row["search"][-1]
    row.update({"fraction": fraction, "naive_invalid": naive["invalid"], "naive_tets": naive["tets"],
                "naive_error": None if naive["invalid"] is not None else last_line(run["output"])})
    run, report = run_curvemesh(args, path, fraction, [], "elastic")
    quality, curving = report.get("quality", {}), report.get("curving", {})
    row.update({"rc": run["rc"], "timed_out": run["timed_out"], "wall_s": run["wall_s"],
                "tets": report.get("mesh", {}).get("tetrahedra"),
                "attempts": report.get("surface", {}).get("attempts"),
                "iterations": curving.get("iterations"), "relaxed_edges": curving.get("relaxed_edges"),
                "valid": quality.get("certified_valid"), "invalid": quality.get("certified_invalid"),
                "undecided": quality.get("undecided"), "min_sj": quality.get("min_scaled_jacobian"),
                "node_distance_rel": report.get("geometry", {}).get("max_boundary_node_distance_rel"),
                "error": report.get("error", {}).get("message") if run["rc"] != 0 else None})
    if run["timed_out"]:
        row["error"] = "timeout after %.0f s" % args.timeout
    return row


def verdict(row):
    if row["rc"] != 0:
        return "exit %s" % row["rc"] if row["rc"] is not None else "timeout"
    if row.get("invalid") or row.get("undecided"):
        return "INVALID"
    if row.get("node_distance_rel") is not None and row["node_distance_rel"] >= 1e-9:
        return "certified, off CAD"
    return "certified"


def fmt(value, spec="%s"):
    return spec % value if value is not None else "–"


def markdown(rows, info, args):
    head = ["file", "size/diag", "naive: tets", "naive: invalid", "elastic", "tets", "attempts", "iter",
            "min S_J", "node dist/diag", "held-back edges", "wall s"]
    lines = ["# Coarse meshes: boundary-only against the elastic loop", "",
             "Produced by `/usr/bin/python3 bench/coarse.py` (see bench/README.md). The size is the first of "
             "%s × the bounding-box diagonal at which boundary-only curving leaves elements certified invalid; "
             "the elastic loop then runs with default options at that size." % " / ".join("%g" % f for f in args.fractions),
             "", machine_markdown(info), "", "| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    notes = []
    for row in rows:
        lines.append("| " + " | ".join([
            row["file"], "%g" % row["fraction"], fmt(row["naive_tets"]), fmt(row["naive_invalid"]), verdict(row),
            fmt(row["tets"]), fmt(row["attempts"]), fmt(row["iterations"]), fmt(row["min_sj"], "%.3g"),
            fmt(row["node_distance_rel"], "%.1e"), fmt(row["relaxed_edges"]), "%.1f" % row["wall_s"]]) + " |")
        if not row["naive_invalid"]:
            notes.append("- %s: boundary-only inverts no element up to %g × diagonal%s" % (
                row["file"], row["fraction"], " (%s)" % row["naive_error"] if row["naive_error"] else ""))
        if row.get("error"):
            notes.append("- %s: %s" % (row["file"], row["error"][:300]))
    done = [r for r in rows if r["naive_invalid"]]
    ok = [r for r in done if verdict(r) == "certified"]
    lines += ["", "Of %d files where boundary-only inverted elements, the elastic loop gave %d certified meshes "
              "with every boundary node on the CAD (< 1e-9 × diagonal)." % (len(done), len(ok))]
    return "\n".join(lines + ([""] + notes if notes else [])) + "\n"


def main():
    args = parse_args()
    os.makedirs(args.work, exist_ok=True)
    info = machine_info(args.curvemesh, args.commit)
    if args.files:
        paths = corpus_files(args.corpus, args.files)
    else:
        paths = (corpus_files(args.corpus) if os.path.isdir(args.corpus) else []) + corpus_files(args.samples)
    rows = []
    if args.resume:  # the earlier rows; files named by --files are measured again in place
        redo = {os.path.basename(p) for p in (args.files or [])}
        rows = resumed_rows(args.out, info, redo)
        done = {r["file"] for r in rows} - redo
        paths = [p for p in paths if os.path.basename(p) not in done]
    json_path = None
    for path in paths:
        row = bench_file(args, path)
        print("%s: %g x diag, naive invalid %s, elastic %s in %.1f s" % (
            row["file"], row["fraction"], row["naive_invalid"], verdict(row), row["wall_s"]), flush=True)
        at = [i for i, r in enumerate(rows) if r["file"] == row["file"]]
        if at:
            rows[at[0]] = row
        else:
            rows.append(row)
        json_path = write_results(args.out, markdown(rows, info, args), {"machine": info, "rows": rows})
    print("wrote %s and %s" % (args.out, json_path))


if __name__ == "__main__":
    main()
