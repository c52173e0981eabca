//! Mode metrics of a campaign run: a quantity of one mode of the linear model at the run's trim
//! (windaxis_analysis::linearize and ::modes, as `windaxis modes` computes them).

use windaxis_analysis::modes::{Mode, ModeKind, candidate};

use super::CampaignError;

/// The modes a metric may name (those [`candidate`] can find).
pub const MODES: [(ModeKind, &str); 5] = [
    (ModeKind::ShortPeriod, "short_period"),
    (ModeKind::Phugoid, "phugoid"),
    (ModeKind::Roll, "roll"),
    (ModeKind::DutchRoll, "dutch_roll"),
    (ModeKind::Spiral, "spiral"),
];

/// A quantity of a mode.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ModeQuantity {
    /// −Re λ/|λ| (±1 for a real root).
    DampingRatio,
    /// |λ|, rad/s.
    NaturalFrequency,
    /// 2π/Im λ, s (undefined for a real root).
    Period,
    /// −1/Re λ, s (negative: divergent).
    TimeConstant,
    /// ln 2/|Re λ|, s.
    TimeToHalfOrDouble,
}

const QUANTITIES: [(ModeQuantity, &str); 5] = [
    (ModeQuantity::DampingRatio, "damping_ratio"),
    (ModeQuantity::NaturalFrequency, "natural_frequency_rps"),
    (ModeQuantity::Period, "period_s"),
    (ModeQuantity::TimeConstant, "time_constant_s"),
    (ModeQuantity::TimeToHalfOrDouble, "time_to_half_or_double_s"),
];

/// `MODE:QUANTITY`, e.g. `dutch_roll:damping_ratio`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ModeMetric {
    pub mode: ModeKind,
    pub quantity: ModeQuantity,
}

fn names<T>(table: &[(T, &'static str)]) -> String {
    table.iter().map(|(_, n)| *n).collect::<Vec<_>>().join(", ")
}

impl ModeMetric {
    /// `None` when `spec` does not start with a mode name (then it is a signal metric).
    pub fn parse(spec: &str) -> Option<Result<ModeMetric, CampaignError>> {
        let (mode, quantity) = spec.split_once(':')?;
        let &(mode, _) = MODES.iter().find(|(_, n)| *n == mode)?;
        Some(
            QUANTITIES
                .iter()
                .find(|(_, n)| *n == quantity)
                .map(|&(quantity, _)| ModeMetric { mode, quantity })
                .ok_or_else(|| {
                    CampaignError::spec(
                        spec,
                        format!(
                            "unknown mode quantity `{quantity}`; quantities: {}",
                            names(&QUANTITIES)
                        ),
                    )
                }),
        )
    }

    fn mode_name(&self) -> &'static str {
        MODES
            .iter()
            .find(|(k, _)| *k == self.mode)
            .map_or("mode", |(_, n)| n)
    }

    fn quantity_name(&self) -> &'static str {
        QUANTITIES
            .iter()
            .find(|(q, _)| *q == self.quantity)
            .map_or("quantity", |(_, n)| n)
    }

    /// The CSV column: `<mode>_<quantity>`.
    pub fn column(&self) -> String {
        format!("{}_{}", self.mode_name(), self.quantity_name())
    }

    /// The value from the run's modes: the identified mode, else the closest candidate
    /// ([`candidate`]); NaN when there is none or the quantity is undefined (period of a real root).
    pub fn value(&self, modes: &[Mode]) -> f64 {
        let Some(m) = candidate(modes, self.mode) else {
            return f64::NAN;
        };
        match self.quantity {
            ModeQuantity::DampingRatio => m.damping_ratio,
            ModeQuantity::NaturalFrequency => m.natural_frequency_rps,
            ModeQuantity::Period => m.period_s.unwrap_or(f64::NAN),
            ModeQuantity::TimeConstant => m.time_constant_s,
            ModeQuantity::TimeToHalfOrDouble => m.time_to_half_or_double_s,
        }
    }

    /// The accepted forms, for messages.
    pub fn accepted() -> String {
        format!(
            "MODE:QUANTITY with MODE one of {} and QUANTITY one of {}",
            names(&MODES),
            names(&QUANTITIES)
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn grammar() {
        let m = ModeMetric::parse("dutch_roll:damping_ratio")
            .unwrap()
            .unwrap();
        assert_eq!(m.mode, ModeKind::DutchRoll);
        assert_eq!(m.column(), "dutch_roll_damping_ratio");
        assert!(ModeMetric::parse("beta_deg:peak").is_none());
        assert!(ModeMetric::parse("roll:damping").unwrap().is_err());
    }
}
