//! Single-wake physics: the scalar functions of one turbine's wake at one point.
//!
//! This is the one place the wake equations live. The steady farm solver ([`crate::FarmEvaluator`])
//! and the dynamic simulator (`wake-dyn-sim`) both call these functions, so both give FLORIS's
//! numbers. Each model kind has a submodule with a trait (the interface another model plugs
//! into) and an enum keyed by FLORIS's `model_strings` (`gauss`, `jensen`, `crespo_hernandez`, `sosfs`, …):
//!
//! | kind | trait | enum | FLORIS 4.7 source |
//! |---|---|---|---|
//! | velocity deficit | [`velocity::VelocityDeficit`] | [`velocity::VelocityModel`] | `core/wake_velocity/{gauss,jensen,turboparkgauss,empirical_gauss,cumulative_gauss_curl,turbopark,none}.py` |
//! | deflection | [`deflection::Deflection`] | [`deflection::DeflectionModel`] | `core/wake_deflection/{gauss,jimenez,empirical_gauss,none}.py` |
//! | added turbulence | [`turbulence::AddedTurbulence`] | [`turbulence::TurbulenceModel`] | `core/wake_turbulence/{crespo_hernandez,wake_induced_mixing,none}.py` |
//! | superposition | [`combination::Combination`] | [`combination::CombinationModel`] | `core/wake_combination/{sosfs,fls,max}.py` |
//!
//! The empirical Gauss family (`empirical_gauss` velocity and deflection, `wake_induced_mixing`
//! turbulence) goes together and runs on FLORIS's own `empirical_gauss_solver`, which books a
//! wake-induced mixing per turbine (`WakeSource::wake_induced_mixing`) instead of raising the
//! TI, and deflects wakes vertically by the rotor tilt
//! ([`deflection::Deflection::vertical_deflection_m`]).
//!
//! `cc` and `turbopark` are not single wakes at a point (a `cc` wake's amplitude depends on the
//! wakes before it, a `turbopark` deficit is already a rotor average): their scalar functions
//! live in [`velocity::cc`] and [`velocity::turbopark`], their farm solvers in `solver::cc` and
//! `solver::turbopark` (FLORIS's `cc_solver`, `turbopark_solver`), and through
//! [`velocity::VelocityDeficit`] they act as `none`.
//!
//! The Gauss-Curl Hybrid terms are solver options in FLORIS (`wake.enable_*`), not a model
//! kind: their physics is [`gch`], switched by [`crate::FarmModel::gch`].
//!
//! # Frames and how to call them
//!
//! Everything is in the wind frame (docs/conventions.md): `dx_m` downstream of the source's hub,
//! `dy_m` to the left looking downwind, `dz_m` up, all relative to the source's hub. A wake
//! evaluation at a point is
//!
//! 1. `p = velocity.prepare(&source)` and `q = deflection.prepare(&source)` — once per source
//!    (they depend only on [`WakeSource`]);
//! 2. `delta = deflection.deflection_m(&q, dx_m)` — the lateral wake-centre offset at `dx_m`;
//! 3. `fraction = velocity.deficit_fraction(&p, dx_m, dy_m - delta, dz_m)` — the deficit as a
//!    fraction of the free-stream speed at the point; the deficit in m/s is
//!    `fraction * free_stream_mps` (FLORIS multiplies by `u_initial` at the point);
//! 4. combine deficits of several sources with `combination.combine(total, deficit)`;
//!    the speed is `free_stream_mps - total`.
//!
//! [`WakeModel::deficit_mps`] does 1–3 in one call. The wake-added turbulence of a source at a
//! point `dx_m` downstream is `turbulence.added_ti(&source, dx_m)`; FLORIS's solver then scales it
//! by the wake's area overlap with the rotor and limits it laterally (2 D) and downstream (15 D);
//! those farm-level rules are the small functions of [`turbulence`] (e.g.
//! [`turbulence::overlap_scaled`]), which the solver and the dynamic simulator both call.

pub mod combination;
pub mod deflection;
pub mod gch;
pub mod turbulence;
pub mod velocity;

use crate::error::{FlorisError, Result};

/// The state of a wake-shedding turbine that the wake models need.
///
/// Build it from the turbine's operating point ([`crate::turbine::Turbine::operating_point`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WakeSource {
    /// Rotor diameter D.
    pub rotor_diameter_m: f64,
    /// FLORIS's `ct_i`: the operation model's thrust coefficient, which for `cosine-loss` is
    /// already `Ct(v)·cos(yaw)`. (The Gauss models multiply by `cos(yaw)` once more where
    /// FLORIS does.)
    pub thrust_coefficient: f64,
    /// FLORIS's `axial_induction_i` (used by the added-turbulence model).
    pub axial_induction: f64,
    /// Yaw misalignment, FLORIS sign (positive deflects the wake toward −y').
    pub yaw_rad: f64,
    /// The turbulence intensity at the source that sets the wake's expansion (FLORIS's
    /// `turbulence_intensity_i`: ambient TI combined with wake-added TI from upstream).
    pub turbulence_intensity: f64,
    /// The ambient (free-stream) turbulence intensity, which the Crespo–Hernández model takes.
    pub ambient_turbulence_intensity: f64,
    /// Hub height (m) above the ground (`turboparkgauss` places its ground image from it).
    pub hub_height_m: f64,
    /// Rotor tilt (rad, positive tilted back): FLORIS's `tilt_angle_i`, which only the
    /// `empirical_gauss` models take (the other models ignore it).
    pub tilt_rad: f64,
    /// The source's wake-induced mixing (FLORIS's `mixing_i`), booked by the empirical Gauss
    /// solver; 0 for, and ignored by, the other models.
    pub wake_induced_mixing: f64,
}

#[cfg(test)]
impl WakeSource {
    /// The models' unit tests' source: a 126 m rotor on a 90 m hub at Ct 0.76, a = 0.25 and
    /// 6 % TI, with the given yaw, tilt and wake-induced mixing.
    pub(crate) fn test_126m(yaw_deg: f64, tilt_deg: f64, mixing: f64) -> Self {
        Self {
            rotor_diameter_m: 126.0,
            thrust_coefficient: 0.76,
            axial_induction: 0.25,
            yaw_rad: yaw_deg.to_radians(),
            turbulence_intensity: 0.06,
            ambient_turbulence_intensity: 0.06,
            hub_height_m: 90.0,
            tilt_rad: tilt_deg.to_radians(),
            wake_induced_mixing: mixing,
        }
    }
}

/// The four model kinds together, with FLORIS's names and defaults.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct WakeModel {
    /// `model_strings.velocity_model`.
    pub velocity: velocity::VelocityModel,
    /// `model_strings.deflection_model`.
    pub deflection: deflection::DeflectionModel,
    /// `model_strings.turbulence_model`.
    pub turbulence: turbulence::TurbulenceModel,
    /// `model_strings.combination_model`.
    pub combination: combination::CombinationModel,
}

impl WakeModel {
    /// The velocity deficit (m/s) of `source`'s wake at a point `(dx_m, dy_m, dz_m)` relative
    /// to its hub, where the undisturbed speed is `free_stream_mps`. Includes the deflection.
    pub fn deficit_mps(
        &self,
        source: &WakeSource,
        dx_m: f64,
        dy_m: f64,
        dz_m: f64,
        free_stream_mps: f64,
    ) -> f64 {
        use deflection::Deflection;
        use velocity::VelocityDeficit;
        let q = self.deflection.prepare(source);
        let delta = self.deflection.deflection_m(&q, dx_m);
        let delta_z = self.deflection.vertical_deflection_m(&q, dx_m);
        let p = self.velocity.prepare(source);
        self.velocity
            .deficit_fraction(&p, dx_m, dy_m - delta, dz_m - delta_z)
            * free_stream_mps
    }

    /// The lateral wake-centre offset y' (m) of `source`'s wake at `dx_m` downstream.
    pub fn deflection_m(&self, source: &WakeSource, dx_m: f64) -> f64 {
        use deflection::Deflection;
        let q = self.deflection.prepare(source);
        self.deflection.deflection_m(&q, dx_m)
    }

    /// This model with the wake expansion rates `ka`, `kb` of its `gauss` velocity and `gauss`
    /// deflection models (whichever are in use) multiplied by `scale`; the other models have no
    /// such rates and are returned as they are. `scale` 1 changes no bit.
    pub fn with_expansion_scale(mut self, scale: f64) -> Self {
        if let velocity::VelocityModel::Gauss(m) = &mut self.velocity {
            m.ka *= scale;
            m.kb *= scale;
        }
        if let deflection::DeflectionModel::Gauss(m) = &mut self.deflection {
            m.ka *= scale;
            m.kb *= scale;
        }
        self
    }

    /// Whether [`Self::with_expansion_scale`] acts on this model: its velocity or deflection
    /// model is `gauss`.
    pub fn has_expansion_rates(&self) -> bool {
        matches!(self.velocity, velocity::VelocityModel::Gauss(_))
            || matches!(self.deflection, deflection::DeflectionModel::Gauss(_))
    }

    /// Checks every parameter is finite (and positive where it must be).
    pub fn validate(&self) -> Result<()> {
        self.velocity.validate()?;
        self.deflection.validate()?;
        self.turbulence.validate()
    }

    /// The empirical Gauss models go together: FLORIS's `empirical_gauss_solver` calls the
    /// deflection and turbulence models with the family's own arguments, and the sequential
    /// solver calls them with the others' (either way FLORIS fails with a TypeError). The
    /// error names the first model out of the family, `prefix` before its option.
    pub(crate) fn check_family(&self, prefix: &str) -> Result<()> {
        let velocity = matches!(self.velocity, velocity::VelocityModel::EmpiricalGauss(_));
        let deflection = matches!(
            self.deflection,
            deflection::DeflectionModel::EmpiricalGauss(_)
        );
        let turbulence = matches!(
            self.turbulence,
            turbulence::TurbulenceModel::WakeInducedMixing(_)
        );
        if !(velocity || deflection || turbulence) {
            return Ok(());
        }
        for (option, value, member) in [
            ("velocity_model", self.velocity.name(), velocity),
            ("deflection_model", self.deflection.name(), deflection),
            ("turbulence_model", self.turbulence.name(), turbulence),
        ] {
            if !member {
                return Err(FlorisError::Unsupported {
                    option: format!("{prefix}{option}"),
                    value: value.into(),
                    hint: "the empirical Gauss family goes together: velocity empirical_gauss, \
                           deflection empirical_gauss, turbulence wake_induced_mixing (FLORIS's \
                           empirical_gauss_solver)",
                });
            }
        }
        Ok(())
    }

    /// `velocity/deflection/combination/turbulence` model strings, e.g. `gauss/gauss/sosfs/crespo_hernandez`.
    pub fn name(&self) -> String {
        format!(
            "{}/{}/{}/{}",
            self.velocity.name(),
            self.deflection.name(),
            self.combination.name(),
            self.turbulence.name()
        )
    }
}

pub(crate) fn check_param(model: &str, name: &str, value: f64) -> Result<()> {
    if value.is_finite() {
        Ok(())
    } else {
        Err(FlorisError::InvalidValue {
            field: format!("{model}.{name}"),
            value,
            reason: "must be finite",
        })
    }
}
