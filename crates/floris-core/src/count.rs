//! Counts derived from input (grid points, table rows, simulation steps, plane cells, farm
//! turbines), checked before anything is allocated: one place for "span / step" arithmetic, so
//! a zero, tiny, huge or non-finite step is a typed error naming the key or flag and its value
//! rather than a capacity overflow, an allocation abort or a loop that never ends (issue 13).
//!
//! Every crate that sizes a buffer from input uses these helpers (wake-dyn-sim and wakesteer
//! depend on floris-core already; the crates that depend on no project crate size nothing
//! from user input).

/// Why a count derived from input was refused.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum CountError {
    /// A span or step that is not a finite number of the required sign.
    #[error("`{key}` = {}: {expected}", Shown(*.value))]
    Invalid {
        /// The config key or CLI flag.
        key: String,
        /// The value given.
        value: f64,
        /// What it must be.
        expected: &'static str,
    },
    /// The count exceeds its limit (or does not fit in memory's index type).
    #[error(
        "`{key}` = {} gives {count:e} {what}, more than the limit of {limit}",
        Shown(*.value)
    )]
    TooMany {
        /// The config key or CLI flag whose value sets the count.
        key: String,
        /// That value.
        value: f64,
        /// The count it gives (as a float: it may not fit in an integer).
        count: f64,
        /// What is counted.
        what: &'static str,
        /// The limit.
        limit: usize,
    },
    /// A period that is not a whole multiple of the step it runs on.
    #[error(
        "`{key}` = {} is not a whole multiple of `{step_key}` = {} \
         (within a relative tolerance of {tolerance:e})",
        Shown(*.value),
        Shown(*.step)
    )]
    NotAMultiple {
        /// The period's key.
        key: String,
        /// The period.
        value: f64,
        /// The step's key.
        step_key: String,
        /// The step.
        step: f64,
        /// The relative tolerance.
        tolerance: f64,
    },
}

/// A value as a user wrote it: plain for everyday magnitudes, in scientific notation for tiny
/// or huge ones (`1e-300` rather than 300 zeros).
struct Shown(f64);

impl std::fmt::Display for Shown {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let a = self.0.abs();
        if a != 0.0 && a.is_finite() && !(1e-4..1e9).contains(&a) {
            write!(f, "{:e}", self.0)
        } else {
            write!(f, "{}", self.0)
        }
    }
}

/// Relative slack that keeps the last point of a grid whose span is a whole number of steps
/// up to rounding (e.g. 0:359:1 over 359 steps).
const GRID_SLACK: f64 = 1e-9;

/// Relative tolerance for a period to be a whole multiple of a step ([`whole_multiple`]).
pub const MULTIPLE_TOLERANCE: f64 = 1e-6;

fn invalid(key: &str, value: f64, expected: &'static str) -> CountError {
    CountError::Invalid {
        key: key.into(),
        value,
        expected,
    }
}

fn bounded(
    key: &str,
    value: f64,
    count: f64,
    what: &'static str,
    limit: usize,
) -> Result<usize, CountError> {
    if count.is_finite() && count <= limit as f64 {
        Ok(count as usize)
    } else {
        Err(CountError::TooMany {
            key: key.into(),
            value,
            count,
            what,
            limit,
        })
    }
}

/// Points of the inclusive grid `first, first + step, …, ≤ last` (the last kept when it is a
/// whole number of steps away up to rounding): at most `limit`, `step` finite and > 0, the
/// bounds finite with `last ≥ first`. `key` names the step in errors.
pub fn grid_points(
    key: &str,
    first: f64,
    last: f64,
    step: f64,
    limit: usize,
) -> Result<usize, CountError> {
    if !(first.is_finite() && last.is_finite()) {
        let v = if first.is_finite() { last } else { first };
        return Err(invalid(key, v, "grid bounds must be finite"));
    }
    if last < first {
        return Err(invalid(
            key,
            last,
            "the last grid value must be >= the first",
        ));
    }
    if !(step.is_finite() && step > 0.0) {
        return Err(invalid(key, step, "a step must be finite and > 0"));
    }
    let count = ((last - first) / step + GRID_SLACK).floor() + 1.0;
    bounded(key, step, count, "grid points", limit)
}

/// Whole steps of `step` in `span` (rounded to the nearest, at least 1): a simulation length.
/// `key` names the step (the flag or key a user would change), `limit` bounds the count.
pub fn steps_in(key: &str, span: f64, step: f64, limit: usize) -> Result<usize, CountError> {
    if !(step.is_finite() && step > 0.0) {
        return Err(invalid(key, step, "a step must be finite and > 0"));
    }
    if !(span.is_finite() && span >= 0.0) {
        return Err(invalid(key, span, "a span must be finite and >= 0"));
    }
    let count = (span / step).round().max(1.0);
    bounded(key, step, count, "steps", limit)
}

/// `period / step` when it is a whole number ≥ 1 within [`MULTIPLE_TOLERANCE`] (relative to the
/// period); an error naming both keys otherwise. A controller sampled every `period` on a
/// simulator stepped by `step` must not be rounded silently: it would integrate over one period
/// while running at another.
pub fn whole_multiple(
    key: &str,
    period: f64,
    step_key: &str,
    step: f64,
) -> Result<usize, CountError> {
    if !(period.is_finite() && period > 0.0) {
        return Err(invalid(key, period, "a period must be finite and > 0"));
    }
    if !(step.is_finite() && step > 0.0) {
        return Err(invalid(step_key, step, "a step must be finite and > 0"));
    }
    let n = (period / step).round();
    if n < 1.0 || (n * step - period).abs() > MULTIPLE_TOLERANCE * period {
        return Err(CountError::NotAMultiple {
            key: key.into(),
            value: period,
            step_key: step_key.into(),
            step,
            tolerance: MULTIPLE_TOLERANCE,
        });
    }
    bounded(key, period, n, "steps per period", usize::MAX >> 1)
}

/// `a × b` (a resolution, rows × columns) when it is at most `limit`; checked, so it cannot
/// wrap. `key` names the pair in errors.
pub fn product(
    key: &str,
    a: usize,
    b: usize,
    what: &'static str,
    limit: usize,
) -> Result<usize, CountError> {
    match a.checked_mul(b) {
        Some(n) if n <= limit => Ok(n),
        _ => Err(CountError::TooMany {
            key: key.into(),
            value: a as f64,
            count: a as f64 * b as f64,
            what,
            limit,
        }),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn grids_keep_a_whole_last_step_and_refuse_bad_steps() {
        assert_eq!(grid_points("s", 0.0, 359.0, 1.0, 1000), Ok(360));
        assert_eq!(grid_points("s", 0.0, 1.0, 0.3, 1000), Ok(4));
        assert_eq!(grid_points("s", 5.0, 5.0, 1.0, 1000), Ok(1));
        for step in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            assert!(matches!(
                grid_points("s", 0.0, 1.0, step, 10),
                Err(CountError::Invalid { .. })
            ));
        }
        let e = grid_points("--directions-deg", 0.0, 359.0, 1e-9, 1_000_000).unwrap_err();
        assert!(matches!(e, CountError::TooMany { .. }));
        assert!(e.to_string().contains("--directions-deg"), "{e}");
        assert!(grid_points("s", 1.0, 0.0, 1.0, 10).is_err());
        assert!(grid_points("s", f64::NAN, 0.0, 1.0, 10).is_err());
    }

    #[test]
    fn tiny_and_huge_values_print_in_scientific_notation() {
        let e = steps_in("--dt-s", 10.0, 1e-300, 1000)
            .unwrap_err()
            .to_string();
        assert!(e.contains("`--dt-s` = 1e-300"), "{e}");
        assert!(!e.contains("0.000"), "{e}");
        let e = steps_in("--dt-s", f64::MAX, 1.0, 1000)
            .unwrap_err()
            .to_string();
        assert!(e.contains("gives 1.7976931348623157e308 steps"), "{e}");
        let e = grid_points("--step-deg", 0.0, 1.0, -1e12, 1000)
            .unwrap_err()
            .to_string();
        assert!(e.contains("`--step-deg` = -1e12"), "{e}");
        let e = steps_in("--dt-s", 10.0, -0.5, 1000)
            .unwrap_err()
            .to_string();
        assert!(e.contains("`--dt-s` = -0.5"), "{e}");
    }

    #[test]
    fn steps_are_bounded_and_never_zero() {
        assert_eq!(steps_in("dt", 10.0, 0.5, 100), Ok(20));
        assert_eq!(steps_in("dt", 0.0, 0.5, 100), Ok(1));
        assert!(steps_in("--dt-s", 10.0, 0.0, 100).is_err());
        assert!(steps_in("--dt-s", 10.0, 1e-300, 100).is_err());
        assert!(steps_in("--duration-s", 1e300, 1.0, 100).is_err());
        assert!(steps_in("--duration-s", f64::INFINITY, 1.0, 100).is_err());
    }

    #[test]
    fn periods_must_be_whole_multiples() {
        assert_eq!(whole_multiple("ts_s", 2.0, "dt_s", 1.0), Ok(2));
        assert_eq!(whole_multiple("ts_s", 0.3, "dt_s", 0.1), Ok(3));
        let e = whole_multiple("ts_s", 1.5, "dt_s", 1.0).unwrap_err();
        assert!(
            e.to_string().contains("ts_s") && e.to_string().contains("dt_s"),
            "{e}"
        );
        assert!(whole_multiple("ts_s", 0.5, "dt_s", 1.0).is_err());
        assert!(whole_multiple("ts_s", 1.0, "dt_s", 0.0).is_err());
    }

    #[test]
    fn products_cannot_wrap() {
        assert_eq!(product("g", 3, 3, "turbines", 10), Ok(9));
        assert!(product("g", 100_000, 100_000, "turbines", 1_000_000).is_err());
        assert!(product("g", usize::MAX, 2, "turbines", usize::MAX).is_err());
    }
}
