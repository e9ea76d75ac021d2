"""Set-points beside yaw, operation models, multi-dimensional Cp/Ct, heterogeneous inflow and
wind veer: FLORIS 4.7's numbers (1e-6) side by side, on the settings of FLORIS's own examples
(`examples/examples_control_types`, `examples_multidim`, `examples_heterogeneous`), and the
errors for bad input."""

from __future__ import annotations

import numpy as np
import pytest

import floris
import wakesteer
from conftest import EXAMPLES
from test_parity import RTOL, assert_same_results, close

GCH = EXAMPLES / "inputs" / "gch.yaml"
HELIX = EXAMPLES / "inputs" / "emgauss_helix.yaml"
EMGAUSS = EXAMPLES / "inputs" / "emgauss.yaml"
MULTIDIM = EXAMPLES / "inputs" / "gch_multi_dim_cp_ct.yaml"
HETEROGENEOUS = EXAMPLES / "inputs" / "gch_heterogeneous_inflow.yaml"


def pair(path):
    return floris.FlorisModel(path), wakesteer.FlorisModel(path)


def each(models, method, *args, **kwargs):
    for m in models:
        getattr(m, method)(*args, **kwargs)


def run(models, **settings):
    for m in models:
        if settings:
            m.set(**settings)
        m.run()


def conditions(wd, ws, ti):
    n = max(np.size(wd), np.size(ws), np.size(ti))
    return dict(
        wind_directions=np.broadcast_to(np.asarray(wd, float), (n,)).copy(),
        wind_speeds=np.broadcast_to(np.asarray(ws, float), (n,)).copy(),
        turbulence_intensities=np.broadcast_to(np.asarray(ti, float), (n,)).copy(),
    )


# ---- power set-points: examples_control_types/001_derating_control.py ----


def test_derating_matches_floris_with_none_entries_and_kept_across_set():
    ms = pair(GCH)
    each(ms, "set_operation_model", "simple-derating")
    assert ms[1].get_operation_model() == ms[0].get_operation_model() == "simple-derating"
    run(ms, layout_x=[0.0, 1000.0], layout_y=[0.0, 0.0],
        **conditions([270.0, 270.0, 265.0, 280.0, 270.0, 270.0], [10.0, 8.0, 12.0, 10.0, 6.0, 15.0], 0.06))
    base = ms[1].get_turbine_powers()
    setpoints = np.array([[1.0, 1.0], [2e6, 3e6], [4e6, None], [None, 1e6], [6e6, 6e6], [0.5e6, None]], dtype=object)
    run(ms, power_setpoints=setpoints)
    assert_same_results(*ms)
    p = ms[1].get_turbine_powers()
    assert p[2, 0] == pytest.approx(4e6, rel=1e-9) and p[2, 0] < base[2, 0]  # the cap is active
    # Kept across a set() of other settings, as FLORIS keeps non-default set-points.
    run(ms, wind_speeds=[11.0, 9.0, 12.0, 10.0, 7.0, 14.0])
    assert_same_results(*ms)
    np.testing.assert_array_equal(ms[1].power_setpoints[1], [2e6, 3e6])
    each(ms, "reset_operation")
    run(ms)
    assert_same_results(*ms)
    assert (ms[1].power_setpoints == 1e12).all()


# ---- disable_turbines: 002_disable_turbines.py, 003_setting_yaw_and_disabling.py ----


def test_disable_turbines_under_mixed_matches_floris():
    ms = pair(GCH)
    each(ms, "set_operation_model", "mixed")
    disable = np.array([[False, False, False], [True, True, False], [False, True, False]])
    run(ms, layout_x=[0.0, 500.0, 1000.0], layout_y=[0.0, 0.0, 0.0],
        **conditions([270.0, 270.0, 275.0], [8.0, 8.0, 10.0], 0.06), disable_turbines=disable)
    assert_same_results(*ms)
    p = ms[1].get_turbine_powers()
    assert p[1, 0] < 1.0 and p[1, 2] > p[0, 2]  # off, and the last turbine sees no wake


def test_yaw_and_disabling_match_floris_and_the_two_turbine_farm():
    """003: three turbines with the middle one off equal two turbines, under `mixed`."""
    n = 12
    series = floris.TimeSeries(wind_directions=270.0 * np.ones(n), wind_speeds=8.0, turbulence_intensities=0.06)
    two, three = pair(GCH), pair(GCH)
    for ms, xs in ((two, [0.0, 1000.0]), (three, [0.0, 500.0, 1000.0])):
        each(ms, "set_operation_model", "mixed")
        run(ms, layout_x=xs, layout_y=[0.0] * len(xs), wind_data=series)
    upstream = np.linspace(-20.0, 20.0, n)
    run(two, yaw_angles=np.array([upstream, np.zeros(n)]).T)
    disable = np.array([np.zeros(n), np.ones(n), np.zeros(n)]).T.astype(bool)
    run(three, yaw_angles=np.array([upstream, np.zeros(n), np.zeros(n)]).T, disable_turbines=disable)
    assert_same_results(*two)
    assert_same_results(*three)
    p2, p3 = two[1].get_turbine_powers(), three[1].get_turbine_powers()
    assert close(p3[:, [0, 2]], p2) <= RTOL


# ---- AWC: 004_helix_active_wake_mixing.py (emgauss_helix.yaml) ----


@pytest.mark.parametrize("ws", [6.0, 8.0])
def test_helix_matches_floris(ws):
    ms = pair(HELIX)
    each(ms, "set_operation_model", "awc")
    n, d = 6, 240.0
    amplitudes = np.zeros((n, 4))
    amplitudes[:, 0] = np.linspace(0.0, 5.0, n)
    amplitudes[:, 2] = 2.5
    modes = np.array([["helix", "baseline", "helix", "baseline"]] * n)
    run(ms, layout_x=[0.0, 4 * d, 0.0, 4 * d], layout_y=[0.0, 0.0, -3 * d, -3 * d],
        **conditions(np.linspace(265.0, 275.0, n), ws, 0.06), awc_modes=modes, awc_amplitudes=amplitudes)
    assert_same_results(*ms)
    p = ms[1].get_turbine_powers()
    assert p[-1, 0] < p[0, 0] and p[-1, 1] > p[0, 1]  # helix: upstream loses, downstream gains
    # FLORIS's set() puts the AWC settings back to baseline unless passed again.
    run(ms, wind_speeds=np.full(n, ws + 1.0))
    assert_same_results(*ms)
    assert (ms[1].awc_modes == "baseline").all()


# ---- peak shaving: 005_peak_shaving.py ----


def test_peak_shaving_and_simple_match_floris():
    series = floris.TimeSeries(wind_directions=270.0 * np.ones(16), wind_speeds=np.linspace(3.0, 25.0, 16),
                               turbulence_intensities=0.10)
    ms = pair(GCH)
    run(ms, layout_x=[0.0, 1000.0], layout_y=[0.0, 0.0], wind_data=series)
    for model in ("simple", "peak-shaving"):
        each(ms, "set_operation_model", model)
        run(ms)
        assert_same_results(*ms)
        assert ms[1].get_operation_model() == model
    shaved = ms[1].get_turbine_thrust_coefficients()
    each(ms, "set_operation_model", "simple")
    run(ms)
    assert (shaved <= ms[1].get_turbine_thrust_coefficients() + 1e-15).all()
    assert (shaved < ms[1].get_turbine_thrust_coefficients() - 1e-3).any()


def test_per_turbine_operation_models_match_floris():
    ms = pair(GCH)
    models = ["cosine-loss", "simple-derating", "mixed"]
    each(ms, "set_operation_model", models)
    assert ms[1].get_operation_model() == ms[0].get_operation_model() == models
    run(ms, **conditions([270.0, 260.0], [9.0, 11.0], 0.07),
        yaw_angles=[[20.0, 0.0, 0.0], [10.0, 0.0, 0.0]], power_setpoints=[[1e12, 2e6, 3e6], [None, 1e6, 1e12]])
    assert_same_results(*ms)


# ---- multi-dimensional Cp/Ct: examples_multidim ----


@pytest.mark.parametrize("hs", [None, 1.0, 5.0])
def test_multidim_conditions_match_floris(hs):
    ms = pair(MULTIDIM)
    settings = conditions(np.repeat([260.0, 270.0, 280.0], 3), np.tile([8.0, 9.0, 10.0], 3), 0.06)
    if hs is not None:
        settings["multidim_conditions"] = {"Tp": 2.5, "Hs": hs}
    run(ms, layout_x=[0.0, 500.0, 1000.0], layout_y=[0.0, 0.0, 0.0], **settings)
    assert_same_results(*ms)
    run(ms, yaw_angles=np.tile([15.0, 5.0, 0.0], (9, 1)))
    assert_same_results(*ms)


def test_multidim_conditions_change_the_power():
    m = wakesteer.FlorisModel(MULTIDIM)
    powers = []
    for hs in (1.0, 5.0):
        m.set(multidim_conditions={"Tp": 2.5, "Hs": hs})
        m.run()
        powers.append(m.get_turbine_powers())
    assert not np.allclose(powers[0], powers[1])


# ---- heterogeneous inflow: examples_heterogeneous ----

X_LOCS = [-500.0, -500.0, 1000.0, 1000.0]
Y_LOCS = [-500.0, 1000.0, -500.0, 1000.0]


def test_heterogeneous_inflow_single_and_per_findex_match_floris():
    ms = pair(GCH)
    run(ms, layout_x=[0.0, 0.0, 500.0, 500.0], layout_y=[0.0, 500.0, 0.0, 500.0],
        **conditions(270.0, 8.0, 0.06),
        heterogeneous_inflow_config={"speed_multipliers": [[1.0, 1.25, 1.0, 1.25]], "x": X_LOCS, "y": Y_LOCS})
    assert_same_results(*ms)
    series = floris.TimeSeries(wind_directions=np.array([269.0, 270.0, 271.0, 282.0]), wind_speeds=8.0,
                               turbulence_intensities=0.06)
    multipliers = [[1.0, 1.25, 1.0, 1.25]] * 3 + [[1.0, 1.35, 1.0, 1.35]]
    ms = pair(GCH)  # FLORIS cannot take 4 findex while the 1-row map above is set
    for m in ms:
        m.set(layout_x=[0.0, 0.0, 500.0, 500.0], layout_y=[0.0, 500.0, 0.0, 500.0])
        m.set(wind_data=series)
        m.set(heterogeneous_inflow_config={"speed_multipliers": multipliers, "x": X_LOCS, "y": Y_LOCS})
        m.run()
    assert_same_results(*ms)
    p = ms[1].get_turbine_powers()
    assert p[0, 1] > p[0, 0] * 1.1  # the speed-up is felt
    # Kept across set(), as FLORIS keeps it in its flow field.
    run(ms, yaw_angles=np.tile([10.0, 0.0, 0.0, 0.0], (4, 1)))
    assert_same_results(*ms)


def test_heterogeneous_map_through_wind_data_matches_floris():
    """003: a HeterogeneousMap by direction and speed, through a TimeSeries."""
    hmap = floris.HeterogeneousMap(
        x=np.array([0.0, 0.0, 250.0, 500.0, 500.0]),
        y=np.array([0.0, 500.0, 250.0, 0.0, 500.0]),
        speed_multipliers=np.array([[1.0] * 5, [1.0] * 5, [1.5, 1.0, 1.25, 1.5, 1.0], [1.0, 1.5, 1.25, 1.0, 1.5]]),
        wind_directions=np.array([270.0, 270.0, 90.0, 90.0]),
        wind_speeds=np.array([5.0, 10.0, 5.0, 10.0]),
    )
    series = floris.TimeSeries(wind_directions=np.array([275.0, 95.0, 75.0]), wind_speeds=np.array([7.0, 6.2, 8.0]),
                               turbulence_intensities=0.06, heterogeneous_map=hmap)
    ms = pair(GCH)
    run(ms, layout_x=[200.0, 200.0], layout_y=[50.0, 450.0], wind_data=series)
    assert_same_results(*ms)


def test_heterogeneous_example_file_and_3d_map_match_floris():
    """The example input file, then 004's 3-D map (which FLORIS takes with zero shear only)."""
    ms = pair(HETEROGENEOUS)
    run(ms, wind_shear=0.0)
    assert_same_results(*ms)
    run(ms, **conditions([270.0], [9.0], [0.08]), yaw_angles=[[15.0, 0.0, 0.0]])
    assert_same_results(*ms)
    ms = pair(GCH)
    het = {"speed_multipliers": [[1.0, 1.0, 2.0, 2.0, 1.0, 1.0, 2.0, 2.0]],
           "x": [-300.0, -300.0, -300.0, -300.0, 2600.0, 2600.0, 2600.0, 2600.0],
           "y": [-300.0, 300.0, -300.0, 300.0, -300.0, 300.0, -300.0, 300.0],
           "z": [540.0, 540.0, 0.0, 0.0, 540.0, 540.0, 0.0, 0.0]}
    run(ms, wind_shear=0.0, heterogeneous_inflow_config=het)
    assert_same_results(*ms)


# ---- wind veer under the empirical Gauss model ----


@pytest.mark.parametrize("veer", [3.0, -8.0])
def test_wind_veer_under_empirical_gauss_matches_floris(veer):
    ms = pair(EMGAUSS)
    n = wakesteer.FlorisModel(EMGAUSS).n_turbines
    run(ms, wind_veer=veer, **conditions([270.0, 265.0, 280.0], [8.0, 10.0, 12.0], [0.06, 0.08, 0.1]))
    assert_same_results(*ms)
    run(ms, yaw_angles=np.tile(np.linspace(20.0, 0.0, n), (3, 1)))
    assert_same_results(*ms)


# ---- errors ----


def derating_model(model="simple-derating"):
    m = wakesteer.FlorisModel(GCH)
    m.set_operation_model(model)
    m.set(**conditions([270.0, 275.0], [8.0, 9.0], 0.06))
    return m


@pytest.mark.parametrize(
    "kwargs, match",
    [
        (dict(power_setpoints=np.full((2, 2), 1e6)), r"power_setpoints has shape \(2, 2\).*n_turbines=3"),
        (dict(power_setpoints=[[1e6, np.nan, 1e6], [1e6, 1e6, 1e6]]), r"power_setpoints\[0, 1\] = nan"),
        (dict(power_setpoints=[[1e6, 1e6, 1e6], [1e6, 1e6, -5.0]]), r"power_setpoints\[1, 2\] = -5"),
        (dict(awc_amplitudes=[[0.0, -1.0, 0.0], [0.0, 0.0, 0.0]]), r"awc_amplitudes\[0, 1\] = -1"),
        (dict(awc_modes=[["helix", "pulse", "baseline"]] * 2), r"awc_modes\[0, 1\] = 'pulse'"),
        (dict(disable_turbines=np.zeros((3, 3), bool)), r"disable_turbines.*n_findex=2"),
        (dict(disable_turbines=np.zeros((2, 3))), r"disable_turbines must be booleans"),
        (dict(yaw_angles=np.zeros((2, 4))), r"yaw_angles has shape \(2, 4\)"),
    ],
)
def test_bad_setpoints_are_input_errors_naming_argument_and_value(kwargs, match):
    m = derating_model()
    with pytest.raises(wakesteer.InputError, match=match) as e:
        m.set(**kwargs)
    assert isinstance(e.value, ValueError)


def test_derating_a_model_that_ignores_it_is_an_error_naming_the_model():
    """FLORIS would run the turbine undisturbed; wakesteer says why nothing would happen."""
    m = wakesteer.FlorisModel(GCH)
    m.set(**conditions([270.0, 275.0], [8.0, 9.0], 0.06))
    m.set(disable_turbines=[[False, True, False], [False, False, False]])
    with pytest.raises(wakesteer.InputError, match=r"disable_turbines derates turbine 1.*`cosine-loss`"):
        m.run()
    m.reset_operation()
    m.set(power_setpoints=[[1e12, 1e12, 2e6], [1e12, 1e12, 1e12]])
    with pytest.raises(wakesteer.InputError, match=r"power_setpoints\[0, 2\] = 2000000.0 W.*cosine-loss"):
        m.run()
    m.set_operation_model("simple-derating")  # the set-points are kept, as FLORIS keeps them
    m.run()
    assert m.get_turbine_powers()[0, 2] <= 2e6 + 1e-6


def test_errors_floris_raises_at_run_are_input_errors():
    m = derating_model("mixed")
    m.set(yaw_angles=[[10.0, 0.0, 0.0], [0.0, 0.0, 0.0]], power_setpoints=[[2e6, 1e12, 1e12], [1e12] * 3])
    f = floris.FlorisModel(GCH)
    f.set_operation_model("mixed")
    f.set(**conditions([270.0, 275.0], [8.0, 9.0], 0.06), yaw_angles=[[10.0, 0.0, 0.0], [0.0, 0.0, 0.0]],
          power_setpoints=[[2e6, 1e12, 1e12], [1e12] * 3])
    with pytest.raises(ValueError):
        f.run()
    with pytest.raises(wakesteer.InputError, match=r"findex 0"):
        m.run()
    # Helix at rated power (FLORIS raises a UserWarning).
    h = wakesteer.FlorisModel(HELIX)
    h.set_operation_model("awc")
    h.set(**conditions(270.0, 15.0, 0.06), awc_modes=[["helix"] + ["baseline"] * (h.n_turbines - 1)],
          awc_amplitudes=[[2.5] + [0.0] * (h.n_turbines - 1)])
    with pytest.raises(wakesteer.InputError, match=r"awc_modes\[0\].*rated"):
        h.run()


def test_heterogeneous_and_veer_errors():
    m = wakesteer.FlorisModel(GCH)
    m.set(**conditions([270.0, 275.0, 280.0], 8.0, 0.06))
    het = {"speed_multipliers": [[1.0, 1.2, 1.0]] * 2, "x": [-500.0, -500.0, 2000.0], "y": [-500.0, 900.0, 0.0]}
    with pytest.raises(wakesteer.InputError, match="speed_multipliers"):
        m.set(heterogeneous_inflow_config=het)
    with pytest.raises(ValueError, match="z term"):
        m.set(heterogeneous_inflow_config=dict(het, z=[0.0, 100.0, 200.0]))
    het["speed_multipliers"] = [[1.0, 1.2, 1.0]] * 3
    m.set(heterogeneous_inflow_config=het)
    m.set(**conditions([270.0, 275.0], 8.0, 0.06))  # the map's 3 rows no longer fit
    with pytest.raises(wakesteer.InputError, match="speed_multipliers has 3 rows, expected n_findex = 2"):
        m.run()
    with pytest.raises(wakesteer.UnsupportedError, match="wind_veer"):
        m.set(wind_veer=5.0)  # only the empirical Gauss models take veer (docs/case-format.md)


def test_yaw_optimisation_and_tables_refuse_active_setpoints_and_maps():
    m = derating_model()
    m.set(power_setpoints=[[2e6, 1e12, 1e12], [1e12] * 3])
    with pytest.raises(wakesteer.UnsupportedError, match="power_setpoints"):
        wakesteer.serial_refine(m)
    with pytest.raises(wakesteer.UnsupportedError, match="power_setpoints"):
        wakesteer.yaw_table(m, [270.0], [8.0], [0.06])
    m.reset_operation()
    assert wakesteer.serial_refine(m)["yaw_angles_opt"].shape == (2, 3)
    h = wakesteer.FlorisModel(HETEROGENEOUS)
    with pytest.raises(wakesteer.UnsupportedError, match="heterogeneous_inflow_config"):
        wakesteer.yaw_table(h, [270.0], [8.0], [0.06])


# ---- flow sampling at the set-points (FLORIS samples the flow at them too) ----


def test_flow_sampling_at_setpoints_matches_floris(classic_config):
    # The classic model: floris-core's flow sampling does not follow FLORIS's GCH terms (as
    # test_parity's sampling tests).
    ms = pair(classic_config)
    each(ms, "set_operation_model", "mixed")
    run(ms, **conditions([270.0, 268.0], [8.0, 10.0], 0.06), yaw_angles=[[0.0, 15.0, 0.0], [0.0, 0.0, 0.0]],
        power_setpoints=[[1e6, 1e12, 1e12], [1e12, 1e12, 1e12]], disable_turbines=[[False] * 3, [False, True, False]])
    x, y, z = np.linspace(-100.0, 2000.0, 30), np.linspace(-60.0, 60.0, 30), np.full(30, 90.0)
    ours, theirs = ms[1].sample_flow_at_points(x, y, z), ms[0].sample_flow_at_points(x, y, z)
    assert close(ours, theirs, 1e-3) <= RTOL
    ms[1].reset_operation()
    assert np.abs(ms[1].sample_flow_at_points(x, y, z) - ours).max() > 0.1  # the set-points matter
    helix = pair(HELIX)
    each(helix, "set_operation_model", "awc")
    run(helix, **conditions(270.0, 8.0, 0.06), awc_modes=np.array([["helix", "baseline", "baseline"]]),
        awc_amplitudes=np.array([[2.5, 0.0, 0.0]]))
    kw = dict(x_resolution=30, y_resolution=12)
    theirs, ours = helix[0].calculate_horizontal_plane(150.0, **kw), helix[1].calculate_horizontal_plane(150.0, **kw)
    assert close(ours.df["u"], theirs.df["u"], 1e-3) <= RTOL


def test_horizontal_plane_with_a_heterogeneous_map_matches_floris(classic_config):
    ms = pair(classic_config)
    multipliers = [[1.0, 1.25, 1.0, 1.25], [1.0, 1.35, 1.0, 1.35]]
    run(ms, layout_x=[0.0, 0.0, 500.0, 500.0], layout_y=[0.0, 500.0, 0.0, 500.0],
        **conditions([270.0, 282.0], 8.0, 0.06),
        heterogeneous_inflow_config={"speed_multipliers": multipliers, "x": X_LOCS, "y": Y_LOCS})
    for k in (0, 1):  # each findex with its own multiplier row
        kw = dict(x_resolution=25, y_resolution=20, findex_for_viz=k)
        theirs, ours = ms[0].calculate_horizontal_plane(90.0, **kw), ms[1].calculate_horizontal_plane(90.0, **kw)
        assert close(ours.df["u"], theirs.df["u"], 1e-3) <= RTOL


def test_set_operation_model_errors_like_floris():
    m = wakesteer.FlorisModel(GCH)
    with pytest.raises(ValueError, match="length of the operation_model list"):
        m.set_operation_model(["simple", "mixed"])
    with pytest.raises(NotImplementedError, match="controller-dependent"):
        m.set_operation_model("controller-dependent")
