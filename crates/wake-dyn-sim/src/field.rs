//! The simulator's wind field at one instant: ambient inflow (mean with shear, travelling
//! events, frozen turbulence) minus the wakes of every OP chain. Lidars, rotors and flow
//! snapshots all sample it through here, so they see the same wind.

use floris_core::WakeModel;
use floris_core::WakeSource;
use floris_core::wake::combination::Combination;
use floris_core::wake::deflection::Deflection;
use floris_core::wake::gch::{self, GchTerms, VortexSource, Vortices};
use floris_core::wake::velocity::{LateralReach, VelocityDeficit};

use crate::chain::{Chain, ChainPosition, OpState};
use crate::drift::TravellingDrift;
use crate::inflow::{MeanWind, MeanWindSeries, TravellingEvent};
use crate::meander::MeanderProfile;
use crate::turbulence::TurbulenceField;
use floris_core::wake::velocity::VelocitySlice;

/// `ln(1e17)`: where a wake's deficit fraction at a point is surely below `exp(−this)` =
/// 1e-17, the wake is left out there without evaluating it. Its deficit is then below 1e-17 of
/// the speed, under half an ulp of it (≥ 1.1e-16 relative): subtracted alone it leaves the
/// speed's bits unchanged, and combined by root-sum-square with a deficit 1e8 times larger
/// it vanishes below that one's ulp; only where every deficit at a point is below ≈ 1e-9 of
/// the speed can the result move, by rounding. It never reaches the 0.05 m/s overlap
/// threshold of the added TI either. The steady solver skips at 1e-12 (floris-core's
/// `LN_INV_SKIP_TOLERANCE`); this one is stricter so the study's numbers keep their digits.
pub(crate) const LN_INV_NEGLIGIBLE: f64 = 39.14394658089878;

/// A chain's wake at a located point: its cross-section there and the point's lateral offset
/// from the deflected centre; the deficit fraction at any height is one exponential away.
#[derive(Debug, Clone, Copy)]
pub(crate) struct LocatedWake {
    slice: VelocitySlice,
    /// Lateral offset of the point from the deflected wake centre (m).
    dy_m: f64,
    hub_height_m: f64,
}

/// The mean wind now, with its frame vectors.
#[derive(Debug, Clone, Copy)]
pub(crate) struct MeanNow {
    pub speed_mps: f64,
    /// Meteorological direction (rad).
    pub direction_rad: f64,
    /// Unit vector downwind (x' of the wind frame).
    pub unit: [f64; 2],
    /// Unit vector to the left looking downwind (y').
    pub normal: [f64; 2],
}

impl MeanNow {
    pub(crate) fn new(mean: MeanWind) -> Self {
        let unit = mean.flow_unit();
        Self {
            speed_mps: mean.speed_mps,
            direction_rad: mean.direction_deg.to_radians(),
            unit,
            normal: [-unit[1], unit[0]],
        }
    }
}

/// A wake-shedding turbine as the field sees it.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Shedder {
    pub rotor_diameter_m: f64,
    pub hub_height_m: f64,
    /// Tip-speed ratio (the circulation of GCH's wake-rotation vortex).
    pub tsr: f64,
}

/// Most points in a column of a rotor grid: floris-core's largest n of the n×n grid.
const MAX_COLUMN_POINTS: usize = floris_core::grid::MAX_TURBINE_GRID_POINTS;

/// Everything that makes the wind at a point.
#[derive(Debug, Clone)]
pub(crate) struct WindField {
    pub wake: WakeModel,
    /// The Gauss-Curl Hybrid terms on (floris-core's `gch`; all off: the classic model).
    pub gch: GchTerms,
    pub ambient_ti: f64,
    pub wind_shear: f64,
    pub reference_height_m: f64,
    pub series: MeanWindSeries,
    pub events: Vec<TravellingEvent>,
    /// The direction drift entering at the inflow boundary, if any.
    pub drift: Option<TravellingDrift>,
    pub turbulence: Option<TurbulenceField>,
    /// The meandering frame ([`crate::turbulence::Meander::WakeScale`]): σ_m(x) of the
    /// chains; the OPs then move with the wake-scale turbulence and the wakes are the
    /// instantaneous ones. `None`: chains move with the point turbulence and carry the steady
    /// wake (laminar, or [`crate::turbulence::Meander::Point`]).
    pub meander: Option<MeanderProfile>,
    /// Scales the deflection of every wake (`SimConfig::deflection_scale`).
    pub deflection_scale: f64,
    /// How far the frozen turbulence has been carried by the mean wind (m, ground frame).
    pub turbulence_offset_m: [f64; 2],
    /// The turbulence field's axes in the ground frame: along and across the mean wind at
    /// t = 0.
    pub turbulence_axes: [[f64; 2]; 2],
    pub time_s: f64,
    pub mean: MeanNow,
    pub shedders: Vec<Shedder>,
    pub chains: Vec<Chain>,
    /// Skip wakes that cannot reach a point (see [`LN_INV_NEGLIGIBLE`]); off only to test
    /// that skipping changes nothing.
    pub prune: bool,
    /// The downstream distance up to which each OP's deflection bound holds (m): beyond it no
    /// wake is skipped.
    pub deflection_bound_distance_m: f64,
}

impl WindField {
    /// The power-law shear factor (z / z_ref)^α.
    #[inline]
    pub fn shear_factor(&self, z_m: f64) -> f64 {
        (z_m / self.reference_height_m).powf(self.wind_shear)
    }

    /// The ambient (wake-free) wind vector at `p` (ground frame, m/s) for a shear factor.
    #[inline]
    pub fn ambient_mps(&self, p: [f64; 2], shear_factor: f64) -> [f64; 2] {
        self.ambient_sampled(p, shear_factor, TurbulenceField::sample)
    }

    /// The wind that carries the OPs at `p`: the ambient wind, with the wake-scale
    /// turbulence in the meandering frame.
    #[inline]
    pub fn advection_mps(&self, p: [f64; 2], shear_factor: f64) -> [f64; 2] {
        if self.meander.is_some() {
            self.ambient_sampled(p, shear_factor, TurbulenceField::sample_meander)
        } else {
            self.ambient_mps(p, shear_factor)
        }
    }

    /// The ambient wind at `p` without the turbulence: mean with shear, turned by the
    /// direction drift, and the events (what the wakes' yaw is taken against in the
    /// meandering frame).
    #[inline]
    pub fn resolved_mps(&self, p: [f64; 2], shear_factor: f64) -> [f64; 2] {
        let (along, cross) = self.resolved_along_cross(p, shear_factor);
        let (w, n) = (self.mean.unit, self.mean.normal);
        [along * w[0] + cross * n[0], along * w[1] + cross * n[1]]
    }

    /// [`Self::resolved_mps`] along and across the mean wind (m/s). The drift turns the mean
    /// with its shear (clockwise for δ > 0: to the right looking downwind); the events and
    /// the turbulence keep their frames.
    #[inline]
    fn resolved_along_cross(&self, p: [f64; 2], shear_factor: f64) -> (f64, f64) {
        let mut along = self.mean.speed_mps * shear_factor;
        let mut cross = 0.0;
        if let Some(d) = &self.drift {
            let (sin, cos) = d.at_deg(p, self.time_s).to_radians().sin_cos();
            cross = -along * sin;
            along *= cos;
        }
        for e in &self.events {
            let (a, c) = e.velocity_mps(p, self.time_s);
            along += a;
            cross += c;
        }
        (along, cross)
    }

    #[inline]
    fn ambient_sampled(
        &self,
        p: [f64; 2],
        shear_factor: f64,
        sample: impl Fn(&TurbulenceField, [f64; 2]) -> (f64, f64),
    ) -> [f64; 2] {
        let (mut along, mut cross) = self.resolved_along_cross(p, shear_factor);
        if let Some(t) = &self.turbulence {
            let r = [
                p[0] - self.turbulence_offset_m[0],
                p[1] - self.turbulence_offset_m[1],
            ];
            let [ex, ey] = self.turbulence_axes;
            let (u, v) = sample(
                t,
                [r[0] * ex[0] + r[1] * ex[1], r[0] * ey[0] + r[1] * ey[1]],
            );
            along += u;
            cross += v;
        }
        let (w, n) = (self.mean.unit, self.mean.normal);
        [along * w[0] + cross * n[0], along * w[1] + cross * n[1]]
    }

    /// The wake's cross-section at `distance_m` as the chains carry it: the steady one, or
    /// in the meandering frame the instantaneous one.
    #[inline]
    pub fn instantaneous(&self, steady: VelocitySlice, distance_m: f64) -> VelocitySlice {
        match &self.meander {
            Some(m) => m.instantaneous(steady, distance_m),
            None => steady,
        }
    }

    /// The wake source of chain `j` with the interpolated state `state`, as the velocity
    /// deficit takes it (see [`OpState`]).
    #[inline]
    pub fn source(&self, j: usize, state: &OpState) -> WakeSource {
        WakeSource {
            rotor_diameter_m: self.shedders[j].rotor_diameter_m,
            thrust_coefficient: state.thrust_coefficient,
            axial_induction: state.axial_induction,
            yaw_rad: state.yaw_rad,
            turbulence_intensity: state.turbulence_intensity,
            ambient_turbulence_intensity: self.ambient_ti,
            hub_height_m: self.shedders[j].hub_height_m,
            // Only the empirical Gauss models take these, and the simulator runs `gauss` only.
            tilt_rad: 0.0,
            wake_induced_mixing: 0.0,
        }
    }

    /// [`Self::source`] as the deflection takes it: at the effective yaw (GCH's secondary
    /// steering) and the TI before the yaw-added mixing, as in FLORIS's solver step.
    #[inline]
    pub fn deflection_source(&self, j: usize, state: &OpState) -> WakeSource {
        WakeSource {
            yaw_rad: state.effective_yaw_rad,
            turbulence_intensity: state.deflection_turbulence_intensity,
            ..self.source(j, state)
        }
    }

    /// Chain `j`'s turbine as a shedder of GCH vortices with the OP state `state`.
    #[inline]
    pub fn vortex_source(&self, j: usize, state: &OpState) -> VortexSource {
        VortexSource {
            rotor_diameter_m: self.shedders[j].rotor_diameter_m,
            hub_height_m: self.shedders[j].hub_height_m,
            thrust_coefficient: state.thrust_coefficient,
            axial_induction: state.axial_induction,
            tsr: self.shedders[j].tsr,
            rotor_average_velocity_mps: state.rotor_average_velocity_mps,
            u_inf_mps: state.u_inf_mps,
            shear_speed_ratios: gch::shear_speed_ratios(
                self.shedders[j].rotor_diameter_m,
                self.shedders[j].hub_height_m,
                self.wind_shear,
            ),
        }
    }

    /// GCH's transverse velocities at a column of rotor points: the sums (Σ v, Σ max(w, 0))
    /// (m/s, floris-core's [`Vortices::rotor_sums`]) that the vortices of chain `j`'s turbine
    /// in the state `state` induce at points `dx_m` downstream of it along the chain,
    /// `lateral_m` to the left of its centreline, at heights `z_m[p]` where the free stream's
    /// shear is `dudz_per_s[p]`. At most [`MAX_COLUMN_POINTS`] points.
    pub fn transverse_sums(
        &self,
        j: usize,
        state: &OpState,
        dx_m: f64,
        lateral_m: f64,
        z_m: &[f64],
        dudz_per_s: &[f64],
    ) -> (f64, f64) {
        if state.thrust_coefficient <= 0.0 {
            // A shut-down turbine (a fault) sheds no vortices.
            return (0.0, 0.0);
        }
        let n = z_m.len();
        let lambda = Vortices::mixing_lambda_m(self.shedders[j].rotor_diameter_m);
        let lateral = [lateral_m; MAX_COLUMN_POINTS];
        let mut decay = [0.0; MAX_COLUMN_POINTS];
        for ((a, &z), &dudz) in decay.iter_mut().zip(z_m).zip(dudz_per_s) {
            *a = gch::decay_coefficient(z, dudz, lambda, state.u_inf_mps);
        }
        // The set-point yaw, not the effective one (FLORIS's `calculate_transverse_velocity`).
        Vortices::new(&self.vortex_source(j, state), state.yaw_rad).rotor_sums(
            dx_m,
            &lateral[..n],
            0.0,
            z_m,
            &decay[..n],
        )
    }

    /// Chain `j`'s wake deflection `distance_m` downstream for the OP state `state` (m).
    #[inline]
    pub fn deflection_m(&self, j: usize, state: &OpState, distance_m: f64) -> f64 {
        let d = &self.wake.deflection;
        let delta = d.deflection_m(&d.prepare(&self.deflection_source(j, state)), distance_m);
        // × 1.0 (the default) is exact: the unscaled plant's deflection is the model's bit for bit.
        self.deflection_scale * delta
    }

    /// A bound on |deflection| of chain `j`'s wake for an OP with `state`, anywhere up to
    /// [`Self::deflection_bound_distance_m`] downstream (m): floris-core's bound, scaled as the
    /// deflection is, with a margin of a quarter (and 1 m) for the states interpolated between
    /// OPs, which lie between neighbours' states but need not give a deflection between theirs.
    pub fn op_deflection_bound_m(&self, j: usize, state: &OpState) -> f64 {
        let d = &self.wake.deflection;
        let bound = d.deflection_bound_m(
            &d.prepare(&self.deflection_source(j, state)),
            self.deflection_bound_distance_m,
        );
        let b = 1.25 * self.deflection_scale * bound + 1.0;
        if b.is_finite() { b } else { f64::INFINITY }
    }

    /// A bound on the lateral reach of chain `j`'s wake for an OP with `state`, about the
    /// deflected centre: floris-core's [`VelocityDeficit::lateral_reach`] at the tolerance
    /// [`LN_INV_NEGLIGIBLE`]. The meandering frame only narrows the cross-section
    /// (σ_i ≤ σ_y), so the steady wake's reach bounds the instantaneous one's.
    pub fn op_reach(&self, j: usize, state: &OpState) -> LateralReach {
        let v = &self.wake.velocity;
        v.lateral_reach(&v.prepare(&self.source(j, state)), LN_INV_NEGLIGIBLE)
    }

    /// Chain `j` located at `p` for the wind there: [`Chain::locate`], or with
    /// [`Self::prune`] [`Chain::locate_in_reach`], which leaves out only the points where
    /// [`Self::located_wake`] would say `None`.
    #[inline]
    pub fn locate_for_wind(&self, j: usize, p: [f64; 2]) -> Option<ChainPosition> {
        let chain = &self.chains[j];
        if self.prune {
            chain.locate_in_reach(p, self.deflection_bound_distance_m)
        } else {
            chain.locate(p)
        }
    }

    /// Chain `j`'s wake at the located point `at`, or `None` where it has none: upstream of
    /// the near-wake start, or (with [`Self::prune`]) laterally so far from the chain that the
    /// deficit fraction is below exp(−[`LN_INV_NEGLIGIBLE`]) at any height, whatever the
    /// deflection (bounded by the chain's [`Chain::deflection_bound_m`]). The cross-section
    /// is evaluated first (cheap); the deflection, the dearer part, only where it can matter.
    /// `fraction` of the result equals [`Self::deficit_fraction`] bit for bit.
    #[inline]
    pub fn located_wake(&self, j: usize, at: &ChainPosition) -> Option<LocatedWake> {
        if at.state.thrust_coefficient <= 0.0 {
            // Shed by a shut-down turbine (a fault): no thrust, no wake. (The near-wake
            // equations are 0/0 at Ct = 0.)
            return None;
        }
        let src = self.source(j, &at.state);
        let v = &self.wake.velocity;
        let slice = self.instantaneous(v.slice(&v.prepare(&src), at.distance_m)?, at.distance_m);
        if self.prune && at.distance_m <= self.deflection_bound_distance_m {
            // Any deficit model's fraction is at most its cross-section's lateral factor.
            let nearest_m = (at.lateral_m.abs() - self.chains[j].deflection_bound_m()).max(0.0);
            if v.slice_negligible(&slice, nearest_m, LN_INV_NEGLIGIBLE) {
                return None;
            }
        }
        let delta = self.deflection_m(j, &at.state, at.distance_m);
        Some(LocatedWake {
            slice,
            dy_m: at.lateral_m - delta,
            hub_height_m: self.shedders[j].hub_height_m,
        })
    }

    /// The deficit fraction of a [`LocatedWake`] at height `z_m`.
    #[inline]
    pub fn fraction(&self, wake: &LocatedWake, z_m: f64) -> f64 {
        self.wake
            .velocity
            .slice_fraction(&wake.slice, wake.dy_m, z_m - wake.hub_height_m)
    }

    /// The deficit fraction of chain `j`'s wake at a located point at height `z_m`, evaluated
    /// in full (the reference [`Self::located_wake`] is tested against).
    #[cfg(test)]
    pub fn deficit_fraction(&self, j: usize, at: &ChainPosition, z_m: f64) -> f64 {
        if at.state.thrust_coefficient <= 0.0 {
            // Shed by a shut-down turbine (a fault): no thrust, no wake. (The near-wake
            // equations are 0/0 at Ct = 0.)
            return 0.0;
        }
        let src = self.source(j, &at.state);
        let delta = self.deflection_m(j, &at.state, at.distance_m);
        let v = &self.wake.velocity;
        match v.slice(&v.prepare(&src), at.distance_m) {
            Some(s) => v.slice_fraction(
                &self.instantaneous(s, at.distance_m),
                at.lateral_m - delta,
                z_m - self.shedders[j].hub_height_m,
            ),
            None => 0.0,
        }
    }

    /// The wind vector at `p`, height `z_m`: ambient, slowed by the combined wakes along its
    /// own direction (m/s).
    pub fn wind_mps(&self, p: [f64; 2], z_m: f64) -> [f64; 2] {
        self.wind_among_mps(p, z_m, 0..self.chains.len())
    }

    /// [`Self::wind_mps`] with only the chains `candidates` (indices, ascending) taken: the
    /// same bits wherever the others are out of reach of `p` (what
    /// [`Chain::box_in_reach`] tells for a box around many points).
    #[inline]
    pub fn wind_among_mps(
        &self,
        p: [f64; 2],
        z_m: f64,
        candidates: impl IntoIterator<Item = usize>,
    ) -> [f64; 2] {
        let a = self.ambient_mps(p, self.shear_factor(z_m));
        let speed = (a[0] * a[0] + a[1] * a[1]).sqrt();
        if speed <= 0.0 {
            return a;
        }
        let mut total = 0.0;
        for j in candidates {
            // A chain out of reach adds no deficit: `combine(total, 0)` is `total` for every
            // combination model (sqrt(t²) = t in IEEE arithmetic).
            if let Some(at) = self.locate_for_wind(j, p) {
                let fraction = self
                    .located_wake(j, &at)
                    .map_or(0.0, |w| self.fraction(&w, z_m));
                total = self.wake.combination.combine(total, fraction * speed);
            }
        }
        let scale = (speed - total) / speed;
        [a[0] * scale, a[1] * scale]
    }

    /// The mean wind at the current time, and the drift ready to be read then.
    pub fn refresh_inflow(&mut self) {
        self.mean = MeanNow::new(self.series.at(self.time_s));
        if let Some(d) = &mut self.drift {
            d.advance_to(self.time_s);
        }
    }
}

/// The flow on a horizontal plane at one instant, ground frame.
#[derive(Debug, Clone, PartialEq)]
pub struct FlowSnapshot {
    /// Simulation time (s).
    pub time_s: f64,
    /// Grid x coordinates (m).
    pub x_m: Vec<f64>,
    /// Grid y coordinates (m).
    pub y_m: Vec<f64>,
    /// Height of the plane (m).
    pub z_m: f64,
    /// East component at (`x_m[i]`, `y_m[j]`), index `j * x_m.len() + i` (m/s).
    pub u_mps: Vec<f64>,
    /// North component, same layout (m/s).
    pub v_mps: Vec<f64>,
}

impl FlowSnapshot {
    /// Horizontal speed at every grid point, same layout (m/s).
    pub fn speed_mps(&self) -> Vec<f64> {
        self.u_mps
            .iter()
            .zip(&self.v_mps)
            .map(|(u, v)| u.hypot(*v))
            .collect()
    }
}
