//! The paper's example wake fit (figure `fig:example-wake-fit`): u measured at 3 D downstream at
//! hub height, y = 0..560 m. The paper's fit is one Gaussian with its estimated position at
//! y = 214.81 m (`lidar_example_estimated_position.csv`).

use lidar_fit::{CentreRule, FitConfig, Fitter, Loss, WakeFit};

const DATA: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared/data/");
/// DTU 10 MW rotor diameter, the paper's turbine: sets the σ bounds [0.05 D, 2 D].
const D_M: f64 = 178.3;

fn read_csv(name: &str) -> (Vec<f64>, Vec<f64>) {
    let text = std::fs::read_to_string(format!("{DATA}{name}")).expect("shared data present");
    text.lines()
        .skip(1)
        .filter(|l| !l.trim().is_empty())
        .map(|l| {
            let mut it = l.split(',').map(|v| v.trim().parse::<f64>().unwrap());
            (it.next().unwrap(), it.next().unwrap())
        })
        .unzip()
}

fn fit(cfg: FitConfig) -> WakeFit {
    let (y, u) = read_csv("lidar_example_profile.csv");
    Fitter::new(cfg).unwrap().fit_profile(&y, &u).unwrap()
}

fn config(gaussians: usize, loss: Loss) -> FitConfig {
    FitConfig {
        gaussians,
        loss,
        ..FitConfig::for_rotor(D_M)
    }
}

fn paper_position_m() -> f64 {
    read_csv("lidar_example_estimated_position.csv").0[0]
}

#[test]
fn one_gaussian_least_squares_gives_the_papers_position() {
    let f = fit(config(1, Loss::Linear));
    assert!(
        (f.wake_centre_m - paper_position_m()).abs() < 1.0,
        "{} vs {}",
        f.wake_centre_m,
        paper_position_m()
    );
    // Its standard error is a few metres: the paper's one-Gaussian model misses the partial
    // deficit near y = 40 m and the speed-up shoulders, so the residual is large.
    let se = f.std_errors.unwrap().weighted_centre_m;
    assert!(se > 1.0 && se < 10.0, "{se}");
}

#[test]
fn one_gaussian_reproduces_the_papers_fitted_curve() {
    // The plotted "Gaussian fit" curve, point by point.
    let f = fit(config(1, Loss::Linear));
    let (y, u) = read_csv("lidar_example_fit.csv");
    let worst = y
        .iter()
        .zip(&u)
        .map(|(&y, &u)| (f.profile.speed_mps(y) - u).abs())
        .fold(0.0, f64::max);
    assert!(
        worst < 0.02,
        "largest difference to the paper's curve {worst} m/s"
    );
}

#[test]
fn robust_losses_move_the_centre_by_about_a_metre_or_two() {
    let plain = fit(config(1, Loss::Linear)).wake_centre_m;
    for loss in [Loss::Huber, Loss::SoftL1] {
        let shift = fit(config(1, loss)).wake_centre_m - plain;
        // With k = 0.25 m/s both downweight the misfit on the wake's right flank (y ≈ 230 m,
        // where the measured profile has a second dip) and move the centre toward it.
        assert!(shift > 0.3 && shift < 3.0, "{loss:?}: {shift} m");
    }
}

#[test]
fn two_gaussians_separate_the_partial_deficit_near_40_m() {
    let f = fit(config(2, Loss::Linear));
    let [main, side] = f.profile.components;
    assert!((main.centre_m - paper_position_m()).abs() < 3.0, "{main:?}");
    assert!((side.centre_m - 40.0).abs() < 10.0, "{side:?}");
    // The second component pulls Eq. 3's weighted mean far from the main wake…
    assert!(
        f.weighted_centre_m < paper_position_m() - 30.0,
        "{}",
        f.weighted_centre_m
    );
    // …while the component nearest the expected position stays on it.
    let nearest = fit(FitConfig {
        centre_rule: CentreRule::NearestSetpoint,
        expected_m: Some(200.0),
        ..config(2, Loss::Linear)
    });
    assert_eq!(nearest.wake_centre_m, main.centre_m);
    // Two Gaussians fit the data better than one.
    assert!(f.rmse_mps < fit(config(1, Loss::Linear)).rmse_mps);
}

/// The one centre rule in a single fit: the deepest component is the main wake too, and the
/// nearest rules refuse to run without an expected position.
#[test]
fn every_centre_rule_reports_from_the_detectable_components() {
    let f = fit(FitConfig {
        centre_rule: CentreRule::LargestAmplitude,
        ..config(2, Loss::Linear)
    });
    assert_eq!(f.wake_centre_m, f.profile.components[0].centre_m);
    let weighted = fit(config(2, Loss::Linear));
    assert_eq!(weighted.wake_centre_m, weighted.weighted_centre_m);
    for rule in [CentreRule::NearestSetpoint, CentreRule::Tracking] {
        let e = Fitter::new(FitConfig {
            centre_rule: rule,
            ..config(2, Loss::Linear)
        })
        .unwrap_err()
        .to_string();
        assert!(e.contains("expected_m"), "{e}");
    }
}
