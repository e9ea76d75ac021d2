"""The comparison rules of python/tools/run_floris_examples.py (the scripts themselves are
FLORIS's and are not in this repository): printed numbers equal to 1e-6 or one unit in their
last printed digit, the same text around them, timing lines left out, verdicts."""

from __future__ import annotations

import importlib.util
from pathlib import Path

TOOL = Path(__file__).resolve().parents[1] / "tools" / "run_floris_examples.py"
spec = importlib.util.spec_from_file_location("run_floris_examples", TOOL)
runner = importlib.util.module_from_spec(spec)
spec.loader.exec_module(runner)


def test_numbers_compare_to_their_printed_precision():
    assert runner.same_number("1234.57", "1234.58")  # one unit in the last digit
    assert not runner.same_number("1234.57", "1234.60")
    assert runner.same_number("3.1415926535", "3.1415926540")  # 1e-6 relative
    assert not runner.same_number("3.14159", "3.14259")
    assert runner.same_number("2.5e6", "2.6e6")  # the last digit of the mantissa, scaled
    assert runner.same_number("nan", "NaN") and not runner.same_number("nan", "0.0")


def test_outputs_compare_text_and_numbers_but_not_timings():
    floris = "Farm power: 1234.567 kW\nTime spent: 3.2 s\n[[1. 2.]]\n"
    ours = "Farm power: 1234.567 kW\nTime spent: 0.1 s\n[[1. 2.]]\n"
    same, why, n = runner.compare(floris, ours)
    assert same and why == "" and n == 3
    same, why, _ = runner.compare(floris, ours.replace("1234.567", "1234.600"))
    assert not same and "1234.567" in why
    same, why, _ = runner.compare(floris, ours.replace("Farm power", "Farm  energy"))
    assert not same and "line 1" in why
    assert not runner.compare(floris, ours + "extra 1\n")[0]


def test_verdicts():
    ok = {"rc": 0, "stdout": "x 1.0\n", "stderr": "", "floris_solves": 0}
    stopped = {"rc": 1, "stdout": "", "stderr": "Traceback\nwakesteer._errors.UnsupportedError: `core.x`\n",
               "floris_solves": 0}
    assert runner.verdict(ok, ok) == ("match", "")
    assert runner.verdict(ok, stopped)[0] == "unsupported" and "core.x" in runner.verdict(ok, stopped)[1]
    assert runner.verdict(ok, dict(stopped, stderr="ValueError: bad"))[0] == "error"
    assert runner.verdict(ok, dict(ok, floris_solves=2))[0] == "floris-solved"
    assert runner.verdict(dict(ok, rc="timeout"), ok)[0] == "floris-fails"
    assert runner.verdict(ok, dict(ok, stdout="x 2.0\n"))[0] == "differ"
