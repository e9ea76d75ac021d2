//! Typed errors, one enum per fallible stage. Each variant names the field and the offending value.

use thiserror::Error;

/// Errors building or reading a model (transfer function, FRD, CSV/TOML input).
#[derive(Debug, Error, Clone, PartialEq)]
#[non_exhaustive]
pub enum ModelError {
    /// A coefficient, frequency or delay is NaN or infinite.
    #[error("{field}[{index}] = {value} is not finite")]
    NonFinite {
        /// Which field held the value (`num`, `den`, `delay_s`, `freq_hz`, ...).
        field: &'static str,
        /// Position of the value in its field.
        index: usize,
        /// The value.
        value: f64,
    },
    /// The denominator is empty or all zeros.
    #[error("den is zero (all {len} coefficients are 0)")]
    ZeroDenominator {
        /// Number of coefficients given.
        len: usize,
    },
    /// The numerator has higher degree than the denominator.
    #[error("improper transfer function: deg num = {num_degree} > deg den = {den_degree}")]
    Improper {
        /// Degree of the numerator.
        num_degree: usize,
        /// Degree of the denominator.
        den_degree: usize,
    },
    /// A negative input delay.
    #[error("delay_s = {0} is negative")]
    NegativeDelay(f64),
    /// A frequency-response table with no rows.
    #[error("{field} is empty")]
    Empty {
        /// Which table is empty.
        field: &'static str,
    },
    /// Frequencies that are not strictly increasing and positive.
    #[error("{field}[{index}] = {value} does not increase strictly (previous {previous})")]
    NonMonotone {
        /// Which axis.
        field: &'static str,
        /// Position of the offending value.
        index: usize,
        /// The value.
        value: f64,
        /// The value before it.
        previous: f64,
    },
    /// A frequency that is not positive.
    #[error("{field}[{index}] = {value} must be > 0")]
    NonPositiveFrequency {
        /// Which axis.
        field: &'static str,
        /// Position.
        index: usize,
        /// The value.
        value: f64,
    },
    /// Reading or parsing a file failed.
    #[error("{path}: {reason}")]
    Read {
        /// The file.
        path: String,
        /// What went wrong.
        reason: String,
    },
    /// A model read from a file is not a valid model.
    #[error("{path}: {what}: {error}")]
    InFile {
        /// The file.
        path: String,
        /// Which model of the file (`transfer function`, `weight ws`).
        what: &'static str,
        /// Why it is not valid.
        error: Box<ModelError>,
    },
    /// An eigenvalue computation (roots) failed to converge.
    #[error("eigenvalue computation failed for {what}")]
    Eigen {
        /// What was being computed.
        what: &'static str,
    },
    /// A requested Padé order of zero or above 10.
    #[error("pade order = {0} must be in 1..=10")]
    PadeOrder(usize),
}

/// Errors computing an H∞ norm.
#[derive(Debug, Error, Clone, PartialEq)]
#[non_exhaustive]
pub enum NormError {
    /// The system has a pole with non-negative real part: its H∞ norm is infinite / undefined.
    #[error("system is not stable: pole {re} + {im}j has Re >= 0")]
    Unstable {
        /// Real part of the offending pole.
        re: f64,
        /// Imaginary part of the offending pole.
        im: f64,
    },
    /// An underlying model error.
    #[error(transparent)]
    Model(#[from] ModelError),
    /// The iteration did not converge.
    #[error("H-infinity iteration did not converge after {0} steps")]
    NoConvergence(usize),
}

/// Errors from identification (step-response or FRD fits).
#[derive(Debug, Error, Clone, PartialEq)]
#[non_exhaustive]
pub enum IdentError {
    /// Data columns differ in length or are too short.
    #[error("{field} has {len} samples, need {need}")]
    TooFewSamples {
        /// Which column.
        field: &'static str,
        /// Its length.
        len: usize,
        /// How many are needed.
        need: usize,
    },
    /// A non-finite sample.
    #[error("{field}[{index}] = {value} is not finite")]
    NonFinite {
        /// Which column.
        field: &'static str,
        /// Position.
        index: usize,
        /// The value.
        value: f64,
    },
    /// The input contains no step.
    #[error("input has no step (max |Δu| = {0})")]
    NoStep(f64),
    /// Time does not increase strictly.
    #[error("time_s[{index}] = {value} does not increase strictly")]
    NonMonotoneTime {
        /// Position.
        index: usize,
        /// The value.
        value: f64,
    },
    /// Requested model orders that the data cannot support.
    #[error("model order num {num_degree} / den {den_degree} invalid for {points} points")]
    BadOrder {
        /// Numerator degree.
        num_degree: usize,
        /// Denominator degree.
        den_degree: usize,
        /// Data points available.
        points: usize,
    },
    /// A model error.
    #[error(transparent)]
    Model(#[from] ModelError),
    /// A singular least-squares problem.
    #[error("least-squares problem is singular ({0})")]
    Singular(&'static str),
    /// The fit ended outside its model's domain or with a non-finite quality figure: a failed
    /// fit, never reported as a success.
    #[error("the {what} fit failed: {reason}")]
    FitFailed {
        /// Which fit (`step response`, `rational`).
        what: &'static str,
        /// What is wrong with its result.
        reason: &'static str,
    },
}

/// Errors from the fixed-structure synthesis.
#[derive(Debug, Error, Clone, PartialEq)]
#[non_exhaustive]
pub enum SynthError {
    /// A multi-model problem was given an empty set of plants.
    #[error("plants is empty: give at least one plant")]
    NoPlants,
    /// A plant's frequency response is NaN or infinite at a design frequency.
    #[error("plants[{plant}] response at omega_rad_s = {omega_rad_s} is {value} (not finite)")]
    NonFinitePlant {
        /// Index of the plant in the set (0 for a single-plant problem).
        plant: usize,
        /// The grid frequency (rad/s).
        omega_rad_s: f64,
        /// The response, as `re + imj`.
        value: String,
    },
    /// No weight was given, so there is nothing to minimise.
    #[error("no weight given: set at least one of ws, wt, wu")]
    NoWeights,
    /// A weight is unstable or improper (a weight must be a stable, proper filter).
    #[error("weight {name} is invalid: {reason}")]
    BadWeight {
        /// `ws`, `wt` or `wu`.
        name: &'static str,
        /// Why.
        reason: String,
    },
    /// The frequency grid is invalid.
    #[error("frequency grid invalid: {0}")]
    BadGrid(String),
    /// No controller of the structure stabilises the loop in the start search.
    #[error("no stabilising start found for structure {structure} after {tried} candidates")]
    NoStabilisingStart {
        /// Structure name.
        structure: String,
        /// Candidates tried.
        tried: usize,
    },
    /// The given start controller does not stabilise the loop.
    #[error("start controller {params:?} does not stabilise the loop")]
    StartNotStabilising {
        /// The parameters.
        params: Vec<f64>,
    },
    /// The weights make the problem infeasible: κ is unbounded for every controller tried
    /// (e.g. a weight on T or U that does not vanish where it must).
    #[error("problem infeasible: {0}")]
    Infeasible(String),
    /// The conic solver failed.
    #[error("SOCP solver failed: {0}")]
    Solver(String),
    /// A parameter vector of the wrong length.
    #[error("structure {structure} has {expected} parameters, got {got}")]
    ParamCount {
        /// Structure name.
        structure: String,
        /// Expected count.
        expected: usize,
        /// Given count.
        got: usize,
    },
    /// A model error.
    #[error(transparent)]
    Model(#[from] ModelError),
    /// A norm error.
    #[error(transparent)]
    Norm(#[from] NormError),
}

/// Errors drawing a Bode or sensitivity plot.
#[derive(Debug, Error, Clone, PartialEq)]
#[non_exhaustive]
pub enum PlotError {
    /// The frequency grid is empty, not finite, not positive or not strictly increasing
    /// (field `omega_rad_s`).
    #[error("plot grid: {0}")]
    Grid(ModelError),
    /// Nothing to draw: no curves (or panels) were given.
    #[error("no curves to plot in {what}")]
    NoCurves {
        /// The figure or panel that is empty.
        what: String,
    },
    /// A curve has no finite point inside the grid (e.g. FRD data outside it).
    #[error("curve {label:?} has no finite point on the grid")]
    NoFinitePoints {
        /// The curve's label.
        label: String,
    },
    /// The output path's extension is neither `png` nor `svg`.
    #[error("{path}: output must end in .png or .svg")]
    UnsupportedFormat {
        /// The path given.
        path: String,
    },
    /// The drawing backend failed (file not writable, font missing, ...).
    #[error("{path}: {reason}")]
    Render {
        /// The output file.
        path: String,
        /// What went wrong.
        reason: String,
    },
}

// The model error is in the message above, so it is not also the `source()`: a one-line
// report of the cause chain names it once.
impl From<ModelError> for PlotError {
    fn from(e: ModelError) -> Self {
        Self::Grid(e)
    }
}
