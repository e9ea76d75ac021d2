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
use wide::f64x2;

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
    /// The free stream's speed at the rotor's top and bottom over its hub-height speed
    /// ([`shear_speed_ratios`]; FLORIS's `vel_top`, `vel_bottom`).
    pub shear_speed_ratios: [f64; 2],
}

/// FLORIS's `vel_top`, `vel_bottom`: a power-law profile's speed (exponent `wind_shear`) at
/// the top and bottom of a rotor over its speed at hub height — the top and bottom vortices'
/// circulations scale with them. A function of the geometry and shear alone, so a solver
/// computes it once per rotor geometry and conditions.
pub fn shear_speed_ratios(rotor_diameter_m: f64, hub_height_m: f64, wind_shear: f64) -> [f64; 2] {
    let (d, hh) = (rotor_diameter_m, hub_height_m);
    [
        ((hh + d / 2.0) / hh).powf(wind_shear),
        ((hh - d / 2.0) / hh).powf(wind_shear),
    ]
}

/// FLORIS's `gamma`: circulation `π/8·D·vel·U∞·Ct` (m²/s).
#[inline]
fn gamma(d: f64, vel: f64, u_inf: f64, ct: f64) -> f64 {
    (PI / 8.0) * d * vel * u_inf * ct
}

/// Circulations (m²/s) of the top, bottom and wake-rotation vortices, before the yaw factor.
#[inline]
fn circulations(s: &VortexSource) -> (f64, f64, f64) {
    let d = s.rotor_diameter_m;
    let [vel_top, vel_bottom] = s.shear_speed_ratios;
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

/// A rotor's own top, bottom and wake-rotation vortices' spanwise speeds per unit circulation,
/// averaged over its points (1/m): FLORIS's `wake_added_yaw` evaluates them at every call, but
/// they depend on the rotor's geometry alone (the induced speed is linear in the circulation),
/// so a solver computes them once per rotor geometry.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct OwnVortexShape {
    top_per_m: f64,
    bottom_per_m: f64,
    core_per_m: f64,
}

impl OwnVortexShape {
    /// The shape of a rotor of diameter `rotor_diameter_m` at `hub_height_m` whose points are
    /// `points`, as (lateral offset from the hub, height above ground).
    pub fn new(
        rotor_diameter_m: f64,
        hub_height_m: f64,
        points: impl Iterator<Item = (f64, f64)>,
    ) -> Self {
        let (d, hh) = (rotor_diameter_m, hub_height_m);
        let eps = EPS_GAIN * d;
        let eps2 = eps * eps;
        let (mut top, mut bottom, mut core, mut count) = (0.0, 0.0, 0.0, 0usize);
        for (dy, z) in points {
            let y_loc = dy + NUM_EPS;
            top += spanwise(1.0, y_loc, z - (hh + d / 2.0) + NUM_EPS, eps2);
            bottom += spanwise(1.0, y_loc, z - (hh - d / 2.0) + NUM_EPS, eps2);
            core += spanwise(1.0, y_loc, z - hh + NUM_EPS, eps2);
            count += 1;
        }
        let n = count as f64;
        Self {
            top_per_m: top / n,
            bottom_per_m: bottom / n,
            core_per_m: core / n,
        }
    }
}

/// FLORIS's `wake_added_yaw` (degrees): the yaw that would make the rotor's own top/bottom
/// vortices induce the spanwise speed `mean_v_mps` seen on the rotor (less the wake-rotation
/// vortex's), `½·asin(clip(2(v̄ − v_core)/(v_top + v_bottom), −1, 1))`, the induced speeds
/// averaged over the rotor's points (`shape`).
pub fn wake_added_yaw_deg(s: &VortexSource, shape: &OwnVortexShape, mean_v_mps: f64) -> f64 {
    let (g_top, g_bottom, g_rot) = circulations(s);
    let v_top = g_top * shape.top_per_m;
    let v_bottom = g_bottom * shape.bottom_per_m;
    let v_core = g_rot * shape.core_per_m;
    let val = (2.0 * (mean_v_mps - v_core) / (v_top + v_bottom)).clamp(-1.0, 1.0);
    (0.5 * val.asin()).to_degrees()
}

/// The vortices of one source for [`Vortices::rotor_sums`], prepared once per source: three
/// pairs, each a vortex and its ground image (opposite circulation, mirrored height) — the
/// wake-rotation vortex at the hub, then the top and bottom vortices.
///
/// A pair is evaluated as one term: with `z₁ = z − H`, `z₂ = z + H` (the point's heights
/// above the core and above the image, FLORIS's `NUM_EPS` added to `z`) and `r₁², r₂²` the
/// squared distances, the pair induces `v = Γ/(2π)·(z₁c₁/r₁² − z₂c₂/r₂²)` and
/// `w = −y·Γ/(2π)·(c₁/r₁² − c₂/r₂²)` (`c` the core shapes), one division for both vortices.
/// Outside both cores (`c₁ = c₂ = 1`) the numerators are exact identities,
/// `z₁r₂² − z₂r₁² = −2H(y² − z₁z₂)` and `r₂² − r₁² = 4Hz`, which also avoid the cancellation
/// of the two vortices' opposite velocities far from the pair.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Vortices {
    /// `Γ·ε²/(2π)` per pair (m⁴/s): the circulation over 2π, times the decay's numerator ε².
    g_eps2: [f64; 3],
    /// The core's height H (m).
    height_m: [f64; 3],
    /// `−2H` and `4H` (m), the far-field numerators' factors.
    minus_two_h_m: [f64; 3],
    four_h_m: [f64; 3],
    /// Pairs with non-zero circulation, from the front of the arrays: 1 (wake rotation) when
    /// the rotor is not yawed, else 3. The others would add exact zeros.
    active: usize,
    eps2: f64,
    /// `sqrt(40)·ε` with a margin: a point this far from every core has core shape exactly 1.
    far_m: f64,
}

/// One point's `(y_loc, z_loc)` quantities a pair's term needs (see [`Vortices`]).
#[derive(Clone, Copy, Default)]
struct PairPoint {
    /// z₁, z₂ and the product z₁z₂.
    z1: f64,
    z2: f64,
    z1_z2: f64,
    /// z₁², z₂².
    z1_sq: f64,
    z2_sq: f64,
    /// `4H·z`.
    four_h_z: f64,
}

impl PairPoint {
    #[inline(always)]
    fn new(v: &Vortices, k: usize, z_loc: f64) -> Self {
        let z1 = z_loc - v.height_m[k];
        let z2 = z_loc + v.height_m[k];
        Self {
            z1,
            z2,
            z1_z2: z1 * z2,
            z1_sq: z1 * z1,
            z2_sq: z2 * z2,
            four_h_z: v.four_h_m[k] * z_loc,
        }
    }
}

/// The rotors [`Vortices::add_grid_sums`] (or [`Vortices::add_rotor_sums`]) adds a source's
/// vortices to: rotor `r`'s points are `r·m..(r+1)·m` of the point slices (`m` points per
/// rotor; for the grid form an `n × n` grid in [`Vortices::rotor_sums_grid`]'s layout).
#[derive(Debug, Clone, Copy)]
pub struct GridRotors<'a> {
    /// Each rotor's x (m; the rotor is a plane).
    pub x_m: &'a [f64],
    /// Each point's lateral position (m).
    pub point_y_m: &'a [f64],
    /// Each point's height above ground (m).
    pub point_z_m: &'a [f64],
    /// Each point's [`decay_coefficient`] for this source's mixing length.
    pub decay: &'a [f64],
}

/// How each rotor's points are laid out for [`Vortices::add_sums`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RotorLayout {
    /// An `n × n` grid in [`Vortices::rotor_sums_grid`]'s layout.
    Grid(usize),
    /// Any layout, this many points per rotor.
    Points(usize),
}

/// Two lanes from an array: `wide` 1.7's `f64x2::new`, renamed `from_array` in 1.8 (which keeps
/// `new`, deprecated); the builds here resolve either.
#[inline(always)]
#[allow(deprecated)]
fn two_lanes(values: [f64; 2]) -> f64x2 {
    f64x2::new(values)
}

/// The pairs' row factors of an `N × N` rotor in two-lane chunks, point `p` in lane `p % 2`
/// of chunk `p / 2` (`C` chunks; a lane past the last point repeats the point before it and
/// is masked out of the sums), for the rows' heights `z_row_m`: shared by every rotor with
/// those heights.
struct FarLanes<const K: usize, const N: usize, const C: usize> {
    z_row_m: [f64; N],
    z1_z2: [[f64x2; C]; K],
    z1_sq: [[f64x2; C]; K],
    z2_sq: [[f64x2; C]; K],
    four_h_z: [[f64x2; C]; K],
}

impl<const K: usize, const N: usize, const C: usize> FarLanes<K, N, C> {
    fn new(v: &Vortices, point_z_m: &[f64]) -> Self {
        let mut lanes = Self {
            z_row_m: [0.0; N],
            z1_z2: [[f64x2::ZERO; C]; K],
            z1_sq: [[f64x2::ZERO; C]; K],
            z2_sq: [[f64x2::ZERO; C]; K],
            four_h_z: [[f64x2::ZERO; C]; K],
        };
        lanes.z_row_m.copy_from_slice(&point_z_m[..N]);
        for k in 0..K {
            for c in 0..C {
                let point = |lane: usize| {
                    let p = (2 * c + lane).min(N * N - 1);
                    PairPoint::new(v, k, point_z_m[p % N] + NUM_EPS)
                };
                let (a, b) = (point(0), point(1));
                lanes.z1_z2[k][c] = two_lanes([a.z1_z2, b.z1_z2]);
                lanes.z1_sq[k][c] = two_lanes([a.z1_sq, b.z1_sq]);
                lanes.z2_sq[k][c] = two_lanes([a.z2_sq, b.z2_sq]);
                lanes.four_h_z[k][c] = two_lanes([a.four_h_z, b.four_h_z]);
            }
        }
        lanes
    }

    /// Whether these are the lanes of a rotor with row heights `point_z_m[..N]`.
    fn holds(&self, point_z_m: &[f64]) -> bool {
        self.z_row_m
            .iter()
            .zip(point_z_m)
            .all(|(a, b)| a.to_bits() == b.to_bits())
    }
}

/// The sums over a rotor's points in the one order every form takes: point `p` into
/// accumulator `p % 2`, the two added at the end (two chains, so the vectorised far field
/// keeps a lane each).
#[derive(Default)]
struct PointSums {
    v: [f64; 2],
    w: [f64; 2],
}

impl PointSums {
    /// Adds point `p`'s `v` and, FLORIS's `W = where(W >= 0, W, 0)` after summing the
    /// vortices, its `max(w, 0)`.
    #[inline(always)]
    fn add(&mut self, p: usize, v: f64, w: f64) {
        self.v[p % 2] += v;
        self.w[p % 2] += w.max(0.0);
    }

    #[inline(always)]
    fn total(&self) -> (f64, f64) {
        (self.v[0] + self.v[1], self.w[0] + self.w[1])
    }
}

impl Vortices {
    /// The vortices of `s` yawed by `yaw_rad` (the set-point, not the effective yaw: FLORIS's
    /// `calculate_transverse_velocity` takes `yaw_angle_i`).
    pub fn new(s: &VortexSource, yaw_rad: f64) -> Self {
        let (g_top, g_bottom, g_rot) = circulations(s);
        let sc = yaw_rad.sin() * yaw_rad.cos();
        let eps = EPS_GAIN * s.rotor_diameter_m;
        let eps2 = eps * eps;
        let (hh, r) = (s.hub_height_m, s.rotor_diameter_m / 2.0);
        let (top, bottom) = (sc * g_top, sc * g_bottom);
        let height_m = [hh, hh + r, hh - r];
        Self {
            g_eps2: [g_rot, top, bottom].map(|g| g / (2.0 * PI) * eps2),
            height_m,
            minus_two_h_m: height_m.map(|h| -2.0 * h),
            four_h_m: height_m.map(|h| 4.0 * h),
            active: if top == 0.0 && bottom == 0.0 { 1 } else { 3 },
            eps2,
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
            (1, true) => self.sums::<1, true>(dx_m, point_y_m, y_source_m, point_z_m, decay),
            (1, false) => self.sums::<1, false>(dx_m, point_y_m, y_source_m, point_z_m, decay),
            (_, true) => self.sums::<3, true>(dx_m, point_y_m, y_source_m, point_z_m, decay),
            (_, false) => self.sums::<3, false>(dx_m, point_y_m, y_source_m, point_z_m, decay),
        }
    }

    /// Pair `k`'s `(v, w)` at a point `y_loc` to the side and `p` (its heights) above, with
    /// `den_m2` the decay's denominator `a·dx + ε²`. `FAR`: the point is known to lie
    /// outside both cores. The one formula [`Self::sums`] and [`Self::grid_sums_at`] share,
    /// so that their sums have the same bits.
    #[inline(always)]
    fn pair<const FAR: bool>(
        &self,
        k: usize,
        y_loc: f64,
        y_loc_sq: f64,
        p: &PairPoint,
        den_m2: f64,
    ) -> (f64, f64) {
        let r1_sq = y_loc_sq + p.z1_sq;
        let r2_sq = y_loc_sq + p.z2_sq;
        let q = self.g_eps2[k] / (den_m2 * (r1_sq * r2_sq));
        let limit = CORE_SHAPE_ONE * self.eps2;
        if FAR || (r1_sq > limit && r2_sq > limit) {
            let v = (self.minus_two_h_m[k] * (y_loc_sq - p.z1_z2)) * q;
            let w = (y_loc * p.four_h_z) * q;
            (v, -w)
        } else {
            let c1 = core_shape(r1_sq, self.eps2);
            let c2 = core_shape(r2_sq, self.eps2);
            let v = (p.z1 * c1 * r2_sq - p.z2 * c2 * r1_sq) * q;
            let w = (y_loc * (c1 * r2_sq - c2 * r1_sq)) * q;
            (v, -w)
        }
    }

    /// [`Self::rotor_sums`] on an `n × n` grid of points, to the same bits: point `p = i·n + j`
    /// of the slices lies in column `i` (its `point_y_m` the same for every `j`) and row `j`
    /// (its `point_z_m` and `decay` those of point `j`) — the turbine grid's layout wherever
    /// the shear does not vary across the rotor. Other layouts must take
    /// [`Self::rotor_sums`]; grids other than 3 × 3 to 5 × 5 do so here. One rotor of
    /// [`Self::add_grid_sums`].
    pub fn rotor_sums_grid(
        &self,
        n: usize,
        dx_m: f64,
        point_y_m: &[f64],
        y_source_m: f64,
        point_z_m: &[f64],
        decay: &[f64],
    ) -> (f64, f64) {
        let rotors = GridRotors {
            x_m: &[dx_m],
            point_y_m,
            point_z_m,
            decay,
        };
        let (mut v, mut w) = ([0.0], [0.0]);
        self.add_grid_sums(n, (0.0, y_source_m), &rotors, &mut v, &mut w);
        (v[0], w[0])
    }

    /// [`Self::rotor_sums_grid`] of every rotor of `rotors` (a source at `(x, y)`
    /// `source_m`, `dx` = the rotor's x − the source's), added to `v_sum_mps[r]` and
    /// `w_sum_mps[r]`: the same bits as one call per rotor. The factors of a row (each pair's
    /// heights) are computed once for every rotor with the same row heights, those of a
    /// column and the decay's once per rotor instead of at every point (near a core, the core
    /// shape's exponential stays per point): the GCH terms' cost is this function.
    pub fn add_grid_sums(
        &self,
        n: usize,
        source_m: (f64, f64),
        rotors: &GridRotors<'_>,
        v_sum_mps: &mut [f64],
        w_sum_mps: &mut [f64],
    ) {
        let count = rotors.x_m.len();
        let np = n * n;
        let grid = [rotors.point_y_m, rotors.point_z_m, rotors.decay]
            .iter()
            .all(|s| s.len() == count * np)
            && v_sum_mps.len() == count
            && w_sum_mps.len() == count;
        // Fixed grid sizes, so that the row and column factors stay in registers.
        let out = (v_sum_mps, w_sum_mps);
        // `C`: two-point chunks.
        match (grid, self.active, n) {
            (true, 1, 3) => self.add_grid::<1, 3, 5>(source_m, rotors, out),
            (true, 1, 4) => self.add_grid::<1, 4, 8>(source_m, rotors, out),
            (true, 1, 5) => self.add_grid::<1, 5, 13>(source_m, rotors, out),
            (true, 3, 3) => self.add_grid::<3, 3, 5>(source_m, rotors, out),
            (true, 3, 4) => self.add_grid::<3, 4, 8>(source_m, rotors, out),
            (true, 3, 5) => self.add_grid::<3, 5, 13>(source_m, rotors, out),
            _ => {
                let points = rotors.point_y_m.len() / count.max(1);
                self.add_rotor_sums(points, source_m, rotors, out.0, out.1);
            }
        }
    }

    /// [`Self::add_grid_sums`] or [`Self::add_rotor_sums`], as `layout` says.
    pub fn add_sums(
        &self,
        layout: RotorLayout,
        source_m: (f64, f64),
        rotors: &GridRotors<'_>,
        v_sum_mps: &mut [f64],
        w_sum_mps: &mut [f64],
    ) {
        match layout {
            RotorLayout::Grid(n) => self.add_grid_sums(n, source_m, rotors, v_sum_mps, w_sum_mps),
            RotorLayout::Points(np) => {
                self.add_rotor_sums(np, source_m, rotors, v_sum_mps, w_sum_mps)
            }
        }
    }

    /// [`Self::rotor_sums`] of every rotor of `rotors` (`points` points each, any layout),
    /// added as in [`Self::add_grid_sums`].
    pub fn add_rotor_sums(
        &self,
        points: usize,
        (x_source_m, y_source_m): (f64, f64),
        rotors: &GridRotors<'_>,
        v_sum_mps: &mut [f64],
        w_sum_mps: &mut [f64],
    ) {
        for (r, (v_sum, w_sum)) in v_sum_mps.iter_mut().zip(w_sum_mps.iter_mut()).enumerate() {
            let p = r * points..(r + 1) * points;
            let (v, w) = self.rotor_sums(
                rotors.x_m[r] - x_source_m,
                &rotors.point_y_m[p.clone()],
                y_source_m,
                &rotors.point_z_m[p.clone()],
                &rotors.decay[p],
            );
            *v_sum += v;
            *w_sum += w;
        }
    }

    /// [`Self::add_grid_sums`] on `N × N` grids (in `C` chunks of two points).
    #[inline(always)]
    fn add_grid<const K: usize, const N: usize, const C: usize>(
        &self,
        (x_source_m, y_source_m): (f64, f64),
        rotors: &GridRotors<'_>,
        (v_sum_mps, w_sum_mps): (&mut [f64], &mut [f64]),
    ) {
        debug_assert_eq!(C, (N * N).div_ceil(2));
        let np = N * N;
        let mut lanes: Option<FarLanes<K, N, C>> = None;
        for (r, (v_sum, w_sum)) in v_sum_mps.iter_mut().zip(w_sum_mps.iter_mut()).enumerate() {
            let dx_m = rotors.x_m[r] - x_source_m;
            let points = r * np..(r + 1) * np;
            let (point_y_m, point_z_m, decay) = (
                &rotors.point_y_m[points.clone()],
                &rotors.point_z_m[points.clone()],
                &rotors.decay[points],
            );
            debug_assert!((0..np).all(|p| {
                point_y_m[p].to_bits() == point_y_m[p / N * N].to_bits()
                    && point_z_m[p].to_bits() == point_z_m[p % N].to_bits()
                    && decay[p].to_bits() == decay[p % N].to_bits()
            }));
            // FLORIS's mask: nothing upstream.
            let (v, w) = if dx_m < 0.0 {
                (0.0, 0.0)
            } else {
                let mut y_loc = [0.0; N];
                for (iy, y) in y_loc.iter_mut().enumerate() {
                    *y = point_y_m[iy * N] - y_source_m + NUM_EPS;
                }
                // `rotor_sums`'s far test (a NaN offset counts as far in both).
                if y_loc.iter().any(|y| y.abs() <= self.far_m) {
                    self.near_grid_sums::<K, N>(dx_m, y_loc, point_z_m, decay)
                } else {
                    let rows = lanes.get_or_insert_with(|| FarLanes::new(self, point_z_m));
                    if !rows.holds(point_z_m) {
                        *rows = FarLanes::new(self, point_z_m);
                    }
                    self.far_grid_sums(dx_m, y_loc, decay, rows)
                }
            };
            *v_sum += v;
            *w_sum += w;
        }
    }

    /// One `N × N` rotor's sums with points near a core: [`Self::sums`] with the row and
    /// column factors hoisted, the core shape per point.
    #[inline(always)]
    fn near_grid_sums<const K: usize, const N: usize>(
        &self,
        dx_m: f64,
        y_loc: [f64; N],
        point_z_m: &[f64],
        decay: &[f64],
    ) -> (f64, f64) {
        let mut den = [0.0; N];
        let mut rows = [[PairPoint::default(); K]; N];
        for iz in 0..N {
            den[iz] = decay[iz] * dx_m + self.eps2;
            for (k, p) in rows[iz].iter_mut().enumerate() {
                *p = PairPoint::new(self, k, point_z_m[iz] + NUM_EPS);
            }
        }
        let mut sums = PointSums::default();
        for (iy, y_loc) in y_loc.into_iter().enumerate() {
            let y_loc_sq = y_loc * y_loc;
            for iz in 0..N {
                let (mut v, mut w) = (0.0, 0.0);
                for (k, p) in rows[iz].iter().enumerate() {
                    let (pv, pw) = self.pair::<false>(k, y_loc, y_loc_sq, p, den[iz]);
                    v += pv;
                    w += pw;
                }
                sums.add(iy * N + iz, v, w);
            }
        }
        sums.total()
    }

    /// One `N × N` rotor's sums outside every core: `pair::<true>` on two points at a time
    /// (SIMD lanes, the operations of the scalar form lane by lane), each lane summed in
    /// [`PointSums`]'s order.
    #[inline(always)]
    fn far_grid_sums<const K: usize, const N: usize, const C: usize>(
        &self,
        dx_m: f64,
        y_loc: [f64; N],
        decay: &[f64],
        rows: &FarLanes<K, N, C>,
    ) -> (f64, f64) {
        let (dx, eps2) = (f64x2::splat(dx_m), f64x2::splat(self.eps2));
        let (mut sum_v, mut sum_w) = (f64x2::ZERO, f64x2::ZERO);
        for c in 0..C {
            let p = [2 * c, (2 * c + 1).min(N * N - 1)];
            let y = two_lanes(p.map(|p| y_loc[p / N]));
            let den = two_lanes(p.map(|p| decay[p % N])) * dx + eps2;
            let y_sq = y * y;
            let (mut v, mut w) = (f64x2::ZERO, f64x2::ZERO);
            for k in 0..K {
                // `pair::<true>`, operation for operation.
                let r1_sq = y_sq + rows.z1_sq[k][c];
                let r2_sq = y_sq + rows.z2_sq[k][c];
                let q = f64x2::splat(self.g_eps2[k]) / (den * (r1_sq * r2_sq));
                v += (f64x2::splat(self.minus_two_h_m[k]) * (y_sq - rows.z1_z2[k][c])) * q;
                w += -((y * rows.four_h_z[k][c]) * q);
            }
            // `max` with a constant 0: no NaN to choose around on x86 (`f64::max`'s NaN rule
            // is what maxpd does with 0 second).
            let w = w.fast_max(f64x2::ZERO);
            if 2 * c + 1 < N * N {
                sum_v += v;
                sum_w += w;
            } else {
                // The last chunk's second lane repeats a point: masked out (× 0 adds ±0).
                let first = two_lanes([1.0, 0.0]);
                sum_v += v * first;
                sum_w += w * first;
            }
        }
        let ([v0, v1], [w0, w1]) = (sum_v.to_array(), sum_w.to_array());
        (v0 + v1, w0 + w1)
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
        let mut sums = PointSums::default();
        let points = point_y_m.iter().zip(point_z_m).zip(decay);
        for (p, ((&y, &z), &a)) in points.enumerate() {
            // FLORIS: decay = ε² / (4 ν dx / U∞ + ε²), with `a` = 4ν/U∞.
            let den = a * dx_m + self.eps2;
            let y_loc = y - y_source_m + NUM_EPS;
            let y_loc_sq = y_loc * y_loc;
            let (mut v, mut w) = (0.0, 0.0);
            for k in 0..K {
                let p = PairPoint::new(self, k, z + NUM_EPS);
                let (pv, pw) = self.pair::<FAR>(k, y_loc, y_loc_sq, &p, den);
                v += pv;
                w += pw;
            }
            sums.add(p, v, w);
        }
        sums.total()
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
            shear_speed_ratios: shear_speed_ratios(126.0, 90.0, 0.12),
        }
    }

    /// The far-field shortcut and the zero-circulation skip give the sums of the plain
    /// six-vortex evaluation (to rounding), and nothing flows upstream.
    #[test]
    fn rotor_sums_equal_the_plain_sum_and_vanish_upstream() {
        let src = source();
        // FLORIS's form: six vortices one by one, each with its core shape, the decay a
        // separate factor.
        let plain = |yaw_deg: f64, dx: f64, ys: &[f64], zs: &[f64], a: &[f64]| {
            let (g_top, g_bottom, g_rot) = circulations(&src);
            let sc = f64::to_radians(yaw_deg).sin() * f64::to_radians(yaw_deg).cos();
            let (hh, r) = (src.hub_height_m, src.rotor_diameter_m / 2.0);
            let g = [
                g_rot,
                -g_rot,
                sc * g_top,
                -sc * g_top,
                sc * g_bottom,
                -sc * g_bottom,
            ];
            let offset = [-hh, hh, -(hh + r), hh + r, -(hh - r), hh - r];
            let eps2 = (EPS_GAIN * src.rotor_diameter_m).powi(2);
            let (mut sv, mut sw) = (0.0, 0.0);
            for ((&y, &z), &a) in ys.iter().zip(zs).zip(a) {
                let d = eps2 / (a * dx + eps2);
                let (mut pv, mut pw) = (0.0, 0.0);
                for k in 0..6 {
                    let zl = z + offset[k] + NUM_EPS;
                    let yl = y + NUM_EPS;
                    let r2 = yl * yl + zl * zl;
                    let f = g[k] * (1.0 - (-r2 / eps2).exp()) * d / (2.0 * PI * r2);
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
            assert_eq!(v.active, if yaw_deg == 0.0 { 1 } else { 3 });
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
                    let (pv, pw) = plain(yaw_deg, dx, &ys, &zs, &a);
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
                shear_speed_ratios: shear_speed_ratios(d, hub_over_d * d, 0.12),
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

    /// The batch form adds, rotor by rotor, the bits of one `rotor_sums_grid` call per
    /// rotor — with rotors of other heights between (the shared row factors recomputed and
    /// recomputed back), upstream rotors (nothing added) and rotors near and far from the
    /// cores — and the non-grid batch those of `rotor_sums`.
    #[test]
    fn add_grid_sums_adds_each_rotors_sums() {
        let src = source();
        let hubs = [90.0, 90.0, 119.0, 90.0, 90.0, 119.0, 119.0, 90.0];
        let dys = [0.0, 40.0, 190.0, 300.0, -630.0, 2500.0, -80.0, 1200.0];
        let xs = [-10.0, 0.0, 630.0, 900.0, 1260.0, 2000.0, 3000.0, 6000.0];
        for yaw_deg in [0.0, 20.0] {
            let v = Vortices::new(&src, f64::to_radians(yaw_deg));
            for n in [3, 4, 5] {
                let (mut ys, mut zs, mut a) = (vec![], vec![], vec![]);
                for (&hub, &dy) in hubs.iter().zip(&dys) {
                    let [y, z, d] = grid_rotor(n, dy, 126.0, hub);
                    ys.extend(y);
                    zs.extend(z);
                    a.extend(d);
                }
                let rotors = GridRotors {
                    x_m: &xs,
                    point_y_m: &ys,
                    point_z_m: &zs,
                    decay: &a,
                };
                let start = [0.25; 8];
                let (mut v_sum, mut w_sum) = (start, start);
                v.add_grid_sums(n, (0.0, 0.0), &rotors, &mut v_sum, &mut w_sum);
                let (mut v_flat, mut w_flat) = (start, start);
                v.add_rotor_sums(n * n, (0.0, 0.0), &rotors, &mut v_flat, &mut w_flat);
                for r in 0..xs.len() {
                    let p = r * n * n..(r + 1) * n * n;
                    let (sv, sw) = v.rotor_sums_grid(
                        n,
                        xs[r],
                        &ys[p.clone()],
                        0.0,
                        &zs[p.clone()],
                        &a[p.clone()],
                    );
                    let (fv, fw) = v.rotor_sums(xs[r], &ys[p.clone()], 0.0, &zs[p.clone()], &a[p]);
                    assert_eq!(
                        v_sum[r].to_bits(),
                        (0.25 + sv).to_bits(),
                        "{yaw_deg} {n} {r}"
                    );
                    assert_eq!(
                        w_sum[r].to_bits(),
                        (0.25 + sw).to_bits(),
                        "{yaw_deg} {n} {r}"
                    );
                    assert_eq!(
                        v_flat[r].to_bits(),
                        (0.25 + fv).to_bits(),
                        "{yaw_deg} {n} {r}"
                    );
                    assert_eq!(
                        w_flat[r].to_bits(),
                        (0.25 + fw).to_bits(),
                        "{yaw_deg} {n} {r}"
                    );
                    assert_eq!(sv.to_bits(), fv.to_bits(), "{yaw_deg} {n} {r}");
                    if xs[r] < 0.0 {
                        assert_eq!((sv, sw), (0.0, 0.0));
                    } else {
                        assert!(sv != 0.0, "{yaw_deg} {n} {r}");
                    }
                }
            }
        }
    }

    /// The wake-added yaw from the cached shape equals FLORIS's `wake_added_yaw`, which
    /// evaluates each vortex's induced speed (circulation included) at every point, to
    /// rounding.
    #[test]
    fn wake_added_yaw_from_the_shape_is_floriss() {
        let src = source();
        let (d, hh) = (src.rotor_diameter_m, src.hub_height_m);
        let [ys, zs, _] = grid_rotor(3, 0.0, d, hh);
        let points = || ys.iter().copied().zip(zs.iter().copied());
        let shape = OwnVortexShape::new(d, hh, points());
        let floris = |mean_v: f64| {
            let (g_top, g_bottom, g_rot) = circulations(&src);
            let eps2 = (EPS_GAIN * d).powi(2);
            let (mut top, mut bottom, mut core) = (0.0, 0.0, 0.0);
            for (dy, z) in points() {
                let y = dy + NUM_EPS;
                top += spanwise(g_top, y, z - (hh + d / 2.0) + NUM_EPS, eps2);
                bottom += spanwise(g_bottom, y, z - (hh - d / 2.0) + NUM_EPS, eps2);
                core += spanwise(g_rot, y, z - hh + NUM_EPS, eps2);
            }
            let n = ys.len() as f64;
            let val = (2.0 * (mean_v - core / n) / (top / n + bottom / n)).clamp(-1.0, 1.0);
            (0.5 * val.asin()).to_degrees()
        };
        for mean_v in [-2.0, -0.3, 0.0, 0.05, 0.4, 3.0] {
            let ours = wake_added_yaw_deg(&src, &shape, mean_v);
            let theirs = floris(mean_v);
            assert!(
                (ours - theirs).abs() <= 1e-12 * theirs.abs().max(1.0),
                "{mean_v}: {ours} {theirs}"
            );
        }
        assert!(wake_added_yaw_deg(&src, &shape, 0.4).abs() > 0.1);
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
