#!/usr/bin/python3
"""Side-by-side benchmark of curvemesh against Gmsh on the real-world CAD corpus.

Run with Debian's python (it has python3-gmsh), from the repository root:

    /usr/bin/python3 bench/compare_gmsh.py [--files a.step b.stp ...] [--repeats 3]
        [--out bench/RESULTS-gmsh.md] [--curvemesh BIN] [--check BIN] [--timeout 300]

For each corpus file (default: every file in --corpus except bad_*):
  1. curvemesh at its default size -> N tets (its report gives the size used);
  2. a Gmsh -clmax H with a linear tet count within +-20% of N: H starts from curvemesh's size
     (scaled to Gmsh's model units by the bounding-box diagonals) and is multiplied by
     (count/N)^(1/3) up to --search-steps times; the closest H is kept;
  3. `gmsh F -3 -order P -clmax H -nt T -o out.msh` (P = --order, default 2, curvemesh gets the same;
     T = --threads, idem), plain, with Mesh.HighOrderOptimize 2 and 3 (--variants picks among them);
  4. every mesh (curvemesh's and Gmsh's) is certified by curvemesh-check (invalid count, min S_J);
  5. each mesher is timed as a whole process; the wall time is the median of --repeats runs
     (a run that fails, times out, or takes more than --repeat-limit = 60 s is not repeated).
IGES files and files that curvemesh had to sew are given to Gmsh with Geometry.OCCSewFaces=1 and
Geometry.OCCMakeSolids=1 (the corpus's IGES files hold faces only; without sewing Gmsh meshes nothing). Failures are table rows with the exit code and message.
Writes the markdown table to --out and the raw figures to the same name with .json (rewritten after
every file; --resume keeps the rows already there and measures only the other files).
"""
import argparse
import os
import subprocess
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from bench_common import (CORPUS, certify, corpus_files, curvemesh_file_options, default_binary,  # noqa: E402
                          last_line, machine_info, machine_markdown, median, read_json, resumed_rows,
                          run_timed, write_results)

GMSH_VARIANTS = [("plain", []), ("ho2", ["-setnumber", "Mesh.HighOrderOptimize", "2"]),
                 ("ho3", ["-setnumber", "Mesh.HighOrderOptimize", "3"])]
GMSH_SEW = ["-setnumber", "Geometry.OCCSewFaces", "1", "-setnumber", "Geometry.OCCMakeSolids", "1"]


def parse_args():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--corpus", default=CORPUS)
    p.add_argument("--files", nargs="*", help="file names in --corpus (or paths); default all but bad_*")
    p.add_argument("--repeats", type=int, default=3)
    p.add_argument("--out", default=os.path.join("bench", "RESULTS-gmsh.md"))
    p.add_argument("--curvemesh", default=default_binary("curvemesh"))
    p.add_argument("--check", default=default_binary("curvemesh-check"))
    p.add_argument("--timeout", type=float, default=300.0, help="seconds per mesher run")
    p.add_argument("--repeat-limit", type=float, default=60.0, help="a run longer than this is not repeated")
    p.add_argument("--resume", action="store_true",
                   help="keep the rows already in the .json next to --out and skip those files")
    p.add_argument("--search-steps", type=int, default=8)
    p.add_argument("--threads", type=int, default=os.cpu_count() or 1,
                   help="threads for both Gmsh (-nt) and curvemesh (--threads)")
    p.add_argument("--order", type=int, default=2, help="element order for both meshers (2, 3, 4)")
    p.add_argument("--variants", default="plain,ho2,ho3",
                   help="Gmsh runs, among plain, ho2 (HighOrderOptimize 2) and ho3 (comma-separated)")
    p.add_argument("--commit", help="git commit the binary was built from (default: the repository HEAD)")
    p.add_argument("--work", default="/tmp/curvemesh-bench-gmsh", help="scratch folder for meshes")
    return p.parse_args()


def failure_message(run, output_lines_with=("error", "Error")):
    """'timeout', or the exit code and the first error line of the output."""
    if run["timed_out"]:
        return "timeout"
    errors = [l.strip() for l in run["output"].splitlines() if any(k in l for k in output_lines_with)]
    message = errors[0] if errors else last_line(run["output"])
    return "exit %s: %s" % (run["rc"], message[:200])


def run_ours(args, path, work, report):
    out = os.path.join(work, "ours.msh")
    cmd = ([args.curvemesh, path, "-o", out, "--report", report, "-q", "--threads", str(THREADS[0]),
            "--order", str(args.order)] + curvemesh_file_options(path))
    return run_timed(cmd, args.timeout), out


def gmsh_diagonal(path, sew, timeout=120):
    """Bounding-box diagonal of the model as Gmsh loads it (Gmsh's units), or None."""
    code = ("import gmsh,sys\ngmsh.initialize(['', '-nopopup'])\ngmsh.option.setNumber('General.Terminal', 0)\n"
            "%s\ngmsh.open(sys.argv[1])\nb = gmsh.model.getBoundingBox(-1, -1)\n"
            "print(sum((b[i + 3] - b[i]) ** 2 for i in range(3)) ** 0.5)\n") % (
        "gmsh.option.setNumber('Geometry.OCCSewFaces', 1); gmsh.option.setNumber('Geometry.OCCMakeSolids', 1)"
        if sew else "")
    try:
        result = subprocess.run(["/usr/bin/python3", "-c", code, path], capture_output=True, text=True,
                                timeout=timeout)
        return float(result.stdout.strip().splitlines()[-1])
    except (subprocess.TimeoutExpired, ValueError, IndexError):
        return None


# Both meshers get the same number of threads (--threads) and the same order (--order).
THREADS = [os.cpu_count() or 1]
ORDER = [2]


def gmsh_command(path, size, out, sew, extra=(), order=None):
    order = ORDER[0] if order is None else order
    return (["gmsh", path, "-3", "-order", str(order), "-clmax", "%.6g" % size, "-nt", str(THREADS[0]), "-o", out]
            + (GMSH_SEW if sew else []) + list(extra))


def gmsh_linear_count(args, path, size, sew, work):
    """Linear tet count of Gmsh at -clmax size (None on failure) and the failure message."""
    out = os.path.join(work, "search.msh")
    if os.path.exists(out):
        os.remove(out)
    run = run_timed(gmsh_command(path, size, out, sew, order=1), args.timeout)
    tets = certify(args.check, out)["tets"] if os.path.exists(out) else None
    failed = run["timed_out"] or run["rc"] != 0 or not tets
    return tets, (failure_message(run) if failed else None)


def search_gmsh_size(args, path, target, start, sew, work):
    """-clmax giving a count within +-20% of target. Returns dict size, count, history, error."""
    size, history, best = start, [], None
    for _ in range(args.search_steps):
        count, error = gmsh_linear_count(args, path, size, sew, work)
        history.append({"size": size, "tets": count, "error": error})
        if not count:
            return {"size": size, "count": None, "history": history, "error": error}
        if best is None or abs(count / target - 1) < abs(best[1] / target - 1):
            best = (size, count)
        if abs(count / target - 1) <= 0.2:
            break
        size *= (count / target) ** (1.0 / 3.0)
    return {"size": best[0], "count": best[1], "history": history, "error": None}


def timed_repeats(args, make_run):
    """Runs make_run() up to args.repeats times (stops at the first failure); median wall time."""
    runs = []
    for _ in range(args.repeats):
        run = make_run()
        runs.append(run)
        if run["timed_out"] or run["rc"] != 0 or run["wall_s"] > args.repeat_limit:
            break
    return runs, median([r["wall_s"] for r in runs if not r["timed_out"] and r["rc"] == 0])


def bench_ours(args, path, work):
    report = os.path.join(work, "ours.json")
    outs = []

    def once():
        run, out = run_ours(args, path, work, report)
        outs.append(out)
        return run
    runs, wall = timed_repeats(args, once)
    last = runs[-1]
    data = read_json(report) or {}
    result = {"wall_s": wall, "walls": [r["wall_s"] for r in runs], "max_rss_kb": last["max_rss_kb"],
              "rc": last["rc"], "error": None if last["rc"] == 0 else failure_message(last),
              "size": data.get("mesh", {}).get("size"), "diag": data.get("cad", {}).get("bbox_diagonal"),
              "sewn": bool(data.get("cad", {}).get("sewn")), "iterations": data.get("curving", {}).get("iterations"),
              "timings_s": data.get("timings_s")}
    result.update(certify(args.check, outs[-1]) if os.path.exists(outs[-1]) else {"tets": data.get("mesh", {}).get("tetrahedra")})
    return result


def linear_count(args, path, work):
    """Tet count of a linear (--order 1) curvemesh run, to match Gmsh when curving failed; or None."""
    report = os.path.join(work, "ours-linear.json")
    cmd = [args.curvemesh, path, "-o", os.path.join(work, "ours-linear.msh"), "--report", report, "-q",
           "--order", "1"] + curvemesh_file_options(path)
    run = run_timed(cmd, args.timeout)
    data = read_json(report) if run["rc"] == 0 else None
    return data["mesh"]["tetrahedra"] if data else None


def bench_gmsh_variant(args, path, size, sew, extra, work, name):
    out = os.path.join(work, "gmsh-%s.msh" % name)
    runs, wall = timed_repeats(args, lambda: run_timed(gmsh_command(path, size, out, sew, extra), args.timeout))
    last = runs[-1]
    failed = last["timed_out"] or last["rc"] != 0 or not os.path.exists(out)
    errors = [l.strip() for l in last["output"].splitlines() if l.startswith("Error")]
    result = {"wall_s": wall, "walls": [r["wall_s"] for r in runs], "max_rss_kb": last["max_rss_kb"],
              "rc": last["rc"], "error": failure_message(last) if failed else (errors[0][:200] if errors else None)}
    if os.path.exists(out) and not last["timed_out"]:
        result.update(certify(args.check, out))
        os.remove(out)
    if not result.get("tets") and not result["error"]:
        result["error"] = "no tetrahedra written"
    return result


def bench_file(args, path):
    name = os.path.basename(path)
    work = os.path.join(args.work, name)
    os.makedirs(work, exist_ok=True)
    print("== %s" % name, flush=True)
    load_before = os.getloadavg()[0]
    ours = bench_ours(args, path, work)
    print("   ours: %s" % {k: ours.get(k) for k in ("tets", "invalid", "min_sj", "wall_s", "error")}, flush=True)
    row = {"file": name, "ours": ours, "gmsh": {}}
    sew = ours["sewn"] or name.lower().endswith((".igs", ".iges"))
    diag = gmsh_diagonal(path, sew)
    ours_size = ours["size"] or (0.05 * ours["diag"] if ours["diag"] else None)
    if diag and ours_size and ours["diag"]:
        start = ours_size * diag / ours["diag"]
    else:
        start = 0.05 * diag if diag else 1.0
    target = ours.get("tets") or linear_count(args, path, work)
    if target:
        search = search_gmsh_size(args, path, target, start, sew, work)
    else:
        search = {"size": start, "count": None, "history": [], "error": None}
    search["target"] = target
    row["gmsh_size"] = search
    print("   gmsh -clmax %.4g -> %s tets %s" % (search["size"], search["count"], search["error"] or ""), flush=True)
    for variant, extra in selected_variants(args):
        if search["error"] == "timeout":
            row["gmsh"][variant] = {"error": "timeout (size search)", "wall_s": None}
            continue
        row["gmsh"][variant] = bench_gmsh_variant(args, path, search["size"], sew, extra, work, variant)
        g = row["gmsh"][variant]
        print("   gmsh %s: %s" % (variant, {k: g.get(k) for k in ("tets", "invalid", "min_sj", "wall_s", "error")}),
              flush=True)
    row["load"] = [round(load_before, 2), round(os.getloadavg()[0], 2)]  # 1-minute load: the machine may be shared
    return row


def selected_variants(args):
    names = args.variants.split(",")
    return [(v, extra) for v, extra in GMSH_VARIANTS if v in names]


VARIANT_LABELS = {"plain": "plain", "ho2": "HO=2", "ho3": "HO=3"}


def fmt(value, spec="%s"):
    return "–" if value is None else spec % value


def cells(result):
    if result.get("tets") is None and result.get("error"):
        error = result["error"]
        code = "timeout" if error.startswith("timeout") else error.split(":")[0]
        walls = result.get("walls") or []
        return ["FAIL (%s)" % code, "", "", fmt(walls[-1] if walls and code != "timeout" else None, "%.2f")]
    return [fmt(result.get("tets")), fmt(result.get("invalid")), fmt(result.get("min_sj"), "%.3f"),
            fmt(result.get("wall_s"), "%.2f")]


def ratio(ours, gmsh):
    if ours.get("wall_s") and gmsh.get("wall_s"):
        return "%.2f" % (ours["wall_s"] / gmsh["wall_s"])
    return "–"


def markdown(rows, info, args):
    variants = [v for v, _ in selected_variants(args)]
    head = ["file", "ours tets", "inv", "min S_J", "s"]
    for v in variants:
        head += ["gmsh %s tets" % VARIANT_LABELS[v], "inv", "min S_J", "s"]
    head += ["ours/%s" % VARIANT_LABELS[v].replace("=", "") for v in variants] + ["load"]
    title = "# curvemesh vs Gmsh on the real-world corpus" + ("" if args.order == 2 else ", order %d" % args.order)
    lines = [title, "",
             "Produced by `/usr/bin/python3 bench/compare_gmsh.py%s` (see bench/README.md). Wall times are whole " % (
                 "" if args.order == 2 else " --order %d" % args.order) +
             "processes, median of %d runs (1 when a run took > %.0f s); `inv` = tets certified invalid by curvemesh-check "
             "(Bezier bounds of det J; undecided tets are listed in the JSON). Ratios < 1: curvemesh faster. load: the "
             "1-minute load average before / after the file's runs." % (
                 args.repeats, args.repeat_limit),
             "", machine_markdown(info), "", "| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    notes = []
    for row in rows:
        ours, gmsh = row["ours"], row["gmsh"]
        line = [row["file"]] + cells(ours)
        for v in variants:
            line += cells(gmsh.get(v, {}))
        line += [ratio(ours, gmsh.get(v, {})) for v in variants]
        line.append("%s / %s" % tuple(row["load"]) if row.get("load") else "–")
        lines.append("| " + " | ".join(line) + " |")
        size = row["gmsh_size"]
        if size.get("target"):
            matched = "target %s%s" % (size["target"], "" if ours.get("tets") else " = curvemesh --order 1 count")
        else:
            matched = "no curvemesh count to match: 0.05 x diagonal, as curvemesh's default"
        note = "`%s`: Gmsh -clmax %.4g, %s tets linear (%s; search %s)" % (
            row["file"], size["size"], fmt(size["count"]), matched,
            ", ".join("%.4g->%s" % (h["size"], h["tets"]) for h in size["history"]))
        errors = ["ours: " + ours["error"]] if ours.get("error") else []
        errors += ["gmsh %s: %s" % (v, gmsh[v]["error"]) for v in variants
                   if gmsh.get(v, {}).get("error")]
        notes.append(note + ("; " + "; ".join(errors) if errors else ""))
    lines += ["", "## Gmsh sizes and failures", ""] + ["- " + n for n in notes]
    return "\n".join(lines) + "\n"


def main():
    args = parse_args()
    THREADS[0] = args.threads
    ORDER[0] = args.order
    os.makedirs(args.work, exist_ok=True)
    info = machine_info(args.curvemesh, args.commit)
    json_path = os.path.splitext(args.out)[0] + ".json"
    rows = resumed_rows(args.out, info) if args.resume else []
    done = {r["file"] for r in rows}
    for path in corpus_files(args.corpus, args.files):
        if os.path.basename(path) in done:
            continue
        rows.append(bench_file(args, path))
        write_results(args.out, markdown(rows, info, args), {"machine": info, "rows": rows})
    print("wrote %s and %s" % (args.out, json_path))


if __name__ == "__main__":
    main()
