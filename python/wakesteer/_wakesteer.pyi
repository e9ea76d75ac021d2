"""Type stubs of the Rust extension ``wakesteer._wakesteer`` (PyO3)."""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

F64 = npt.NDArray[np.float64]
I64 = npt.NDArray[np.int64]

class Core:
    """A FLORIS v4 farm and wake model read by floris-core, evaluated over findex arrays."""

    def __init__(self, text: str, dir: str) -> None: ...
    @property
    def name(self) -> str: ...
    @property
    def n_turbines(self) -> int: ...
    @property
    def layout_x(self) -> F64: ...
    @property
    def layout_y(self) -> F64: ...
    @property
    def hub_heights(self) -> F64: ...
    @property
    def rotor_diameters(self) -> F64: ...
    @property
    def turbine_names(self) -> list[str]: ...
    @property
    def reference_wind_height(self) -> float: ...
    @property
    def air_density(self) -> float: ...
    @property
    def wind_shear(self) -> float: ...
    @property
    def wind_veer(self) -> float: ...
    @property
    def turbine_grid_points(self) -> int: ...
    @property
    def operation_models(self) -> list[str]: ...
    @property
    def has_heterogeneous_inflow(self) -> bool: ...
    @property
    def model_name(self) -> str: ...
    def initial_conditions(self) -> tuple[F64, F64, F64]: ...
    def check_conditions(self, wind_directions: F64, wind_speeds: F64, turbulence_intensities: F64) -> None: ...
    def run(
        self,
        wind_directions: F64,
        wind_speeds: F64,
        turbulence_intensities: F64,
        yaw_angles: F64,
        power_setpoints: F64 | None = None,
        awc_helix: npt.NDArray[np.bool_] | None = None,
        awc_amplitudes: F64 | None = None,
        solve_order: I64 | None = None,
    ) -> tuple[F64, F64, F64, F64, F64]: ...
    def sample_points(
        self,
        wind_directions: F64,
        wind_speeds: F64,
        turbulence_intensities: F64,
        yaw_angles: F64,
        x: F64,
        y: F64,
        z: F64,
        power_setpoints: F64 | None = None,
        awc_helix: npt.NDArray[np.bool_] | None = None,
        awc_amplitudes: F64 | None = None,
        turbulence_intensity: bool = False,
        solve_order: I64 | None = None,
    ) -> F64: ...
    def flow_plane(
        self,
        wind_direction: float,
        wind_speed: float,
        turbulence_intensity: float,
        yaw_angles: F64,
        normal: str,
        coordinate: float,
        res1: int,
        res2: int,
        bounds1: tuple[float, float] | None = None,
        bounds2: tuple[float, float] | None = None,
        findex: int = 0,
        n_findex: int = 1,
        power_setpoints: F64 | None = None,
        awc_helix: npt.NDArray[np.bool_] | None = None,
        awc_amplitudes: F64 | None = None,
        solve_order: list[int] | None = None,
    ) -> list[F64]: ...

def yaml_to_json(text: str, dir: str) -> str: ...
def builtin_turbine_yaml(name: str) -> str | None: ...
def builtin_library_files() -> list[tuple[str, str]]: ...
def solve_count() -> int: ...
def wind_frame(core: Core, wind_directions: F64) -> tuple[F64, F64]: ...
def rotor_offsets(core: Core) -> tuple[F64, F64, F64 | None]: ...
def tilt_deg(core: Core, velocities: F64) -> F64: ...
def default_wake_parameters() -> str: ...
def optimize_yaw(
    core: Core,
    wind_directions: F64,
    wind_speeds: F64,
    turbulence_intensities: F64,
    method_name: str,
    minimum_yaw_angle: F64,
    maximum_yaw_angle: F64,
    ny_passes: list[int] = ...,
    step: float = 1.0,
    tie_rows: bool = False,
    refine_step: float | None = None,
    wake_centre_distance: float | None = None,
    solve_order: I64 | None = None,
    visiting_order: I64 | None = None,
) -> tuple[F64, F64, F64, F64, npt.NDArray[np.uint64]]: ...
def yaw_table(
    core: Core,
    wind_directions: F64,
    wind_speeds: F64,
    turbulence_intensities: F64,
    method_name: str,
    minimum_yaw_angle: F64,
    maximum_yaw_angle: F64,
    ny_passes: list[int] = ...,
    step: float = 1.0,
    tie_rows: bool = False,
    refine_step: float | None = None,
    wake_centre_distance: float | None = None,
) -> str: ...
def run_study(text: str, dir: str, kp: float | None = None, ki: float | None = None, seed: int | None = None) -> str: ...
def set_num_threads(n: int) -> None: ...
def get_num_threads() -> int: ...
def _after_fork_in_child() -> None: ...
def _time_run(core: Core, wind_directions: F64, wind_speeds: F64, turbulence_intensities: F64, repeats: int) -> list[float]: ...
def _panic_for_test(message: str) -> None: ...
