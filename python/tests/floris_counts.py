"""Counts FLORIS's own solves (its Core's solve entry points), to show that a FLORIS tool given
a wakesteer model solved with wakesteer."""

from __future__ import annotations

import contextlib

import floris.core.core as _core

SOLVE_ENTRY_POINTS = ("steady_state_atmospheric_condition", "finalize", "solve_for_viz", "solve_for_points",
                      "solve_for_velocity_deficit_profiles")


@contextlib.contextmanager
def floris_solves():
    """Within the block, FLORIS's Core solve calls are counted; yields a function giving the
    count so far."""
    calls = []
    saved = {name: getattr(_core.Core, name) for name in SOLVE_ENTRY_POINTS}

    def counting(name, original):
        def counted(self, *args, **kwargs):
            calls.append(name)
            return original(self, *args, **kwargs)

        return counted

    for name, original in saved.items():
        setattr(_core.Core, name, counting(name, original))
    try:
        yield lambda: sum(1 for c in calls if c != "finalize")
    finally:
        for name, original in saved.items():
            setattr(_core.Core, name, original)
