"""wakesteer's heterogeneous wind direction (beyond FLORIS 4.7) through the FLORIS API:
`heterogeneous_inflow_config.wind_direction_offsets` (deg, one row per findex or one for all)
carries each wake along the direction field (docs/case-format.md, "Heterogeneous wind
direction"; the analytic checks are crates/floris-core/tests/heterogeneous_direction.rs)."""

from __future__ import annotations

import copy

import numpy as np
import pytest

import wakesteer

D = 126.0
CORNERS = {"x": [-1e4, 1e4, -1e4, 1e4], "y": [-1e4, -1e4, 1e4, 1e4]}


def grid_model(classic_config):
    cfg = copy.deepcopy(classic_config)
    k = np.arange(9)
    cfg["farm"]["layout_x"] = ((k % 3) * 7 * D).tolist()
    cfg["farm"]["layout_y"] = ((k // 3) * 3 * D).tolist()
    return cfg


def conditions(wd):
    return dict(wind_directions=wd, wind_speeds=[8.0] * len(wd), turbulence_intensities=[0.06] * len(wd))


def test_a_uniform_turn_gives_the_turned_directions_numbers(classic_config):
    """One row of offsets per findex, uniform over the farm: each findex solves as at its
    direction plus its offset (the wakes, yawed deflections and added TI turned with it)."""
    cfg = grid_model(classic_config)
    yaw = np.tile(np.where(np.arange(9) % 3 < 2, 15.0, 0.0), (3, 1))
    offsets = [8.0, -5.0, 3.0]
    turned, ref = wakesteer.FlorisModel(cfg), wakesteer.FlorisModel(cfg)
    turned.set(**conditions([270.0, 268.0, 275.0]), yaw_angles=yaw,
               heterogeneous_inflow_config=dict(CORNERS, wind_direction_offsets=[[o] * 4 for o in offsets]))
    ref.set(**conditions([278.0, 263.0, 278.0]), yaw_angles=yaw)
    for m in (turned, ref):
        m.run()
    err = np.max(np.abs(turned.get_turbine_powers() - ref.get_turbine_powers()) / ref.get_turbine_powers())
    assert err < 1e-9, err


def test_zero_offsets_are_todays_numbers_exactly(classic_config):
    cfg = grid_model(classic_config)
    plain, zero = wakesteer.FlorisModel(cfg), wakesteer.FlorisModel(cfg)
    plain.set(**conditions([270.0, 0.0]))
    zero.set(**conditions([270.0, 0.0]),
             heterogeneous_inflow_config=dict(CORNERS, wind_direction_offsets=[[0.0] * 4]))
    for m in (plain, zero):
        m.run()
    np.testing.assert_array_equal(plain.get_turbine_powers(), zero.get_turbine_powers())


def test_what_the_direction_field_refuses_is_named(gch_yaml):
    wf = wakesteer.FlorisModel(gch_yaml)  # every GCH term on
    wf.set(heterogeneous_inflow_config=dict(CORNERS, wind_direction_offsets=[[5.0] * 4]))
    with pytest.raises(wakesteer.UnsupportedError, match="GCH"):
        wf.run()
    with pytest.raises(wakesteer.InputError, match=r"wind_direction_offsets\[0\]\[1\]"):
        wf.set(heterogeneous_inflow_config=dict(CORNERS, wind_direction_offsets=[[0.0, 60.0, 0.0, 0.0]]))


def test_tables_and_flow_sampling_refuse_a_direction_field(classic_config):
    """Neither follows curved wakes yet: each says so rather than ignore the field."""
    wf = wakesteer.FlorisModel(grid_model(classic_config))
    wf.set(heterogeneous_inflow_config=dict(CORNERS, wind_direction_offsets=[[5.0] * 4]))
    with pytest.raises(wakesteer.UnsupportedError, match="direction offset"):
        wakesteer.yaw_table(wf, [270.0, 280.0], [8.0], [0.06])
    with pytest.raises(wakesteer.UnsupportedError, match="wind_direction_offsets"):
        wf.sample_flow_at_points([1000.0], [0.0], [90.0])
    # FLORIS's visualisation path reduces the model to one findex first, offsets included.
    two = wakesteer.FlorisModel(grid_model(classic_config))
    two.set(**conditions([270.0, 280.0]),
            heterogeneous_inflow_config=dict(CORNERS, wind_direction_offsets=[[5.0] * 4, [-5.0] * 4]))
    two.set_for_viz(1, None)
    assert np.asarray(two.core.flow_field.heterogeneous_inflow_config["wind_direction_offsets"]).tolist() == [[-5.0] * 4]
    with pytest.raises(wakesteer.UnsupportedError, match="wind_direction_offsets"):
        two.calculate_horizontal_plane(90.0, x_resolution=5, y_resolution=5)
