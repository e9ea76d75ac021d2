"""FLORIS-API calls give FLORIS 4.7's numbers (1e-6) and shapes, run side by side."""

from __future__ import annotations

import glob

import numpy as np
import pytest

import floris
import wakesteer
from conftest import EXAMPLES, GCH_TERMS, load_yaml

RTOL = 1e-6
# FLORIS's 19 example inputs match to rounding (worst measured 1e-15 over every quantity).
EXAMPLE_RTOL = 1e-12


def close(ours, theirs, floor=1.0):
    """Relative error of ours against theirs, with an absolute floor (1 W for powers)."""
    ours, theirs = np.asarray(ours), np.asarray(theirs)
    assert ours.shape == theirs.shape, (ours.shape, theirs.shape)
    same_nan = np.isnan(ours) == np.isnan(theirs)
    assert same_nan.all(), "NaN entries differ"
    ok = ~np.isnan(theirs)
    err = np.abs(ours[ok] - theirs[ok]) / np.maximum(np.abs(theirs[ok]), floor)
    return float(err.max()) if err.size else 0.0


def both(config):
    return floris.FlorisModel(config), wakesteer.FlorisModel(config)


def run_both(pair, **settings):
    for m in pair:
        m.set(**settings)
        m.run()


def assert_same_results(ff, wf, rtol=RTOL):
    assert close(wf.get_turbine_powers(), ff.get_turbine_powers()) <= rtol
    assert close(wf.get_farm_power(), ff.get_farm_power()) <= rtol
    assert close(wf.turbine_average_velocities, ff.turbine_average_velocities, 1e-3) <= rtol
    assert close(wf.get_turbine_TIs(), ff.get_turbine_TIs(), 1e-3) <= rtol
    assert close(wf.get_turbine_thrust_coefficients(), ff.get_turbine_thrust_coefficients(), 1e-3) <= rtol
    assert close(wf.get_turbine_ais(), ff.get_turbine_ais(), 1e-3) <= rtol


EXAMPLE_FILES = sorted(glob.glob(str(EXAMPLES / "inputs*" / "*.yaml")))
# The files compared against FLORIS by the parametrised test below (each appends its own).
COMPARED = []


def example_name(path):
    return path.split("examples/")[-1]


def test_the_19_example_inputs_are_there():
    """FLORIS 4.7's 19 example inputs (crates/floris-core/tests/floris_examples.rs lists them)."""
    assert len(EXAMPLE_FILES) == 19, [example_name(p) for p in EXAMPLE_FILES]


@pytest.mark.parametrize("path", EXAMPLE_FILES, ids=example_name)
def test_floris_example_input_gives_floris_numbers(path):
    """Every FLORIS example file runs unchanged and gives FLORIS's numbers to EXAMPLE_RTOL,
    unyawed and yawed (a file wakesteer refuses fails here: floris-core reads all 19)."""
    wf = wakesteer.FlorisModel(path)
    ff = floris.FlorisModel(path)
    settings = dict(
        wind_directions=[270.0, 255.0, 290.0],
        wind_speeds=[8.0, 10.0, 12.0],
        turbulence_intensities=[0.06, 0.08, 0.1],
    )
    het = ff.core.as_dict()["flow_field"].get("heterogeneous_inflow_config")
    if het is not None:
        # FLORIS wants one row of multipliers per findex.
        settings["heterogeneous_inflow_config"] = dict(het, speed_multipliers=het["speed_multipliers"][:1] * 3)
    run_both((ff, wf), **settings)
    assert_same_results(ff, wf, EXAMPLE_RTOL)
    yaw = np.tile(np.linspace(20.0, -10.0, wf.n_turbines), (3, 1))
    try:
        run_both((ff,), yaw_angles=yaw)
    except ValueError:
        # FLORIS refuses yaw under the `none` deflection model (turboparkgauss*.yaml); so do we,
        # naming the yaw.
        with pytest.raises(wakesteer.InputError, match="yaw"):
            run_both((wf,), yaw_angles=yaw)
    else:
        run_both((wf,), yaw_angles=yaw)
        assert_same_results(ff, wf, EXAMPLE_RTOL)
    COMPARED.append(path)


def test_all_19_example_inputs_were_compared(request):
    """Runs after the parametrised test (pytest keeps a module's order): every file was
    compared, none skipped on the way."""
    parametrised = [
        i for i in request.session.items if i.originalname == "test_floris_example_input_gives_floris_numbers"
    ]
    if len(parametrised) < len(EXAMPLE_FILES):
        pytest.skip("the parametrised parity tests were deselected")
    assert sorted(COMPARED) == EXAMPLE_FILES
    assert len(COMPARED) == 19


def test_classic_gauss_example_matches_floris_with_yaw(classic_config):
    ff, wf = both(classic_config)
    yaw = [[25.0, 10.0, 0.0], [0.0, 0.0, 0.0], [-20.0, 15.0, 5.0], [30.0, 0.0, 0.0]]
    run_both(
        (ff, wf),
        wind_directions=[270.0, 275.0, 268.0, 90.0],
        wind_speeds=[8.0, 11.0, 6.5, 9.0],
        turbulence_intensities=[0.06, 0.1, 0.04, 0.08],
        yaw_angles=yaw,
    )
    assert_same_results(ff, wf)
    # The wake matters in these conditions: the test could fail.
    p = wf.get_turbine_powers()
    assert p[1, 2] < p[1, 0]


@pytest.mark.parametrize("seed", range(6))
def test_random_layouts_match_floris(classic_config, seed):
    rng = np.random.default_rng(seed)
    n = int(rng.integers(2, 13))
    d = 126.0
    xs, ys = [], []
    while len(xs) < n:  # random positions at least 2 D apart
        x, y = rng.uniform(0.0, 12 * d * np.sqrt(n)), rng.uniform(0.0, 6 * d * np.sqrt(n))
        if all(np.hypot(x - a, y - b) >= 2 * d for a, b in zip(xs, ys)):
            xs.append(x)
            ys.append(y)
    m = 8
    settings = dict(
        layout_x=xs,
        layout_y=ys,
        wind_directions=rng.uniform(0.0, 360.0, m),
        wind_speeds=rng.uniform(4.0, 20.0, m),
        turbulence_intensities=rng.uniform(0.03, 0.15, m),
        yaw_angles=rng.uniform(-30.0, 30.0, (m, n)),
    )
    ff, wf = both(classic_config)
    run_both((ff, wf), **settings)
    assert_same_results(ff, wf)
    assert wf.get_turbine_powers().shape == (m, n)


def test_set_keeps_earlier_settings_as_floris_does(classic_config):
    ff, wf = both(classic_config)
    steps = [
        dict(wind_directions=[270.0, 280.0], wind_speeds=[8.0, 9.0], turbulence_intensities=[0.06, 0.06]),
        dict(yaw_angles=[[20.0, 10.0, 0.0], [5.0, 0.0, 0.0]]),
        dict(wind_speeds=[10.0, 7.0]),  # non-zero yaw angles are kept
        dict(air_density=1.1, wind_shear=0.2),
        dict(layout_x=[0.0, 700.0, 1400.0], layout_y=[0.0, 50.0, -50.0]),  # yaw still kept
        dict(reference_wind_height=100.0),
    ]
    for step in steps:
        run_both((ff, wf), **step)
        assert_same_results(ff, wf)
        np.testing.assert_array_equal(wf.layout_x, ff.layout_x)
        np.testing.assert_array_equal(wf.wind_speeds, ff.wind_speeds)
    assert wf.reference_wind_height == ff.reference_wind_height
    for m in (ff, wf):
        m.reset_operation()
        m.run()
    assert_same_results(ff, wf)


def test_aep_and_expected_power_match_floris(classic_config):
    ff, wf = both(classic_config)
    wd = np.arange(0.0, 360.0, 30.0)
    settings = dict(wind_directions=wd, wind_speeds=np.full(12, 8.0), turbulence_intensities=np.full(12, 0.06))
    run_both((ff, wf), **settings)
    freq = np.linspace(1.0, 2.0, 12)
    freq /= freq.sum()
    assert close(wf.get_farm_AEP(freq), ff.get_farm_AEP(freq)) <= RTOL
    assert close(wf.get_farm_AEP(freq=freq, hours_per_year=8000), ff.get_farm_AEP(freq=freq, hours_per_year=8000)) <= RTOL
    assert close(wf.get_expected_farm_power(), ff.get_expected_farm_power()) <= RTOL
    assert close(wf.get_expected_turbine_powers(freq), ff.get_expected_turbine_powers(freq)) <= RTOL
    w = [1.0, 0.0, 1.0]
    assert close(wf.get_farm_power(turbine_weights=w), ff.get_farm_power(turbine_weights=w)) <= RTOL


def wind_data_objects():
    wd = np.arange(0.0, 360.0, 45.0)
    ws = np.array([6.0, 9.0, 12.0])
    ti = np.array([0.05, 0.1])
    freq = np.ones((len(wd), len(ws)))
    freq[2, 1] = 0.0  # a zero-frequency bin: NaN in the output, as FLORIS
    freq_ti = np.ones((len(wd), len(ws), len(ti)))
    freq_ti[1, 0, 1] = 0.0
    return {
        "TimeSeries": floris.TimeSeries(wind_directions=np.array([270.0, 260.0, 250.0]), wind_speeds=8.0, turbulence_intensities=0.06),
        "WindRose": floris.WindRose(wind_directions=wd, wind_speeds=ws, ti_table=0.06, freq_table=freq / freq.sum()),
        "WindTIRose": floris.WindTIRose(wind_directions=wd, wind_speeds=ws, turbulence_intensities=ti, freq_table=freq_ti / freq_ti.sum()),
    }


@pytest.mark.parametrize("kind", ["TimeSeries", "WindRose", "WindTIRose"])
def test_wind_data_objects_give_floris_shapes_and_numbers(classic_config, kind):
    wind_data = wind_data_objects()[kind]
    ff, wf = both(classic_config)
    run_both((ff, wf), wind_data=wind_data, yaw_angles=None)
    assert wf.wind_data is wind_data
    for ours, theirs in [
        (wf.get_turbine_powers(), ff.get_turbine_powers()),
        (wf.get_farm_power(), ff.get_farm_power()),
    ]:
        assert ours.shape == theirs.shape
        assert close(ours, theirs) <= RTOL
    assert close(wf.get_farm_AEP(), ff.get_farm_AEP()) <= RTOL
    if kind != "TimeSeries":
        assert np.isnan(wf.get_farm_power()).sum() == 1
    # Setting wind lists again drops the wind data, as FLORIS does.
    run_both((ff, wf), wind_directions=[270.0], wind_speeds=[8.0], turbulence_intensities=[0.06])
    assert wf.wind_data is None and wf.get_turbine_powers().shape == ff.get_turbine_powers().shape


@pytest.fixture
def gch_config(gch_yaml) -> dict:
    """FLORIS's gch.yaml as it is: every GCH term on."""
    return load_yaml(gch_yaml)


@pytest.mark.parametrize("config", ["classic_config", "gch_config"])
def test_sample_flow_at_points_matches_floris(config, request):
    ff, wf = both(request.getfixturevalue(config))
    run_both(
        (ff, wf),
        wind_directions=[270.0, 265.0],
        wind_speeds=[8.0, 10.0],
        turbulence_intensities=[0.06, 0.08],
        yaw_angles=[[20.0, 0.0, 0.0], [0.0, -10.0, 0.0]],
    )
    x = np.linspace(-200.0, 2500.0, 40)
    y = np.linspace(-150.0, 150.0, 40)
    z = np.full(40, 90.0)
    ours, theirs = wf.sample_flow_at_points(x, y, z), ff.sample_flow_at_points(x, y, z)
    assert ours.shape == theirs.shape == (2, 40)
    assert close(ours, theirs, 1e-3) <= RTOL
    assert ours.min() < 0.9 * ours.max()  # some points are in a wake


@pytest.mark.parametrize("config", ["classic_config", "gch_config"])
def test_sample_ti_at_points_matches_floris(config, request):
    ff, wf = both(request.getfixturevalue(config))
    run_both(
        (ff, wf),
        wind_directions=[270.0, 263.0],
        wind_speeds=[8.0, 10.0],
        turbulence_intensities=[0.06, 0.08],
        yaw_angles=[[20.0, 0.0, 0.0], [0.0, -10.0, 0.0]],
    )
    # Off round coordinates: a point exactly on the added TI's reach limits falls on the side
    # the last bit of the rotation says.
    gx, gy = np.meshgrid(np.linspace(-200.0, 4000.0, 30) + 0.37, np.linspace(-400.0, 400.0, 9) + 0.23)
    x, y = gx.ravel(), gy.ravel()
    z = np.full(x.size, 90.0)
    ours, theirs = wf.sample_ti_at_points(x, y, z), ff.sample_ti_at_points(x, y, z)
    assert ours.shape == theirs.shape == (2, x.size)
    assert np.abs(ours - theirs).max() <= 1e-12
    assert (theirs > np.array([[0.06], [0.08]]) + 1e-3).sum() > 20  # the wakes raise it
    with pytest.raises(ValueError):
        wf.sample_ti_at_points(x, y, z[:-1])


@pytest.mark.parametrize("direction", ["cross-stream", "vertical"])
def test_velocity_deficit_profiles_match_floris(gch_config, direction):
    ff, wf = both(gch_config)
    for m in (ff, wf):
        m.set(wind_directions=[262.0], wind_speeds=[8.0], turbulence_intensities=[0.06],
              wind_shear=0.12, yaw_angles=[[20.0, 0.0, 0.0]])
    # Vertical lines stay above ground: FLORIS samples below it with a warning (its default
    # range, ±2 D about the hub); wakesteer's flow has no ground there (UnsupportedError
    # naming it, the model untouched).
    above = {} if direction == "cross-stream" else {"profile_range": [-80.0, 160.0]}
    if direction == "vertical":
        with pytest.raises(wakesteer.UnsupportedError, match="below ground"):
            wf.sample_velocity_deficit_profiles(direction=direction)
        assert wf.wind_directions.tolist() == [262.0]
    kw = dict(direction=direction, downstream_dists=[300.0, 630.0, 1100.0], resolution=21,
              homogeneous_wind_speed=9.0, x_start=630.0, y_start=0.0, **above)
    for call in (kw, {"direction": direction, **above}):
        theirs = ff.sample_velocity_deficit_profiles(**call)
        ours = wf.sample_velocity_deficit_profiles(**call)
        assert len(ours) == len(theirs) and len(ours) >= 3
        for o, t in zip(ours, theirs):
            assert list(o.columns) == list(t.columns)
            for col in ("x", "y", "z", "x1/D", "x2/D", "x3/D"):
                np.testing.assert_allclose(o[col], t[col], rtol=1e-12, atol=1e-9)
            assert np.abs(o["velocity_deficit"] - t["velocity_deficit"]).max() <= 1e-10
        assert max(o["velocity_deficit"].max() for o in ours) > 0.1  # the wake is in them
    # The conditions and shear come back as they were.
    wf.run()
    ff.run()
    assert close(wf.get_turbine_powers(), ff.get_turbine_powers(), 1.0) <= RTOL
    # Two conditions: FLORIS needs a direction, and its set() then refuses the TI array's
    # length (it sets one direction and speed only); so do we.
    for m in (ff, wf):
        m.set(wind_directions=[270.0, 262.0], wind_speeds=[8.0, 10.0],
              turbulence_intensities=[0.06, 0.08], yaw_angles=np.zeros((2, 3)))
        with pytest.raises(ValueError, match="wind direction"):
            m.sample_velocity_deficit_profiles()
        with pytest.raises(ValueError):
            m.sample_velocity_deficit_profiles(wind_direction=262.0, homogeneous_wind_speed=9.0)


@pytest.mark.parametrize("config", ["classic_config", "gch_config"])
@pytest.mark.parametrize("bounds", [None, ((-300.0, 2600.0), (-400.0, 400.0))])
def test_horizontal_plane_matches_floris(config, bounds, request):
    ff, wf = both(request.getfixturevalue(config))
    run_both(
        (ff, wf),
        wind_directions=[270.0, 250.0],
        wind_speeds=[8.0, 9.0],
        turbulence_intensities=[0.06, 0.06],
        yaw_angles=[[0.0, 0.0, 0.0], [25.0, 0.0, 0.0]],
    )
    kw = dict(x_resolution=40, y_resolution=25, findex_for_viz=1)
    if bounds:
        kw.update(x_bounds=bounds[0], y_bounds=bounds[1])
    theirs, ours = ff.calculate_horizontal_plane(90.0, **kw), wf.calculate_horizontal_plane(90.0, **kw)
    assert ours.resolution == tuple(theirs.resolution) and ours.normal_vector == theirs.normal_vector
    assert list(ours.df.columns) == list(theirs.df.columns)
    assert ours.df.shape == theirs.df.shape == (40 * 25, 6)
    for col in ("x1", "x2", "x3"):
        np.testing.assert_allclose(ours.df[col], theirs.df[col], rtol=1e-9, atol=1e-6)
    assert close(ours.df["u"], theirs.df["u"], 1e-3) <= RTOL
    # FLORIS's v, w on a plane; the classic model has none.
    for c in ("v", "w"):
        scale = max(np.abs(theirs.df[c]).max(), 1e-3)
        assert np.abs(ours.df[c] - theirs.df[c]).max() <= RTOL * scale
    if config == "gch_config":
        assert np.abs(ours.df["v"]).max() > 0.1  # the yawed rotor's vortices are there


def test_cc_flow_sampling_matches_floris():
    """FLORIS's cc.yaml (three turbines in a row, every GCH term on). FLORIS's cc flow solver
    places upstream source m of the cumulative term at the m-th sample point (docs/validation.md,
    "cc flow sampling"); with the first point at the front hub its numbers are the physical ones,
    which are ours."""
    ff, wf = both(load_yaml(EXAMPLES / "inputs" / "cc.yaml"))
    run_both(
        (ff, wf),
        wind_directions=[270.0, 267.0],
        wind_speeds=[8.0, 10.0],
        turbulence_intensities=[0.06, 0.08],
        yaw_angles=[[20.0, 10.0, 0.0], [-15.0, 0.0, 0.0]],
    )
    x = np.concatenate([[0.0], np.linspace(-200.0, 3000.0, 40)])
    y = np.concatenate([[0.0], np.linspace(-150.0, 150.0, 40)])
    z = np.full(41, 90.0)
    ours, theirs = wf.sample_flow_at_points(x, y, z), ff.sample_flow_at_points(x, y, z)
    assert ours.shape == theirs.shape == (2, 41)
    assert close(ours, theirs, 1e-3) <= RTOL
    assert ours.min() < 0.8 * ours.max()  # some points are in a wake
    # With two turbines the cumulative term is empty and FLORIS's plane has no row quirk.
    for fm in (ff, wf):
        fm.set(layout_x=[0.0, 630.0], layout_y=[0.0, 50.0], yaw_angles=[[20.0, 0.0], [0.0, 0.0]])
    kw = dict(x_resolution=30, y_resolution=15, findex_for_viz=0)
    theirs, ours = ff.calculate_horizontal_plane(90.0, **kw), wf.calculate_horizontal_plane(90.0, **kw)
    assert ours.df.shape == theirs.df.shape == (30 * 15, 6)
    assert close(ours.df["u"], theirs.df["u"], 1e-3) <= RTOL


# Two yawed conditions (the second turns the layout) for the plane and no-wake tests.
YAWED = dict(wind_directions=[270.0, 262.0], wind_speeds=[8.0, 9.0], turbulence_intensities=[0.06, 0.07],
             yaw_angles=[[20.0, 10.0, 0.0], [-15.0, 5.0, 0.0]])

PLANES = [
    ("calculate_y_plane", (0.0,), dict(x_resolution=30, z_resolution=12)),
    ("calculate_y_plane", (40.0,), dict(x_resolution=20, z_resolution=10, x_bounds=(100.0, 2000.0),
                                        z_bounds=(10.0, 200.0))),
    ("calculate_cross_plane", (900.0,), dict(y_resolution=25, z_resolution=12)),
    ("calculate_cross_plane", (1500.0,), dict(y_resolution=15, z_resolution=9, y_bounds=(-300.0, 300.0))),
]


def plane_errors(ff, wf, method, args, kw):
    """Worst differences of one plane: coordinates (absolute, m), u (relative), v and w
    (relative to the largest |v|, |w| of FLORIS's plane)."""
    theirs, ours = getattr(ff, method)(*args, **kw), getattr(wf, method)(*args, **kw)
    assert ours.resolution == tuple(theirs.resolution) and ours.normal_vector == theirs.normal_vector
    assert list(ours.df.columns) == list(theirs.df.columns)
    assert ours.df.shape == theirs.df.shape
    coords = max(np.abs(ours.df[c] - theirs.df[c]).max() for c in ("x1", "x2", "x3"))
    vw = [np.abs(ours.df[c] - theirs.df[c]).max() / max(np.abs(theirs.df[c]).max(), 1e-3)
          for c in ("v", "w")]
    return coords, close(ours.df["u"], theirs.df["u"], 1e-3), max(vw), np.abs(theirs.df["v"]).max()


@pytest.mark.parametrize("config", ["classic_config", "gch_config"])
@pytest.mark.parametrize("method,args,kw", PLANES)
def test_vertical_planes_match_floris(config, method, args, kw, request):
    """`calculate_y_plane` and `calculate_cross_plane` (FLORIS's wind-frame coordinates,
    default and given bounds), both conditions, u, v and w."""
    ff, wf = both(request.getfixturevalue(config))
    run_both((ff, wf), **YAWED)
    for k in (0, 1):
        coords, u, vw, v_max = plane_errors(ff, wf, method, args, dict(kw, findex_for_viz=k))
        assert coords <= 1e-9 and u <= RTOL and vw <= RTOL, (k, coords, u, vw)
        assert (v_max > 0.1) == (config == "gch_config")


def test_cc_plane_transverse_velocities_match_floris():
    """cc.yaml: FLORIS's cc flow solver sheds each rotor's vortices at its state after the solve
    (scale 2); v and w on every kind of plane match. (Its u differs on planes by FLORIS's row
    quirk, docs/validation.md.)"""
    ff, wf = both(load_yaml(EXAMPLES / "inputs" / "cc.yaml"))
    run_both((ff, wf), **YAWED)
    planes = PLANES + [("calculate_horizontal_plane", (90.0,), dict(x_resolution=30, y_resolution=12))]
    for method, args, kw in planes:
        for k in (0, 1):
            _, _, vw, v_max = plane_errors(ff, wf, method, args, dict(kw, findex_for_viz=k))
            assert vw <= RTOL and v_max > 0.1, (method, args, k, vw)


@pytest.mark.parametrize("name", ["gch.yaml", "cc.yaml", "emgauss.yaml", "turbopark.yaml"])
def test_run_no_wake_matches_floris(name):
    """`run_no_wake`: every turbine in its own free stream, yawed; the wakes' effect is gone."""
    ff, wf = both(load_yaml(EXAMPLES / "inputs" / name))
    run_both((ff, wf), **YAWED)
    waked = wf.get_turbine_powers()
    for fm in (ff, wf):
        fm.run_no_wake()
    assert close(wf.get_turbine_powers(), ff.get_turbine_powers()) <= RTOL
    assert close(wf.get_turbine_TIs(), ff.get_turbine_TIs()) <= RTOL
    assert close(wf.turbine_average_velocities, ff.turbine_average_velocities) <= RTOL
    assert (wf.get_turbine_powers()[0, 1:] > 1.2 * waked[0, 1:]).all()  # the row's wakes are gone


def test_a_script_written_for_floris_runs_unchanged(classic_config):
    """The same lines with either import give the same numbers."""

    def script(FlorisModel):
        fmodel = FlorisModel(classic_config)
        fmodel.set(wind_directions=np.array([270.0, 280.0]), wind_speeds=np.array([8.0, 8.0]),
                   turbulence_intensities=np.array([0.06, 0.06]))
        fmodel.run()
        base = fmodel.get_farm_power()
        fmodel.set(yaw_angles=np.array([[25.0, 0.0, 0.0]] * 2))
        fmodel.run()
        return fmodel.get_farm_power() / base, fmodel.get_turbine_powers()

    (gain_f, p_f), (gain_w, p_w) = script(floris.FlorisModel), script(wakesteer.FlorisModel)
    assert close(gain_w, gain_f, 1e-6) <= RTOL and close(p_w, p_f) <= RTOL


def test_the_classic_fixture_really_is_classic(classic_config):
    assert all(classic_config["wake"][k] is False for k in GCH_TERMS)
    assert load_yaml(EXAMPLES / "inputs" / "gch.yaml")["wake"]["enable_secondary_steering"] is True
