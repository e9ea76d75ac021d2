"""Turbines abreast (equal downstream coordinate) as FLORIS solves them in this process.

On a regular grid at the directions that align it, FLORIS 4.7 solves the tied turbines in the
order numpy's `argsort` gives, which is not stable and depends on the CPU; under GCH, cc and
yawed turbopark that order changes the result. `wakesteer.FlorisModel` computes the order with
the same numpy calls (`floris_solve_order`, and `floris_visiting_order` for Serial-Refine) and
passes it to floris-core, so on any machine it gives the numbers FLORIS gives on that machine.
The grids are those of crates/floris-core/scripts/gen_abreast_refs.py (whose stored orders
hold the Rust tests independent of the machine); here FLORIS runs beside wakesteer.
"""

from __future__ import annotations

import copy

import numpy as np
import pytest

import floris
import wakesteer
from conftest import EXAMPLES, GCH_TERMS, REPO, load_yaml
from floris.optimization.yaw_optimization.yaw_optimizer_sr import YawOptimizationSR
from wakesteer.floris_model import floris_solve_order
from wakesteer.optimization import floris_visiting_order

# Per-turbine relative agreement given FLORIS's order (the Rust reference set: worst 4.7e-14).
RTOL = 1e-9
MODEL_FILES = {"gauss": "gch.yaml", "gch": "gch.yaml", "jensen": "jensen.yaml",
               "turbopark": "turbopark.yaml", "emgauss": "emgauss.yaml", "cc": "cc.yaml"}
DIRECTIONS_DEG = [0.0, 45.0, 90.0, 135.0, 180.0, 225.0, 270.0, 315.0, 1.0, 89.0, 181.0, 271.0]
YAW_DEG = 20.0
# floris-core's turbine library (FLORIS's has no DTU 10 MW), given inline to both.
LIBRARY = REPO / "crates" / "floris-core" / "turbine_library"
SIDES = {3: (125.88, "nrel_5MW"), 6: (125.88, "nrel_5MW"), 10: (178.3, "dtu_10MW")}


def grid_config(model, side, spacing, directions=DIRECTIONS_DEG):
    """FLORIS's example input for `model` with a side x side grid (turbine k = row * side +
    column, x = column * sx * D, y = row * sy * D) at 8 m/s, TI 0.06."""
    d, turbine = SIDES[side]
    cfg = copy.deepcopy(load_yaml(EXAMPLES / "inputs" / MODEL_FILES[model]))
    k = np.arange(side * side)
    cfg["farm"] = {"layout_x": ((k % side) * spacing[0] * d).tolist(),
                   "layout_y": ((k // side) * spacing[1] * d).tolist(),
                   "turbine_type": [load_yaml(LIBRARY / f"{turbine}.yaml")]}
    n = len(directions)
    cfg["flow_field"].update({"wind_directions": list(directions), "wind_speeds": [8.0] * n,
                              "turbulence_intensities": [0.06] * n, "reference_wind_height": -1})
    cfg["flow_field"].pop("multidim_conditions", None)
    if model == "gauss":
        for key in GCH_TERMS:
            cfg["wake"][key] = False
    return cfg


def yaw_rows(side, yawed, n):
    """Every column but the last (largest x) at 20 deg, or none."""
    k = np.arange(side * side)
    row = np.where(k % side < side - 1, YAW_DEG, 0.0) if yawed else np.zeros(side * side)
    return np.tile(row, (n, 1))


def relative(ours, theirs, floor):
    ours, theirs = np.asarray(ours), np.asarray(theirs)
    assert ours.shape == theirs.shape
    return float(np.max(np.abs(ours - theirs) / np.maximum(np.abs(theirs), floor)))


def run_pair(cfg, yaw):
    ff, wf = floris.FlorisModel(copy.deepcopy(cfg)), wakesteer.FlorisModel(copy.deepcopy(cfg))
    for m in (ff, wf):
        m.set(yaw_angles=yaw)
        m.run()
    return ff, wf


CASES = [(model, side, spacing, yawed)
         for model in ("gch", "cc", "turbopark", "gauss", "jensen", "emgauss")
         for side in (3, 6)
         for spacing in ((7.0, 5.0), (5.0, 5.0))
         for yawed in (False, True)]
CASES += [(model, 10, (7.0, 5.0), True) for model in ("gch", "cc", "turbopark")]


@pytest.mark.parametrize("model,side,spacing,yawed", CASES,
                         ids=[f"{m}-{s}x{s}-{a:g}x{b:g}D-{'yaw' if y else 'zero'}"
                              for m, s, (a, b), y in CASES])
def test_abreast_grid_matches_floris_in_this_process(model, side, spacing, yawed):
    """Every turbine's power, rotor-average velocity and TI within 1e-9 of FLORIS run here, at
    every aligned direction and its 1 deg neighbours; the order wakesteer passed is FLORIS's
    own (`sorted_coord_indices`, and every rotor point's `sorted_indices`)."""
    cfg = grid_config(model, side, spacing)
    ff, wf = run_pair(cfg, yaw_rows(side, yawed, len(DIRECTIONS_DEG)))
    order = wf._solve_order()
    np.testing.assert_array_equal(order, ff.core.grid.sorted_coord_indices)
    points = ff.core.grid.sorted_indices.reshape(order.shape + (-1,))
    assert (points == order[:, :, None]).all()
    assert relative(wf.get_turbine_powers(), ff.get_turbine_powers(), 1.0) <= RTOL
    assert relative(wf.turbine_average_velocities, ff.turbine_average_velocities, 1e-3) <= RTOL
    assert relative(wf.get_turbine_TIs(), ff.get_turbine_TIs(), 1e-3) <= RTOL


def test_the_order_passed_decides_gch_on_an_aligned_grid():
    """The order reaches floris-core: a 2 x 2 GCH grid at 270 deg (front pair abreast) solved
    with the pair swapped gives other powers, and FlorisModel's follows FLORIS's order, whatever
    this numpy's argsort makes of the tie."""
    cfg = grid_config("gch", 3, (7.0, 5.0), [270.0])
    cfg["farm"]["layout_x"], cfg["farm"]["layout_y"] = [0.0, 0.0, 882.0, 882.0], [0.0, 630.0, 0.0, 630.0]
    ff, wf = run_pair(cfg, np.array([[20.0, 20.0, 0.0, 0.0]]))
    yaw = np.array([[20.0, 20.0, 0.0, 0.0]])
    args = (wf.wind_directions, wf.wind_speeds, wf.turbulence_intensities, yaw)
    front_first = wf._core.run(*args, solve_order=np.array([[0, 1, 2, 3]]))[0]
    swapped = wf._core.run(*args, solve_order=np.array([[1, 0, 2, 3]]))[0]
    assert relative(front_first, swapped, 1.0) > 1e-6
    floris_first = ff.core.grid.sorted_coord_indices[0][0]
    expected = front_first if floris_first == 0 else swapped
    assert relative(wf.get_turbine_powers(), expected, 1.0) == 0.0
    assert relative(wf.get_turbine_powers(), ff.get_turbine_powers(), 1.0) <= RTOL


def test_planes_and_points_follow_floris_order():
    """The flow sampled at points and in a horizontal plane on an aligned, yawed GCH grid: as
    FLORIS's, which solves a plane on a copy holding that findex alone."""
    cfg = grid_config("gch", 3, (5.0, 5.0), [0.0, 90.0, 180.0])
    ff, wf = run_pair(cfg, yaw_rows(3, True, 3))
    x, y = np.meshgrid(np.linspace(-200.0, 1500.0, 12), np.linspace(-200.0, 1500.0, 12))
    z = np.full(x.size, 90.0)
    assert relative(wf.sample_flow_at_points(x.ravel(), y.ravel(), z),
                    ff.sample_flow_at_points(x.ravel(), y.ravel(), z), 1e-3) <= RTOL
    for k in range(3):
        kw = dict(x_resolution=20, y_resolution=15, findex_for_viz=k)
        ours = wf.calculate_horizontal_plane(90.0, **kw).df
        theirs = ff.calculate_horizontal_plane(90.0, **kw).df
        for column in ("u", "v", "w"):
            assert relative(ours[column].to_numpy(), theirs[column].to_numpy(), 1e-3) <= RTOL, (k, column)


SR_DIRECTIONS_DEG = [0.0, 45.0, 90.0, 180.0, 270.0]
# 3 x 3 only: FLORIS's SR takes ~1.5 min per 6 x 6 case (the Rust reference set holds those).
SR_CASES = [(model, 3, spacing) for model in ("gch", "cc") for spacing in ((7.0, 5.0), (5.0, 5.0))]


@pytest.mark.parametrize("model,side,spacing", SR_CASES,
                         ids=[f"{m}-{s}x{s}-{a:g}x{b:g}D" for m, s, (a, b) in SR_CASES])
def test_serial_refine_on_abreast_grids_matches_floris(model, side, spacing):
    """FLORIS's YawOptimizationSR and wakesteer's beside it: wakesteer visits the turbines in
    FLORIS's order (`turbines_ordered_array_subset`, computed here the same way), and the
    optima's farm powers agree to 1e-9 (compared on power, not yaw angles); so do those of
    FLORIS's optimiser run on wakesteer's model."""
    cfg = grid_config(model, side, spacing, SR_DIRECTIONS_DEG)
    ff, wf = floris.FlorisModel(copy.deepcopy(cfg)), wakesteer.FlorisModel(copy.deepcopy(cfg))
    theirs = YawOptimizationSR(ff, minimum_yaw_angle=-25.0, maximum_yaw_angle=25.0, Ny_passes=[5, 4])
    df_theirs = theirs.optimize(print_progress=False)
    np.testing.assert_array_equal(
        floris_visiting_order(wf.layout_x, wf.layout_y, wf.wind_directions),
        theirs.turbines_ordered_array_subset)
    df_ours = wakesteer.YawOptimizationSR(wf, minimum_yaw_angle=-25.0, maximum_yaw_angle=25.0,
                                          Ny_passes=[5, 4]).optimize()
    assert relative(df_ours["farm_power_opt"], df_theirs["farm_power_opt"], 1.0) <= RTOL
    assert relative(df_ours["farm_power_baseline"], df_theirs["farm_power_baseline"], 1.0) <= RTOL
    # FLORIS's own YawOptimizationSR on wakesteer's model: its every run() in FLORIS's order.
    df_tool = YawOptimizationSR(wf, minimum_yaw_angle=-25.0, maximum_yaw_angle=25.0,
                                Ny_passes=[5, 4]).optimize(print_progress=False)
    assert relative(df_tool["farm_power_opt"], df_theirs["farm_power_opt"], 1.0) <= RTOL


def test_bad_orders_are_typed_errors():
    """A wrong order handed to the core names the array: negative, wrong row count, not a
    permutation, or against the flow."""
    cfg = grid_config("gch", 3, (7.0, 5.0), [270.0, 0.0])
    wf = wakesteer.FlorisModel(cfg)
    args = (wf.wind_directions, wf.wind_speeds, wf.turbulence_intensities, np.zeros((2, 9)))
    good = wf._solve_order()
    bad = {
        "negative": np.where(good == 0, -1, good),
        "rows": good[:1],
        "repeat": np.where(good == 1, 0, good),
        "upstream": good[:, ::-1].copy(),
    }
    for order in bad.values():
        with pytest.raises(wakesteer.InputError, match="solve_order"):
            wf._core.run(*args, solve_order=np.ascontiguousarray(order))
    with pytest.raises(wakesteer.InputError, match="visiting_order"):
        wakesteer._wakesteer.optimize_yaw(
            wf._core, *args[:3], "brute-force", np.full(9, -5.0), np.full(9, 5.0),
            visiting_order=good)
