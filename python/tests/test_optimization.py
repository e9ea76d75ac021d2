"""Yaw optimisation: FLORIS's YawOptimizationSR numbers, brute force, yaw tables."""

from __future__ import annotations

import numpy as np
import pytest

import wakesteer
from wakesteer.optimization import YawOptimizationSR, brute_force, serial_refine, yaw_table


def conditions(m, wd, ws=8.0, ti=0.06):
    wd = np.asarray(wd, dtype=float)
    m.set(wind_directions=wd, wind_speeds=np.full(len(wd), ws), turbulence_intensities=np.full(len(wd), ti))


def test_serial_refine_matches_floris_yaw_optimization_sr(classic_config):
    from floris import FlorisModel as FFM
    from floris.optimization.yaw_optimization.yaw_optimizer_sr import YawOptimizationSR as FSR

    wd = [270.0, 275.0, 262.0]
    ff, wf = FFM(classic_config), wakesteer.FlorisModel(classic_config)
    for m in (ff, wf):
        conditions(m, wd)
    theirs = FSR(ff, minimum_yaw_angle=0.0, maximum_yaw_angle=25.0).optimize()
    ours = YawOptimizationSR(wf, minimum_yaw_angle=0.0, maximum_yaw_angle=25.0).optimize()
    assert list(ours.columns) == list(theirs.columns)
    np.testing.assert_allclose(np.vstack(ours.yaw_angles_opt), np.vstack(theirs.yaw_angles_opt), atol=1e-9)
    np.testing.assert_allclose(ours.farm_power_opt, theirs.farm_power_opt, rtol=1e-6)
    np.testing.assert_allclose(ours.farm_power_baseline, theirs.farm_power_baseline, rtol=1e-6)
    assert (ours.farm_power_opt >= ours.farm_power_baseline).all()
    assert ours.farm_power_opt[0] > 1.05 * ours.farm_power_baseline[0]  # steering pays at 270 deg


def test_brute_force_finds_at_least_the_serial_refine_power(classic_config):
    m = wakesteer.FlorisModel(classic_config)
    conditions(m, [270.0, 268.0])
    bf = brute_force(m, minimum_yaw_angle=-30.0, maximum_yaw_angle=30.0, step=2.0)
    sr = serial_refine(m, minimum_yaw_angle=-30.0, maximum_yaw_angle=30.0)
    assert bf["yaw_angles_opt"].shape == (2, 3) and bf["yaw_angles_opt"].dtype == np.float64
    assert (bf["farm_power_opt"] >= sr["farm_power_opt"] * (1 - 1e-3)).all()
    # The optimum is the power of a plain run at those yaw angles.
    m.set(yaw_angles=bf["yaw_angles_opt"])
    m.run()
    np.testing.assert_allclose(m.get_farm_power(), bf["farm_power_opt"], rtol=1e-12)
    assert bf["evaluations"].min() > 10


def test_yaw_table_matches_per_condition_optima(classic_config):
    m = wakesteer.FlorisModel(classic_config)
    wd, ws, ti = [265.0, 270.0, 275.0], [8.0, 10.0], [0.06]
    table = yaw_table(m, wd, ws, ti, minimum_yaw_angle=0.0, maximum_yaw_angle=25.0)
    assert table["format"] == "wakesteer-yaw-table"
    yaw = np.array(table["yaw_deg"])
    assert yaw.shape == (3, 2, 1, 3)
    g_wd, g_ws = np.meshgrid(wd, ws, indexing="ij")
    m.set(wind_directions=g_wd.ravel(), wind_speeds=g_ws.ravel(), turbulence_intensities=np.full(6, 0.06))
    direct = serial_refine(m, 0.0, 25.0)
    np.testing.assert_array_equal(yaw.reshape(6, 3), direct["yaw_angles_opt"])
    np.testing.assert_array_equal(np.array(table["farm_power_w"]).ravel(), direct["farm_power_opt"])


def test_optimiser_errors_are_typed(classic_config):
    m = wakesteer.FlorisModel(classic_config)
    conditions(m, [270.0])
    with pytest.raises(wakesteer.InputError, match="ny_passes"):
        serial_refine(m, Ny_passes=[1])
    with pytest.raises(wakesteer.InputError, match="bounds"):
        serial_refine(m, minimum_yaw_angle=30.0, maximum_yaw_angle=10.0)
    with pytest.raises(wakesteer.UnsupportedError, match="x0"):
        YawOptimizationSR(m, x0=np.zeros((1, 3)))
    with pytest.raises(wakesteer.InputError, match="strictly increasing"):
        yaw_table(m, [270.0, 260.0], [8.0], [0.06])
