//! The repository's config files say "every key is optional; the defaults are shown": each
//! shown value must be the default the code takes when the key is left out, or a user who
//! deletes a line gets a different study than the file documents.

use std::path::Path;
use wakesteer::config::{DesignConfig, StudyConfig};

const CONFIGS: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../configs");

#[test]
fn design_toml_shows_the_defaults() {
    let file = DesignConfig::from_path(Path::new(CONFIGS).join("design.toml")).unwrap();
    assert_eq!(file, DesignConfig::default());
}

#[test]
fn study_sections_of_3x3_toml_show_the_defaults() {
    let path = Path::new(CONFIGS).join("3x3.toml");
    let file = StudyConfig::from_path(&path).unwrap();
    // The same file with every study section removed: the code's defaults for the same case.
    let text = std::fs::read_to_string(&path).unwrap();
    let case_only: toml::Table = text
        .parse::<toml::Table>()
        .unwrap()
        .into_iter()
        .filter(|(k, _)| floris_core::input::CASE_KEYS.contains(&k.as_str()))
        .collect();
    let defaults =
        StudyConfig::from_toml_str(&toml::to_string(&case_only).unwrap(), Path::new(CONFIGS))
            .unwrap();
    assert_eq!(file.seed, defaults.seed);
    assert_eq!(file.turbulence, defaults.turbulence);
    assert_eq!(file.plant, defaults.plant);
    assert_eq!(file.sweep, defaults.sweep);
    assert_eq!(file.disturbance, defaults.disturbance);
    assert_eq!(file.lidar, defaults.lidar);
    assert_eq!(file.controller, defaults.controller);
    assert_eq!(file.feedforward, defaults.feedforward);
    assert_eq!(file.simulation, defaults.simulation);
}
