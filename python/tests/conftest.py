"""Shared fixtures: the shared reference folder and FLORIS's example inputs."""

from __future__ import annotations

import copy
import os
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
# The project's reference data sit beside the repository (`../shared`), as for the Rust tests.
SHARED = Path(os.environ.get("WAKESTEER_SHARED", REPO.parent / "shared"))
EXAMPLES = SHARED / "refs" / "floris" / "examples"
GCH_TERMS = ("enable_secondary_steering", "enable_yaw_added_recovery", "enable_transverse_velocities")


def load_yaml(path: Path) -> dict:
    import yaml  # installed with floris

    with open(path) as f:
        return yaml.safe_load(f)


@pytest.fixture(scope="session")
def gch_yaml() -> Path:
    path = EXAMPLES / "inputs" / "gch.yaml"
    assert path.is_file(), f"{path} missing: the shared reference folder must sit beside the repository"
    return path


@pytest.fixture()
def classic_config(gch_yaml) -> dict:
    """FLORIS's gch.yaml with the GCH terms off: the classic Gauss model."""
    cfg = copy.deepcopy(load_yaml(gch_yaml))
    for key in GCH_TERMS:
        cfg["wake"][key] = False
    return cfg
