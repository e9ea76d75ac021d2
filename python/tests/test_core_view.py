"""`FlorisModel.core`: FLORIS 4.7's names, shapes, dtypes and values, computed by wakesteer,
side by side with FLORIS's own Core; `as_dict()` rebuilding wakesteer; `FlorisModel("defaults")`;
FLORIS's copy/get_param/set_param/merge semantics."""

from __future__ import annotations

import copy
import inspect

import numpy as np
import pytest

import floris
import wakesteer
from conftest import EXAMPLES
from floris_counts import floris_solves

GCH = EXAMPLES / "inputs" / "gch.yaml"
LAYOUT = dict(layout_x=[0.0, 500.0, 1000.0, 250.0], layout_y=[0.0, 10.0, 0.0, 400.0])
CONDITIONS = dict(wind_directions=[270.0, 280.0, 3.0], wind_speeds=[8.0, 9.0, 11.0],
                  turbulence_intensities=[0.06, 0.08, 0.06])
YAW = np.array([[10.0, 0.0, 0.0, -5.0], [0.0, 5.0, 0.0, 0.0], [0.0, 0.0, 0.0, 20.0]])

FARM = ["n_turbines", "layout_x", "layout_y", "coordinates", "rotor_diameters", "rotor_diameters_sorted",
        "hub_heights", "hub_heights_sorted", "TSRs", "ref_tilts", "tilt_angles", "turbine_type",
        "turbine_type_map", "yaw_angles", "yaw_angles_sorted", "power_setpoints", "power_setpoints_sorted",
        "awc_modes", "awc_amplitudes", "awc_frequencies", "correct_cp_ct_for_tilt"]
FLOW = ["n_findex", "wind_directions", "wind_speeds", "turbulence_intensities", "air_density",
        "reference_wind_height", "wind_shear", "wind_veer", "heterogeneous_inflow_config",
        "multidim_conditions", "turbulence_intensity_field"]
GRID = ["n_findex", "n_turbines", "grid_resolution", "sorted_indices", "sorted_coord_indices", "unsorted_indices",
        "x_sorted", "y_sorted", "z_sorted", "x_center_of_rotation", "y_center_of_rotation", "average_method",
        "cubature_weights"]


def same(ours, theirs, what):
    """Same type, shape, dtype and values (floats to 1e-9 relative)."""
    if isinstance(theirs, np.ndarray):
        assert isinstance(ours, np.ndarray), what
        assert ours.shape == theirs.shape, (what, ours.shape, theirs.shape)
        assert ours.dtype.kind == theirs.dtype.kind, (what, ours.dtype, theirs.dtype)
        if theirs.dtype.kind == "f":
            np.testing.assert_allclose(ours, theirs, rtol=1e-9, atol=1e-9, err_msg=what)
        else:
            np.testing.assert_array_equal(ours, theirs, err_msg=what)
    elif isinstance(theirs, float):
        assert ours == pytest.approx(theirs, rel=1e-12), what
    else:
        assert type(ours) is type(theirs) or (theirs is None and ours is None), (what, type(ours), type(theirs))
        assert ours == theirs, what


def pair(path=GCH, **settings):
    ff, wf = floris.FlorisModel(path), wakesteer.FlorisModel(path)
    for m in (ff, wf):
        m.set(**settings)
    return ff, wf


def compare_views(ff, wf, grid=GRID):
    for name in FARM:
        same(getattr(wf.core.farm, name), getattr(ff.core.farm, name), f"farm.{name}")
    for name in FLOW:
        same(getattr(wf.core.flow_field, name), getattr(ff.core.flow_field, name), f"flow_field.{name}")
    for name in grid:
        same(getattr(wf.core.grid, name), getattr(ff.core.grid, name), f"grid.{name}")
    assert wf.core.state is ff.core.state
    assert wf.core.solver == ff.core.solver
    assert wf.core.wake.model_strings == ff.core.wake.model_strings
    assert wf.core.wake.enable_secondary_steering == ff.core.wake.enable_secondary_steering


def test_the_core_view_has_floris_names_shapes_and_values_before_and_after_run():
    ff, wf = pair(**LAYOUT, **CONDITIONS, yaw_angles=YAW)
    compare_views(ff, wf)  # before run: per-turbine arrays are 1-D, the state uninitialised
    with floris_solves() as count:
        for m in (ff, wf):
            m.run()
    assert count() == 1  # FLORIS's own model; wakesteer's solved without FLORIS
    compare_views(ff, wf)  # after run: n_findex x n_turbines, FLORIS's State.USED
    assert ff.core.state is floris.core.State.USED
    for f, w in zip(ff.core.farm.turbine_definitions, wf.core.farm.turbine_definitions):
        assert w["rotor_diameter"] == f["rotor_diameter"] and w["hub_height"] == f["hub_height"]
        assert w["operation_model"] == f["operation_model"]
    t = wf.core.farm.turbine_map[0]
    np.testing.assert_allclose(t.power_thrust_table["power"], ff.core.farm.turbine_map[0].power_thrust_table["power"])
    assert t.rotor_diameter == ff.core.farm.turbine_map[0].rotor_diameter


def test_the_cubature_grid_has_floris_points_and_weights():
    ff, wf = pair(EXAMPLES / "inputs" / "turbopark_cubature.yaml", **LAYOUT, **CONDITIONS)
    assert wf.core.grid.average_method == "simple-cubature"
    compare_views(ff, wf, grid=[g for g in GRID if g != "sorted_indices" and g != "unsorted_indices"])


def test_floating_tilt_is_floris_tilt():
    inputs = EXAMPLES / "inputs_floating"
    for name in ("gch_fixed.yaml", "gch_floating.yaml", "gch_floating_defined_floating.yaml"):
        ff, wf = pair(inputs / name, **CONDITIONS)
        for m in (ff, wf):
            m.run()
        v = np.array([[3.0], [7.5], [20.0]]) * np.ones((1, wf.n_turbines))
        np.testing.assert_allclose(wf.core.farm.calculate_tilt_for_eff_velocities(v),
                                   ff.core.farm.calculate_tilt_for_eff_velocities(v), rtol=1e-12, err_msg=name)


def test_the_heterogeneous_map_is_the_live_dict_floris_tools_edit():
    het = dict(x=[-1000.0, 3000.0, -1000.0, 3000.0], y=[-1000.0, -1000.0, 3000.0, 3000.0],
               speed_multipliers=[[1.0, 1.2, 1.0, 1.2]] * 3)
    ff, wf = pair(**LAYOUT, **CONDITIONS, heterogeneous_inflow_config=het)
    # FLORIS's yaw optimisers write expanded multipliers into the dict, then call set().
    for m in (ff, wf):
        m.core.flow_field.heterogeneous_inflow_config["speed_multipliers"] = [[1.0, 1.3, 1.0, 1.3]] * 2
        m.set(wind_directions=[270.0, 275.0], wind_speeds=[8.0, 8.0], turbulence_intensities=[0.06, 0.06])
        m.run()
    np.testing.assert_allclose(wf.get_turbine_powers(), ff.get_turbine_powers(), rtol=1e-6)


def test_the_view_is_read_only_and_names_what_it_lacks():
    wf = wakesteer.FlorisModel(GCH)
    with pytest.raises(wakesteer.UnsupportedError, match=r"core\.farm\.hub_heights"):
        wf.core.farm.hub_heights = np.array([1.0, 2.0, 3.0])
    with pytest.raises(ValueError, match="read-only"):
        wf.core.farm.yaw_angles[0, 0] = 5.0
    with pytest.raises(wakesteer.UnsupportedError, match=r"core\.solve_for_viz"):
        wf.core.solve_for_viz()
    with pytest.raises(wakesteer.UnsupportedError, match=r"core\.flow_field\.v"):
        wf.core.flow_field.v
    assert not wf.core.farm.yaw_angles.any()
    wf.run()
    with pytest.raises(wakesteer.UnsupportedError, match=r"core\.flow_field\.u.*rotor point"):
        wf.core.flow_field.u  # FLORIS's rotor-point speeds: floris-core's results hold averages


def test_the_internal_turbine_library_holds_the_turbines_set_takes():
    wf = wakesteer.FlorisModel(GCH)
    names = sorted(p.stem for p in wf.core.farm.internal_turbine_library.iterdir() if p.suffix == ".yaml")
    assert {"nrel_5MW", "iea_10MW", "iea_15MW", "iea_22MW"} <= set(names)
    for name in names:
        if "multi_dim" not in name:
            wf.set(turbine_type=[name])
            assert wf.core.farm.turbine_definitions[0]["turbine_type"] == name


def test_as_dict_rebuilds_wakesteer_in_floris_own_constructors():
    wf = wakesteer.FlorisModel(GCH)
    wf.set(**LAYOUT, **CONDITIONS)
    d = wf.core.as_dict()
    assert d["wakesteer"] == {"class": "FlorisModel", "dir": str(GCH.parent.resolve())}
    ff = floris.FlorisModel(wf.core.as_dict())
    d.pop("wakesteer")
    reference = floris.FlorisModel(d)  # without the key: FLORIS itself
    assert type(ff) is wakesteer.FlorisModel and type(reference) is floris.FlorisModel
    before = wakesteer.solve_count()
    with floris_solves() as count:
        ff.run()
    assert count() == 0 and wakesteer.solve_count() == before + 3
    reference.run()
    np.testing.assert_allclose(ff.get_turbine_powers(), reference.get_turbine_powers(), rtol=1e-6)
    # What a worker without wakesteer imported (multiprocessing's spawn) does with the dict:
    # FLORIS's Core refuses the key, naming it; it never solves it with FLORIS.
    with pytest.raises(AttributeError, match="wakesteer"):
        floris.core.Core.from_dict(wf.core.as_dict())
    # floris.ParFlorisModel given a wakesteer model is wakesteer's.
    par = floris.ParFlorisModel(wf, interface=None)
    assert isinstance(par, wakesteer.ParFlorisModel) and isinstance(par, floris.ParFlorisModel)


def test_defaults_are_floris_defaults():
    ff, wf = floris.FlorisModel("defaults"), wakesteer.FlorisModel("defaults")
    assert wf.n_findex == ff.n_findex == 0
    theirs = floris.FlorisModel.get_defaults()
    ours = wakesteer.FlorisModel.get_defaults()
    for section in ("solver", "farm", "flow_field", "logging"):
        assert ours[section] == theirs[section], section
    assert ours["wake"]["model_strings"] == theirs["wake"]["model_strings"]
    for block in ("wake_velocity_parameters", "wake_deflection_parameters", "wake_turbulence_parameters"):
        for model, params in ours["wake"][block].items():
            assert params == pytest.approx(theirs["wake"][block][model]), (block, model)
    for m in (ff, wf):
        m.set(layout_x=[0.0, 630.0], layout_y=[0.0, 0.0], **CONDITIONS, yaw_angles=YAW[:, :2])
        m.run()
    np.testing.assert_allclose(wf.get_turbine_powers(), ff.get_turbine_powers(), rtol=1e-6)


def test_copy_param_and_merge_follow_floris():
    ff, wf = pair(**LAYOUT, **CONDITIONS, yaw_angles=YAW)
    for m in (ff, wf):
        m.run()
    # FLORIS's copy() rebuilds from as_dict(): conditions kept, set-points back to default.
    for a, b in ((ff.copy(), wf.copy()),):
        assert not b.core.farm.yaw_angles.any() and not a.core.farm.yaw_angles.any()
        a.run()
        b.run()
        np.testing.assert_allclose(b.get_turbine_powers(), a.get_turbine_powers(), rtol=1e-6)
    deep = copy.deepcopy(wf)  # keeps everything
    np.testing.assert_array_equal(deep.get_turbine_powers(), wf.get_turbine_powers())
    key = ["wake", "wake_velocity_parameters", "gauss", "ka"]
    assert wf.get_param(key) == ff.get_param(key)
    for m in (ff, wf):
        m.set_param(key, 0.3)
        m.set(**CONDITIONS)
        m.run()
    np.testing.assert_allclose(wf.get_turbine_powers(), ff.get_turbine_powers(), rtol=1e-6)
    second = dict(layout_x=[3000.0, 3500.0], layout_y=[0.0, 0.0])
    other_f, other_w = pair(**second)
    merged_f = floris.FlorisModel.merge_floris_models([ff, other_f])
    merged_w = wakesteer.FlorisModel.merge_floris_models([wf, other_w])
    assert isinstance(merged_w, wakesteer.FlorisModel)
    np.testing.assert_array_equal(merged_w.layout_x, merged_f.layout_x)


def test_every_floris_method_is_wakesteer_own():
    """With FLORIS as the base class, a FLORIS method left inherited would compute with (or
    read) FLORIS's Core: each one FLORIS 4.7 has is defined by wakesteer's class."""
    ours = {name for klass in wakesteer.FlorisModel.__mro__
            if not issubclass(floris.FlorisModel, klass) for name in vars(klass)}
    inherited_on_purpose = {"logger"}  # FLORIS's logging, no state
    missing = [name for name, _ in inspect.getmembers(floris.FlorisModel)
               if not name.startswith("__") and name not in ours and name not in inherited_on_purpose]
    assert missing == []


def test_rebuilds_read_turbine_files_from_the_model_folder(tmp_path, monkeypatch):
    """copy(), set_param() and floris.FlorisModel(as_dict()) rebuild from the dict: its
    `wakesteer` key names the folder a relative turbine_library_path is read from."""
    (tmp_path / "lib").mkdir()
    turbine = wakesteer._wakesteer.builtin_turbine_yaml("nrel_5MW").replace("nrel_5MW", "my_5mw")
    (tmp_path / "lib" / "my_5mw.yaml").write_text(turbine)
    text = GCH.read_text().replace("nrel_5MW", "my_5mw").replace("turbine_type:", "turbine_library_path: lib\n  turbine_type:")
    (tmp_path / "farm.yaml").write_text(text)
    wf = wakesteer.FlorisModel(tmp_path / "farm.yaml")
    wf.run()
    monkeypatch.chdir(tmp_path.parent)
    for other in (wf.copy(), floris.FlorisModel(wf.core.as_dict())):
        other.run()
        np.testing.assert_array_equal(other.get_turbine_powers(), wf.get_turbine_powers())
    wf.set_param(["wake", "wake_velocity_parameters", "gauss", "ka"], 0.3)
    wf.run()
