"""FLORIS 4.7's own tools given a wakesteer model, side by side with the same tool given FLORIS's
model, on FLORIS's example inputs: the yaw and layout optimisers (compared on farm power, not
on yaw angles), the visualisation modules, UncertainFlorisModel / ApproxFlorisModel /
ParFlorisModel, WindRoseWRG. Each shows that wakesteer did the solves: wakesteer's solve count
rises and FLORIS's Core is never asked to solve for the wakesteer model."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

import floris  # noqa: E402
import floris.flow_visualization as flowviz  # noqa: E402
import floris.layout_visualization as layoutviz  # noqa: E402
import wakesteer  # noqa: E402
from conftest import EXAMPLES  # noqa: E402
from floris.optimization.layout_optimization.layout_optimization_random_search import (  # noqa: E402
    LayoutOptimizationRandomSearch,
)
from floris.optimization.layout_optimization.layout_optimization_scipy import LayoutOptimizationScipy  # noqa: E402
from floris.optimization.yaw_optimization.yaw_optimizer_geometric import YawOptimizationGeometric  # noqa: E402
from floris.optimization.yaw_optimization.yaw_optimizer_scipy import YawOptimizationScipy  # noqa: E402
from floris.optimization.yaw_optimization.yaw_optimizer_sr import YawOptimizationSR  # noqa: E402
from floris_counts import floris_solves  # noqa: E402

GCH = EXAMPLES / "inputs" / "gch.yaml"
D = 126.0


def pair(path=GCH, **settings):
    ff, wf = floris.FlorisModel(path), wakesteer.FlorisModel(path)
    for m in (ff, wf):
        m.set(**settings)
    return ff, wf


class Solves:
    """wakesteer's and FLORIS's solves within a block."""

    def __enter__(self):
        self._floris = floris_solves()
        self.floris = self._floris.__enter__()
        self._start = wakesteer.solve_count()
        return self

    def __exit__(self, *exc):
        self.wakesteer = wakesteer.solve_count() - self._start
        self.floris = self.floris()
        self._floris.__exit__(*exc)


def run_tool(tool, fmodel):
    """``tool(fmodel)`` with its solves counted."""
    with Solves() as s:
        out = tool(fmodel)
    return out, s


def assert_wakesteer_solved(s):
    assert s.wakesteer > 0 and s.floris == 0, (s.wakesteer, s.floris)


# ---- yaw optimisers (FLORIS's examples_control_optimization settings) ----

THREE_IN_A_ROW = dict(layout_x=[0.0, 5 * D, 10 * D], layout_y=[0.0, 0.0, 0.0])


def test_floris_serial_refine_on_wakesteer_gives_floris_farm_power():
    wd = np.array([255.0, 266.0, 270.0, 275.0])
    ff, wf = pair(**THREE_IN_A_ROW, wind_directions=wd, wind_speeds=np.full(4, 8.0),
                  turbulence_intensities=np.full(4, 0.06))
    ours, s = run_tool(lambda m: YawOptimizationSR(m, minimum_yaw_angle=0.0, maximum_yaw_angle=25.0).optimize(), wf)
    theirs, _ = run_tool(lambda m: YawOptimizationSR(m, minimum_yaw_angle=0.0, maximum_yaw_angle=25.0).optimize(), ff)
    assert_wakesteer_solved(s)
    np.testing.assert_allclose(ours.farm_power_opt, theirs.farm_power_opt, rtol=1e-6)
    np.testing.assert_allclose(ours.farm_power_baseline, theirs.farm_power_baseline, rtol=1e-6)
    assert (ours.farm_power_opt > 1.01 * ours.farm_power_baseline).any()  # steering gains here


def test_floris_scipy_and_geometric_yaw_optimisers_on_wakesteer():
    settings = dict(layout_x=[0.0, 5 * D], layout_y=[0.0, 0.0], wind_directions=[270.0, 273.0],
                    wind_speeds=[8.0, 8.0], turbulence_intensities=[0.06, 0.06])
    ff, wf = pair(**settings)
    scipy_opt = lambda m: YawOptimizationScipy(m, minimum_yaw_angle=-25.0, maximum_yaw_angle=25.0).optimize()  # noqa: E731
    ours, s = run_tool(scipy_opt, wf)
    theirs, _ = run_tool(scipy_opt, ff)
    assert_wakesteer_solved(s)
    np.testing.assert_allclose(ours.farm_power_opt, theirs.farm_power_opt, rtol=1e-6)
    # The geometric rule solves nothing itself (its yaw comes from the layout and the rotor
    # diameter the model reports): the farm power at its yaw angles.
    def geometric(m):
        yaw = np.vstack(YawOptimizationGeometric(m, minimum_yaw_angle=-25.0, maximum_yaw_angle=25.0)
                        .optimize().yaw_angles_opt)
        m.set(yaw_angles=yaw)
        m.run()
        return m.get_farm_power(), yaw

    (ours, yaw), s = run_tool(geometric, wf)
    (theirs, _), _ = run_tool(geometric, ff)
    assert_wakesteer_solved(s)
    assert np.abs(yaw).max() > 1.0
    np.testing.assert_allclose(ours, theirs, rtol=1e-6)


def test_floris_serial_refine_on_a_heterogeneous_wakesteer_model():
    """FLORIS's optimiser writes expanded speed multipliers into core.flow_field's live map."""
    het = dict(x=[-500.0, 2000.0, -500.0, 2000.0], y=[-500.0, -500.0, 500.0, 500.0],
               speed_multipliers=[[1.0, 1.1, 1.0, 1.1]] * 2)
    ff, wf = pair(**THREE_IN_A_ROW, wind_directions=[270.0, 272.0], wind_speeds=[8.0, 8.0],
                  turbulence_intensities=[0.06, 0.06], heterogeneous_inflow_config=het)
    ours, s = run_tool(lambda m: YawOptimizationSR(m, Ny_passes=[3, 2]).optimize(), wf)
    theirs, _ = run_tool(lambda m: YawOptimizationSR(m, Ny_passes=[3, 2]).optimize(), ff)
    assert_wakesteer_solved(s)
    np.testing.assert_allclose(ours.farm_power_opt, theirs.farm_power_opt, rtol=1e-6)


# ---- layout optimisers ----

BOUNDARY = [(0.0, 0.0), (0.0, 1000.0), (1000.0, 1000.0), (1000.0, 0.0)]


def small_rose():
    return floris.WindRose(wind_directions=np.array([270.0, 300.0]), wind_speeds=np.array([8.0]),
                           ti_table=0.06, freq_table=np.array([[0.6], [0.4]]))


def test_floris_layout_scipy_on_wakesteer_gives_floris_aep():
    settings = dict(layout_x=[0.0, 500.0], layout_y=[0.0, 0.0], wind_data=small_rose())
    ff, wf = pair(**settings)

    def optimise(m):
        opt = LayoutOptimizationScipy(m, BOUNDARY, min_dist=2 * D, optOptions={"maxiter": 2, "disp": False})
        x, y = opt.optimize()
        m.set(layout_x=x, layout_y=y)
        m.run()
        return m.get_farm_AEP()

    ours, s = run_tool(optimise, wf)
    theirs, _ = run_tool(optimise, ff)
    assert_wakesteer_solved(s)
    assert ours == pytest.approx(theirs, rel=1e-6)


def test_floris_random_search_rebuilds_wakesteer_from_as_dict():
    """Its workers call floris.FlorisModel(fmodel.core.as_dict()): that builds wakesteer's."""
    _, wf = pair(layout_x=[100.0, 600.0], layout_y=[100.0, 100.0], wind_data=small_rose())
    opt = LayoutOptimizationRandomSearch(wf, BOUNDARY, min_dist_D=2.0, seconds_per_iteration=0.2,
                                         total_optimization_seconds=0.4, use_dist_based_init=False,
                                         random_seed=0, interface=None, n_individuals=1, relegation_number=0)
    with Solves() as s:
        objective, x, y = opt._test_optimize()
    assert_wakesteer_solved(s)
    assert objective >= opt.objective_initial * (1 - 1e-12) and len(x) == len(y) == 2


# ---- visualisation ----

def test_floris_visualisation_draws_wakesteer_planes_and_layouts():
    settings = dict(layout_x=[0.0, 5 * D, 10 * D, 5 * D], layout_y=[0.0, 0.0, 0.0, 4 * D], wind_directions=[270.0],
                    wind_speeds=[8.0], turbulence_intensities=[0.06], yaw_angles=[[20.0, 10.0, 0.0, 0.0]])
    ff, wf = pair(**settings)
    drawn = []
    for m in (ff, wf):
        m.run()
        fig, axes = plt.subplots(1, 3)
        plane = m.calculate_horizontal_plane(height=90.0, x_resolution=40, y_resolution=20)
        flowviz.visualize_cut_plane(plane, ax=axes[0])
        layoutviz.plot_turbine_rotors(m, ax=axes[0])
        layoutviz.plot_turbine_points(m, ax=axes[1])
        layoutviz.plot_turbine_labels(m, ax=axes[1])
        layoutviz.plot_waking_directions(m, ax=axes[2])
        layoutviz.plot_farm_terrain(m, ax=axes[2])
        contours = axes[0].collections[0]
        drawn.append((np.asarray(contours.levels), np.vstack([p.vertices for p in contours.get_paths()]),
                       [line.get_xydata() for ax in axes for line in ax.lines]))
        plt.close(fig)
    (levels, vertices, lines), (their_levels, their_vertices, their_lines) = drawn[1], drawn[0]
    np.testing.assert_allclose(levels, their_levels, rtol=1e-6)
    np.testing.assert_allclose(vertices, their_vertices, rtol=1e-6, atol=1e-3)
    assert len(lines) == len(their_lines) > 0
    for ours, theirs in zip(lines, their_lines):
        np.testing.assert_allclose(ours, theirs, rtol=1e-9)


# ---- the uncertain and parallel models ----

def uncertain_settings():
    return dict(layout_x=[0.0, 300.0], layout_y=[0.0, 0.0], wind_directions=np.array([267.0, 270.0, 271.3]),
                wind_speeds=np.array([8.0, 8.0, 8.7]), turbulence_intensities=np.array([0.06, 0.06, 0.061]),
                yaw_angles=np.array([[0.0, 0.0], [15.0, 0.0], [0.0, 7.3]]))


@pytest.mark.parametrize("kwargs", [dict(), dict(fix_yaw_to_nominal_direction=True, wd_std=4.0),
                                    dict(wd_sample_points=[-6.0, 0.0, 6.0], wd_resolution=0.5)])
def test_uncertain_model_gives_floris_expected_powers(kwargs):
    ours_u = wakesteer.UncertainFlorisModel(GCH, **kwargs)
    theirs_u = floris.UncertainFlorisModel(GCH, **kwargs)
    for m in (ours_u, theirs_u):
        m.set(**uncertain_settings())
        m.run()
    np.testing.assert_allclose(ours_u.get_turbine_powers(), theirs_u.get_turbine_powers(), rtol=1e-6)
    np.testing.assert_allclose(ours_u.turbine_average_velocities, theirs_u.turbine_average_velocities, rtol=1e-6)
    assert ours_u.n_unique == theirs_u.n_unique
    np.testing.assert_array_equal(ours_u.weights, theirs_u.weights)
    # The uncertainty changes the answer (the test could fail).
    nominal = wakesteer.FlorisModel(GCH)
    nominal.set(**uncertain_settings())
    nominal.run()
    assert np.abs(ours_u.get_turbine_powers() - nominal.get_turbine_powers()).max() > 1e3


def test_floris_uncertain_model_accepts_a_wakesteer_model_and_solves_with_it():
    ff, wf = pair(**uncertain_settings())
    with Solves() as s:
        wrapped = floris.UncertainFlorisModel(wf)
        wrapped.run()
        ours = wrapped.get_farm_power()
    assert_wakesteer_solved(s)
    theirs_u = floris.UncertainFlorisModel(ff)
    theirs_u.run()
    np.testing.assert_allclose(ours, theirs_u.get_farm_power(), rtol=1e-6)


def test_approx_and_par_models_give_floris_numbers():
    ours_a, theirs_a = wakesteer.ApproxFlorisModel(GCH, wd_resolution=2.0), floris.ApproxFlorisModel(GCH, wd_resolution=2.0)
    for m in (ours_a, theirs_a):
        m.set(**uncertain_settings())
        m.run()
    np.testing.assert_allclose(ours_a.get_turbine_powers(), theirs_a.get_turbine_powers(), rtol=1e-6)
    ff, wf = pair(**uncertain_settings())
    ours_p = wakesteer.ParFlorisModel(wf, interface="multiprocessing", max_workers=2)
    theirs_p = floris.ParFlorisModel(ff, interface=None)
    assert ours_p.secondary_init_kwargs["max_workers"] == 2
    # As FLORIS's, it runs itself when powers are asked for first.
    np.testing.assert_allclose(ours_p.get_turbine_powers(), theirs_p.get_turbine_powers(), rtol=1e-6)
    with pytest.raises(ValueError, match="Invalid parallelization interface"):
        wakesteer.ParFlorisModel(GCH, interface="threads")


# ---- a wind resource grid ----

def write_wrg(path, n_sectors=4):
    """A 2 x 2 WRG file in the fixed columns FLORIS reads (WAsP's format)."""
    lines = ["2 2 0.0 0.0 1000.0\n"]
    for x in (0.0, 1000.0):
        for y in (0.0, 1000.0):
            sectors = "".join(f"{250 if s == 3 else 250 - int(x / 20):4d}{80 + int(y / 50):4d}{200:5d}"
                              for s in range(n_sectors))
            lines.append(f"{'':10s}{x:10.0f}{y:10.0f}{0:8d}{90:5d}{'':27s}{n_sectors:2d}{sectors}\n")
    path.write_text("".join(lines))


def test_wind_rose_wrg_gives_floris_aep(tmp_path):
    wrg = tmp_path / "farm.wrg"
    write_wrg(wrg)
    settings = dict(layout_x=[100.0, 700.0], layout_y=[200.0, 800.0])
    ff, wf = pair(**settings)
    for m in (ff, wf):
        m.set(wind_data=floris.WindRoseWRG(str(wrg), wind_speeds=np.array([6.0, 9.0, 12.0])))
        m.run()
    assert wf.get_farm_power().shape == ff.get_farm_power().shape
    assert wf.get_farm_AEP() == pytest.approx(ff.get_farm_AEP(), rel=1e-6)
    for m in (ff, wf):  # the roses follow the turbines
        m.set(layout_x=[900.0, 100.0])
        m.run()
    assert wf.get_farm_AEP() == pytest.approx(ff.get_farm_AEP(), rel=1e-6)
