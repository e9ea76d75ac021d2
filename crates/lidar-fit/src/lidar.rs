//! A nacelle lidar: pose in the ground frame, scan pattern, probe volume, and the measurement
//! equation `v_los = d · V` (paper Eq. 8: `v_los = (x u + y v + z w) / f`).
//!
//! Frames (docs/conventions.md): the **ground frame** has x east, y north, z up; the **lidar
//! frame** has x along the rotor axis pointing downwind, y to its left, z up, origin at the
//! lidar. A nacelle facing the meteorological direction `θ_n` (the direction the rotor faces,
//! i.e. where the wind comes from when aligned) has its lidar x-axis pointing toward
//! `θ_n + 180°`, i.e. at the mathematical heading `ψ = 270° − θ_n` from ground +x. A positive
//! `tilt_deg` raises the lidar x-axis above the horizontal.
//!
//! The sign of `v_los` is positive for flow away from the lidar along the beam (a downwind
//! lidar in aligned flow measures positive speeds).

use nalgebra::{Point3, Rotation3, Unit, Vector3};

use crate::error::LidarError;
use crate::pattern::ScanPattern;
use crate::probe::ProbeVolume;

/// Quadrature nodes per measurement for a probe volume that is not a point.
pub const DEFAULT_QUADRATURE_NODES: usize = 21;

/// A nacelle-mounted lidar with a fixed scan pattern.
///
/// Everything that depends only on the pattern (focal distances, beam directions, probe
/// quadrature) is prepared at construction; [`Lidar::set_pose`] updates the ground-frame
/// geometry in place without allocating, so a simulator can move the nacelle every step.
#[derive(Debug, Clone)]
pub struct Lidar {
    position_m: Point3<f64>,
    nacelle_direction_deg: f64,
    tilt_deg: f64,
    probe: ProbeVolume,
    lidar_to_ground: Rotation3<f64>,
    focus_lidar_m: Vec<Point3<f64>>,
    focal_distance_m: Vec<f64>,
    beam_lidar: Vec<Unit<Vector3<f64>>>,
    beam_ground: Vec<Unit<Vector3<f64>>>,
    focus_ground_m: Vec<Point3<f64>>,
    nodes_per_point: usize,
    probe_offset_m: Vec<f64>,
    probe_weight: Vec<f64>,
}

/// The lidar-to-ground rotation for a nacelle facing `nacelle_direction_deg` (meteorological)
/// with the lidar tilted up by `tilt_deg`.
pub fn lidar_to_ground_rotation(nacelle_direction_deg: f64, tilt_deg: f64) -> Rotation3<f64> {
    let heading_rad = (270.0 - nacelle_direction_deg).to_radians();
    Rotation3::from_axis_angle(&Vector3::z_axis(), heading_rad)
        * Rotation3::from_axis_angle(&Vector3::y_axis(), -tilt_deg.to_radians())
}

/// The mean-wind direction as an angle in the lidar's horizontal plane (degrees,
/// counter-clockwise from the lidar x-axis, in (−180, 180]), for a nacelle facing
/// `nacelle_direction_deg` in wind from `wind_direction_deg`. This is what the fitter needs.
/// It equals `−yaw_deg` with the FLORIS yaw sign (`yaw = wind direction − nacelle direction`).
pub fn wind_angle_in_lidar_frame_deg(wind_direction_deg: f64, nacelle_direction_deg: f64) -> f64 {
    let a = (nacelle_direction_deg - wind_direction_deg).rem_euclid(360.0);
    if a > 180.0 { a - 360.0 } else { a }
}

fn check_finite(field: &'static str, value: f64) -> Result<(), LidarError> {
    if value.is_finite() {
        Ok(())
    } else {
        Err(LidarError::NonFinite {
            field,
            index: 0,
            value,
        })
    }
}

impl Lidar {
    /// A point-measuring, untilted lidar at `position_m` (ground frame, m) on a nacelle facing
    /// `nacelle_direction_deg` (meteorological, the direction the rotor faces).
    pub fn new(
        position_m: Point3<f64>,
        nacelle_direction_deg: f64,
        pattern: &ScanPattern,
    ) -> Result<Self, LidarError> {
        Self::with_options(
            position_m,
            nacelle_direction_deg,
            0.0,
            pattern,
            ProbeVolume::Point,
            DEFAULT_QUADRATURE_NODES,
        )
    }

    /// A lidar with every option: tilt (degrees, positive up), probe volume and the number of
    /// quadrature nodes per measurement (ignored for [`ProbeVolume::Point`]).
    pub fn with_options(
        position_m: Point3<f64>,
        nacelle_direction_deg: f64,
        tilt_deg: f64,
        pattern: &ScanPattern,
        probe: ProbeVolume,
        quadrature_nodes: usize,
    ) -> Result<Self, LidarError> {
        probe.validate()?;
        check_finite("tilt_deg", tilt_deg)?;
        if quadrature_nodes == 0 {
            return Err(LidarError::InvalidParameter {
                field: "quadrature_nodes",
                value: 0.0,
                expected: "at least 1",
            });
        }
        let focus_lidar_m = pattern.focus_points()?;
        let focal_distance_m: Vec<f64> = focus_lidar_m.iter().map(|p| p.coords.norm()).collect();
        let beam_lidar: Vec<_> = focus_lidar_m
            .iter()
            .map(|p| Unit::new_normalize(p.coords))
            .collect();
        let nodes_per_point = probe.node_count(quadrature_nodes);
        let mut probe_offset_m = vec![0.0; nodes_per_point * focus_lidar_m.len()];
        let mut probe_weight = vec![0.0; probe_offset_m.len()];
        for (i, &f) in focal_distance_m.iter().enumerate() {
            let range = i * nodes_per_point..(i + 1) * nodes_per_point;
            probe.fill_nodes(
                f,
                &mut probe_offset_m[range.clone()],
                &mut probe_weight[range],
            );
        }
        let n = focus_lidar_m.len();
        let mut lidar = Lidar {
            position_m,
            nacelle_direction_deg,
            tilt_deg,
            probe,
            lidar_to_ground: Rotation3::identity(),
            focus_lidar_m,
            focal_distance_m,
            beam_ground: beam_lidar.clone(),
            beam_lidar,
            focus_ground_m: vec![Point3::origin(); n],
            nodes_per_point,
            probe_offset_m,
            probe_weight,
        };
        lidar.set_pose(position_m, nacelle_direction_deg)?;
        Ok(lidar)
    }

    /// Moves the lidar (ground frame, m) and turns the nacelle; allocation-free.
    pub fn set_pose(
        &mut self,
        position_m: Point3<f64>,
        nacelle_direction_deg: f64,
    ) -> Result<(), LidarError> {
        for (index, &value) in position_m.coords.iter().enumerate() {
            if !value.is_finite() {
                return Err(LidarError::NonFinite {
                    field: "position_m",
                    index,
                    value,
                });
            }
        }
        check_finite("nacelle_direction_deg", nacelle_direction_deg)?;
        self.position_m = position_m;
        self.nacelle_direction_deg = nacelle_direction_deg;
        self.lidar_to_ground = lidar_to_ground_rotation(nacelle_direction_deg, self.tilt_deg);
        for i in 0..self.focus_lidar_m.len() {
            self.beam_ground[i] = self.lidar_to_ground * self.beam_lidar[i];
            self.focus_ground_m[i] =
                position_m + self.lidar_to_ground * self.focus_lidar_m[i].coords;
        }
        Ok(())
    }

    /// Number of measurements per scan.
    pub fn len(&self) -> usize {
        self.focus_lidar_m.len()
    }

    /// Always false: a lidar cannot be built with an empty pattern.
    pub fn is_empty(&self) -> bool {
        self.focus_lidar_m.is_empty()
    }

    /// Lidar position, ground frame, m.
    pub fn position_m(&self) -> Point3<f64> {
        self.position_m
    }

    /// Direction the nacelle faces, meteorological degrees.
    pub fn nacelle_direction_deg(&self) -> f64 {
        self.nacelle_direction_deg
    }

    /// The probe volume.
    pub fn probe(&self) -> ProbeVolume {
        self.probe
    }

    /// Rotation taking lidar-frame vectors to the ground frame.
    pub fn lidar_to_ground(&self) -> Rotation3<f64> {
        self.lidar_to_ground
    }

    /// Focus points in the lidar frame, m (what the fitter takes).
    pub fn focus_points_lidar_m(&self) -> &[Point3<f64>] {
        &self.focus_lidar_m
    }

    /// Focus points in the ground frame, m (where a simulator samples its field).
    pub fn focus_points_ground_m(&self) -> &[Point3<f64>] {
        &self.focus_ground_m
    }

    /// Unit beam directions in the ground frame.
    pub fn beam_directions_ground(&self) -> &[Unit<Vector3<f64>>] {
        &self.beam_ground
    }

    /// Focal distances `f_i`, m.
    pub fn focal_distances_m(&self) -> &[f64] {
        &self.focal_distance_m
    }

    /// The quadrature of measurement `i`: ground-frame sample points and their weights
    /// (sum 1). One point, the focus, for a point probe. Panics if `i >= len()`.
    pub fn probe_samples(&self, i: usize) -> impl Iterator<Item = (Point3<f64>, f64)> + '_ {
        let range = i * self.nodes_per_point..(i + 1) * self.nodes_per_point;
        let d = self.beam_ground[i];
        let f = self.focal_distance_m[i];
        self.probe_offset_m[range.clone()]
            .iter()
            .zip(&self.probe_weight[range])
            .map(move |(&s, &w)| (self.position_m + d.into_inner() * (f + s), w))
    }

    /// Line-of-sight speeds of one scan of the wind field `field` (ground-frame point in m →
    /// ground-frame velocity in m/s), written to `out_vlos_mps` (one per focus point).
    /// Allocation-free; `field` is called `len() × nodes` times.
    pub fn measure<F>(&self, field: F, out_vlos_mps: &mut [f64]) -> Result<(), LidarError>
    where
        F: Fn(Point3<f64>) -> Vector3<f64>,
    {
        if out_vlos_mps.len() != self.len() {
            return Err(LidarError::LengthMismatch {
                field: "out_vlos_mps",
                expected: self.len(),
                found: out_vlos_mps.len(),
            });
        }
        for (i, out) in out_vlos_mps.iter_mut().enumerate() {
            let d = self.beam_ground[i];
            *out = self
                .probe_samples(i)
                .map(|(p, w)| w * d.dot(&field(p)))
                .sum();
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn line() -> ScanPattern {
        ScanPattern::horizontal_line(500.0, 250.0, 11).unwrap()
    }

    #[test]
    fn aligned_lidar_points_downwind() {
        // Nacelle faces west (270°): wind from the west flows along +x, so does the lidar axis.
        let lidar = Lidar::new(Point3::new(10.0, 20.0, 119.0), 270.0, &line()).unwrap();
        let mid = lidar.focus_points_ground_m()[5];
        assert!((mid - Point3::new(510.0, 20.0, 119.0)).norm() < 1e-9);
        // Lidar +y (left looking downwind) is north.
        assert!(lidar.focus_points_ground_m()[10].y > 20.0);
        // Nacelle facing south (180°): the lidar looks north.
        let lidar = Lidar::new(Point3::origin(), 180.0, &line()).unwrap();
        assert!((lidar.focus_points_ground_m()[5] - Point3::new(0.0, 500.0, 0.0)).norm() < 1e-9);
    }

    #[test]
    fn uniform_flow_gives_the_measurement_equation() {
        // Paper Eq. 8 in the lidar frame: v_los = (x u + y v + z w)/f.
        let pattern = ScanPattern::FocusPoints(vec![
            Point3::new(300.0, 40.0, -10.0),
            Point3::new(100.0, -80.0, 30.0),
        ]);
        let lidar = Lidar::with_options(
            Point3::new(5.0, 6.0, 90.0),
            250.0,
            3.0,
            &pattern,
            ProbeVolume::Point,
            1,
        )
        .unwrap();
        let wind_ground = Vector3::new(7.0, 2.0, 0.5);
        let mut v = [0.0; 2];
        lidar.measure(|_| wind_ground, &mut v).unwrap();
        let wind_lidar = lidar.lidar_to_ground().inverse() * wind_ground;
        for (p, v) in lidar.focus_points_lidar_m().iter().zip(v) {
            let expected = p.coords.dot(&wind_lidar) / p.coords.norm();
            assert!((v - expected).abs() < 1e-12);
        }
    }

    #[test]
    fn wind_angle_is_minus_yaw() {
        // Nacelle at 260° in wind from 270°: yaw = +10°, the wind comes 10° clockwise of the
        // rotor axis, i.e. it blows toward −y in the lidar frame: angle −10°.
        assert!((wind_angle_in_lidar_frame_deg(270.0, 260.0) + 10.0).abs() < 1e-12);
        assert!((wind_angle_in_lidar_frame_deg(5.0, 355.0) + 10.0).abs() < 1e-12);
        let lidar = Lidar::new(Point3::origin(), 260.0, &line()).unwrap();
        let wind = Vector3::new(1.0, 0.0, 0.0); // from 270°
        let in_lidar = lidar.lidar_to_ground().inverse() * wind;
        assert!((in_lidar.y.atan2(in_lidar.x).to_degrees() + 10.0).abs() < 1e-9);
    }

    #[test]
    fn pulsed_probe_averages_a_linear_field_exactly() {
        let lidar = Lidar::with_options(
            Point3::origin(),
            270.0,
            0.0,
            &line(),
            ProbeVolume::Pulsed {
                range_gate_m: 30.0,
                pulse_fwhm_m: 30.0,
            },
            31,
        )
        .unwrap();
        let field = |p: Point3<f64>| Vector3::new(5.0 + 0.01 * p.x, 0.0, 0.0);
        let mut v = vec![0.0; lidar.len()];
        lidar.measure(field, &mut v).unwrap();
        let mut point = vec![0.0; lidar.len()];
        Lidar::new(Point3::origin(), 270.0, &line())
            .unwrap()
            .measure(field, &mut point)
            .unwrap();
        for (a, b) in v.iter().zip(&point) {
            assert!((a - b).abs() < 1e-9, "{a} vs {b}");
        }
    }

    #[test]
    fn probe_volume_smooths_a_sharp_feature() {
        // A step in u at x = 500 m: a point lidar at 500 m sees half of it only by luck of the
        // tie; a 30 m range gate sees the average across the step.
        let pattern = ScanPattern::FocusPoints(vec![Point3::new(500.0, 0.0, 0.0)]);
        let field = |p: Point3<f64>| Vector3::new(if p.x < 500.0 { 4.0 } else { 8.0 }, 0.0, 0.0);
        let pulsed = Lidar::with_options(
            Point3::origin(),
            270.0,
            0.0,
            &pattern,
            ProbeVolume::Pulsed {
                range_gate_m: 30.0,
                pulse_fwhm_m: 30.0,
            },
            40,
        )
        .unwrap();
        let mut v = [0.0];
        pulsed.measure(field, &mut v).unwrap();
        assert!((v[0] - 6.0).abs() < 1e-9, "{}", v[0]);
    }

    #[test]
    fn wrong_output_length_is_an_error() {
        let lidar = Lidar::new(Point3::origin(), 270.0, &line()).unwrap();
        let mut v = [0.0; 3];
        assert_eq!(
            lidar.measure(|_| Vector3::x(), &mut v),
            Err(LidarError::LengthMismatch {
                field: "out_vlos_mps",
                expected: 11,
                found: 3
            })
        );
    }
}
