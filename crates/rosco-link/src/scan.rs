//! Raw lidar scans on the scan socket (docs/rosco.md, "Raw lidar scans"): everything the
//! wake-centre estimator uses, in binary little-endian, so every float arrives with the bits it
//! was sent with.
//!
//! | bytes | field | |
//! |---|---|---|
//! | 0..8 | magic `WSSCAN` `\0` `\x01` | format version 1 |
//! | 8..16 | `ZMQ_ID` (f64) | the turbine, as in its requests |
//! | 16..24 | `Time` (f64, s) | on the clock of the requests' `Time` |
//! | 24..32 | `NacHeading` (f64, deg) | the nacelle heading at the scan, in the requests' convention |
//! | 32..40 | `WindDir` (f64, deg) | the measured flow direction at the scan (ROSCO's `NacHeading + NacVane`), same convention; NaN if none |
//! | 40..48 | points n (u64) | 1..=[`MAX_SCAN_POINTS`] |
//! | 48.. | n × (x_m, y_m, z_m, vlos_mps) (f64) | focus points in the lidar frame (x along the rotor axis downwind, y left, z up; lidar at the origin) and their line-of-sight speeds (NaN: a dropout) |
//!
//! Decoding never panics on any bytes: every failure is a [`ScanError`].
//!
//! [`ScanEstimators`] runs lidar-fit's wake-centre estimator ([`lidar_fit::CentreEstimator`],
//! the one the study runs) on each turbine's scans for the [`crate::Link`].

use lidar_fit::nalgebra::Point3;
use lidar_fit::{CentreEstimator, EstimatorConfig, FitError, Reference, Scan};

use crate::convention::HeadingConvention;

/// The magic and version at the start of every scan message.
pub const SCAN_MAGIC: [u8; 8] = *b"WSSCAN\0\x01";
/// Most focus points in one scan (a line of 49, a conical scan of a few hundred, with room):
/// the largest scan fits in the sockets' [`crate::serve::MAX_FRAME_BYTES`].
pub const MAX_SCAN_POINTS: usize = 2000;
/// Bytes before the points.
pub const SCAN_HEADER_BYTES: usize = 48;
/// The largest scan message.
pub const MAX_SCAN_BYTES: usize = SCAN_HEADER_BYTES + 32 * MAX_SCAN_POINTS;

/// One raw lidar scan.
#[derive(Debug, Clone, PartialEq)]
pub struct ScanMessage {
    /// The turbine's `ZMQ_ID` (as sent).
    pub zmq_id: f64,
    /// When the scan was taken (s, the requests' clock).
    pub time_s: f64,
    /// `NacHeading` at the scan (deg, the requests' heading convention).
    pub nac_heading_deg: f64,
    /// The measured flow direction at the scan (deg, the requests' convention; NaN if none).
    pub wind_dir_deg: f64,
    /// Focus points in the lidar frame (m).
    pub points_m: Vec<[f64; 3]>,
    /// Line-of-sight speed at each point (m/s; NaN marks a dropout).
    pub vlos_mps: Vec<f64>,
}

/// Why a scan message could not be read.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum ScanError {
    /// Shorter than the header, or without the magic.
    #[error(
        "not a scan message: {len} bytes, expected the magic `WSSCAN\\0\\x01` and a {SCAN_HEADER_BYTES}-byte header"
    )]
    NotAScan {
        /// Bytes received.
        len: usize,
    },
    /// A point count outside 1..=MAX_SCAN_POINTS.
    #[error("scan has {points} points, expected 1..={MAX_SCAN_POINTS}")]
    PointCount {
        /// The count sent.
        points: u64,
    },
    /// The length does not match the point count.
    #[error("scan of {points} points needs {expected} bytes, got {len}")]
    Length {
        /// The count sent.
        points: usize,
        /// Bytes it needs.
        expected: usize,
        /// Bytes received.
        len: usize,
    },
}

fn f64_at(bytes: &[u8], offset: usize) -> f64 {
    let mut b = [0u8; 8];
    b.copy_from_slice(&bytes[offset..offset + 8]);
    f64::from_le_bytes(b)
}

impl ScanMessage {
    /// Parses one scan message; never panics.
    pub fn parse(bytes: &[u8]) -> Result<Self, ScanError> {
        if bytes.len() < SCAN_HEADER_BYTES || bytes[..8] != SCAN_MAGIC {
            return Err(ScanError::NotAScan { len: bytes.len() });
        }
        let mut count = [0u8; 8];
        count.copy_from_slice(&bytes[40..48]);
        let points = u64::from_le_bytes(count);
        if points == 0 || points > MAX_SCAN_POINTS as u64 {
            return Err(ScanError::PointCount { points });
        }
        let points = points as usize;
        let expected = SCAN_HEADER_BYTES + 32 * points;
        if bytes.len() != expected {
            return Err(ScanError::Length {
                points,
                expected,
                len: bytes.len(),
            });
        }
        let at = |i: usize| f64_at(bytes, SCAN_HEADER_BYTES + 8 * i);
        Ok(Self {
            zmq_id: f64_at(bytes, 8),
            time_s: f64_at(bytes, 16),
            nac_heading_deg: f64_at(bytes, 24),
            wind_dir_deg: f64_at(bytes, 32),
            points_m: (0..points)
                .map(|p| [at(4 * p), at(4 * p + 1), at(4 * p + 2)])
                .collect(),
            vlos_mps: (0..points).map(|p| at(4 * p + 3)).collect(),
        })
    }

    /// The message form. The points and speeds must be as many (the shorter sets the count).
    pub fn to_bytes(&self) -> Vec<u8> {
        let n = self.points_m.len().min(self.vlos_mps.len());
        let mut out = Vec::with_capacity(SCAN_HEADER_BYTES + 32 * n);
        out.extend_from_slice(&SCAN_MAGIC);
        for v in [
            self.zmq_id,
            self.time_s,
            self.nac_heading_deg,
            self.wind_dir_deg,
        ] {
            out.extend_from_slice(&v.to_le_bytes());
        }
        out.extend_from_slice(&(n as u64).to_le_bytes());
        for (p, v) in self.points_m.iter().zip(&self.vlos_mps) {
            for c in [p[0], p[1], p[2], *v] {
                out.extend_from_slice(&c.to_le_bytes());
            }
        }
        out
    }
}

/// What one scan gave.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ScanOutcome {
    /// The turbine (0-based).
    pub turbine: usize,
    /// The scan's time (s).
    pub time_s: f64,
    /// The single-scan wake centre (m); `None` for a dropout (no wake, no convergence, a
    /// non-finite nacelle heading).
    pub single_m: Option<f64>,
    /// The averaged estimate after this scan (m), what the controller's next steps use; `None`
    /// before the first valid scan and once the valid ones are a window old.
    pub estimate_m: Option<f64>,
    /// The reference direction the scan was estimated against (deg, meteorological): the
    /// controller's for the turbine at its last step.
    pub reference_direction_deg: f64,
    /// The set-point it was estimated against (m; NaN without one).
    pub expected_m: f64,
}

/// Why a scan was not estimated.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ScanRefused {
    /// Its time is not finite.
    #[error("scan time {time_s} is not finite")]
    Time {
        /// The time sent.
        time_s: f64,
    },
    /// Not later than the turbine's previous scan: the estimator averages scans in order.
    #[error("scan at {time_s} s is not later than the previous one ({previous_s} s)")]
    OutOfOrder {
        /// The time sent.
        time_s: f64,
        /// The previous scan's.
        previous_s: f64,
    },
    /// The fitter refused the scan's data (non-finite focus points, a point at the lidar, a
    /// flow direction that cannot be placed).
    #[error("scan refused by the fit: {0}")]
    Fit(FitError),
}

/// One wake-centre estimator per turbine, and what it needs between scans.
#[derive(Debug, Clone)]
pub struct ScanEstimators {
    estimators: Vec<CentreEstimator>,
    previous_s: Vec<f64>,
    /// The focus points of the scan being estimated (reused).
    points: Vec<Point3<f64>>,
}

impl ScanEstimators {
    /// One estimator per turbine, with its settings (in the turbines' order).
    pub fn new(configs: &[EstimatorConfig]) -> Result<Self, FitError> {
        Ok(Self {
            estimators: configs
                .iter()
                .map(|c| CentreEstimator::new(*c))
                .collect::<Result<_, _>>()?,
            previous_s: vec![f64::NEG_INFINITY; configs.len()],
            points: Vec::new(),
        })
    }

    /// Turbines.
    pub fn len(&self) -> usize {
        self.estimators.len()
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.estimators.is_empty()
    }

    /// Estimates turbine `k`'s scan against the controller's `reference_direction_deg` and
    /// set-point `expected_m`, its directions read in `convention`.
    pub fn update(
        &mut self,
        k: usize,
        scan: &ScanMessage,
        convention: HeadingConvention,
        reference_direction_deg: f64,
        expected_m: f64,
    ) -> Result<ScanOutcome, ScanRefused> {
        if !scan.time_s.is_finite() {
            return Err(ScanRefused::Time {
                time_s: scan.time_s,
            });
        }
        if scan.time_s <= self.previous_s[k] {
            return Err(ScanRefused::OutOfOrder {
                time_s: scan.time_s,
                previous_s: self.previous_s[k],
            });
        }
        self.points.clear();
        self.points
            .extend(scan.points_m.iter().map(|p| Point3::new(p[0], p[1], p[2])));
        let input = Scan {
            focus_points_lidar_m: &self.points,
            vlos_mps: &scan.vlos_mps,
            nacelle_direction_deg: convention.direction_deg(scan.nac_heading_deg),
            flow_direction_deg: convention.direction_deg(scan.wind_dir_deg),
            // No wake model on the link: the estimator's rule picks among the components.
            background_deficit: None,
        };
        let reference = Reference {
            direction_deg: reference_direction_deg,
            expected_m,
        };
        let estimator = &mut self.estimators[k];
        let single_m = estimator
            .update(&input, reference)
            .map_err(ScanRefused::Fit)?;
        self.previous_s[k] = scan.time_s;
        Ok(ScanOutcome {
            turbine: k,
            time_s: scan.time_s,
            single_m,
            estimate_m: estimator.estimate_m(),
            reference_direction_deg,
            expected_m,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn message(n: usize) -> ScanMessage {
        ScanMessage {
            zmq_id: 2.0,
            time_s: 601.0,
            nac_heading_deg: 243.123_456_789_012_34,
            wind_dir_deg: f64::NAN,
            points_m: (0..n)
                .map(|i| [534.9, 0.1 + i as f64 / 3.0, -1e-300])
                .collect(),
            vlos_mps: (0..n).map(|i| 7.0 + i as f64 * 1e-17).collect(),
        }
    }

    #[test]
    fn a_scan_round_trips_bit_for_bit() {
        let m = message(49);
        let bytes = m.to_bytes();
        assert_eq!(bytes.len(), SCAN_HEADER_BYTES + 32 * 49);
        let back = ScanMessage::parse(&bytes).unwrap();
        assert_eq!(back.zmq_id, m.zmq_id);
        assert_eq!(back.nac_heading_deg.to_bits(), m.nac_heading_deg.to_bits());
        assert!(back.wind_dir_deg.is_nan());
        for (a, b) in back
            .points_m
            .iter()
            .flatten()
            .zip(m.points_m.iter().flatten())
        {
            assert_eq!(a.to_bits(), b.to_bits());
        }
        for (a, b) in back.vlos_mps.iter().zip(&m.vlos_mps) {
            assert_eq!(a.to_bits(), b.to_bits());
        }
    }

    #[test]
    fn malformed_scans_are_named() {
        let bytes = message(3).to_bytes();
        assert_eq!(
            ScanMessage::parse(&bytes[..40]),
            Err(ScanError::NotAScan { len: 40 })
        );
        let mut other = bytes.clone();
        other[0] = b'X';
        assert!(matches!(
            ScanMessage::parse(&other),
            Err(ScanError::NotAScan { .. })
        ));
        assert_eq!(
            ScanMessage::parse(&bytes[..bytes.len() - 1]),
            Err(ScanError::Length {
                points: 3,
                expected: bytes.len(),
                len: bytes.len() - 1
            })
        );
        for points in [0u64, MAX_SCAN_POINTS as u64 + 1, u64::MAX] {
            let mut b = bytes.clone();
            b[40..48].copy_from_slice(&points.to_le_bytes());
            assert_eq!(
                ScanMessage::parse(&b),
                Err(ScanError::PointCount { points })
            );
        }
        assert!(MAX_SCAN_BYTES as i64 <= crate::serve::MAX_FRAME_BYTES);
    }

    proptest! {
        /// Any bytes: an error or a scan, never a panic; a scan read back writes the same bytes.
        #[test]
        fn any_bytes_parse_or_fail_cleanly(bytes in prop::collection::vec(any::<u8>(), 0..400),
                                           magic in any::<bool>()) {
            let mut bytes = bytes;
            if magic && bytes.len() >= 48 {
                bytes[..8].copy_from_slice(&SCAN_MAGIC);
                let n = ((bytes.len() - 48) / 32) as u64;
                bytes[40..48].copy_from_slice(&n.to_le_bytes());
                bytes.truncate(48 + 32 * n as usize);
            }
            if let Ok(scan) = ScanMessage::parse(&bytes) {
                prop_assert_eq!(scan.to_bytes(), bytes);
            }
        }
    }
}
