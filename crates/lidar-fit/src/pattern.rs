//! Scan patterns: where a lidar focuses, in the lidar frame.

use nalgebra::{Point3, Vector3};

use crate::error::LidarError;

/// The scan line's distance downstream of the rotor, in rotor diameters: the paper's lidar
/// measurement distance (3 D; floris-core's `WAKE_CENTRE_DISTANCE_D` is the same figure for the
/// model's wake centre — lidar-fit depends on no other project crate).
pub const SCAN_DISTANCE_D: f64 = 3.0;

/// Focus points of one scan, in the **lidar frame** (x along the rotor axis pointing downwind,
/// y to its left, z up, origin at the lidar; docs/conventions.md), metres.
#[derive(Debug, Clone, PartialEq)]
pub enum ScanPattern {
    /// Explicit focus points. Each defines its own beam, from the lidar through the point.
    FocusPoints(Vec<Point3<f64>>),
    /// Beam directions (need not be unit length), each measured at every range gate: focus
    /// point `r d/|d|` for each direction `d` and range `r`, directions outermost.
    Beams {
        /// Beam directions in the lidar frame.
        directions: Vec<Vector3<f64>>,
        /// Range gates (focal distances along each beam), m.
        range_gates_m: Vec<f64>,
    },
}

impl ScanPattern {
    /// A horizontal line of `points` focus points at `distance_m` downstream, from
    /// `−half_width_m` to `+half_width_m` laterally, at the lidar's height.
    pub fn horizontal_line(
        distance_m: f64,
        half_width_m: f64,
        points: usize,
    ) -> Result<Self, LidarError> {
        for (field, value) in [("distance_m", distance_m), ("half_width_m", half_width_m)] {
            if !(value.is_finite() && value > 0.0) {
                return Err(LidarError::InvalidParameter {
                    field,
                    value,
                    expected: "finite and > 0",
                });
            }
        }
        if points < 2 {
            return Err(LidarError::InvalidParameter {
                field: "points",
                value: points as f64,
                expected: "at least 2",
            });
        }
        let step = 2.0 * half_width_m / (points - 1) as f64;
        Ok(ScanPattern::FocusPoints(
            (0..points)
                .map(|k| Point3::new(distance_m, -half_width_m + k as f64 * step, 0.0))
                .collect(),
        ))
    }

    /// The project default for a rotor of diameter `rotor_diameter_m`: 41 points across ±1.5 D
    /// at [`SCAN_DISTANCE_D`] downstream, at hub height.
    pub fn default_for_rotor(rotor_diameter_m: f64) -> Result<Self, LidarError> {
        Self::horizontal_line(
            SCAN_DISTANCE_D * rotor_diameter_m,
            1.5 * rotor_diameter_m,
            41,
        )
    }

    /// Number of measurements in one scan.
    pub fn len(&self) -> usize {
        match self {
            ScanPattern::FocusPoints(p) => p.len(),
            ScanPattern::Beams {
                directions,
                range_gates_m,
            } => directions.len() * range_gates_m.len(),
        }
    }

    /// True when the pattern has no measurements.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The focus points in the lidar frame, validated: finite, and not at the lidar.
    pub fn focus_points(&self) -> Result<Vec<Point3<f64>>, LidarError> {
        let points: Vec<Point3<f64>> = match self {
            ScanPattern::FocusPoints(p) => p.clone(),
            ScanPattern::Beams {
                directions,
                range_gates_m,
            } => {
                for &r in range_gates_m {
                    if !(r.is_finite() && r > 0.0) {
                        return Err(LidarError::InvalidParameter {
                            field: "range_gates_m",
                            value: r,
                            expected: "finite and > 0",
                        });
                    }
                }
                let mut out = Vec::with_capacity(self.len());
                for (index, d) in directions.iter().enumerate() {
                    let norm = d.norm();
                    if !norm.is_finite() {
                        return Err(LidarError::NonFinite {
                            field: "directions",
                            index,
                            value: norm,
                        });
                    }
                    if norm == 0.0 {
                        return Err(LidarError::InvalidParameter {
                            field: "directions",
                            value: norm,
                            expected: "non-zero beam direction",
                        });
                    }
                    for &r in range_gates_m {
                        out.push(Point3::from(d * (r / norm)));
                    }
                }
                out
            }
        };
        if points.is_empty() {
            return Err(LidarError::EmptyPattern);
        }
        for (index, p) in points.iter().enumerate() {
            if let Some(&value) = p.coords.iter().find(|c| !c.is_finite()) {
                return Err(LidarError::NonFinite {
                    field: "focus_points_m",
                    index,
                    value,
                });
            }
            let focal_distance_m = p.coords.norm();
            if focal_distance_m == 0.0 {
                return Err(LidarError::ZeroFocalDistance {
                    index,
                    focal_distance_m,
                });
            }
        }
        Ok(points)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_line_spans_three_diameters_at_three_diameters() {
        let p = ScanPattern::default_for_rotor(178.3)
            .unwrap()
            .focus_points()
            .unwrap();
        assert_eq!(p.len(), 41);
        assert!((p[0].y + 1.5 * 178.3).abs() < 1e-9);
        assert!((p[40].y - 1.5 * 178.3).abs() < 1e-9);
        assert!(
            p.iter()
                .all(|q| (q.x - 3.0 * 178.3).abs() < 1e-9 && q.z == 0.0)
        );
    }

    #[test]
    fn beams_times_gates() {
        let p = ScanPattern::Beams {
            directions: vec![Vector3::new(2.0, 0.0, 0.0), Vector3::new(1.0, 1.0, 0.0)],
            range_gates_m: vec![100.0, 200.0, 300.0],
        };
        let pts = p.focus_points().unwrap();
        assert_eq!(pts.len(), 6);
        assert!((pts[2] - Point3::new(300.0, 0.0, 0.0)).norm() < 1e-9);
        assert!((pts[3].coords.norm() - 100.0).abs() < 1e-9);
    }

    #[test]
    fn bad_patterns_are_typed_errors() {
        assert_eq!(
            ScanPattern::FocusPoints(vec![]).focus_points(),
            Err(LidarError::EmptyPattern)
        );
        assert!(matches!(
            ScanPattern::FocusPoints(vec![Point3::origin()]).focus_points(),
            Err(LidarError::ZeroFocalDistance { index: 0, .. })
        ));
        assert!(matches!(
            ScanPattern::FocusPoints(vec![Point3::new(1.0, f64::NAN, 0.0)]).focus_points(),
            Err(LidarError::NonFinite { index: 0, .. })
        ));
        assert!(matches!(
            ScanPattern::Beams {
                directions: vec![Vector3::zeros()],
                range_gates_m: vec![100.0]
            }
            .focus_points(),
            Err(LidarError::InvalidParameter {
                field: "directions",
                ..
            })
        ));
    }
}
