"""The closed-loop wake-steering study (``wakesteer study`` / ``cargo xtask sim-3x3``) from
Python: feedforward yaw, the dynamic simulator with lidars, the PI feedback, summarised."""

from __future__ import annotations

import json
import os
from pathlib import Path

from . import _wakesteer

__all__ = ["run_study", "read_study"]


def read_study(study: str | os.PathLike) -> tuple[str, str]:
    """(TOML text, directory for relative paths) of a study file path or TOML text."""
    if isinstance(study, os.PathLike) or (isinstance(study, str) and "\n" not in study and study.endswith(".toml")):
        path = Path(study)
        if not path.is_file():
            raise FileNotFoundError(f"study file `{path}` does not exist")
        return path.read_text(), str(path.resolve().parent)
    return str(study), os.getcwd()


def run_study(study: str | os.PathLike, kp: float | None = None, ki: float | None = None,
              seed: int | None = None) -> dict:
    """Runs the study (a ``.toml`` path or the TOML text itself; e.g. ``configs/3x3.toml``)
    and returns its summary (the CLI's ``--json``: energies per case, gains over BL, wake
    errors, feedforward yaw, per cross-wind sign). ``kp``/``ki`` (deg/m, deg/(m·s)) replace
    the study's gains file; ``seed`` replaces its seed. Deterministic given the seed."""
    text, base = read_study(study)
    return json.loads(_wakesteer.run_study(text, base, kp, ki, None if seed is None else int(seed)))
