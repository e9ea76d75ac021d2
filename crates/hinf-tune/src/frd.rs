//! Frequency-response data (FRD): measured or published Bode tables.
//!
//! Published Bode plots often carry magnitude and phase on different grids (the plot export
//! drops points on straight segments), so [`BodeData`] keeps each as published and [`Frd`]
//! holds a complex response on one grid, interpolated linearly in log10(f).

use crate::error::ModelError;
use crate::tf::FrequencyResponse;
use faer::c64;
use std::f64::consts::PI;
use std::path::Path;

/// Magnitude and phase tables, each on its own frequency grid, exactly as published.
#[derive(Debug, Clone, PartialEq)]
pub struct BodeData {
    /// Magnitude grid (Hz), strictly increasing.
    pub mag_freq_hz: Vec<f64>,
    /// Magnitude (dB).
    pub mag_db: Vec<f64>,
    /// Phase grid (Hz), strictly increasing.
    pub phase_freq_hz: Vec<f64>,
    /// Unwrapped phase (degrees).
    pub phase_deg: Vec<f64>,
}

/// A complex frequency response on one grid.
#[derive(Debug, Clone, PartialEq)]
pub struct Frd {
    omega_rad_s: Vec<f64>,
    mag_db: Vec<f64>,
    phase_deg: Vec<f64>,
}

pub(crate) fn validate_axis(field: &'static str, f: &[f64]) -> Result<(), ModelError> {
    if f.is_empty() {
        return Err(ModelError::Empty { field });
    }
    for (i, &v) in f.iter().enumerate() {
        if !v.is_finite() {
            return Err(ModelError::NonFinite {
                field,
                index: i,
                value: v,
            });
        }
        if v <= 0.0 {
            return Err(ModelError::NonPositiveFrequency {
                field,
                index: i,
                value: v,
            });
        }
        if i > 0 && v <= f[i - 1] {
            return Err(ModelError::NonMonotone {
                field,
                index: i,
                value: v,
                previous: f[i - 1],
            });
        }
    }
    Ok(())
}

fn validate_values(field: &'static str, v: &[f64], len: usize) -> Result<(), ModelError> {
    if v.len() != len {
        return Err(ModelError::Read {
            path: field.into(),
            reason: format!("{} values for {} frequencies", v.len(), len),
        });
    }
    match v.iter().position(|x| !x.is_finite()) {
        Some(i) => Err(ModelError::NonFinite {
            field,
            index: i,
            value: v[i],
        }),
        None => Ok(()),
    }
}

/// Reads a CSV with a header row and `ncols` numeric columns.
fn read_columns(path: &Path, ncols: usize) -> Result<Vec<Vec<f64>>, ModelError> {
    let err = |reason: String| ModelError::Read {
        path: path.display().to_string(),
        reason,
    };
    let mut rdr = csv::Reader::from_path(path).map_err(|e| err(e.to_string()))?;
    let mut cols = vec![Vec::new(); ncols];
    for (row, rec) in rdr.records().enumerate() {
        let rec = rec.map_err(|e| err(e.to_string()))?;
        if rec.len() < ncols {
            return Err(err(format!(
                "row {} has {} columns, need {ncols}",
                row + 1,
                rec.len()
            )));
        }
        for (c, col) in cols.iter_mut().enumerate() {
            let v: f64 = rec[c]
                .trim()
                .parse()
                .map_err(|_| err(format!("row {}: `{}` is not a number", row + 1, &rec[c])))?;
            col.push(v);
        }
    }
    Ok(cols)
}

/// Linear interpolation of `y(x)` at `x0`, holding the end values outside the table.
pub(crate) fn interp(x: &[f64], y: &[f64], x0: f64) -> f64 {
    if x0 <= x[0] {
        return y[0];
    }
    if x0 >= x[x.len() - 1] {
        return y[y.len() - 1];
    }
    let i = x.partition_point(|&v| v <= x0) - 1;
    let t = (x0 - x[i]) / (x[i + 1] - x[i]);
    y[i] + t * (y[i + 1] - y[i])
}

impl BodeData {
    /// Validates the four columns (non-empty, finite, strictly increasing positive frequencies).
    pub fn new(
        mag_freq_hz: Vec<f64>,
        mag_db: Vec<f64>,
        phase_freq_hz: Vec<f64>,
        phase_deg: Vec<f64>,
    ) -> Result<Self, ModelError> {
        validate_axis("mag_freq_hz", &mag_freq_hz)?;
        validate_axis("phase_freq_hz", &phase_freq_hz)?;
        validate_values("mag_db", &mag_db, mag_freq_hz.len())?;
        validate_values("phase_deg", &phase_deg, phase_freq_hz.len())?;
        Ok(Self {
            mag_freq_hz,
            mag_db,
            phase_freq_hz,
            phase_deg,
        })
    }

    /// Reads `freq_hz,mag_db` and `freq_hz,phase_deg` CSV files (header row first).
    pub fn from_csv_pair(
        mag_path: impl AsRef<Path>,
        phase_path: impl AsRef<Path>,
    ) -> Result<Self, ModelError> {
        let m = read_columns(mag_path.as_ref(), 2)?;
        let p = read_columns(phase_path.as_ref(), 2)?;
        let [mf, mv]: [Vec<f64>; 2] = m.try_into().expect("two columns");
        let [pf, pv]: [Vec<f64>; 2] = p.try_into().expect("two columns");
        Self::new(mf, mv, pf, pv)
    }

    /// Complex response on the union of both grids, each table interpolated in log10(f).
    pub fn to_frd(&self) -> Frd {
        let mut f: Vec<f64> = self
            .mag_freq_hz
            .iter()
            .chain(&self.phase_freq_hz)
            .copied()
            .collect();
        f.sort_by(f64::total_cmp);
        // Grids print the same frequency with float noise; merge within 1e-9 relative.
        f.dedup_by(|a, b| (*a - *b).abs() <= 1e-9 * b.abs());
        let lm: Vec<f64> = self.mag_freq_hz.iter().map(|v| v.log10()).collect();
        let lp: Vec<f64> = self.phase_freq_hz.iter().map(|v| v.log10()).collect();
        let mag_db = f
            .iter()
            .map(|v| interp(&lm, &self.mag_db, v.log10()))
            .collect();
        let phase_deg = f
            .iter()
            .map(|v| interp(&lp, &self.phase_deg, v.log10()))
            .collect();
        Frd {
            omega_rad_s: f.iter().map(|v| 2.0 * PI * v).collect(),
            mag_db,
            phase_deg,
        }
    }
}

impl Frd {
    /// Builds an FRD from frequencies (rad/s) and complex responses; the phase is unwrapped.
    pub fn new(omega_rad_s: Vec<f64>, response: &[c64]) -> Result<Self, ModelError> {
        validate_axis("omega_rad_s", &omega_rad_s)?;
        if response.len() != omega_rad_s.len() {
            return Err(ModelError::Read {
                path: "response".into(),
                reason: format!(
                    "{} values for {} frequencies",
                    response.len(),
                    omega_rad_s.len()
                ),
            });
        }
        if let Some(i) = response
            .iter()
            .position(|z| !z.re.is_finite() || !z.im.is_finite() || z.norm() == 0.0)
        {
            return Err(ModelError::NonFinite {
                field: "response",
                index: i,
                value: response[i].norm(),
            });
        }
        let mag_db = response.iter().map(|z| 20.0 * z.norm().log10()).collect();
        let mut phase_deg: Vec<f64> = Vec::with_capacity(response.len());
        for z in response {
            let mut p = z.arg().to_degrees();
            if let Some(&prev) = phase_deg.last() {
                p += 360.0 * ((prev - p) / 360.0).round();
            }
            phase_deg.push(p);
        }
        Ok(Self {
            omega_rad_s,
            mag_db,
            phase_deg,
        })
    }

    /// Samples a model's response on a grid (rad/s).
    pub fn from_model(
        model: &impl FrequencyResponse,
        omega_rad_s: Vec<f64>,
    ) -> Result<Self, ModelError> {
        let r: Vec<c64> = omega_rad_s.iter().map(|&w| model.response(w)).collect();
        Self::new(omega_rad_s, &r)
    }

    /// Reads a `freq_hz,mag_db,phase_deg` CSV (header row first, phase unwrapped).
    pub fn from_csv(path: impl AsRef<Path>) -> Result<Self, ModelError> {
        let c = read_columns(path.as_ref(), 3)?;
        let [f, m, p]: [Vec<f64>; 3] = c.try_into().expect("three columns");
        validate_axis("freq_hz", &f)?;
        validate_values("mag_db", &m, f.len())?;
        validate_values("phase_deg", &p, f.len())?;
        Ok(Self {
            omega_rad_s: f.iter().map(|v| 2.0 * PI * v).collect(),
            mag_db: m,
            phase_deg: p,
        })
    }

    /// The grid (rad/s).
    pub fn omega_rad_s(&self) -> &[f64] {
        &self.omega_rad_s
    }

    /// Magnitudes (dB) on the grid.
    pub fn mag_db(&self) -> &[f64] {
        &self.mag_db
    }

    /// Unwrapped phases (deg) on the grid.
    pub fn phase_deg(&self) -> &[f64] {
        &self.phase_deg
    }
}

impl FrequencyResponse for Frd {
    /// Interpolated in log ω (dB and unwrapped phase linear); holds the end values outside the grid.
    fn response(&self, omega_rad_s: f64) -> c64 {
        let lw: f64 = omega_rad_s.max(1e-300).ln();
        let n = self.omega_rad_s.len();
        let (m, p) = if omega_rad_s <= self.omega_rad_s[0] {
            (self.mag_db[0], self.phase_deg[0])
        } else if omega_rad_s >= self.omega_rad_s[n - 1] {
            (self.mag_db[n - 1], self.phase_deg[n - 1])
        } else {
            let i = self.omega_rad_s.partition_point(|&v| v <= omega_rad_s) - 1;
            let (a, b) = (self.omega_rad_s[i].ln(), self.omega_rad_s[i + 1].ln());
            let t = (lw - a) / (b - a);
            (
                self.mag_db[i] + t * (self.mag_db[i + 1] - self.mag_db[i]),
                self.phase_deg[i] + t * (self.phase_deg[i + 1] - self.phase_deg[i]),
            )
        };
        c64::from_polar(10f64.powf(m / 20.0), p.to_radians())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rejects_empty_and_non_monotone() {
        assert!(matches!(
            BodeData::new(vec![], vec![], vec![1.0], vec![0.0]),
            Err(ModelError::Empty { .. })
        ));
        assert!(matches!(
            BodeData::new(vec![1.0, 0.5], vec![0.0, 0.0], vec![1.0], vec![0.0]),
            Err(ModelError::NonMonotone {
                field: "mag_freq_hz",
                index: 1,
                ..
            })
        ));
    }

    #[test]
    fn interpolates_between_points() {
        let f = Frd::new(vec![1.0, 10.0], &[c64::new(1.0, 0.0), c64::new(0.1, 0.0)]).unwrap();
        let mid = f.response(10f64.sqrt());
        assert!((20.0 * mid.norm().log10() + 10.0).abs() < 1e-12);
    }
}
