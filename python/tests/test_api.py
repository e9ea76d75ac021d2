"""Shapes, dtypes, errors, pickling and threads of the Python API."""

from __future__ import annotations

import copy
import os
import pickle

import numpy as np
import pytest

import wakesteer
from wakesteer import _wakesteer
from conftest import EXAMPLES


def model(config, n=4):
    m = wakesteer.FlorisModel(config)
    m.set(
        wind_directions=np.linspace(260.0, 280.0, n),
        wind_speeds=np.full(n, 8.0),
        turbulence_intensities=np.full(n, 0.06),
    )
    return m


def test_outputs_have_floris_shapes_and_float64(classic_config):
    m = model(classic_config)
    m.run()
    for a in (m.get_turbine_powers(), m.turbine_average_velocities, m.get_turbine_TIs(),
              m.get_turbine_thrust_coefficients(), m.get_turbine_ais()):
        assert a.shape == (4, 3) and a.dtype == np.float64
    assert m.get_farm_power().shape == (4,)
    assert np.ndim(m.get_farm_AEP()) == 0
    assert m.n_findex == 4 and m.n_turbines == 3
    assert m.wind_directions.dtype == np.float64
    assert m.yaw_angles.shape == (4, 3)
    assert m.wake_model.startswith("gauss")


def test_results_before_run_are_an_error(classic_config):
    m = model(classic_config)
    with pytest.raises(RuntimeError, match="run"):
        m.get_turbine_powers()
    m.run()
    m.set(wind_speeds=np.full(4, 9.0))
    with pytest.raises(wakesteer.NotRunError):
        m.get_farm_power()


def test_bad_input_is_a_typed_error_naming_field_and_value(classic_config):
    m = model(classic_config)
    with pytest.raises(wakesteer.InputError, match=r"wind_speed.*-3.*findex 2") as e:
        m.set(wind_speeds=[8.0, 8.0, -3.0, 8.0])
    assert isinstance(e.value, ValueError) and isinstance(e.value, wakesteer.WakesteerError)
    with pytest.raises(ValueError, match="same length"):
        m.set(wind_speeds=[8.0, 8.0])
    with pytest.raises(ValueError, match="n_turbines"):
        m.set(yaw_angles=np.zeros((4, 2)))
    m.set(yaw_angles=np.full((4, 3), 95.0))
    with pytest.raises(wakesteer.InputError, match=r"yaw_deg\[0\].*95"):
        m.run()
    bad = copy.deepcopy(classic_config)
    bad["flow_field"]["wind_sheer"] = 0.1
    with pytest.raises(wakesteer.InputError, match="wind_sheer"):
        wakesteer.FlorisModel(bad)
    bad = copy.deepcopy(classic_config)
    bad["farm"]["layout_x"] = [0.0, 10.0, 1260.0]
    with pytest.raises(wakesteer.InputError, match="closer than a rotor diameter"):
        wakesteer.FlorisModel(bad)
    with pytest.raises(FileNotFoundError):
        wakesteer.FlorisModel("no/such/file.yaml")
    with pytest.raises(TypeError):
        wakesteer.FlorisModel(42)


def test_unsupported_floris_features_raise_not_implemented_naming_them(classic_config):
    # `curl`: FLORIS v2's velocity model, not in v4 (cc.yaml, the example used here before, runs now).
    bad = copy.deepcopy(classic_config)
    bad["wake"]["model_strings"]["velocity_model"] = "curl"
    with pytest.raises(NotImplementedError, match="velocity_model` = curl"):
        wakesteer.FlorisModel(bad)
    m = model(classic_config)
    for kwargs, name in [
        # FLORIS's list per key (one value per findex); floris-core takes one value per key.
        (dict(multidim_conditions={"Tp": [2.5, 3.0, 3.5, 4.0]}), "multidim_conditions.Tp"),
    ]:
        with pytest.raises(wakesteer.UnsupportedError, match=name):
            m.set(**kwargs)
    for name in ("get_plane_of_points", "get_turbine_grid_TIs", "get_turbine_sector_average_TI"):
        with pytest.raises(NotImplementedError, match=name):
            getattr(m, name)()
    with pytest.raises(NotImplementedError, match=r"core\.steady_state_atmospheric_condition"):
        m.core.steady_state_atmospheric_condition()
    with pytest.raises(AttributeError):
        m.no_such_method
    with pytest.raises(wakesteer.UnsupportedError, match="wind_veer"):
        m.set(wind_veer=5.0)


def test_a_rust_panic_is_an_internal_error_not_a_base_exception():
    with pytest.raises(wakesteer.InternalError, match="boom") as e:
        _wakesteer._panic_for_test("boom")
    assert isinstance(e.value, Exception)


def test_models_pickle_and_deepcopy_with_their_state(classic_config):
    m = model(classic_config)
    m.set(yaw_angles=np.tile([20.0, 5.0, 0.0], (4, 1)), layout_y=[0.0, 30.0, 60.0])
    m.run()
    for other in (pickle.loads(pickle.dumps(m)), copy.deepcopy(m)):
        np.testing.assert_array_equal(other.get_turbine_powers(), m.get_turbine_powers())
        other.run()
        np.testing.assert_array_equal(other.get_turbine_powers(), m.get_turbine_powers())
        np.testing.assert_array_equal(other.layout_y, [0.0, 30.0, 60.0])


def test_the_thread_pool_size_does_not_change_results(classic_config):
    m = model(classic_config, n=16)
    m.run()
    before = m.get_turbine_powers()
    wakesteer.set_num_threads(1)
    try:
        assert wakesteer.get_num_threads() == 1
        m.run()
        np.testing.assert_array_equal(m.get_turbine_powers(), before)
    finally:
        wakesteer.set_num_threads(0)
    assert wakesteer.get_num_threads() >= 1


def _farm_power_at(direction):
    m = wakesteer.FlorisModel(EXAMPLES / "inputs" / "gch.yaml")
    m.set(wind_directions=[direction] * 4, wind_speeds=[8.0] * 4, turbulence_intensities=[0.06] * 4)
    m.run()
    return m.get_farm_power().tolist()


@pytest.mark.skipif(not hasattr(os, "fork"), reason="needs fork()")
def test_forked_workers_solve_after_the_parent_did():
    """A fork()ed child has none of the parent's Rust pool threads (waiting on them hung
    FLORIS's multiprocessing layout optimiser): the package gives it a pool of its own."""
    import multiprocessing

    here = [_farm_power_at(d) for d in (270.0, 275.0)]  # the parent's pool is running
    with multiprocessing.get_context("fork").Pool(2) as pool:
        there = pool.map_async(_farm_power_at, [270.0, 275.0]).get(timeout=300)
    assert there == here


def test_floris_stays_optional():
    """Without FLORIS importable the models subclass nothing and still run (the uncertain
    model's composition included); `core.state` is wakesteer's enum with FLORIS's names."""
    script = f"""
import sys
class NoFloris:
    def find_spec(self, name, path=None, target=None):
        if name == "floris" or name.startswith("floris."):
            raise ModuleNotFoundError(name)
sys.meta_path.insert(0, NoFloris())
import wakesteer
m = wakesteer.FlorisModel({str(EXAMPLES / "inputs" / "gch.yaml")!r})
assert wakesteer.FlorisModel.__mro__[1:] == (wakesteer.floris_config.ConfigHelpers, object), wakesteer.FlorisModel.__mro__
m.set(wind_directions=[270.0], wind_speeds=[8.0], turbulence_intensities=[0.06])
m.run()
assert m.core.state.name == "USED" and "floris" not in sys.modules
u = wakesteer.UncertainFlorisModel(m)
u.run()
assert u.get_farm_power()[0] > m.get_farm_power()[0]  # the row at 270 deg is less waked on average
print("ok", m.get_farm_power()[0])
"""
    import subprocess
    import sys

    out = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr
    assert out.stdout.startswith("ok")
