//! A campaign as a front end describes it (`windaxis sweep`'s arguments, a sweep file, a
//! notebook's keywords): the text specs and counts, assembled and checked into a [`Campaign`].

use super::file::SweepFile;
use super::{
    AnyMetric, Campaign, CampaignError, Metric, MonteCarlo, Shard, Sweep, Vary, parse_metric,
};
use crate::scenario::{Initial, Scenario};

/// The parts of a campaign: a sweep file's entries, then the text specs added to them (the same
/// forms as `--sweep`, `--vary`, `--metric`, `--shard`); counts given here replace the file's.
#[derive(Debug, Default)]
pub struct CampaignSpec<'a> {
    pub file: SweepFile,
    /// `PATH=MIN:MAX:N` each.
    pub sweeps: &'a [String],
    /// `PATH=DISTRIBUTION` each.
    pub vary: &'a [String],
    /// `SIGNAL:peak|rms|final` or `MODE:QUANTITY` each; none: the file's, else the defaults.
    pub metrics: &'a [String],
    /// Monte Carlo samples per grid point and the campaign seed.
    pub monte_carlo_runs: Option<usize>,
    pub seed: Option<u64>,
    /// `K/N`.
    pub shard: Option<&'a str>,
}

impl CampaignSpec<'_> {
    /// The campaign of scenario `s`, checked ([`Campaign::check`]).
    pub fn build(self, s: &Scenario) -> Result<Campaign, CampaignError> {
        let axes = s.vehicle.aircraft.aero.force_axes;
        let mut sweeps = self.file.sweeps;
        for spec in self.sweeps {
            sweeps.push(Sweep::parse(spec, s)?);
        }
        let (file_mc, mut vary) = match self.file.monte_carlo {
            Some(mc) => (Some((mc.runs, mc.seed)), mc.vary),
            None => (None, Vec::new()),
        };
        for spec in self.vary {
            vary.push(Vary::parse(spec, s)?);
        }
        let runs = self.monte_carlo_runs.or(file_mc.map(|m| m.0));
        let seed = self.seed.or(file_mc.map(|m| m.1));
        let invalid = |reason: &str| Err(CampaignError::Definition(reason.to_owned()));
        let monte_carlo = match (runs, seed, vary.is_empty()) {
            (None, _, true) => None,
            (None, _, false) => {
                return invalid("--vary needs --monte-carlo N (the number of samples)");
            }
            (Some(_), None, _) => {
                return invalid(
                    "--monte-carlo needs --seed S (the campaign seed, for reproducible draws)",
                );
            }
            (Some(_), Some(_), true) => {
                return invalid(
                    "--monte-carlo needs at least one --vary PATH=DIST (or [[monte_carlo.vary]] in a sweep file)",
                );
            }
            (Some(0), Some(_), false) => return invalid("--monte-carlo N: N must be ≥ 1"),
            (Some(runs), Some(seed), false) => Some(MonteCarlo { runs, seed, vary }),
        };
        if sweeps.is_empty() && monte_carlo.is_none() {
            return invalid(
                "nothing to vary: give --sweep PATH=MIN:MAX:N, --monte-carlo N --seed S --vary PATH=DIST, or --sweep-file FILE",
            );
        }
        let (metrics, mode_metrics) = if !self.metrics.is_empty() {
            let (mut signals, mut modes) = (Vec::new(), Vec::new());
            for spec in self.metrics {
                match parse_metric(spec, axes)? {
                    AnyMetric::Signal(m) => signals.push(m),
                    AnyMetric::Mode(m) => modes.push(m),
                }
            }
            (signals, modes)
        } else {
            self.file
                .metrics
                .unwrap_or_else(|| (Metric::defaults(axes), Vec::new()))
        };
        if !mode_metrics.is_empty() && matches!(s.initial, Initial::State { .. }) {
            return Err(CampaignError::Definition(format!(
                "{}: mode metrics need a trim [initial] (mode = \"trim\"): the linear model is taken at the run's trim",
                s.path.display()
            )));
        }
        let shard = self.shard.map(Shard::parse).transpose()?;
        let c = Campaign {
            sweeps,
            metrics,
            shard,
            monte_carlo,
            mode_metrics,
        };
        c.check()?;
        Ok(c)
    }
}
