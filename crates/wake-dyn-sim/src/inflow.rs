//! Inflow: the mean wind (a time series held uniform in space) and events that enter at the
//! inflow boundary and travel downstream with the mean wind, such as the paper's 1 m/s
//! cross-wind switched on at the west boundary at t = 1000 s.

use std::path::Path;

use crate::error::{SimError, finite, non_negative, positive};

/// The mean wind at one instant: speed at the reference height and meteorological direction.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MeanWind {
    /// Speed at the reference height (m/s).
    pub speed_mps: f64,
    /// Direction the wind comes from, degrees clockwise from north (may lie outside [0, 360)
    /// after unwrapping a series; only its sine and cosine are used).
    pub direction_deg: f64,
}

impl MeanWind {
    /// Unit vector of the flow (the direction the air moves to), ground frame (x east, y north).
    pub fn flow_unit(&self) -> [f64; 2] {
        flow_unit(self.direction_deg.to_radians())
    }
}

/// Unit vector the flow moves along for a meteorological direction (radians).
/// 270° (from the west) gives +x, 180° (from the south) gives +y.
pub fn flow_unit(direction_rad: f64) -> [f64; 2] {
    let (s, c) = direction_rad.sin_cos();
    [-s, -c]
}

/// Mean wind speed and direction as a piecewise-linear time series, held constant before the
/// first and after the last sample. Two samples at the same time make a step.
#[derive(Debug, Clone, PartialEq)]
pub struct MeanWindSeries {
    time_s: Vec<f64>,
    speed_mps: Vec<f64>,
    /// Unwrapped so that consecutive samples differ by at most 180°: a change from 355° to 5°
    /// turns through north, not through south.
    direction_deg: Vec<f64>,
}

impl MeanWindSeries {
    /// A constant mean wind.
    pub fn constant(speed_mps: f64, direction_deg: f64) -> Result<Self, SimError> {
        Self::from_samples(vec![0.0], vec![speed_mps], vec![direction_deg])
    }

    /// A step at `time_s` from `before` to `after`.
    pub fn step(time_s: f64, before: MeanWind, after: MeanWind) -> Result<Self, SimError> {
        Self::ramp(time_s, time_s, before, after)
    }

    /// A linear ramp from `from` at `start_time_s` to `to` at `end_time_s`.
    pub fn ramp(
        start_time_s: f64,
        end_time_s: f64,
        from: MeanWind,
        to: MeanWind,
    ) -> Result<Self, SimError> {
        Self::from_samples(
            vec![start_time_s, end_time_s],
            vec![from.speed_mps, to.speed_mps],
            vec![from.direction_deg, to.direction_deg],
        )
    }

    /// A series from samples; times must be non-decreasing, speeds positive.
    pub fn from_samples(
        time_s: Vec<f64>,
        speed_mps: Vec<f64>,
        direction_deg: Vec<f64>,
    ) -> Result<Self, SimError> {
        if time_s.is_empty() {
            return Err(SimError::LengthMismatch {
                field: "mean_wind.time_s".into(),
                got: 0,
                expected: 1,
            });
        }
        for (field, len) in [
            ("mean_wind.speed_mps", speed_mps.len()),
            ("mean_wind.direction_deg", direction_deg.len()),
        ] {
            if len != time_s.len() {
                return Err(SimError::LengthMismatch {
                    field: field.into(),
                    got: len,
                    expected: time_s.len(),
                });
            }
        }
        for (i, &t) in time_s.iter().enumerate() {
            finite(format!("mean_wind.time_s[{i}]"), t)?;
            if i > 0 && t < time_s[i - 1] {
                return Err(SimError::NonMonotoneTime {
                    field: "mean_wind".into(),
                    index: i,
                    value: t,
                });
            }
            positive(format!("mean_wind.speed_mps[{i}]"), speed_mps[i])?;
            finite(format!("mean_wind.direction_deg[{i}]"), direction_deg[i])?;
        }
        let mut unwrapped = direction_deg;
        for i in 1..unwrapped.len() {
            let jump = unwrapped[i] - unwrapped[i - 1];
            unwrapped[i] -= 360.0 * (jump / 360.0).round();
        }
        Ok(Self {
            time_s,
            speed_mps,
            direction_deg: unwrapped,
        })
    }

    /// Reads a CSV file with the header `time_s,speed_mps,direction_deg`.
    pub fn from_csv(path: impl AsRef<Path>) -> Result<Self, SimError> {
        let path = path.as_ref();
        let file_error = |message: String| SimError::File {
            path: path.display().to_string(),
            message,
        };
        let mut reader = csv::Reader::from_path(path).map_err(|e| file_error(e.to_string()))?;
        let headers = reader
            .headers()
            .map_err(|e| file_error(e.to_string()))?
            .clone();
        let column = |name: &str| {
            headers
                .iter()
                .position(|h| h.trim() == name)
                .ok_or_else(|| file_error(format!("missing column `{name}`")))
        };
        let (it, is, id) = (
            column("time_s")?,
            column("speed_mps")?,
            column("direction_deg")?,
        );
        let (mut time_s, mut speed_mps, mut direction_deg) = (vec![], vec![], vec![]);
        for (row, record) in reader.records().enumerate() {
            let record = record.map_err(|e| file_error(e.to_string()))?;
            let get = |i: usize, name: &str| -> Result<f64, SimError> {
                let text = record.get(i).unwrap_or("").trim();
                text.parse::<f64>().map_err(|_| {
                    file_error(format!(
                        "row {}: {name} = {text:?} is not a number",
                        row + 1
                    ))
                })
            };
            time_s.push(get(it, "time_s")?);
            speed_mps.push(get(is, "speed_mps")?);
            direction_deg.push(get(id, "direction_deg")?);
        }
        Self::from_samples(time_s, speed_mps, direction_deg)
    }

    /// The mean wind at `time_s`.
    pub fn at(&self, time_s: f64) -> MeanWind {
        // Index of the last sample at or before `time_s`; a step (equal times) takes the later.
        let after = self.time_s.partition_point(|&t| t <= time_s);
        if after == 0 {
            return self.sample(0);
        }
        if after == self.time_s.len() {
            return self.sample(after - 1);
        }
        let (i, j) = (after - 1, after);
        let w = (time_s - self.time_s[i]) / (self.time_s[j] - self.time_s[i]);
        MeanWind {
            speed_mps: self.speed_mps[i] + w * (self.speed_mps[j] - self.speed_mps[i]),
            direction_deg: self.direction_deg[i]
                + w * (self.direction_deg[j] - self.direction_deg[i]),
        }
    }

    fn sample(&self, i: usize) -> MeanWind {
        MeanWind {
            speed_mps: self.speed_mps[i],
            direction_deg: self.direction_deg[i],
        }
    }
}

/// A velocity change that enters at the inflow boundary and travels downstream with the mean
/// wind: at a point a distance `d` downstream of the boundary it starts at
/// `start_time_s + d / U`, then rises linearly over `rise_time_s` to its full size.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct InflowEvent {
    /// Time the event reaches the inflow boundary (s).
    pub start_time_s: f64,
    /// Time from the event's arrival at a point to its full size there (s); 0 for a step.
    #[serde(default)]
    pub rise_time_s: f64,
    /// Change of the velocity along the mean wind (m/s).
    #[serde(default)]
    pub along_mps: f64,
    /// Cross-wind: velocity across the mean wind, positive to the left looking downwind (+y'
    /// of the wind frame; at 270° that is +y, north) (m/s).
    #[serde(default)]
    pub cross_mps: f64,
}

impl InflowEvent {
    /// The paper's disturbance: a cross-wind of `cross_mps` switched on at `start_time_s`.
    pub fn cross_wind(start_time_s: f64, cross_mps: f64) -> Self {
        Self {
            start_time_s,
            rise_time_s: 0.0,
            along_mps: 0.0,
            cross_mps,
        }
    }

    pub(crate) fn validate(&self, index: usize) -> Result<(), SimError> {
        finite(format!("events[{index}].start_time_s"), self.start_time_s)?;
        non_negative(format!("events[{index}].rise_time_s"), self.rise_time_s)?;
        finite(format!("events[{index}].along_mps"), self.along_mps)?;
        finite(format!("events[{index}].cross_mps"), self.cross_mps)?;
        Ok(())
    }
}

/// A front that enters at the inflow boundary and travels downstream at a fixed speed: what
/// arrives at the boundary at time t reaches a point `delay_s(p)` later.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Front {
    /// Flow direction when the front was made, frozen: the front stays a straight line.
    normal: [f64; 2],
    /// A point on the inflow boundary.
    boundary_point_m: [f64; 2],
    /// The speed the front travels at (m/s).
    speed_mps: f64,
}

impl Front {
    /// The front on the boundary of `domain` that the wind `mean` enters through, travelling
    /// at its speed.
    pub(crate) fn new(mean: MeanWind, domain: &Domain) -> Self {
        let normal = mean.flow_unit();
        // The inflow boundary passes through the domain corner farthest upstream.
        let boundary_point_m = domain
            .corners()
            .into_iter()
            .min_by(|a, b| dot(*a, normal).total_cmp(&dot(*b, normal)))
            .unwrap_or([domain.x_min_m, domain.y_min_m]);
        Self {
            normal,
            boundary_point_m,
            speed_mps: mean.speed_mps,
        }
    }

    /// Travel time from the boundary to `p` (s; 0 upstream of the boundary).
    #[inline]
    pub(crate) fn delay_s(&self, p: [f64; 2]) -> f64 {
        let d = dot(sub(p, self.boundary_point_m), self.normal).max(0.0);
        d / self.speed_mps
    }
}

/// An event made ready to evaluate: where its boundary is and how fast it travels.
#[derive(Debug, Clone, Copy)]
pub(crate) struct TravellingEvent {
    event: InflowEvent,
    /// The front, made with the mean wind when the event starts.
    front: Front,
}

impl TravellingEvent {
    /// Places `event` on the boundary of `domain` that the wind `series` enters through.
    pub(crate) fn new(event: InflowEvent, series: &MeanWindSeries, domain: &Domain) -> Self {
        Self {
            event,
            front: Front::new(series.at(event.start_time_s), domain),
        }
    }

    /// Time the event reaches the point `p` (s).
    pub(crate) fn arrival_time_s(&self, p: [f64; 2]) -> f64 {
        self.event.start_time_s + self.front.delay_s(p)
    }

    /// The event's (along, cross) velocity at `p` and `time_s` (m/s).
    pub(crate) fn velocity_mps(&self, p: [f64; 2], time_s: f64) -> (f64, f64) {
        let since = time_s - self.arrival_time_s(p);
        let scale = if since < 0.0 {
            0.0
        } else if self.event.rise_time_s > 0.0 {
            (since / self.event.rise_time_s).min(1.0)
        } else {
            1.0
        };
        (scale * self.event.along_mps, scale * self.event.cross_mps)
    }
}

/// The rectangular simulation domain in the ground frame (m). Observation points are dropped
/// once they leave it.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Domain {
    /// West edge (m).
    pub x_min_m: f64,
    /// East edge (m).
    pub x_max_m: f64,
    /// South edge (m).
    pub y_min_m: f64,
    /// North edge (m).
    pub y_max_m: f64,
}

impl Domain {
    /// The layout's bounding box grown by `margin_m` on every side.
    pub fn around(layout_x_m: &[f64], layout_y_m: &[f64], margin_m: f64) -> Self {
        let min = |v: &[f64]| v.iter().copied().fold(f64::INFINITY, f64::min);
        let max = |v: &[f64]| v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        Self {
            x_min_m: min(layout_x_m) - margin_m,
            x_max_m: max(layout_x_m) + margin_m,
            y_min_m: min(layout_y_m) - margin_m,
            y_max_m: max(layout_y_m) + margin_m,
        }
    }

    /// Whether `p` lies inside (edges included).
    pub fn contains(&self, p: [f64; 2]) -> bool {
        (self.x_min_m..=self.x_max_m).contains(&p[0])
            && (self.y_min_m..=self.y_max_m).contains(&p[1])
    }

    pub(crate) fn corners(&self) -> [[f64; 2]; 4] {
        [
            [self.x_min_m, self.y_min_m],
            [self.x_max_m, self.y_min_m],
            [self.x_min_m, self.y_max_m],
            [self.x_max_m, self.y_max_m],
        ]
    }

    pub(crate) fn validate(&self) -> Result<(), SimError> {
        for (field, v) in [
            ("domain.x_min_m", self.x_min_m),
            ("domain.x_max_m", self.x_max_m),
            ("domain.y_min_m", self.y_min_m),
            ("domain.y_max_m", self.y_max_m),
        ] {
            finite(field, v)?;
        }
        for (field, lo, hi) in [
            ("domain.x_max_m", self.x_min_m, self.x_max_m),
            ("domain.y_max_m", self.y_min_m, self.y_max_m),
        ] {
            if hi <= lo {
                return Err(SimError::OutOfRange {
                    field: field.into(),
                    value: hi,
                    expected: "greater than the matching minimum",
                });
            }
        }
        Ok(())
    }
}

pub(crate) fn dot(a: [f64; 2], b: [f64; 2]) -> f64 {
    a[0] * b[0] + a[1] * b[1]
}

pub(crate) fn sub(a: [f64; 2], b: [f64; 2]) -> [f64; 2] {
    [a[0] - b[0], a[1] - b[1]]
}

#[cfg(test)]
mod tests {
    use super::*;

    const W8: MeanWind = MeanWind {
        speed_mps: 8.0,
        direction_deg: 270.0,
    };

    #[test]
    fn flow_unit_follows_meteorological_convention() {
        let [x, y] = flow_unit(270f64.to_radians());
        assert!((x - 1.0).abs() < 1e-12 && y.abs() < 1e-12);
        let [x, y] = flow_unit(180f64.to_radians());
        assert!(x.abs() < 1e-12 && (y - 1.0).abs() < 1e-12);
    }

    #[test]
    fn ramp_interpolates_and_holds_ends() {
        let to = MeanWind {
            speed_mps: 10.0,
            direction_deg: 280.0,
        };
        let s = MeanWindSeries::ramp(100.0, 200.0, W8, to).unwrap();
        assert_eq!(s.at(0.0), W8);
        assert_eq!(s.at(500.0), to);
        let mid = s.at(150.0);
        assert!((mid.speed_mps - 9.0).abs() < 1e-12);
        assert!((mid.direction_deg - 275.0).abs() < 1e-12);
    }

    #[test]
    fn step_switches_at_its_time() {
        let to = MeanWind {
            speed_mps: 6.0,
            direction_deg: 260.0,
        };
        let s = MeanWindSeries::step(50.0, W8, to).unwrap();
        assert_eq!(s.at(49.999), W8);
        assert_eq!(s.at(50.0), to);
    }

    #[test]
    fn direction_unwraps_through_north() {
        let a = MeanWind {
            speed_mps: 8.0,
            direction_deg: 350.0,
        };
        let b = MeanWind {
            speed_mps: 8.0,
            direction_deg: 10.0,
        };
        let s = MeanWindSeries::ramp(0.0, 10.0, a, b).unwrap();
        assert!((s.at(5.0).direction_deg.rem_euclid(360.0)).abs() < 1e-9);
    }

    #[test]
    fn bad_series_are_typed_errors() {
        assert!(matches!(
            MeanWindSeries::from_samples(vec![0.0, -1.0], vec![8.0, 8.0], vec![270.0, 270.0]),
            Err(SimError::NonMonotoneTime { index: 1, .. })
        ));
        assert!(matches!(
            MeanWindSeries::constant(-1.0, 270.0),
            Err(SimError::OutOfRange { .. })
        ));
        assert!(matches!(
            MeanWindSeries::constant(8.0, f64::NAN),
            Err(SimError::NonFinite { .. })
        ));
    }

    #[test]
    fn csv_series_reads_columns_by_name() {
        let dir = std::env::temp_dir().join(format!("wds-csv-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("wind.csv");
        std::fs::write(
            &path,
            "direction_deg,time_s,speed_mps\n270,0,8\n280,100,9\n",
        )
        .unwrap();
        let s = MeanWindSeries::from_csv(&path).unwrap();
        assert!((s.at(50.0).speed_mps - 8.5).abs() < 1e-12);
        std::fs::write(&path, "time_s,speed_mps\n0,8\n").unwrap();
        assert!(matches!(
            MeanWindSeries::from_csv(&path),
            Err(SimError::File { .. })
        ));
    }

    #[test]
    fn cross_wind_arrives_after_travel_from_the_west_boundary() {
        let domain = Domain {
            x_min_m: -500.0,
            x_max_m: 3000.0,
            y_min_m: -500.0,
            y_max_m: 1500.0,
        };
        let series = MeanWindSeries::constant(8.0, 270.0).unwrap();
        let ev = TravellingEvent::new(InflowEvent::cross_wind(1000.0, 1.0), &series, &domain);
        // At x, the cross-wind arrives at 1000 + (x - x_boundary) / U.
        for x in [-500.0, 0.0, 1248.1, 2900.0] {
            let expected = 1000.0 + (x + 500.0) / 8.0;
            assert!((ev.arrival_time_s([x, 300.0]) - expected).abs() < 1e-9);
            assert_eq!(ev.velocity_mps([x, 300.0], expected - 1e-6), (0.0, 0.0));
            assert_eq!(ev.velocity_mps([x, 300.0], expected + 1e-6), (0.0, 1.0));
        }
    }
}
