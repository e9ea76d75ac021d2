"""Runs FLORIS's own example scripts twice, with FLORIS and with wakesteer, and compares them.

    python python/tools/run_floris_examples.py EXAMPLES_DIR [--only SUBSTRING ...] [--out DIR]
                                                [--timeout S] [--reuse-floris]

``EXAMPLES_DIR`` is NREL/floris's ``examples/`` folder (never copied into this repository).
Each script runs in its own process, in a scratch copy of the folder (scripts write files), with
``MPLBACKEND=Agg``, ``random`` and ``numpy.random`` seeded alike, once as written (FLORIS) and
once with ``floris.FlorisModel``, ``UncertainFlorisModel``, ``ParFlorisModel`` and
``ApproxFlorisModel`` replaced by wakesteer's before the script starts — what a user gets by
changing the import. The printed numbers are compared (relative 1e-6, or one unit in the last
printed digit; lines that print timings are left out), and the wakesteer run counts the solves
each side did: wakesteer's (``wakesteer.solve_count()``) and FLORIS's (its
``Core.steady_state_atmospheric_condition`` and ``Core.finalize`` calls, counted by this runner
in every process the script starts), so a match is shown to come from wakesteer's solves.

Verdicts: ``match`` (both ran, same numbers, no FLORIS solve in the wakesteer run), ``differ``,
``floris-solved`` (numbers came, at least partly, from FLORIS), ``unsupported`` (wakesteer
stopped with its ``UnsupportedError``, named), ``error`` (any other failure), and
``floris-varies`` (the outputs differ, and so do two runs of FLORIS itself: a timed search or
unseeded workers), ``floris-fails`` (FLORIS itself does not run the script here; not counted). A table goes to
stdout and the outputs to ``--out``.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import re
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

# Runs one script: seeds, the import swap, and the solve counters, then the script itself.
PRELUDE = r"""
import os, sys, random, runpy
mode, script, counter = sys.argv[1], sys.argv[2], sys.argv[3]
random.seed(0)
import numpy as np
np.random.seed(0)
import floris.core.core as _fcore

def _counting(name):
    original = getattr(_fcore.Core, name)
    def counted(self, *args, **kwargs):
        with open(counter, "a") as f:
            f.write(name + "\n")
        return original(self, *args, **kwargs)
    setattr(_fcore.Core, name, counted)

for _name in ("steady_state_atmospheric_condition", "finalize", "solve_for_viz", "solve_for_points"):
    _counting(_name)

if mode == "wakesteer":
    import atexit, floris, floris.par_floris_model, floris.uncertain_floris_model, wakesteer
    for _name in ("FlorisModel", "UncertainFlorisModel", "ParFlorisModel", "ApproxFlorisModel"):
        setattr(floris, _name, getattr(wakesteer, _name))
    floris.par_floris_model.ParFlorisModel = wakesteer.ParFlorisModel
    floris.uncertain_floris_model.UncertainFlorisModel = wakesteer.UncertainFlorisModel
    floris.uncertain_floris_model.ApproxFlorisModel = wakesteer.ApproxFlorisModel
    _pid = os.getpid()
    def _report():
        with open(counter, "a") as f:
            f.write(f"wakesteer {wakesteer.solve_count()}\n")
    atexit.register(_report)
    # multiprocessing workers leave through os._exit, so they report after each task instead.
    import multiprocessing.pool as _mpool
    _worker = _mpool.worker
    def worker(*args, **kwargs):
        try:
            return _worker(*args, **kwargs)
        finally:
            if os.getpid() != _pid:
                _report()
    _mpool.worker = worker

sys.argv = [script]
sys.path.insert(0, os.path.dirname(os.path.abspath(script)))
runpy.run_path(script, run_name="__main__")
"""

NUMBER = re.compile(r"[-+]?(?:\d+\.\d*|\.\d+|\d+)(?:[eE][-+]?\d+)?|nan|inf", re.IGNORECASE)
# Lines that print a wall time or a progress rate, left out of the comparison.
TIMING = re.compile(r"time|second|elapsed|took|\bs/it|it/s|\d\s*s\b|\bsec\b|timer", re.IGNORECASE)
RTOL = 1e-6


def scripts(root: Path) -> list[Path]:
    """Every example script under ``root`` (FLORIS's helper for notebooks left out)."""
    return sorted(p for p in root.rglob("*.py") if not p.name.startswith("_"))


def run_one(python: str, mode: str, copy_root: Path, rel: Path, timeout: float) -> dict:
    script = copy_root / rel
    counter = Path(tempfile.mkstemp(prefix="solves-")[1])
    env = dict(os.environ, MPLBACKEND="Agg", PYTHONHASHSEED="0", PYTHONUNBUFFERED="1")
    start = time.perf_counter()
    # Its own session, so that a timeout ends the workers the script started too.
    proc = subprocess.Popen(
        [python, "-c", PRELUDE, mode, str(script), str(counter)],
        cwd=script.parent, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
        start_new_session=True,
    )
    try:
        out, err = proc.communicate(timeout=timeout)
        rc = proc.returncode
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)
        out, err = proc.communicate()
        rc = "timeout"
    seconds = time.perf_counter() - start
    floris_solves = wakesteer_solves = 0
    for line in counter.read_text().splitlines():
        if line.startswith("wakesteer "):
            wakesteer_solves += int(line.split()[1])
        elif line:
            floris_solves += 1
    counter.unlink()
    return {"rc": rc, "stdout": out, "stderr": err, "seconds": round(seconds, 2),
            "floris_solves": floris_solves, "wakesteer_solves": wakesteer_solves}


def comparable_lines(text: str) -> list[str]:
    return [line for line in text.splitlines() if line.strip() and not TIMING.search(line)]


def last_digit(token: str) -> float:
    """One unit in the last printed digit of a number token."""
    mantissa, _, exponent = token.lower().partition("e")
    decimals = len(mantissa.split(".")[1]) if "." in mantissa else 0
    return 10.0 ** (-decimals + (int(exponent) if exponent else 0))


def same_number(a: str, b: str) -> bool:
    x, y = float(a), float(b)
    if math.isnan(x) or math.isnan(y):
        return math.isnan(x) and math.isnan(y)
    if x == y:
        return True
    return abs(x - y) <= max(RTOL * max(abs(x), abs(y)), 1.01 * max(last_digit(a), last_digit(b)))


def compare(floris_out: str, ours_out: str, names=("FLORIS", "wakesteer")) -> tuple[bool, str, int]:
    """Whether the outputs print the same text and numbers; the first difference; how many
    numbers were compared."""
    first, second = names
    a, b = comparable_lines(floris_out), comparable_lines(ours_out)
    if len(a) != len(b):
        return False, f"{len(a)} lines from {first}, {len(b)} from {second}", 0
    n = 0
    for i, (la, lb) in enumerate(zip(a, b)):
        na, nb = NUMBER.findall(la), NUMBER.findall(lb)
        if NUMBER.sub("#", la).split() != NUMBER.sub("#", lb).split() or len(na) != len(nb):
            return False, f"line {i + 1}: {first} {la.strip()!r}, {second} {lb.strip()!r}", n
        for x, y in zip(na, nb):
            n += 1
            if not same_number(x, y):
                return False, f"line {i + 1}: {first} {x}, {second} {y} in {la.strip()!r}", n
    return True, "", n


def last_error(stderr: str) -> str:
    lines = [line for line in stderr.strip().splitlines() if line.strip()]
    for line in reversed(lines):
        if re.match(r"^[A-Za-z_.]+(Error|Exception|Interrupt)\b", line):
            return line.strip()
    return lines[-1].strip() if lines else ""


def verdict(ref: dict, ours: dict) -> tuple[str, str]:
    if ref["rc"] != 0:
        return "floris-fails", last_error(ref["stderr"]) or f"exit {ref['rc']}"
    if ours["rc"] != 0:
        error = last_error(ours["stderr"]) or f"exit {ours['rc']}"
        return ("unsupported" if "UnsupportedError" in error else "error"), error
    same, why, _ = compare(ref["stdout"], ours["stdout"])
    if ours["floris_solves"]:
        return "floris-solved", f"{ours['floris_solves']} FLORIS solves" + (f"; {why}" if why else "")
    return ("match", "") if same else ("differ", why)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("examples", type=Path, help="NREL/floris's examples/ folder")
    parser.add_argument("--only", nargs="*", default=[], help="run scripts whose path contains one of these")
    parser.add_argument("--out", type=Path, default=Path("target/floris-examples-run"))
    parser.add_argument("--timeout", type=float, default=900.0, help="seconds per script and side")
    parser.add_argument("--reuse-floris", action="store_true", help="keep FLORIS's outputs from an earlier run")
    parser.add_argument("--python", default=sys.executable)
    parser.add_argument("--floris-only", action="store_true", help="run FLORIS's side only (the reference)")
    args = parser.parse_args()

    root = args.examples.resolve()
    todo = [p.relative_to(root) for p in scripts(root)]
    if args.only:
        todo = [p for p in todo if any(s in str(p) for s in args.only)]
    args.out.mkdir(parents=True, exist_ok=True)
    results = {}
    with tempfile.TemporaryDirectory() as scratch:
        for rel in todo:
            record = args.out / (str(rel).replace("/", "__") + ".json")
            old = json.loads(record.read_text()) if record.is_file() else {}
            sides = {}
            for mode in ("floris",) if args.floris_only else ("floris", "wakesteer"):
                if mode == "floris" and args.reuse_floris and "floris" in old:
                    sides[mode] = old["floris"]
                    continue
                copy_root = Path(scratch) / mode
                shutil.rmtree(copy_root, ignore_errors=True)
                shutil.copytree(root, copy_root)
                sides[mode] = run_one(args.python, mode, copy_root, rel, args.timeout)
            if args.floris_only:
                old.update(sides)
                record.write_text(json.dumps(old, indent=1))
                print(f"{sides['floris']['rc']!s:8s} {str(rel):70s} {sides['floris']['seconds']:7.1f} s", flush=True)
                continue
            kind, why = verdict(sides["floris"], sides["wakesteer"])
            if kind == "differ":
                # A script whose output FLORIS itself does not repeat (a timed search, unseeded
                # workers) cannot match: run FLORIS once more to tell.
                again = old.get("floris_again") if args.reuse_floris else None
                if again is None:
                    copy_root = Path(scratch) / "floris"
                    shutil.rmtree(copy_root, ignore_errors=True)
                    shutil.copytree(root, copy_root)
                    again = run_one(args.python, "floris", copy_root, rel, args.timeout)
                sides["floris_again"] = again
                same, floris_why, _ = compare(sides["floris"]["stdout"], again["stdout"],
                                              names=("FLORIS", "FLORIS again"))
                if not same:
                    kind, why = "floris-varies", floris_why
            _, _, numbers = compare(sides["floris"]["stdout"], sides["wakesteer"]["stdout"])
            sides.update(verdict=kind, why=why, numbers=numbers)
            record.write_text(json.dumps(sides, indent=1))
            results[str(rel)] = sides
            print(f"{kind:14s} {str(rel):70s} {numbers:5d} numbers  FLORIS {sides['floris']['seconds']:7.1f} s"
                  f"  wakesteer {sides['wakesteer']['seconds']:7.1f} s  solves {sides['wakesteer']['wakesteer_solves']}"
                  f"{'  ' + why if why else ''}", flush=True)
    counts: dict[str, int] = {}
    for r in results.values():
        counts[r["verdict"]] = counts.get(r["verdict"], 0) + 1
    print("summary:", ", ".join(f"{k} {v}" for k, v in sorted(counts.items())))
    return 0


if __name__ == "__main__":
    sys.exit(main())
