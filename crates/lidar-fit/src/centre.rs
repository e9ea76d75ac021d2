//! Which fitted component is the wake: one rule for a single fit ([`crate::FitConfig`]'s
//! `centre_rule`) and for the estimator over a sequence of scans ([`crate::estimate`]).

use serde::{Deserialize, Serialize};

/// How the wake centre is read from a fitted profile. With N = 2 the fit has two components:
/// the turbine's own wake and either an upstream turbine's wake in the same scan or, under
/// turbulence, a meander structure; the rules differ in which one they call the wake.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum CentreRule {
    /// The component nearest the previous (averaged) estimate, the expected position before
    /// the first: it follows the wake when the wake moves, where a fixed expected position
    /// keeps choosing the component nearest the *old* position. In a single fit the previous
    /// estimate is the caller's: the expected position it gives.
    Tracking,
    /// The component nearest the expected position (the turbine's desired or predicted wake
    /// position), so the upstream turbine's wake seen in the same scan does not pull the
    /// estimate.
    NearestSetpoint,
    /// The deepest component.
    LargestAmplitude,
    /// The paper's Eq. 3, the amplitude-weighted mean of the components (read without its 1/N
    /// factor).
    WeightedMean,
}

impl CentreRule {
    /// Every rule.
    pub const ALL: [CentreRule; 4] = [
        CentreRule::Tracking,
        CentreRule::NearestSetpoint,
        CentreRule::LargestAmplitude,
        CentreRule::WeightedMean,
    ];

    /// Whether the rule needs an expected position (the nearest rules).
    pub fn needs_expected(self) -> bool {
        matches!(self, CentreRule::Tracking | CentreRule::NearestSetpoint)
    }

    /// The wake centre by this rule among the wake `components` (centre m, amplitude m/s);
    /// `None` when there is none (no wake: a dropout, not a position), for every rule.
    /// `weighted_m` is the fit's amplitude-weighted mean, `expected_m` the expected position,
    /// `previous_m` the previous estimate (the expected position before the first).
    pub fn pick(
        self,
        components: impl Iterator<Item = (f64, f64)> + Clone,
        weighted_m: Option<f64>,
        expected_m: f64,
        previous_m: f64,
    ) -> Option<f64> {
        let nearest_to = |target_m: f64| {
            components
                .clone()
                .min_by(|a, b| (a.0 - target_m).abs().total_cmp(&(b.0 - target_m).abs()))
                .map(|c| c.0)
        };
        components.clone().next()?;
        match self {
            CentreRule::WeightedMean => weighted_m,
            CentreRule::NearestSetpoint => nearest_to(expected_m),
            CentreRule::Tracking => nearest_to(previous_m),
            CentreRule::LargestAmplitude => components
                .clone()
                .max_by(|a, b| a.1.total_cmp(&b.1))
                .map(|c| c.0),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::CentreRule;

    #[test]
    fn each_rule_picks_its_component() {
        // The own wake moved to +30 m (amplitude 2), a weaker structure at −40 m; the expected
        // position is the old one, −35 m, the previous estimate +25 m.
        let components = [(30.0, 2.0), (-40.0, 1.0)];
        let weighted = Some((30.0 * 2.0 - 40.0) / 3.0);
        let pick = |rule: CentreRule| rule.pick(components.iter().copied(), weighted, -35.0, 25.0);
        assert_eq!(pick(CentreRule::Tracking), Some(30.0));
        assert_eq!(pick(CentreRule::NearestSetpoint), Some(-40.0));
        assert_eq!(pick(CentreRule::LargestAmplitude), Some(30.0));
        assert_eq!(pick(CentreRule::WeightedMean), weighted);
        // No wake among the components: no estimate for any rule, not the weighted mean.
        for rule in CentreRule::ALL {
            assert_eq!(rule.pick(std::iter::empty(), Some(1.0), 0.0, 0.0), None);
        }
    }
}
