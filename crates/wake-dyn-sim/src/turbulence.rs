//! Synthetic turbulence: a seeded, frozen, periodic 2D field of (u', v') in the horizontal
//! plane at hub height, advected with the mean wind (Taylor's hypothesis).
//!
//! Why this model: the controller exists to handle wake meandering, and meandering comes from
//! the lateral velocity v' at the scales of a rotor and larger. A 2D spectral field gives that
//! with exact control of the two quantities the user specifies (TI and length scale), is
//! periodic (long runs tile it), and costs one FFT. Mann's (1998) 3D sheared spectrum would add
//! vertical structure and u–w coupling, which a hub-height OP model cannot use.
//!
//! The spectrum: an isotropic 2D spectral density Φ(k) ∝ (1 + (a k)²)^(-4/3), whose 1D
//! (line) spectrum integrates exactly to the von Kármán form F(k₁) ∝ (1 + (a k₁)²)^(-5/6):
//! flat below 1/a, k₁^(-5/3) in the inertial range. With a = 1.339 L the integral length
//! scale of the field is L. The u' and v' components are the real and imaginary parts of one
//! complex field with circular Gaussian coefficients, so they are independent with the same
//! spectrum; v' is scaled to `lateral_std_ratio` × σ_u (IEC 61400-1 gives 0.8).
//!
//! The field's x axis is laid along the mean wind, and its k_x = 0 modes (structures that are
//! uniform along the wind) are left out: every line along the wind then averages to exactly
//! zero, so the time mean at a fixed point over the field's period is the set mean wind — as
//! the mean wind is defined in the first place. They hold a fraction 1/n_x of the energy.

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};
use rustfft::{FftPlanner, num_complex::Complex};

use crate::error::{SimError, positive};

/// von Kármán's constant relating the spectral length `a` to the integral length scale:
/// a = 1.339 L, from L = a √π Γ(5/6) / Γ(1/3).
const VON_KARMAN_A_OVER_L: f64 = 1.339;

/// The largest grid side generated; larger domains tile the field periodically.
pub const MAX_GRID_SIDE: usize = 2048;

/// What moves the wake centre (the OP chains) through the turbulence.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Meander {
    /// Meandering frame (DWM, FAST.Farm): the chains move with the *wake-scale* part of the
    /// turbulence, the field low-passed by the wake's own cross-section, and the
    /// instantaneous wake is narrowed so that its time mean is the steady (time-averaged)
    /// model it came from. See docs/wake-dyn-sim.md.
    #[default]
    WakeScale,
    /// The chains move with the point value of the turbulence and carry the steady
    /// (time-averaged) Gaussian: wake spreading is counted twice (the model before issue 11,
    /// kept to compare).
    Point,
}

/// Settings of the synthetic turbulence field.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default)]
pub struct TurbulenceConfig {
    /// Integral length scale of u' (m). IEC 61400-1 (hub above 60 m): 3.5 Λ₁ = 147 m.
    pub length_scale_m: f64,
    /// Grid spacing of the field (m).
    pub grid_spacing_m: f64,
    /// Standard deviation of v' over that of u'.
    pub lateral_std_ratio: f64,
    /// What moves the wakes (default [`Meander::WakeScale`]).
    pub meander: Meander,
    /// Standard deviation of the Gaussian filter that makes the wake-scale field (m);
    /// `None` (the default) = the steady wake's lateral width σ_y at 5 D behind the first
    /// turbine, unyawed, at the mean wind (the wake's own cross-section; docs/wake-dyn-sim.md).
    pub meander_filter_sigma_m: Option<f64>,
}

impl Default for TurbulenceConfig {
    fn default() -> Self {
        Self {
            length_scale_m: 147.0,
            grid_spacing_m: 10.0,
            lateral_std_ratio: 0.8,
            meander: Meander::WakeScale,
            meander_filter_sigma_m: None,
        }
    }
}

impl TurbulenceConfig {
    pub(crate) fn validate(&self) -> Result<(), SimError> {
        positive("turbulence.length_scale_m", self.length_scale_m)?;
        positive("turbulence.grid_spacing_m", self.grid_spacing_m)?;
        positive("turbulence.lateral_std_ratio", self.lateral_std_ratio)?;
        if let Some(s) = self.meander_filter_sigma_m {
            positive("turbulence.meander_filter_sigma_m", s)?;
        }
        Ok(())
    }
}

/// A frozen periodic field of turbulent velocity fluctuations (u' along, v' across the mean
/// wind), sampled by bilinear interpolation.
#[derive(Debug, Clone)]
pub struct TurbulenceField {
    nx: usize,
    ny: usize,
    spacing_m: f64,
    /// (u', v') per node, row-major (y slow, x fast), m/s. f32 halves the memory the hot
    /// loop streams through, and a node's two components share a cache line: a sample reads
    /// two lines, not four (the fields are tens of MB, far beyond the caches).
    uv: Vec<[f32; 2]>,
    /// The wake-scale field (u', v' low-passed), same layout, when generated with a filter.
    meander: Option<Vec<[f32; 2]>>,
}

impl TurbulenceField {
    /// Generates a field with standard deviation `sigma_u_mps` of u', covering at least
    /// `extent_m` (x, y) up to [`MAX_GRID_SIDE`] cells a side (then it tiles).
    pub fn generate(
        config: &TurbulenceConfig,
        sigma_u_mps: f64,
        extent_m: [f64; 2],
        seed: u64,
    ) -> Result<Self, SimError> {
        Self::generate_with_meander(config, sigma_u_mps, extent_m, seed, None)
    }

    /// Like [`Self::generate`], and with `filter_sigma_m` also the wake-scale field
    /// ([`Self::sample_meander`]): the same realisation low-passed by an isotropic Gaussian of
    /// standard deviation `filter_sigma_m`, transfer function exp(−k²σ²/2) applied to the
    /// spectral coefficients (exact, one more FFT).
    pub fn generate_with_meander(
        config: &TurbulenceConfig,
        sigma_u_mps: f64,
        extent_m: [f64; 2],
        seed: u64,
        filter_sigma_m: Option<f64>,
    ) -> Result<Self, SimError> {
        config.validate()?;
        positive("turbulence sigma_u_mps", sigma_u_mps)?;
        if let Some(s) = filter_sigma_m {
            positive("turbulence.meander_filter_sigma_m", s)?;
        }
        let h = config.grid_spacing_m;
        // At least 8 integral scales a side so the largest eddies are resolved.
        let side = |extent: f64| {
            let cells = (extent.max(8.0 * config.length_scale_m) / h).ceil() as usize;
            cells
                .clamp(16, MAX_GRID_SIDE)
                .next_power_of_two()
                .min(MAX_GRID_SIDE)
        };
        let (nx, ny) = (side(extent_m[0]), side(extent_m[1]));
        let a = VON_KARMAN_A_OVER_L * config.length_scale_m;
        let wavenumber = |i: usize, n: usize| {
            let m = if i <= n / 2 {
                i as f64
            } else {
                i as f64 - n as f64
            };
            2.0 * std::f64::consts::PI * m / (n as f64 * h)
        };

        // Spectral density on the grid (without the k_x = 0 modes, see the module docs),
        // normalised so that the expected variance of the real part is sigma_u².
        let mut density = vec![0.0; nx * ny];
        for j in 0..ny {
            let ky = wavenumber(j, ny);
            for i in 0..nx {
                let kx = wavenumber(i, nx);
                if i != 0 {
                    density[j * nx + i] = (1.0 + a * a * (kx * kx + ky * ky)).powf(-4.0 / 3.0);
                }
            }
        }
        let total: f64 = density.iter().sum();
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut field: Vec<Complex<f64>> = density
            .iter()
            .map(|&d| {
                // E|c|² = 2 σ² d / Σd, so Var(Re X) = Var(Im X) = σ² after the inverse FFT.
                let amp = (d / total).sqrt() * sigma_u_mps;
                let re: f64 = StandardNormal.sample(&mut rng);
                let im: f64 = StandardNormal.sample(&mut rng);
                Complex::new(amp * re, amp * im)
            })
            .collect();
        let v_scale = config.lateral_std_ratio;
        let meander = filter_sigma_m.map(|s| {
            let mut filtered = field.clone();
            for j in 0..ny {
                let ky = wavenumber(j, ny);
                for i in 0..nx {
                    let kx = wavenumber(i, nx);
                    filtered[j * nx + i] *= (-0.5 * s * s * (kx * kx + ky * ky)).exp();
                }
            }
            inverse_fft_2d(&mut filtered, nx, ny);
            filtered
                .iter()
                .map(|c| [c.re as f32, (c.im * v_scale) as f32])
                .collect()
        });
        inverse_fft_2d(&mut field, nx, ny);

        Ok(Self {
            nx,
            ny,
            spacing_m: h,
            uv: field
                .iter()
                .map(|c| [c.re as f32, (c.im * v_scale) as f32])
                .collect(),
            meander,
        })
    }

    /// Negates every fluctuation (u', v' and their wake-scale part): the antithetic field of
    /// the same draw. Exact (a sign flip), and so is every sample of it, since the bilinear
    /// interpolation is odd in the node values.
    pub fn negate(&mut self) {
        let flip = |uv: &mut [[f32; 2]]| {
            for node in uv {
                *node = [-node[0], -node[1]];
            }
        };
        flip(&mut self.uv);
        if let Some(m) = &mut self.meander {
            flip(m);
        }
    }

    /// Grid size (nx, ny).
    pub fn shape(&self) -> (usize, usize) {
        (self.nx, self.ny)
    }

    /// Grid spacing (m).
    pub fn spacing_m(&self) -> f64 {
        self.spacing_m
    }

    /// The u' grid values (row-major, x fast) (m/s), a copy.
    pub fn u_grid(&self) -> Vec<f32> {
        self.uv.iter().map(|n| n[0]).collect()
    }

    /// The v' grid values (row-major, x fast) (m/s), a copy.
    pub fn v_grid(&self) -> Vec<f32> {
        self.uv.iter().map(|n| n[1]).collect()
    }

    /// (u', v') at field coordinates `p` (m; x along the mean wind), periodic, bilinear
    /// between grid nodes.
    #[inline]
    pub fn sample(&self, p: [f64; 2]) -> (f64, f64) {
        self.bilinear(p, &self.uv)
    }

    /// The wake-scale (low-passed) (u', v') at `p`; the point value if the field was
    /// generated without a filter.
    #[inline]
    pub fn sample_meander(&self, p: [f64; 2]) -> (f64, f64) {
        match &self.meander {
            Some(uv) => self.bilinear(p, uv),
            None => self.sample(p),
        }
    }

    /// The wake-scale v' grid values, if generated (row-major, x fast) (m/s), a copy.
    pub fn meander_v_grid(&self) -> Option<Vec<f32>> {
        self.meander
            .as_ref()
            .map(|uv| uv.iter().map(|n| n[1]).collect())
    }

    #[inline]
    fn bilinear(&self, p: [f64; 2], g: &[[f32; 2]]) -> (f64, f64) {
        let fx = p[0] / self.spacing_m;
        let fy = p[1] / self.spacing_m;
        let (x0, y0) = (fx.floor(), fy.floor());
        let (tx, ty) = ((fx - x0) as f32, (fy - y0) as f32);
        // Both sides are powers of two, so wrapping is a mask (two's complement handles < 0).
        let (mx, my) = (self.nx - 1, self.ny - 1);
        let i0 = (x0 as i64 as usize) & mx;
        let j0 = (y0 as i64 as usize) & my;
        let (i1, j1) = ((i0 + 1) & mx, (j0 + 1) & my);
        let (r0, r1) = (j0 * self.nx, j1 * self.nx);
        let (g00, g10, g01, g11) = (g[r0 + i0], g[r0 + i1], g[r1 + i0], g[r1 + i1]);
        let lerp = |c: usize| {
            let a = g00[c] + tx * (g10[c] - g00[c]);
            let b = g01[c] + tx * (g11[c] - g01[c]);
            f64::from(a + ty * (b - a))
        };
        (lerp(0), lerp(1))
    }
}

/// In-place unnormalised inverse 2D FFT of a row-major (x fast) grid.
fn inverse_fft_2d(data: &mut [Complex<f64>], nx: usize, ny: usize) {
    let mut planner = FftPlanner::new();
    let row = planner.plan_fft_inverse(nx);
    row.process(data);
    let col = planner.plan_fft_inverse(ny);
    let mut column = vec![Complex::new(0.0, 0.0); ny];
    for i in 0..nx {
        for j in 0..ny {
            column[j] = data[j * nx + i];
        }
        col.process(&mut column);
        for j in 0..ny {
            data[j * nx + i] = column[j];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn field(seed: u64) -> TurbulenceField {
        let config = TurbulenceConfig {
            length_scale_m: 100.0,
            grid_spacing_m: 10.0,
            lateral_std_ratio: 0.8,
            ..TurbulenceConfig::default()
        };
        TurbulenceField::generate(&config, 0.48, [5000.0, 5000.0], seed).unwrap()
    }

    fn variance(g: &[f32]) -> f64 {
        let n = g.len() as f64;
        let mean = g.iter().map(|&x| f64::from(x)).sum::<f64>() / n;
        g.iter()
            .map(|&x| (f64::from(x) - mean).powi(2))
            .sum::<f64>()
            / n
    }

    /// The antithetic field: every node of u', v' and of the wake-scale field exactly the
    /// negated one of the same draw, and so every sample between nodes.
    #[test]
    fn a_negated_field_is_exactly_the_negated_draw() {
        let config = TurbulenceConfig::default();
        let drawn =
            TurbulenceField::generate_with_meander(&config, 0.48, [3000.0, 2000.0], 5, Some(68.0))
                .unwrap();
        let mut negated = drawn.clone();
        negated.negate();
        let neg = |g: Vec<f32>| g.into_iter().map(|x| -x).collect::<Vec<_>>();
        let bits = |g: Vec<f32>| g.into_iter().map(f32::to_bits).collect::<Vec<_>>();
        assert_eq!(bits(negated.u_grid()), bits(neg(drawn.u_grid())));
        assert_eq!(bits(negated.v_grid()), bits(neg(drawn.v_grid())));
        assert_eq!(
            bits(negated.meander_v_grid().unwrap()),
            bits(neg(drawn.meander_v_grid().unwrap()))
        );
        for i in 0..2000 {
            let p = [i as f64 * 7.31 - 3000.0, (i as f64 * 3.17).sin() * 4000.0];
            for (a, b) in [
                (drawn.sample(p), negated.sample(p)),
                (drawn.sample_meander(p), negated.sample_meander(p)),
            ] {
                assert_eq!(
                    ((-a.0).to_bits(), (-a.1).to_bits()),
                    (b.0.to_bits(), b.1.to_bits())
                );
            }
        }
    }

    #[test]
    fn variance_matches_ti_squared() {
        // sigma_u = TI U = 0.06 * 8 = 0.48 m/s. A finite field's variance scatters around the
        // expected value; averaged over seeds it must come within a few per cent.
        let seeds = 0u64..4;
        let (mut vu, mut vv) = (0.0, 0.0);
        for seed in seeds.clone() {
            let f = field(seed);
            vu += variance(&f.u_grid());
            vv += variance(&f.v_grid());
        }
        let n = seeds.end as f64;
        let (su, sv) = ((vu / n).sqrt(), (vv / n).sqrt());
        assert!((su / 0.48 - 1.0).abs() < 0.05, "sigma_u = {su}");
        assert!((sv / (0.8 * 0.48) - 1.0).abs() < 0.05, "sigma_v = {sv}");
    }

    /// Row-averaged one-sided power spectrum of u' along x.
    fn line_spectrum(f: &TurbulenceField) -> Vec<f64> {
        let (nx, ny) = f.shape();
        let fft = FftPlanner::new().plan_fft_forward(nx);
        let mut spectrum = vec![0.0; nx / 2];
        let mut row = vec![Complex::new(0.0, 0.0); nx];
        let grid = f.u_grid();
        for j in 0..ny {
            for (r, &u) in row.iter_mut().zip(&grid[j * nx..(j + 1) * nx]) {
                *r = Complex::new(f64::from(u), 0.0);
            }
            fft.process(&mut row);
            for (s, c) in spectrum.iter_mut().zip(&row) {
                *s += c.norm_sqr();
            }
        }
        spectrum
    }

    #[test]
    fn line_spectrum_has_inertial_slope_minus_five_thirds() {
        let config = TurbulenceConfig {
            length_scale_m: 100.0,
            grid_spacing_m: 5.0,
            lateral_std_ratio: 0.8,
            ..TurbulenceConfig::default()
        };
        let f = TurbulenceField::generate(&config, 0.48, [5000.0, 5000.0], 7).unwrap();
        let (nx, ny) = f.shape();
        let spectrum = line_spectrum(&f);
        let dk = 2.0 * std::f64::consts::PI / (nx as f64 * f.spacing_m());
        let a = VON_KARMAN_A_OVER_L * 100.0;
        // Inertial range: well above 1/a, below a quarter of the Nyquist wavenumber. The
        // measured slope is held against -5/3 and against the von Karman shape fitted over the
        // same bins: the grid's line spectrum, the 2D density summed over the resolved k_y
        // (not yet fully -5/3 at k a = 6, and a little steeper near Nyquist where the k_y sum
        // is cut off).
        let fit = |points: &[(f64, f64)]| {
            let n = points.len() as f64;
            let (sx, sy) = points
                .iter()
                .fold((0.0, 0.0), |(a, b), (x, y)| (a + x, b + y));
            let sxx: f64 = points.iter().map(|(x, _)| x * x).sum();
            let sxy: f64 = points.iter().map(|(x, y)| x * y).sum();
            (n * sxy - sx * sy) / (n * sxx - sx * sx)
        };
        let bins: Vec<usize> = (1..nx / 4).filter(|&m| m as f64 * dk * a > 6.0).collect();
        assert!(bins.len() > 50);
        let measured: Vec<(f64, f64)> = bins
            .iter()
            .map(|&m| ((m as f64 * dk).ln(), spectrum[m].ln()))
            .collect();
        let model: Vec<(f64, f64)> = bins
            .iter()
            .map(|&m| {
                let k = m as f64 * dk;
                let line: f64 = (0..ny)
                    .map(|j| {
                        let ky = 2.0 * std::f64::consts::PI * (j.min(ny - j) as f64)
                            / (ny as f64 * f.spacing_m());
                        (1.0 + a * a * (k * k + ky * ky)).powf(-4.0 / 3.0)
                    })
                    .sum();
                (k.ln(), line.ln())
            })
            .collect();
        let (slope, model_slope) = (fit(&measured), fit(&model));
        assert!(
            (slope - model_slope).abs() < 0.05,
            "slope {slope} vs model {model_slope}"
        );
        assert!((slope + 5.0 / 3.0).abs() < 0.1, "slope = {slope}");
    }

    #[test]
    fn integral_length_scale_matches_the_setting() {
        // Autocorrelation along x from the averaged line spectrum (Wiener–Khinchin), integrated
        // to its first zero crossing. That truncation and the finite field bias it low a little.
        let mut scale = 0.0;
        let seeds = 0u64..3;
        for seed in seeds.clone() {
            let f = field(seed);
            let (nx, _) = f.shape();
            let spectrum = line_spectrum(&f);
            let mut full: Vec<Complex<f64>> = (0..nx)
                .map(|m| Complex::new(spectrum[m.min(nx - m).min(nx / 2 - 1)], 0.0))
                .collect();
            full[0] = Complex::new(0.0, 0.0);
            FftPlanner::new().plan_fft_inverse(nx).process(&mut full);
            let r0 = full[0].re;
            let mut integral = 0.0;
            for c in &full[..nx / 2] {
                let rho = c.re / r0;
                if rho <= 0.0 {
                    break;
                }
                integral += rho * f.spacing_m();
            }
            scale += (integral - 0.5 * f.spacing_m()) / seeds.end as f64;
        }
        assert!((scale / 100.0 - 1.0).abs() < 0.25, "L = {scale} m");
    }

    #[test]
    fn every_line_along_the_wind_averages_to_zero() {
        let f = field(5);
        let (nx, ny) = f.shape();
        let grid = f.u_grid();
        for j in (0..ny).step_by(37) {
            let row = &grid[j * nx..(j + 1) * nx];
            let mean = row.iter().map(|&x| f64::from(x)).sum::<f64>() / nx as f64;
            assert!(mean.abs() < 1e-5, "row {j}: mean {mean}");
        }
    }

    #[test]
    fn sampling_is_periodic_and_hits_grid_nodes() {
        let f = field(3);
        let (nx, ny) = f.shape();
        let h = f.spacing_m();
        let (u, v) = f.sample([5.0 * h, 7.0 * h]);
        assert!((u - f64::from(f.u_grid()[7 * nx + 5])).abs() < 1e-6);
        assert!((v - f64::from(f.v_grid()[7 * nx + 5])).abs() < 1e-6);
        let p = [123.4, -56.7];
        let q = [p[0] + nx as f64 * h, p[1] - 2.0 * ny as f64 * h];
        let (a, b) = (f.sample(p), f.sample(q));
        assert!((a.0 - b.0).abs() < 1e-5 && (a.1 - b.1).abs() < 1e-5);
    }

    #[test]
    fn same_seed_same_field_other_seed_differs() {
        assert_eq!(field(11).u_grid(), field(11).u_grid());
        assert_ne!(field(11).u_grid(), field(12).u_grid());
    }

    #[test]
    fn bad_settings_are_typed_errors() {
        let bad = TurbulenceConfig {
            length_scale_m: -1.0,
            ..TurbulenceConfig::default()
        };
        assert!(matches!(
            TurbulenceField::generate(&bad, 0.5, [1000.0, 1000.0], 0),
            Err(SimError::OutOfRange { .. })
        ));
    }
}
