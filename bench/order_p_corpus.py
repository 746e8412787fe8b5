#!/usr/bin/python3
"""--order 3 over every cad-real solid file (not bad_*), with P2 beside it.

  /usr/bin/python3 bench/order_p_corpus.py [--bin build/bin/curvemesh] [--threads 2] [--orders 3,2]
                                           [--files a.stp b.step ...] [--timeout 900] [--out RESULTS.md]
  /usr/bin/python3 bench/order_p_corpus.py --merge a.json b.json   (rows of runs split over processes)

Each file at its default size, each order, one run with --allow-partial (so that a mesh with
boundary nodes off the CAD still reports its figures) and the file's options from
tests/regression_expected.tsv. Per run: certified (no invalid, no undecided element), boundary
nodes off the CAD (curving.relaxed_edges), min S_J, curving attempts, wall time, and the load
average (1 min) before and after it: the machine may be shared. Writes
bench/RESULTS-order-p-corpus.md and .json after every run (an interrupted run keeps what it has).
"""
import argparse
import json
import os
import tempfile

from bench_common import CORPUS, REPO, corpus_files, curvemesh_file_options, default_binary, machine_info, \
    machine_markdown, read_json, run_timed, write_results

OUT = os.path.join(REPO, "bench", "RESULTS-order-p-corpus.md")


def run(binary, path, order, threads, timeout):
    with tempfile.TemporaryDirectory() as tmp:
        report = os.path.join(tmp, "r.json")
        cmd = [binary, path, "-o", os.path.join(tmp, "m.msh"), "--order", str(order), "--threads", str(threads),
               "--allow-partial", "-q", "--report", report] + curvemesh_file_options(path)
        load_before = os.getloadavg()[0]
        t = run_timed(cmd, timeout)
        r = read_json(report) or {}
    q, c, m = r.get("quality", {}), r.get("curving", {}), r.get("mesh", {})
    certified = None
    if q:
        certified = q.get("certified_invalid") == 0 and q.get("undecided") == 0
    return {"file": os.path.basename(path), "order": order, "rc": t["rc"], "timed_out": t["timed_out"],
            "wall_s": round(t["wall_s"], 2), "load_before": round(load_before, 2),
            "load_after": round(os.getloadavg()[0], 2), "tets": m.get("tetrahedra"), "certified": certified,
            "off_cad": c.get("relaxed_edges"), "min_sj": q.get("min_scaled_jacobian"),
            "attempts": r.get("surface", {}).get("attempts"),
            "max_dev_rel": r.get("geometry", {}).get("max_curved_face_deviation_rel"),
            "error": (r.get("error") or {}).get("message") or ("" if t["rc"] == 0 else t["output"].strip()[-200:])}


def fmt(value, spec):
    return "-" if value is None else format(value, spec)


def markdown(info, rows, orders):
    lines = ["# --order 3 over the cad-real corpus (P2 beside it)", "",
             "`/usr/bin/python3 bench/order_p_corpus.py` (default size, `--allow-partial`, the files' options "
             "from tests/regression_expected.tsv). certified: no element invalid or undecided; off CAD: boundary "
             "nodes left off the CAD (`curving.relaxed_edges`); time: wall, one run; load: the 1-minute load "
             "average before / after the run (the machine is shared: times are not idle-machine figures).", "",
             machine_markdown(info), ""] + ([info["note"], ""] if info.get("note") else [])
    header = "| file | tets P3 |"
    rule = "|---|---:|"
    for o in orders:
        header += " P%d certified | P%d off CAD | P%d min S_J | P%d time (s) | load |" % (o, o, o, o)
        rule += "---|---:|---:|---:|---|"
    lines += [header, rule]
    files = sorted({r["file"] for r in rows})
    for name in files:
        by_order = {r["order"]: r for r in rows if r["file"] == name}
        line = "| %s | %s |" % (name, fmt(by_order.get(orders[0], {}).get("tets"), "d"))
        for o in orders:
            r = by_order.get(o)
            if not r:
                line += " | | | | |"
                continue
            cert = "timeout" if r["timed_out"] else ("yes" if r["certified"] else ("no" if r["certified"] is False else "error"))
            line += " %s | %s | %s | %s | %s / %s |" % (cert, fmt(r["off_cad"], "d"), fmt(r["min_sj"], ".3f"),
                                                     fmt(r["wall_s"], ".1f"), r["load_before"], r["load_after"])
        lines.append(line)
    for o in orders:
        done = [r for r in rows if r["order"] == o]
        good = [r for r in done if r["certified"] and r["off_cad"] == 0]
        lines.append("")
        lines.append("P%d: %d of %d files certified with every boundary node on the CAD." % (o, len(good), len(done)))
    errors = [r for r in rows if r["error"]]
    if errors:
        lines += ["", "Errors:", ""] + ["- %s P%d: %s" % (r["file"], r["order"], r["error"].replace("\n", " ")) for r in errors]
    return "\n".join(lines) + "\n"


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--bin", default=default_binary("curvemesh"))
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--orders", default="3,2")
    ap.add_argument("--files", nargs="*")
    ap.add_argument("--timeout", type=float, default=900)
    ap.add_argument("--out", default=OUT)
    ap.add_argument("--merge", nargs="*", help="write --out from these results' rows instead of running")
    ap.add_argument("--commit", help="label of the sources the binary was built from (default: HEAD)")
    ap.add_argument("--note", default="", help="a paragraph for the results file (e.g. runs by hand)")
    a = ap.parse_args()
    orders = [int(o) for o in a.orders.split(",")]
    if a.merge:
        parts = [read_json(p) for p in a.merge]
        rows = [r for p in parts for r in p["rows"]]
        info = dict(parts[0]["machine"], split="%d processes at once, each with --threads as given" % len(parts))
        if a.commit:
            info["commit"] = a.commit
        info["note"] = a.note
        write_results(a.out, markdown(info, rows, orders), {"machine": info, "rows": rows})
        return
    info = dict(machine_info(a.bin, a.commit), note=a.note)
    rows = []
    for path in corpus_files(CORPUS, a.files):
        for order in orders:
            rows.append(run(a.bin, path, order, a.threads, a.timeout))
            print(json.dumps(rows[-1]), flush=True)
            write_results(a.out, markdown(info, rows, orders), {"machine": info, "rows": rows})


if __name__ == "__main__":
    main()
