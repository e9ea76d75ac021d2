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

/// The six vortices of one source for [`Vortices::rotor_sums`], prepared once per source:
/// circulation and core height of the wake-rotation vortex, the top and bottom vortices, each
/// followed by its ground image (opposite circulation, mirrored height).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Vortices {
    /// Circulations (m²/s).
    g: [f64; 6],
    /// Offsets o (m) with the point's height above the core `z + o` (before FLORIS's
    /// `NUM_EPS`): `−H` for a vortex at height H, `+H` for its image.
    offset: [f64; 6],
    /// Vortices with non-zero circulation, from the front of the arrays: 2 (wake rotation and
    /// its image) when the rotor is not yawed, else 6. The others would add exact zeros.
    active: usize,
    eps2: f64,
    /// `sqrt(40)·ε` with a margin: a point this far from every core has core shape exactly 1.
    far_m: f64,
}

impl Vortices {
    /// The vortices of `s` yawed by `yaw_rad` (the set-point, not the effective yaw: FLORIS's
    /// `calculate_transverse_velocity` takes `yaw_angle_i`).
    pub fn new(s: &VortexSource, yaw_rad: f64) -> Self {
        let (g_top, g_bottom, g_rot) = circulations(s);
        let sc = yaw_rad.sin() * yaw_rad.cos();
        let eps = EPS_GAIN * s.rotor_diameter_m;
        let (hh, r) = (s.hub_height_m, s.rotor_diameter_m / 2.0);
        let (top, bottom) = (sc * g_top, sc * g_bottom);
        Self {
            g: [g_rot, -g_rot, top, -top, bottom, -bottom],
            offset: [-hh, hh, -(hh + r), hh + r, -(hh - r), hh - r],
            active: if top == 0.0 && bottom == 0.0 { 2 } else { 6 },
            eps2: eps * eps,
            far_m: 6.33 * eps,
        }
    }

    /// The mixing length's `λ = D/8` FLORIS uses with these vortices, for
    /// [`decay_coefficient`].
    pub fn mixing_lambda_m(rotor_diameter_m: f64) -> f64 {
        rotor_diameter_m / 8.0
    }

    /// FLORIS's `calculate_transverse_velocity` summed over a rotor's points: `(Σ v, Σ max(w,
    /// 0))` (m/s) of the velocities the vortices and their images induce at points `dx_m`
    /// downstream of the source's hub (the rotor is a plane, one `dx` for all its points),
    /// `point_y_m[p] − y_source_m` to the left, at heights `point_z_m[p]` above ground, with
    /// [`decay_coefficient`]s `decay[p]`. Zero upstream (`dx < 0`, FLORIS's mask). The sums
    /// are what the solver needs: GCH uses the transverse velocities only as rotor means.
    pub fn rotor_sums(
        &self,
        dx_m: f64,
        point_y_m: &[f64],
        y_source_m: f64,
        point_z_m: &[f64],
        decay: &[f64],
    ) -> (f64, f64) {
        if dx_m < 0.0 {
            return (0.0, 0.0);
        }
        let nearest = point_y_m
            .iter()
            .map(|&y| (y - y_source_m + NUM_EPS).abs())
            .fold(f64::INFINITY, f64::min);
        // Far from every core (laterally, so at any height) the core shape is exactly 1 and
        // the exponential can go: the common case, and a branch-free loop.
        let far = nearest > self.far_m;
        match (self.active, far) {
            (2, true) => self.sums::<2, true>(dx_m, point_y_m, y_source_m, point_z_m, decay),
            (2, false) => self.sums::<2, false>(dx_m, point_y_m, y_source_m, point_z_m, decay),
            (_, true) => self.sums::<6, true>(dx_m, point_y_m, y_source_m, point_z_m, decay),
            (_, false) => self.sums::<6, false>(dx_m, point_y_m, y_source_m, point_z_m, decay),
        }
    }

    /// [`Self::rotor_sums`] on an `n × n` grid of points, to the same bits: point `p = i·n + j`
    /// of the slices lies in column `i` (its `point_y_m` the same for every `j`) and row `j`
    /// (its `point_z_m` and `decay` those of point `j`) — the turbine grid's layout wherever
    /// the shear does not vary across the rotor. The factors of a row (each vortex's height
    /// offset and its circulation times the decay, with the decay's division) and of a column
    /// are computed once instead of at every point (near a core, the core shape's exponential
    /// stays per point): the GCH terms' cost is this function. Other layouts must take
    /// [`Self::rotor_sums`]; grids other than 3 × 3 to 5 × 5 do so here.
    pub fn rotor_sums_grid(
        &self,
        n: usize,
        dx_m: f64,
        point_y_m: &[f64],
        y_source_m: f64,
        point_z_m: &[f64],
        decay: &[f64],
    ) -> (f64, f64) {
        let np = point_y_m.len();
        let grid = n * n == np && point_z_m.len() == np && decay.len() == np;
        if dx_m < 0.0 || !grid {
            return self.rotor_sums(dx_m, point_y_m, y_source_m, point_z_m, decay);
        }
        debug_assert!((0..np).all(|p| {
            point_y_m[p].to_bits() == point_y_m[p / n * n].to_bits()
                && point_z_m[p].to_bits() == point_z_m[p % n].to_bits()
                && decay[p].to_bits() == decay[p % n].to_bits()
        }));
        let args = (dx_m, point_y_m, y_source_m, point_z_m, decay);
        // Fixed grid sizes, so that the row and column factors stay in registers.
        match (self.active, n) {
            (2, 3) => self.grid_sums::<2, 3>(args),
            (2, 4) => self.grid_sums::<2, 4>(args),
            (2, 5) => self.grid_sums::<2, 5>(args),
            (6, 3) => self.grid_sums::<6, 3>(args),
            (6, 4) => self.grid_sums::<6, 4>(args),
            (6, 5) => self.grid_sums::<6, 5>(args),
            _ => self.rotor_sums(dx_m, point_y_m, y_source_m, point_z_m, decay),
        }
    }

    /// [`Self::sums`] on an `N × N` grid: the same operations on the same values in the
    /// same order, with the row and column factors hoisted.
    #[inline(always)]
    fn grid_sums<const K: usize, const N: usize>(
        &self,
        (dx_m, point_y_m, y_source_m, point_z_m, decay): (f64, &[f64], f64, &[f64], &[f64]),
    ) -> (f64, f64) {
        let mut y_loc = [0.0; N];
        for (iy, y) in y_loc.iter_mut().enumerate() {
            *y = point_y_m[iy * N] - y_source_m + NUM_EPS;
        }
        // `rotor_sums`'s far test (a NaN offset counts as far in both).
        if y_loc.iter().any(|y| y.abs() <= self.far_m) {
            self.grid_sums_at::<K, N, false>(dx_m, y_loc, point_z_m, decay)
        } else {
            self.grid_sums_at::<K, N, true>(dx_m, y_loc, point_z_m, decay)
        }
    }

    /// [`Self::grid_sums`] given the columns' `y_loc`; `FAR` as in [`Self::sums`].
    #[inline(always)]
    fn grid_sums_at<const K: usize, const N: usize, const FAR: bool>(
        &self,
        dx_m: f64,
        y_loc: [f64; N],
        point_z_m: &[f64],
        decay: &[f64],
    ) -> (f64, f64) {
        // Per row: the decay and, per vortex, z_loc, z_loc² and Γ·decay (`sums`'s
        // `g · core · d` where the core shape is 1).
        let mut d = [0.0; N];
        let mut z_loc = [[0.0; K]; N];
        let mut z_loc2 = [[0.0; K]; N];
        let mut g_decay = [[0.0; K]; N];
        for iz in 0..N {
            d[iz] = self.eps2 / (decay[iz] * dx_m + self.eps2);
            for k in 0..K {
                z_loc[iz][k] = point_z_m[iz] + self.offset[k] + NUM_EPS;
                z_loc2[iz][k] = z_loc[iz][k] * z_loc[iz][k];
                g_decay[iz][k] = self.g[k] * d[iz];
            }
        }
        let (mut sum_v, mut sum_w) = (0.0, 0.0);
        for y_loc in y_loc {
            let y_loc2 = y_loc * y_loc;
            for iz in 0..N {
                let (mut v, mut w) = (0.0, 0.0);
                for k in 0..K {
                    let r2 = y_loc2 + z_loc2[iz][k];
                    let g_core_decay = if FAR || r2 > CORE_SHAPE_ONE * self.eps2 {
                        g_decay[iz][k]
                    } else {
                        self.g[k] * core_shape(r2, self.eps2) * d[iz]
                    };
                    let f = g_core_decay / (2.0 * PI * r2);
                    v += z_loc[iz][k] * f;
                    w -= y_loc * f;
                }
                sum_v += v;
                sum_w += w.max(0.0);
            }
        }
        (sum_v, sum_w)
    }

    #[inline(always)]
    fn sums<const K: usize, const FAR: bool>(
        &self,
        dx_m: f64,
        point_y_m: &[f64],
        y_source_m: f64,
        point_z_m: &[f64],
        decay: &[f64],
    ) -> (f64, f64) {
        let (mut sum_v, mut sum_w) = (0.0, 0.0);
        for ((&y, &z), &a) in point_y_m.iter().zip(point_z_m).zip(decay) {
            // FLORIS: decay = ε² / (4 ν dx / U∞ + ε²), with `a` = 4ν/U∞.
            let d = self.eps2 / (a * dx_m + self.eps2);
            let y_loc = y - y_source_m + NUM_EPS;
            let (mut v, mut w) = (0.0, 0.0);
            for k in 0..K {
                let z_loc = z + self.offset[k] + NUM_EPS;
                let r2 = y_loc * y_loc + z_loc * z_loc;
                let core = if FAR { 1.0 } else { core_shape(r2, self.eps2) };
                let f = self.g[k] * core * d / (2.0 * PI * r2);
                v += z_loc * f;
                w -= y_loc * f;
            }
            sum_v += v;
            // FLORIS: W = where(W >= 0, W, 0), per point, after summing the vortices.
            sum_w += w.max(0.0);
        }
        (sum_v, sum_w)
    }
}

/// The decay coefficient `4ν/U∞` (m⁻¹·m… so that `decay = ε²/(a·dx + ε²)`) at a point of
/// height `z_m` where the free stream's shear is `dudz_per_s`: the mixing-length eddy
/// viscosity `ν = l² |du/dz|`, `l = κz/(1 + κz/λ)` (FLORIS's `calculate_transverse_velocity`).
#[inline]
pub fn decay_coefficient(z_m: f64, dudz_per_s: f64, lambda_m: f64, u_inf_mps: f64) -> f64 {
    let lm = KAPPA * z_m / (1.0 + KAPPA * z_m / lambda_m);
    let nu = lm * lm * dudz_per_s.abs();
    4.0 * nu / u_inf_mps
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

    /// The far-field shortcut and the zero-circulation skip give the sums of the plain
    /// six-vortex evaluation (to rounding), and nothing flows upstream.
    #[test]
    fn rotor_sums_equal_the_plain_sum_and_vanish_upstream() {
        let src = source();
        let plain = |v: &Vortices, dx: f64, ys: &[f64], zs: &[f64], a: &[f64]| {
            let (mut sv, mut sw) = (0.0, 0.0);
            for ((&y, &z), &a) in ys.iter().zip(zs).zip(a) {
                let d = v.eps2 / (a * dx + v.eps2);
                let (mut pv, mut pw) = (0.0, 0.0);
                for k in 0..6 {
                    let zl = z + v.offset[k] + NUM_EPS;
                    let yl = y + NUM_EPS;
                    let r2 = yl * yl + zl * zl;
                    let f = v.g[k] * (1.0 - (-r2 / v.eps2).exp()) * d / (2.0 * PI * r2);
                    pv += zl * f;
                    pw -= yl * f;
                }
                sv += pv;
                sw += pw.max(0.0);
            }
            (sv, sw)
        };
        let zs = [58.5, 90.0, 121.5, 58.5, 90.0, 121.5];
        let lambda = Vortices::mixing_lambda_m(126.0);
        let a: Vec<f64> = zs
            .iter()
            .map(|&z| decay_coefficient(z, 0.12 * 8.0 / z, lambda, 8.0))
            .collect();
        for yaw_deg in [0.0, 20.0, -25.0] {
            let v = Vortices::new(&src, f64::to_radians(yaw_deg));
            assert_eq!(v.active, if yaw_deg == 0.0 { 2 } else { 6 });
            for hub_dy in [0.0, 40.0, 300.0, -630.0] {
                let ys = [
                    hub_dy - 31.5,
                    hub_dy - 31.5,
                    hub_dy - 31.5,
                    hub_dy + 31.5,
                    hub_dy + 31.5,
                    hub_dy + 31.5,
                ];
                for dx in [0.0, 630.0, 2000.0] {
                    let (sv, sw) = v.rotor_sums(dx, &ys, 0.0, &zs, &a);
                    let (pv, pw) = plain(&v, dx, &ys, &zs, &a);
                    assert!(
                        (sv - pv).abs() <= 1e-14 * pv.abs().max(1e-3),
                        "{yaw_deg} {hub_dy} {dx}: {sv} {pv}"
                    );
                    assert!(
                        (sw - pw).abs() <= 1e-14 * pw.abs().max(1e-3),
                        "{yaw_deg} {hub_dy} {dx}: {sw} {pw}"
                    );
                    assert!(sw >= 0.0 && sv.is_finite());
                }
                assert_eq!(v.rotor_sums(-1e-9, &ys, 0.0, &zs, &a), (0.0, 0.0));
            }
        }
    }

    /// An n×n rotor grid in `rotor_sums_grid`'s layout (point `iy·n + iz`), hub `hub_dy_m`
    /// to the side of the source, points spread over the rotor, the decay coefficients of
    /// a power-law shear at the point heights.
    fn grid_rotor(n: usize, hub_dy_m: f64, d: f64, hub_m: f64) -> [Vec<f64>; 3] {
        let offset = |i: usize| (i as f64 / (n as f64 - 1.0).max(1.0) - 0.5) * 0.9 * d;
        let lambda = Vortices::mixing_lambda_m(d);
        let (mut ys, mut zs, mut a) = (vec![], vec![], vec![]);
        for iy in 0..n {
            for iz in 0..n {
                let z = hub_m + offset(iz);
                ys.push(hub_dy_m + offset(iy));
                zs.push(z);
                a.push(decay_coefficient(z, 0.12 * 8.0 / z, lambda, 8.0));
            }
        }
        [ys, zs, a]
    }

    /// The grid form hoists factors out of `rotor_sums`'s loop without changing an
    /// operation, so the sums have the same bits, yawed or not, near the cores (the core
    /// shape's exponential per point) or far from them, on every grid size (those without a
    /// fixed-size form defer to `rotor_sums`).
    #[test]
    fn rotor_sums_grid_has_the_bits_of_rotor_sums() {
        let src = source();
        let mut far_cases = 0;
        for yaw_deg in [0.0, 20.0, -25.0] {
            let v = Vortices::new(&src, f64::to_radians(yaw_deg));
            for n in 1..=6 {
                for hub_dy in [0.0, 40.0, 190.0, 300.0, -630.0, 2500.0] {
                    let [ys, zs, a] = grid_rotor(n, hub_dy, 126.0, 90.0);
                    let half_width = if n > 1 { 0.45 * 126.0 } else { 0.0 };
                    far_cases += usize::from(hub_dy.abs() - half_width > v.far_m);
                    for dx in [-1.0, 0.0, 630.0, 2000.0] {
                        let flat = v.rotor_sums(dx, &ys, 0.0, &zs, &a);
                        let grid = v.rotor_sums_grid(n, dx, &ys, 0.0, &zs, &a);
                        assert_eq!(
                            flat.0.to_bits(),
                            grid.0.to_bits(),
                            "{yaw_deg} {n} {hub_dy} {dx}"
                        );
                        assert_eq!(
                            flat.1.to_bits(),
                            grid.1.to_bits(),
                            "{yaw_deg} {n} {hub_dy} {dx}"
                        );
                    }
                }
            }
        }
        assert!(
            far_cases > 20,
            "the far-field grid path must be exercised: {far_cases}"
        );
    }

    proptest::proptest! {
        /// The same on random sources, yaws, grids and positions.
        #[test]
        fn rotor_sums_grid_matches_rotor_sums_bitwise(
            yaw_deg in proptest::prop_oneof![proptest::strategy::Just(0.0), -30.0f64..30.0],
            n in 1usize..=6,
            hub_dy_m in -4000.0f64..4000.0,
            dx_m in -50.0f64..6000.0,
            d in 80.0f64..240.0,
            hub_over_d in 0.6f64..1.2,
            ct in 0.05f64..0.95,
        ) {
            let src = VortexSource {
                rotor_diameter_m: d,
                hub_height_m: hub_over_d * d,
                thrust_coefficient: ct,
                ..source()
            };
            let v = Vortices::new(&src, yaw_deg.to_radians());
            let [ys, zs, a] = grid_rotor(n, hub_dy_m, d, hub_over_d * d);
            let flat = v.rotor_sums(dx_m, &ys, 0.0, &zs, &a);
            let grid = v.rotor_sums_grid(n, dx_m, &ys, 0.0, &zs, &a);
            proptest::prop_assert_eq!(flat.0.to_bits(), grid.0.to_bits());
            proptest::prop_assert_eq!(flat.1.to_bits(), grid.1.to_bits());
        }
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
