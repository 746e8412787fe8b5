"""Small helpers shared by bench/compare_gmsh.py and bench/scaling.py (run with /usr/bin/python3).

run_timed() runs one whole process under /usr/bin/time -v, with a timeout, and returns its exit
code, wall time (s), peak resident memory (kB) and output. certify() runs curvemesh-check on a .msh.
machine_info() describes the machine for the results files.
"""
import json
import os
import re
import signal
import statistics
import subprocess
import tempfile
import time

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
# The shared corpus, beside the repository.
CORPUS = os.path.normpath(os.path.join(REPO, "..", "shared", "cad-real"))
CAD_EXTENSIONS = (".step", ".stp", ".iges", ".igs")


def corpus_files(corpus, files=None):
    """Paths of `files` (names in corpus, or paths), or of every STEP/IGES file in corpus but bad_*."""
    if files:
        return [f if os.path.isabs(f) else os.path.join(corpus, f) for f in files]
    names = sorted(n for n in os.listdir(corpus) if n.lower().endswith(CAD_EXTENSIONS) and not n.startswith("bad_"))
    return [os.path.join(corpus, n) for n in names]


def curvemesh_file_options(path):
    """Extra curvemesh options a corpus file needs, from tests/regression_expected.tsv's third column
    (sew_tolerance_rel=R becomes --sew-tolerance R)."""
    name = os.path.basename(path)
    with open(os.path.join(REPO, "tests", "regression_expected.tsv")) as f:
        for line in f:
            fields = line.rstrip("\n").split("\t")
            if line.startswith("#") or len(fields) < 3 or fields[0] != name:
                continue
            options = dict(kv.split("=", 1) for kv in fields[2].split())
            return ["--sew-tolerance", options["sew_tolerance_rel"]] if "sew_tolerance_rel" in options else []
    return []


def default_binary(name):
    """build/bin/NAME (the README's build), else build-bench/bin/NAME, relative to the repository.
    A stale build-bench must not win over the current build."""
    for build in ("build", "build-bench"):
        path = os.path.join(REPO, build, "bin", name)
        if os.access(path, os.X_OK):
            return path
    return os.path.join(REPO, "build", "bin", name)


def run_timed(cmd, timeout, cwd=None):
    """Runs cmd (list) under /usr/bin/time -v in its own process group; kills the group on timeout.

    Returns dict: rc (None on timeout), timed_out, wall_s, max_rss_kb, output (stdout+stderr text).
    """
    # /usr/bin/time's report goes to a scratch file outside the working tree (a killed run left it there).
    handle, time_file = tempfile.mkstemp(prefix="curvemesh-time-", suffix=".txt")
    os.close(handle)
    start = time.perf_counter()
    proc = subprocess.Popen(["/usr/bin/time", "-v", "-o", time_file] + list(cmd), cwd=cwd,
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                            errors="replace", start_new_session=True)
    timed_out = False
    try:
        output, _ = proc.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)
        output, _ = proc.communicate()
        timed_out = True
    wall = time.perf_counter() - start
    rss = None
    if os.path.exists(time_file):
        with open(time_file) as f:
            match = re.search(r"Maximum resident set size \(kbytes\): (\d+)", f.read())
        rss = int(match.group(1)) if match else None
        os.remove(time_file)
    return {"rc": None if timed_out else proc.returncode, "timed_out": timed_out,
            "wall_s": wall, "max_rss_kb": rss, "output": output}


def write_results(out, markdown_text, data):
    """Writes markdown_text to `out` and data as JSON next to it (same name, .json); returns that path.
    Called after every file, so that a long run keeps what it has."""
    json_path = os.path.splitext(out)[0] + ".json"
    with open(json_path, "w") as f:
        json.dump(data, f, indent=1)
    with open(out, "w") as f:
        f.write(markdown_text)
    return json_path


def resumed_rows(out, info, redo=()):
    """The rows of the .json next to `out` (an earlier run), noting in info["resumed"] those whose
    file is not in `redo` (the ones measured again now)."""
    rows = (read_json(os.path.splitext(out)[0] + ".json") or {}).get("rows", [])
    kept = [r["file"] for r in rows if r["file"] not in redo]
    if kept:
        info["resumed"] = "rows %s measured by an earlier run (%s; same options unless noted)" % (
            ", ".join(kept), (read_json(os.path.splitext(out)[0] + ".json") or {}).get("machine", {}).get("commit", "?"))
    return rows


def read_json(path):
    """The parsed JSON file, or None when it is missing or unreadable."""
    try:
        with open(path) as f:
            return json.load(f)
    except (OSError, ValueError):
        return None


def certify(check_bin, mesh_path, timeout=600):
    """curvemesh-check on mesh_path. Returns dict tets, invalid, undecided, min_sj (None if unreadable)."""
    report = mesh_path + ".check.json"
    if os.path.exists(report):
        os.remove(report)
    run = run_timed([check_bin, mesh_path, "--report", report, "-q"], timeout)
    data = read_json(report)
    if data is None:
        return {"tets": None, "invalid": None, "undecided": None, "min_sj": None,
                "check_error": last_line(run["output"])}
    quality = data.get("quality", {})
    return {"tets": data.get("mesh", {}).get("tetrahedra"),
            "invalid": quality.get("certified_invalid"),
            "undecided": quality.get("undecided"),
            "min_sj": quality.get("min_scaled_jacobian")}


def last_line(text):
    lines = [line.strip() for line in (text or "").splitlines() if line.strip()]
    return lines[-1] if lines else ""


def median(values):
    values = [v for v in values if v is not None]
    return statistics.median(values) if values else None


def machine_info(binary, commit=None):
    """nproc, CPU model, memory, load average, date, git commit (dict of strings).

    commit: label of the sources the binary was built from; default: the repository's HEAD.
    """
    def sh(cmd):
        try:
            return subprocess.run(cmd, shell=True, capture_output=True, text=True, cwd=REPO).stdout.strip()
        except OSError:
            return ""
    return {
        "nproc": sh("nproc"),
        "cpu": sh("lscpu | sed -n 's/^Model name: *//p'"),
        "memory": sh("free -h | awk '/^Mem:/{print $2}'"),
        "date": sh("date -u '+%Y-%m-%d %H:%M UTC'"),
        "uptime": sh("uptime"),
        "commit": commit or (sh("git rev-parse --short HEAD") +
                             (" (uncommitted changes in the tree)" if sh("git status --porcelain -uno") else "")),
        # Relative to the repository: the figures must not name one machine's folders.
        "binary": os.path.relpath(os.path.abspath(binary), REPO),
        "gmsh": sh("gmsh -version 2>&1"),
    }


def machine_markdown(info):
    return "\n".join([
        "- Machine: %s cores (`nproc`), %s, %s RAM" % (info["nproc"], info["cpu"], info["memory"]),
        "- Date: %s; curvemesh `%s` built from git commit %s; Gmsh %s" % (
            info["date"], info["binary"], info["commit"], info["gmsh"]),
        "- Load at start (`uptime`): %s" % info["uptime"],
    ] + (["- Resumed: %s" % info["resumed"]] if info.get("resumed") else []))
