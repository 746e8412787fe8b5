#!/usr/bin/env python3
"""Fuzz test of the curvemesh CLI on damaged CAD files.

Makes deterministic mutations (fixed seed) of the cad-samples and, when present, of the small files
of the real corpus: truncation, byte flips, deleted lines, changed digits, scaled coordinates,
doubled content, wrong extension, empty and random bytes. Runs the CLI on each with a short
--time-limit and a coarse size, and fails on any signal, any exit code outside 0, 2, 3, 4, 5, a run
that outlives the time limit, an output file left after a failure, or a failure without a one-line
`curvemesh: error` message on stderr.

  tests/fuzz_cli.py --bin build/bin/curvemesh --samples cad-samples --corpus ../shared/cad-real \
      --cases 300 --seed 1 [--jobs 2] [--time-limit 8] [--keep DIR]
"""
import argparse
import concurrent.futures
import json
import os
import random
import re
import subprocess
import sys
import tempfile
import time
from collections import Counter
from pathlib import Path

DOCUMENTED_EXIT_CODES = {0, 2, 3, 4, 5}
CAD_SUFFIXES = {".step", ".stp", ".iges", ".igs"}
# Corpus files above this size take too long at the fuzz's size to run hundreds of cases in CI.
MAX_CORPUS_BYTES = 160_000
NUMBER = re.compile(rb"-?\d+\.\d*(?:[eE][-+]?\d+)?")


def truncate(rng, data):
    return data[: rng.randrange(0, max(1, len(data)))], None


def flip_bytes(rng, data):
    out = bytearray(data)
    for _ in range(rng.randint(1, 8)):
        if out:
            out[rng.randrange(len(out))] ^= 1 << rng.randrange(8)
    return bytes(out), None


def delete_lines(rng, data):
    lines = data.split(b"\n")
    for _ in range(rng.randint(1, 5)):
        if len(lines) > 1:
            del lines[rng.randrange(len(lines))]
    return b"\n".join(lines), None


def change_digits(rng, data):
    out = bytearray(data)
    digits = [i for i, c in enumerate(out) if 48 <= c <= 57]
    for i in rng.sample(digits, min(len(digits), rng.randint(1, 10))):
        out[i] = 48 + rng.randrange(10)
    return bytes(out), None


def scale_coordinates(rng, data):
    """Multiplies the decimal numbers of a random share of the lines by 10^k (k in +-3..12)."""
    factor = 10.0 ** rng.choice([-12, -9, -6, -3, 3, 6, 9, 12])
    share = rng.choice([0.05, 0.2, 1.0])
    lines = data.split(b"\n")
    points_only = b"CARTESIAN_POINT" in data  # STEP: the points; IGES: any line with numbers
    for i, line in enumerate(lines):
        if rng.random() < share and (b"CARTESIAN_POINT" in line or not points_only):
            lines[i] = NUMBER.sub(lambda m: repr(float(m.group()) * factor).encode(), line)
    return b"\n".join(lines), None


def double_content(rng, data):
    return data + data, None


def wrong_extension(rng, data):
    return data, rng.choice([".igs", ".step", ".txt", ""])


def empty(rng, data):
    return b"", None


def random_bytes(rng, data):
    return bytes(rng.randrange(256) for _ in range(rng.randint(1, 4096))), None


MUTATIONS = [truncate, flip_bytes, delete_lines, change_digits, scale_coordinates, double_content,
             wrong_extension, empty, random_bytes]
# Byte-level damage is what real files suffer most; weight it so.
WEIGHTS = [3, 4, 4, 4, 3, 1, 1, 0.3, 0.7]


def sources(samples, corpus):
    files = sorted(p for p in Path(samples).iterdir() if p.suffix.lower() in CAD_SUFFIXES)
    if corpus and Path(corpus).is_dir():
        files += sorted(p for p in Path(corpus).iterdir()
                        if p.suffix.lower() in CAD_SUFFIXES and p.stat().st_size <= MAX_CORPUS_BYTES)
    return files


def make_cases(files, n, seed):
    rng = random.Random(seed)
    cases = []
    for k in range(n):
        source = files[k % len(files)]
        mutation = rng.choices(MUTATIONS, WEIGHTS)[0]
        data, suffix = mutation(random.Random(rng.getrandbits(64)), source.read_bytes())
        cases.append((k, source.name, mutation.__name__, data, source.suffix if suffix is None else suffix))
    return cases


def run_case(binary, case, time_limit, workdir):
    k, source, mutation, data, suffix = case
    case_dir = Path(workdir) / f"case{k:04d}"
    case_dir.mkdir()
    cad = case_dir / f"in{suffix}"
    cad.write_bytes(data)
    out = case_dir / "out.msh"
    report = case_dir / "report.json"
    cmd = [binary, str(cad), "-o", str(out), "--relative-size", "0.2", "--time-limit", str(time_limit),
           "--threads", "1", "-q", "--report", str(report)]
    start = time.monotonic()
    # The CLI must stop itself: allow a grace for process start, the last check and writing.
    grace = 5 + time_limit
    try:
        proc = subprocess.run(cmd, capture_output=True, timeout=time_limit + grace)
        code, stderr = proc.returncode, proc.stderr.decode(errors="replace")
    except subprocess.TimeoutExpired:
        code, stderr = None, ""
    seconds = time.monotonic() - start
    problems = []
    if code is None:
        problems.append(f"still running after {time_limit + grace} s")
    elif code < 0:
        problems.append(f"killed by signal {-code}")
    elif code not in DOCUMENTED_EXIT_CODES:
        problems.append(f"undocumented exit code {code}")
    elif seconds > time_limit + 3:
        problems.append(f"ran {seconds:.1f} s with --time-limit {time_limit}")
    if code not in (None, 0):
        left = sorted(p.name for p in case_dir.iterdir() if p.name not in (cad.name, report.name))
        if left:
            problems.append(f"files left after a failure: {left}")
        errors = [line for line in stderr.splitlines() if line.startswith("curvemesh: error")]
        if len(errors) != 1:
            problems.append(f"expected one 'curvemesh: error' line on stderr, got {len(errors)}: {stderr[-300:]!r}")
        if code > 0:
            try:
                if "error" not in json.loads(report.read_text()):
                    problems.append("the report has no error")
            except (OSError, ValueError):
                problems.append("no readable report")
    if code == 0 and not out.is_file():
        problems.append("exit 0 without an output file")
    return {"case": k, "source": source, "mutation": mutation, "exit": code, "seconds": round(seconds, 2),
            "problems": problems, "message": stderr.strip().splitlines()[-1] if stderr.strip() else ""}


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--bin", required=True)
    parser.add_argument("--samples", required=True)
    parser.add_argument("--corpus", default="")
    parser.add_argument("--cases", type=int, default=300)
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--time-limit", type=float, default=8)
    parser.add_argument("--keep", default="", help="keep the failing cases' files in this folder")
    args = parser.parse_args()

    files = sources(args.samples, args.corpus)
    if not files:
        print("fuzz: no source files", file=sys.stderr)
        return 1
    if not (args.corpus and Path(args.corpus).is_dir()):
        print(f"fuzz: corpus '{args.corpus}' not found; mutating the cad-samples only")
    cases = make_cases(files, args.cases, args.seed)
    with tempfile.TemporaryDirectory(prefix="curvemesh-fuzz-") as workdir:
        with concurrent.futures.ThreadPoolExecutor(max_workers=args.jobs) as pool:
            results = list(pool.map(lambda c: run_case(args.bin, c, args.time_limit, workdir), cases))
        bad = [r for r in results if r["problems"]]
        if args.keep and bad:
            keep = Path(args.keep)
            keep.mkdir(parents=True, exist_ok=True)
            for r in bad:
                case = cases[r["case"]]
                (keep / f"case{r['case']:04d}_{case[2]}_{case[1]}{case[4]}").write_bytes(case[3])
    codes = Counter(r["exit"] for r in results)
    signals = sum(1 for r in results if r["exit"] is not None and r["exit"] < 0)
    overruns = sum(1 for r in results if any("ran " in p or "still running" in p for p in r["problems"]))
    stopped = sum(1 for r in results if "time limit of" in r["message"])
    print(f"fuzz: {len(results)} cases from {len(files)} files, seed {args.seed}, --time-limit {args.time_limit}")
    print(f"fuzz: exit codes {dict(sorted(codes.items(), key=lambda kv: str(kv[0])))}; signals {signals}; "
          f"time-limit overruns {overruns}; stopped by the time limit {stopped}; longest {max(r['seconds'] for r in results):.1f} s")
    for mutation in MUTATIONS:
        sub = [r for r in results if r["mutation"] == mutation.__name__]
        if sub:
            print(f"  {mutation.__name__:18s} {len(sub):4d} cases, exit codes "
                  f"{dict(Counter(r['exit'] for r in sub))}")
    for r in bad:
        print(f"FAIL case {r['case']} ({r['mutation']} of {r['source']}): {'; '.join(r['problems'])} "
              f"[{r['message']}]")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
