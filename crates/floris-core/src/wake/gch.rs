//! FLORIS 4.7's Gauss-Curl Hybrid (GCH) terms (`core/wake_deflection/gauss.py`: `gamma`,
//! `wake_added_yaw`, `calculate_transverse_velocity`, `yaw_added_turbulence_mixing`; King et
//! al. 2021, Martínez-Tossas et al. 2019).
//!
//! A yawed rotor sheds a counter-rotating vortex pair at the top and bottom of its rotor, and
//! every rotor sheds a wake-rotation vortex at its hub; each has a ground image. Their induced
//! spanwise and vertical velocities `(v, w)` (decaying downstream with a mixing-length eddy
//! viscosity) are carried to the rotors downstream (*transverse velocities*). A rotor sitting
//! in a spanwise flow `v` deflects its wake as if it were yawed by an extra angle (*wake-added
//! yaw*, "secondary steering"), and the extra kinetic energy of `(v, w)` raises the TI that
//! shapes its wake (*yaw-added recovery*). The solver ([`crate::FarmEvaluator`]) applies them
//! in `sequential_solver`'s order; this module is the physics, one function per FLORIS
//! function.
//!
//! Frames: wind frame, `dy_m` is the lateral offset of a point from the source's hub, `z_m` the
//! point's height above ground (not relative to the hub: the ground images need it).

use std::f64::consts::PI;

/// FLORIS's `BaseModel.NUM_EPS`, added to the offsets from each vortex core.
const NUM_EPS: f64 = 0.001;
/// FLORIS's vortex core size `eps = 0.2 D` (hard-wired in the GCH functions).
const EPS_GAIN: f64 = 0.2;
/// Von Kármán's constant of the mixing-length model.
const KAPPA: f64 = 0.41;
/// Beyond `r² > 40 ε²`, `exp(−r²/ε²) < 5e-18` and `1 − exp(…)` rounds to exactly 1, so the core
/// shape is 1.0 without computing the exponential (the same bits).
const CORE_SHAPE_ONE: f64 = 40.0;
/// FLORIS's `gch_gain` on the yaw-added mixing TI.
pub const GCH_GAIN: f64 = 2.0;

/// Which GCH terms are on: FLORIS's `wake.enable_secondary_steering`,
/// `enable_yaw_added_recovery` and `enable_transverse_velocities`. All off is the classic Gauss
/// model; all on is FLORIS's default input file.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields, default)]
pub struct GchTerms {
    /// Wake-added yaw from the spanwise velocity at the rotor.
    pub secondary_steering: bool,
    /// Yaw-added turbulence mixing (the TI that shapes the wake).
    pub yaw_added_recovery: bool,
    /// The vortices' spanwise/vertical velocities carried downstream.
    pub transverse_velocities: bool,
}

impl GchTerms {
    /// Every term off: the classic Gauss model.
    pub const CLASSIC: Self = Self {
        secondary_steering: false,
        yaw_added_recovery: false,
        transverse_velocities: false,
    };
    /// Every term on: FLORIS's default (`gch`) configuration.
    pub const ALL: Self = Self {
        secondary_steering: true,
        yaw_added_recovery: true,
        transverse_velocities: true,
    };

    /// Whether any term is on.
    pub fn any(&self) -> bool {
        self.secondary_steering || self.yaw_added_recovery || self.transverse_velocities
    }
}

/// The state of a vortex-shedding rotor the GCH terms need (all from the solver's state at the
/// rotor; FLORIS's names in brackets).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VortexSource {
    /// Rotor diameter D.
    pub rotor_diameter_m: f64,
    /// Hub height (`HH`).
    pub hub_height_m: f64,
    /// The operation model's thrust coefficient (`ct_i`, already `Ct·cos γ` for cosine-loss).
    pub thrust_coefficient: f64,
    /// Axial induction (`aI`).
    pub axial_induction: f64,
    /// Tip-speed ratio (`TSR`).
    pub tsr: f64,
    /// The rotor's cubic-mean speed (`turbine_average_velocity`).
    pub rotor_average_velocity_mps: f64,
    /// FLORIS's `Uinf`: the mean of the free-stream speed over every rotor point of the farm.
    pub u_inf_mps: f64,
    /// Power-law shear exponent.
    pub wind_shear: f64,
}

/// FLORIS's `gamma`: circulation `π/8·D·vel·U∞·Ct` (m²/s).
#[inline]
fn gamma(d: f64, vel: f64, u_inf: f64, ct: f64) -> f64 {
    (PI / 8.0) * d * vel * u_inf * ct
}

/// Circulations (m²/s) of the top, bottom and wake-rotation vortices, before the yaw factor.
#[inline]
fn circulations(s: &VortexSource) -> (f64, f64, f64) {
    let (d, hh) = (s.rotor_diameter_m, s.hub_height_m);
    let vel_top = ((hh + d / 2.0) / hh).powf(s.wind_shear);
    let vel_bottom = ((hh - d / 2.0) / hh).powf(s.wind_shear);
    let top = gamma(d, vel_top, s.u_inf_mps, s.thrust_coefficient);
    let bottom = -gamma(d, vel_bottom, s.u_inf_mps, s.thrust_coefficient);
    let a = s.axial_induction;
    let wake_rotation = 0.25 * 2.0 * PI * d * (a - a * a) * s.rotor_average_velocity_mps / s.tsr;
    (top, bottom, wake_rotation)
}

/// `1 − exp(−r²/ε²)`, the vortex core's shape.
#[inline]
fn core_shape(r2: f64, eps2: f64) -> f64 {
    if r2 > CORE_SHAPE_ONE * eps2 {
        1.0
    } else {
        1.0 - (-r2 / eps2).exp()
    }
}

/// The spanwise velocity a vortex of circulation `g` induces at `(y_loc, z_loc)` from its core
/// (both with FLORIS's `NUM_EPS` added), undecayed: `Γ z / (2π r²) · core`.
#[inline]
fn spanwise(g: f64, y_loc: f64, z_loc: f64, eps2: f64) -> f64 {
    let r2 = y_loc * y_loc + z_loc * z_loc;
    (g * z_loc) / (2.0 * PI * r2) * core_shape(r2, eps2)
}

/// FLORIS's `wake_added_yaw` (degrees): the yaw that would make the rotor's own top/bottom
/// vortices induce the spanwise speed `mean_v_mps` seen on the rotor (less the wake-rotation
/// vortex's), `½·asin(clip(2(v̄ − v_core)/(v_top + v_bottom), −1, 1))`.
///
/// `points` are the rotor's points as (lateral offset from the hub, height above ground); the
/// induced speeds are averaged over them.
pub fn wake_added_yaw_deg(
    s: &VortexSource,
    points: impl Iterator<Item = (f64, f64)>,
    mean_v_mps: f64,
) -> f64 {
    let (g_top, g_bottom, g_rot) = circulations(s);
    let (d, hh) = (s.rotor_diameter_m, s.hub_height_m);
    let eps = EPS_GAIN * d;
    let eps2 = eps * eps;
    let (mut v_top, mut v_bottom, mut v_core, mut count) = (0.0, 0.0, 0.0, 0usize);
    for (dy, z) in points {
        let y_loc = dy + NUM_EPS;
        v_top += spanwise(g_top, y_loc, z - (hh + d / 2.0) + NUM_EPS, eps2);
        v_bottom += spanwise(g_bottom, y_loc, z - (hh - d / 2.0) + NUM_EPS, eps2);
        v_core += spanwise(g_rot, y_loc, z - hh + NUM_EPS, eps2);
        count += 1;
    }
    let n = count as f64;
    let (v_top, v_bottom, v_core) = (v_top / n, v_bottom / n, v_core / n);
    let val = (2.0 * (mean_v_mps - v_core) / (v_top + v_bottom)).clamp(-1.0, 1.0);
    (0.5 * val.asin()).to_degrees()
}

/// The six vortices of one source for [`transverse_velocity`], prepared once per source.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Vortices {
    g_top: f64,
    g_bottom: f64,
    g_rot: f64,
    hub_height_m: f64,
    half_d_m: f64,
    eps2: f64,
    /// Mixing length's `λ = D/8`.
    lambda_m: f64,
    u_inf_mps: f64,
}

impl Vortices {
    /// The vortices of `s` yawed by `yaw_rad` (the set-point, not the effective yaw: FLORIS's
    /// `calculate_transverse_velocity` takes `yaw_angle_i`).
    pub fn new(s: &VortexSource, yaw_rad: f64) -> Self {
        let (g_top, g_bottom, g_rot) = circulations(s);
        let sc = yaw_rad.sin() * yaw_rad.cos();
        let eps = EPS_GAIN * s.rotor_diameter_m;
        Self {
            g_top: sc * g_top,
            g_bottom: sc * g_bottom,
            g_rot,
            hub_height_m: s.hub_height_m,
            half_d_m: s.rotor_diameter_m / 2.0,
            eps2: eps * eps,
            lambda_m: s.rotor_diameter_m / 8.0,
            u_inf_mps: s.u_inf_mps,
        }
    }
}

/// FLORIS's `calculate_transverse_velocity` at one point: the spanwise and vertical velocities
/// `(v, w)` (m/s) the source's vortices and their ground images induce `dx_m` downstream,
/// `dy_m` to the left of its hub, at height `z_m` where the free stream's shear is
/// `dudz_per_s`. Zero upstream (`dx < 0`); `w` is clipped at 0 from below as FLORIS does.
#[inline]
pub fn transverse_velocity(
    v: &Vortices,
    dx_m: f64,
    dy_m: f64,
    z_m: f64,
    dudz_per_s: f64,
) -> (f64, f64) {
    if dx_m < 0.0 {
        return (0.0, 0.0);
    }
    let lm = KAPPA * z_m / (1.0 + KAPPA * z_m / v.lambda_m);
    let nu = lm * lm * dudz_per_s.abs();
    let decay = v.eps2 / (4.0 * nu * dx_m / v.u_inf_mps + v.eps2);
    let y_loc = dy_m + NUM_EPS;
    let (hh, r) = (v.hub_height_m, v.half_d_m);
    // (circulation, height of the point above the vortex core + NUM_EPS), FLORIS's order:
    // top, bottom, wake rotation, then the ground images of the three (opposite circulation).
    let vortices = [
        (v.g_top, z_m - (hh + r) + NUM_EPS),
        (v.g_bottom, z_m - (hh - r) + NUM_EPS),
        (v.g_rot, z_m - hh + NUM_EPS),
        (-v.g_top, z_m + (hh + r) + NUM_EPS),
        (-v.g_bottom, z_m + (hh - r) + NUM_EPS),
        (-v.g_rot, z_m + hh + NUM_EPS),
    ];
    let (mut sv, mut sw) = (0.0, 0.0);
    for (g, z_loc) in vortices {
        let r2 = y_loc * y_loc + z_loc * z_loc;
        let f = core_shape(r2, v.eps2) * decay / (2.0 * PI * r2);
        sv += g * z_loc * f;
        sw += -g * y_loc * f;
    }
    (sv, sw.max(0.0))
}

/// FLORIS's `yaw_added_turbulence_mixing` (without the turbine turbulence grid): the TI the
/// transverse flow adds, `sqrt(⅔·k_total)/ū − I` with `k_total = ½(2k + v̄² + w̄²)`,
/// `k = (ū I)²/(⅔)`. `ti` is the rotor's TI at its first point (FLORIS takes `I_i[:, 0, 0, 0]`),
/// `mean_v_mps`/`mean_w_mps` the rotor means of the transverse velocities at the rotor
/// (upstream wakes' plus its own vortices').
#[inline]
pub fn yaw_added_mixing(
    rotor_average_velocity_mps: f64,
    ti: f64,
    mean_v_mps: f64,
    mean_w_mps: f64,
) -> f64 {
    let u = rotor_average_velocity_mps;
    let k = (u * ti) * (u * ti) / (2.0 / 3.0);
    let u_term = (2.0 * k).sqrt();
    let k_total = 0.5 * (u_term * u_term + mean_v_mps * mean_v_mps + mean_w_mps * mean_w_mps);
    ((2.0 / 3.0) * k_total).sqrt() / u - ti
}

#[cfg(test)]
mod tests {
    use super::*;

    fn source() -> VortexSource {
        VortexSource {
            rotor_diameter_m: 126.0,
            hub_height_m: 90.0,
            thrust_coefficient: 0.75,
            axial_induction: 0.25,
            tsr: 8.0,
            rotor_average_velocity_mps: 8.0,
            u_inf_mps: 8.0,
            wind_shear: 0.12,
        }
    }

    #[test]
    fn no_yaw_no_pair_and_no_flow_upstream() {
        let v = Vortices::new(&source(), 0.0);
        assert_eq!((v.g_top, v.g_bottom), (0.0, 0.0));
        assert_eq!(transverse_velocity(&v, -1e-9, 10.0, 90.0, 0.01), (0.0, 0.0));
        let yawed = Vortices::new(&source(), 20f64.to_radians());
        let (sv, sw) = transverse_velocity(&yawed, 630.0, 0.0, 90.0, 0.01);
        assert!(sv.is_finite() && sv != 0.0 && sw >= 0.0);
    }

    #[test]
    fn core_shape_shortcut_is_exact() {
        for ratio in [40.0, 40.000001, 45.0, 100.0, 1e6] {
            assert_eq!(core_shape(ratio * 2.0, 2.0), 1.0 - (-ratio).exp());
        }
    }

    #[test]
    fn mixing_is_zero_without_transverse_flow() {
        assert!(yaw_added_mixing(8.0, 0.06, 0.0, 0.0).abs() < 1e-15);
        assert!(yaw_added_mixing(8.0, 0.06, 0.3, 0.1) > 0.0);
    }
}
