//! Bode and mixed-sensitivity plots: files are written in both formats with the curves asked
//! for, and bad input is a typed error that writes nothing.

mod common;

use std::path::PathBuf;

use hinf_tune::plot::{self, Curve, FrequencyUnit, Panel};
use hinf_tune::{
    ControlLaw, Frd, ModelError, Plant, PlotError, Problem, Structure, Tf, Weights, fit_rational,
};

fn out(name: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("hinf-tune-plot");
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join(name);
    let _ = std::fs::remove_file(&p);
    p
}

/// Width and height from a PNG's IHDR chunk, after checking the signature.
fn png_size(bytes: &[u8]) -> (u32, u32) {
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n", "not a PNG");
    assert_eq!(&bytes[12..16], b"IHDR");
    let be = |i: usize| u32::from_be_bytes(bytes[i..i + 4].try_into().unwrap());
    (be(16), be(20))
}

fn seed() -> (Tf, Frd, Tf, Weights) {
    let data = common::seed_bode();
    let g = fit_rational(&data, 2, 5).unwrap().tf;
    let k = Structure::pi().controller(&[4.35e-3, 7.307e-3]).unwrap();
    let w = Weights::paper(0.02, 1e-7, 2.0, 0.005, 20.0).unwrap();
    (g, data.to_frd(), k, w)
}

#[test]
fn bode_png_and_svg_of_model_data_and_controller() {
    let (g, frd, k, w) = seed();
    let ws = w.ws.unwrap();
    let grid = Problem::grid(1e-4, 10.0, 300);
    let curves = [
        Curve::model("G (2/5 fit)", &g),
        Curve::data("G (published)", &frd),
        Curve::model("K (PI)", &k),
        Curve::inverse_weight("1/|W_S|", &ws, 1.0),
    ];
    let png = out("bode.png");
    plot::bode(&png, "seed plant", FrequencyUnit::Hz, &grid, &curves).unwrap();
    let bytes = std::fs::read(&png).unwrap();
    // Two panels (magnitude, phase) of 380 px below a 60 px title.
    assert_eq!(png_size(&bytes), (1000, 60 + 2 * 380));
    assert!(bytes.len() > 20_000, "PNG only {} bytes", bytes.len());

    let svg = out("bode.svg");
    plot::bode(
        &svg,
        "seed plant",
        FrequencyUnit::RadPerSecond,
        &grid,
        &curves,
    )
    .unwrap();
    let text = std::fs::read_to_string(&svg).unwrap();
    assert!(text.starts_with("<svg"), "{}", &text[..40.min(text.len())]);
    assert!(text.trim_end().ends_with("</svg>"));
    for label in ["G (2/5 fit)", "G (published)", "K (PI)", "1/|W_S|", "rad/s"] {
        assert!(text.contains(label), "SVG lacks {label:?}");
    }
    // Models: 3 magnitude + 2 phase lines and their 5 legend marks; the data as markers, one
    // per published point inside the grid in each panel.
    assert!(text.matches("<polyline").count() >= 10);
    let inside = frd
        .omega_rad_s()
        .iter()
        .filter(|&&w| (grid[0]..=grid[grid.len() - 1]).contains(&w))
        .count();
    assert!(inside > 50);
    assert!(text.matches("<circle").count() >= 2 * inside);
}

#[test]
fn mixed_sensitivity_shows_t_only_with_wt() {
    let (g, _, k, mut w) = seed();
    let grid = Problem::grid(1e-5, 1e2, 300);
    let plant = Plant::Tf(g);
    let svg = out("sens.svg");
    plot::mixed_sensitivity(
        &svg,
        FrequencyUnit::RadPerSecond,
        &grid,
        &plant,
        ControlLaw::Reversed,
        &k,
        &w,
        Some(1.926),
    )
    .unwrap();
    let text = std::fs::read_to_string(&svg).unwrap();
    for label in ["|S|", "1/|W_S|", "κ/|W_S|", "|U|", "1/|W_U|", "κ = 1.9260"] {
        assert!(text.contains(label), "SVG lacks {label:?}");
    }
    assert!(!text.contains("complementary"));

    w.wt = Some(Tf::rational(&[1.0, 0.0], &[0.01, 1.0]).unwrap());
    let png = out("sens.png");
    plot::mixed_sensitivity(
        &png,
        FrequencyUnit::Hz,
        &grid,
        &plant,
        ControlLaw::Reversed,
        &k,
        &w,
        None,
    )
    .unwrap();
    let bytes = std::fs::read(&png).unwrap();
    assert_eq!(
        png_size(&bytes),
        (1000, 60 + 3 * 300),
        "three panels with W_T"
    );
    assert!(bytes.len() > 20_000);
}

#[test]
fn frd_plant_is_not_extrapolated() {
    let (_, frd, k, w) = seed();
    let plant = Plant::Frd {
        frd: frd.clone(),
        unstable_poles: 0,
    };
    // A grid entirely outside the data: nothing may be drawn.
    let hi = frd.omega_rad_s().last().unwrap() * 10.0;
    let e = plot::mixed_sensitivity(
        &out("outside.png"),
        FrequencyUnit::Hz,
        &Problem::grid(hi, hi * 10.0, 20),
        &plant,
        ControlLaw::Reversed,
        &k,
        &w,
        None,
    )
    .unwrap_err();
    assert_eq!(
        e,
        PlotError::Grid(ModelError::Empty {
            field: "omega_rad_s"
        })
    );
    let e = plot::bode(
        &out("outside_bode.png"),
        "data",
        FrequencyUnit::Hz,
        &[hi, hi * 2.0],
        &[Curve::data("G", &frd)],
    )
    .unwrap_err();
    assert_eq!(
        e,
        PlotError::NoFinitePoints {
            label: "G".to_string()
        }
    );
}

#[test]
fn bad_input_is_a_typed_error_and_writes_nothing() {
    let g = Tf::rational(&[1.0], &[1.0, 1.0]).unwrap();
    let curves = [Curve::model("G", &g)];
    let p = out("bad.png");
    let bode = |grid: &[f64]| plot::bode(&p, "bad", FrequencyUnit::Hz, grid, &curves);
    assert_eq!(
        bode(&[]).unwrap_err(),
        PlotError::Grid(ModelError::Empty {
            field: "omega_rad_s"
        })
    );
    assert_eq!(
        bode(&[0.1, 0.0, 1.0]).unwrap_err(),
        PlotError::Grid(ModelError::NonPositiveFrequency {
            field: "omega_rad_s",
            index: 1,
            value: 0.0
        })
    );
    assert!(matches!(
        bode(&[-1.0, 1.0]).unwrap_err(),
        PlotError::Grid(ModelError::NonPositiveFrequency { index: 0, .. })
    ));
    assert!(matches!(
        bode(&[1.0, f64::NAN]).unwrap_err(),
        PlotError::Grid(ModelError::NonFinite { index: 1, .. })
    ));
    assert!(matches!(
        bode(&[1.0, 0.5]).unwrap_err(),
        PlotError::Grid(ModelError::NonMonotone { index: 1, .. })
    ));
    assert!(!p.exists(), "an error must not leave a file");

    let grid = [0.1, 1.0];
    assert!(matches!(
        plot::bode(&p, "none", FrequencyUnit::Hz, &grid, &[]),
        Err(PlotError::NoCurves { .. })
    ));
    assert!(matches!(
        plot::magnitude(
            &p,
            "empty panel",
            FrequencyUnit::Hz,
            &grid,
            &[Panel {
                title: "S".into(),
                curves: vec![]
            }]
        ),
        Err(PlotError::NoCurves { what }) if what == "S"
    ));
    let jpg = out("bad.jpg");
    assert_eq!(
        plot::bode(&jpg, "jpg", FrequencyUnit::Hz, &grid, &curves).unwrap_err(),
        PlotError::UnsupportedFormat {
            path: jpg.display().to_string()
        }
    );
    let missing_dir = out("no-such-dir").join("x.png");
    assert!(matches!(
        plot::bode(&missing_dir, "io", FrequencyUnit::Hz, &grid, &curves),
        Err(PlotError::Render { .. })
    ));
    assert!(!p.exists() && !jpg.exists());
}
