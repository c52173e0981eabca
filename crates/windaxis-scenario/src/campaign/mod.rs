//! Campaigns (docs/scenario-format.md, "Sweeps"): the cartesian product of swept field paths,
//! optionally times N Monte Carlo samples of varied fields, each run trimmed and flown by every
//! model of the scenario and reduced to a few metrics per model. Runs are independent and flown
//! in parallel (rayon); results are sorted by run index and every draw depends only on the
//! campaign seed and the sample index, so tables do not depend on the thread count or run order.
//! A run that fails (no trim, a diverged model) is a result with `success = false` and the
//! reason; it never stops the campaign. Finished runs can be streamed row by row to a table that
//! [`Campaign::finished_runs`] reads back to resume an interrupted campaign.

use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

use rayon::prelude::*;
use windaxis_aero::data::ForceAxes;
use windaxis_analysis::linearize::linearize;
use windaxis_analysis::modes::modes;

pub use error::CampaignError;
pub use spec::CampaignSpec;

use crate::driver::RunError;
use crate::field_path::{self, FieldPath};
use crate::outputs::{Output, VehicleRecord};
use crate::run::{PrepareError, Sink, SinkError, StopReason, fly, prepare};
use crate::scenario::Scenario;
use crate::sinks::{Fanout, McapSink};

mod error;
pub mod file;
pub mod identity;
pub mod mode_metric;
pub mod monte_carlo;
mod resume;
mod spec;

pub use identity::{CampaignIdentity, ShardTable, check_merge, identity_path};
pub use mode_metric::{ModeMetric, ModeQuantity};
pub use monte_carlo::{Distribution, MonteCarlo, Vary};
pub use resume::Finished;

/// The most points one sweep may have: every value is checked against the scenario when the
/// sweep is read, so a mistyped N (AFL++ found `points = 55555555555555555`) is refused instead
/// of exhausting memory.
pub const MAX_SWEEP_POINTS: usize = 1_000_000;

/// The most runs a campaign may have (sweep grid × Monte Carlo samples).
pub const MAX_CAMPAIGN_RUNS: usize = 1_000_000_000_000;

/// The file name of run `index`'s log in `--mcap-dir`: `run_<index, 6 digits>_<model>.mcap`.
fn run_log_name(index: usize, model: &str) -> String {
    format!("run_{index:06}_{model}.mcap")
}

/// Whether a campaign may write a file of this name into its `--mcap-dir`: a run's log
/// ([`run_log_name`]) or the `.tmp` it is written through.
pub fn writes_run_log(name: &str) -> bool {
    name.starts_with("run_") && (name.ends_with(".mcap") || name.ends_with(".mcap.tmp"))
}

/// One swept field: `PATH=MIN:MAX:N`, N points from MIN to MAX (N = 1: MIN).
#[derive(Debug, Clone, PartialEq)]
pub struct Sweep {
    pub path: FieldPath,
    pub min: f64,
    pub max: f64,
    pub points: usize,
}

impl Sweep {
    /// Parses `PATH=MIN:MAX:N` and checks the path against the scenario and every value with
    /// [`field_path::apply`].
    pub fn parse(spec: &str, s: &Scenario) -> Result<Sweep, CampaignError> {
        let form = "a sweep is PATH=MIN:MAX:N (e.g. initial.airspeed_mps=40:60:5)";
        let Some((path, range)) = spec.split_once('=') else {
            return Err(CampaignError::spec(spec, form));
        };
        let path = field_path::parse(path.trim(), s)?;
        let parts: Vec<&str> = range.split(':').collect();
        let [min, max, n] = parts.as_slice() else {
            return Err(CampaignError::spec(spec, form));
        };
        let num = |t: &str| -> Result<f64, CampaignError> {
            t.trim()
                .parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| {
                    CampaignError::spec(spec, format!("`{t}` is not a finite number; {form}"))
                })
        };
        let (min, max) = (num(min)?, num(max)?);
        let points: usize = n.trim().parse().ok().filter(|&n| n >= 1).ok_or_else(|| {
            CampaignError::spec(spec, format!("N = `{n}` must be an integer ≥ 1; {form}"))
        })?;
        Sweep::new(path, min, max, points, s).map_err(|e| e.within(spec))
    }

    /// Checks the range and every value with [`field_path::apply`].
    pub fn new(
        path: FieldPath,
        min: f64,
        max: f64,
        points: usize,
        s: &Scenario,
    ) -> Result<Sweep, CampaignError> {
        let invalid = |reason: String| Err(CampaignError::Definition(reason));
        if !min.is_finite() || !max.is_finite() {
            return invalid(format!("MIN {min} and MAX {max} must be finite"));
        }
        if max < min {
            return invalid(format!("MAX {max} is below MIN {min}"));
        }
        if points == 0 {
            return invalid("N = `0` must be an integer ≥ 1".into());
        }
        if points > MAX_SWEEP_POINTS {
            return invalid(format!(
                "N = {points} is more than the {MAX_SWEEP_POINTS} points a sweep may have"
            ));
        }
        let sweep = Sweep {
            path,
            min,
            max,
            points,
        };
        for v in sweep.values() {
            field_path::apply(s, &sweep.path, v)?;
        }
        Ok(sweep)
    }

    /// The values: linspace(MIN, MAX, N), exactly MAX at the end; N = 1 gives MIN.
    pub fn values(&self) -> Vec<f64> {
        if self.points == 1 {
            return vec![self.min];
        }
        let last = (self.points - 1) as f64;
        (0..self.points)
            .map(|i| {
                if i == self.points - 1 {
                    self.max
                } else {
                    self.min + (self.max - self.min) * (i as f64 / last)
                }
            })
            .collect()
    }
}

/// A per-run reduction of a signal `x` (x0 = its first logged value).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MetricKind {
    /// max |x − x0|.
    Peak,
    /// RMS of x − x0 over the logged samples.
    Rms,
    /// The last logged value.
    Final,
}

impl MetricKind {
    pub fn name(self) -> &'static str {
        match self {
            MetricKind::Peak => "peak",
            MetricKind::Rms => "rms",
            MetricKind::Final => "final",
        }
    }
}

#[derive(Debug, Clone, PartialEq)]
pub struct Metric {
    pub signal: Output,
    pub signal_name: String,
    pub kind: MetricKind,
}

impl Metric {
    /// Parses `SIGNAL:peak|rms|final`.
    pub fn parse(spec: &str, axes: ForceAxes) -> Result<Metric, CampaignError> {
        let form = "a metric is SIGNAL:peak, SIGNAL:rms or SIGNAL:final (e.g. beta_deg:peak)";
        let Some((name, kind)) = spec.split_once(':') else {
            return Err(CampaignError::spec(spec, form));
        };
        let kind = match kind {
            "peak" => MetricKind::Peak,
            "rms" => MetricKind::Rms,
            "final" => MetricKind::Final,
            _ => {
                return Err(CampaignError::spec(
                    spec,
                    format!("unknown metric `{kind}`; {form}"),
                ));
            }
        };
        let signal = Output::from_name(name, axes).ok_or_else(|| {
            CampaignError::spec(
                spec,
                format!("unknown signal `{name}`; signals: {}", Output::names(axes)),
            )
        })?;
        Ok(Metric {
            signal,
            signal_name: name.to_string(),
            kind,
        })
    }

    /// The default metrics: `beta_deg:peak`, `roll_deg:final`.
    pub fn defaults(axes: ForceAxes) -> Vec<Metric> {
        ["beta_deg:peak", "roll_deg:final"]
            .iter()
            .map(|m| Metric::parse(m, axes).expect("known signals"))
            .collect()
    }

    /// The CSV column: `<signal>_<kind>`.
    pub fn column(&self) -> String {
        format!("{}_{}", self.signal_name, self.kind.name())
    }
}

/// A metric of either kind.
#[derive(Debug, Clone, PartialEq)]
pub enum AnyMetric {
    Signal(Metric),
    Mode(ModeMetric),
}

/// Parses `SIGNAL:peak|rms|final` or `MODE:QUANTITY` (a mode metric).
pub fn parse_metric(spec: &str, axes: ForceAxes) -> Result<AnyMetric, CampaignError> {
    match ModeMetric::parse(spec) {
        Some(m) => m.map(AnyMetric::Mode),
        None => Metric::parse(spec, axes)
            .map(AnyMetric::Signal)
            .map_err(|e| match e {
                CampaignError::Spec { spec, reason } => CampaignError::Spec {
                    spec,
                    reason: format!("{reason}; or a mode metric {}", ModeMetric::accepted()),
                },
                other => other,
            }),
    }
}

/// `--shard K/N`: run only the runs with index % N == K − 1.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    /// 1-based.
    pub k: usize,
    pub n: usize,
}

impl Shard {
    pub fn parse(spec: &str) -> Result<Shard, CampaignError> {
        let err = || CampaignError::spec(spec, "a shard is K/N with 1 ≤ K ≤ N (e.g. 2/4)");
        let (k, n) = spec.split_once('/').ok_or_else(err)?;
        let k: usize = k.trim().parse().map_err(|_| err())?;
        let n: usize = n.trim().parse().map_err(|_| err())?;
        if n == 0 || k == 0 || k > n {
            return Err(err());
        }
        Ok(Shard { k, n })
    }

    pub fn contains(&self, run: usize) -> bool {
        run % self.n == self.k - 1
    }
}

/// A campaign: the sweeps, the Monte Carlo samples, the metrics, the shard.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Campaign {
    pub sweeps: Vec<Sweep>,
    pub metrics: Vec<Metric>,
    pub shard: Option<Shard>,
    /// N samples of the varied fields at every grid point (the sample index varies fastest).
    pub monte_carlo: Option<MonteCarlo>,
    /// Mode metrics, in columns after [`Campaign::metrics`].
    pub mode_metrics: Vec<ModeMetric>,
}

/// The result of one model at one run.
#[derive(Debug, Clone, PartialEq)]
pub struct ModelResult {
    pub model: String,
    pub success: bool,
    /// The stop reason, or why the run could not be flown.
    pub stop: String,
    /// One per metric, then one per mode metric (empty when `success` is false; NaN where a
    /// value is undefined).
    pub metrics: Vec<f64>,
}

/// One run: its index, the swept then the drawn values, each model's result.
#[derive(Debug, Clone, PartialEq)]
pub struct RunResult {
    pub index: usize,
    pub values: Vec<f64>,
    pub models: Vec<ModelResult>,
}

/// How a campaign's runs are flown.
#[derive(Debug, Clone, Default)]
pub struct RunOptions {
    /// Write one MCAP per run and model: `<dir>/run_<index, 6 digits>_<model>.mcap`.
    pub mcap_dir: Option<PathBuf>,
    /// Once set, no new run starts and runs in flight stop at their next step (and are not
    /// reported: they are not finished).
    pub interrupt: Arc<AtomicBool>,
}

impl Campaign {
    /// Number of grid points (product of the sweeps' N; 1 without sweeps).
    fn grid_points(&self) -> usize {
        // Saturating: `check` refuses a campaign above MAX_CAMPAIGN_RUNS.
        self.sweeps
            .iter()
            .fold(1, |n: usize, s| n.saturating_mul(s.points))
    }

    fn samples(&self) -> usize {
        self.monte_carlo.as_ref().map_or(1, |m| m.runs)
    }

    /// Number of runs of the whole campaign (all shards).
    pub fn run_count(&self) -> usize {
        self.grid_points().saturating_mul(self.samples())
    }

    /// The varied paths: the swept ones, then the Monte Carlo ones.
    pub fn paths(&self) -> Vec<&FieldPath> {
        let varied = self.monte_carlo.iter().flat_map(|m| m.vary.iter());
        self.sweeps
            .iter()
            .map(|s| &s.path)
            .chain(varied.map(|v| &v.path))
            .collect()
    }

    /// A field may be varied once.
    pub fn check(&self) -> Result<(), CampaignError> {
        let paths = self.paths();
        for (i, p) in paths.iter().enumerate() {
            if let Some(q) = paths[..i].iter().find(|q| q.field == p.field) {
                return Err(CampaignError::Definition(format!(
                    "`{}` is swept or varied twice (same field as `{}`)",
                    p.text, q.text
                )));
            }
        }
        if self.monte_carlo.as_ref().is_some_and(|m| m.runs == 0) {
            return Err(CampaignError::Definition(
                "a Monte Carlo campaign needs at least 1 run".into(),
            ));
        }
        if self.run_count() > MAX_CAMPAIGN_RUNS {
            return Err(CampaignError::Definition(format!(
                "the campaign has more than {MAX_CAMPAIGN_RUNS} runs (sweep points × Monte Carlo runs)"
            )));
        }
        Ok(())
    }

    /// The values of run `index`, in [`Campaign::paths`] order: the grid point `index / M` (the
    /// first sweep varies slowest) and Monte Carlo sample `index % M` (M samples; every grid
    /// point sees the same M draws).
    pub fn point(&self, index: usize) -> Vec<f64> {
        // max(1): a campaign of 0 samples has no runs, but must not divide by zero.
        let samples = self.samples().max(1);
        let mut rest = index / samples;
        let mut out = vec![0.0; self.sweeps.len()];
        for (k, s) in self.sweeps.iter().enumerate().rev() {
            out[k] = s.values()[rest % s.points];
            rest /= s.points;
        }
        if let Some(mc) = &self.monte_carlo {
            out.extend(mc.draw(index % samples));
        }
        out
    }

    /// The run indices of this shard, in order.
    pub fn indices(&self) -> Vec<usize> {
        (0..self.run_count())
            .filter(|&i| self.shard.is_none_or(|s| s.contains(i)))
            .collect()
    }

    /// Flies this shard's runs in parallel; sorted by run index.
    pub fn run(&self, s: &Scenario) -> Vec<RunResult> {
        let results = std::sync::Mutex::new(Vec::new());
        self.run_each(s, &self.indices(), &RunOptions::default(), &|r| {
            results.lock().expect("no panics under the lock").push(r)
        });
        let mut results = results.into_inner().expect("no panics under the lock");
        results.sort_by_key(|r| r.index);
        results
    }

    /// Flies runs `indices` in parallel (rayon, in the current thread pool), handing each
    /// finished run to `done` as it finishes (in any order). Runs cut short by
    /// `options.interrupt` are not handed over.
    pub fn run_each(
        &self,
        s: &Scenario,
        indices: &[usize],
        options: &RunOptions,
        done: &(dyn Fn(RunResult) + Sync),
    ) {
        indices.par_iter().for_each(|&i| {
            if let Some(r) = self.run_with(s, i, options) {
                done(r);
            }
        });
    }

    /// One run: apply the values, then trim and fly each model on its own.
    pub fn run_one(&self, s: &Scenario, index: usize) -> RunResult {
        self.run_with(s, index, &RunOptions::default())
            .expect("never interrupted")
    }

    fn run_with(&self, s: &Scenario, index: usize, options: &RunOptions) -> Option<RunResult> {
        if options.interrupt.load(Ordering::Relaxed) {
            return None;
        }
        let values = self.point(index);
        let failed_all = |why: String| {
            Some(RunResult {
                index,
                values: values.clone(),
                models: s
                    .vehicle
                    .models
                    .iter()
                    .map(|m| ModelResult {
                        model: m.model.name().to_string(),
                        success: false,
                        stop: why.clone(),
                        metrics: Vec::new(),
                    })
                    .collect(),
            })
        };
        let mut scenario = s.clone();
        for (path, v) in self.paths().into_iter().zip(&values) {
            if v.is_nan() {
                return failed_all(format!(
                    "{}: no draw within the bounds after {} tries",
                    path.text,
                    monte_carlo::MAX_DRAWS
                ));
            }
            match field_path::apply(&scenario, path, *v) {
                Ok(next) => scenario = next,
                Err(e) => return failed_all(e.to_string()),
            }
        }
        let mut models = Vec::with_capacity(scenario.vehicle.models.len());
        for m in &scenario.vehicle.models {
            let mut one = scenario.clone();
            one.vehicle.models = vec![m.clone()];
            let flown = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
                self.fly_model(&one, index, options)
            }));
            let (success, stop, metrics) = match flown {
                Ok(Ok((StopReason::Interrupted, _))) => return None,
                Ok(Ok((reason, metrics))) => {
                    let ok = !matches!(reason, StopReason::Failed(_));
                    (
                        ok,
                        reason.to_string(),
                        if ok { metrics } else { Vec::new() },
                    )
                }
                Ok(Err(e)) => (false, e.to_string(), Vec::new()),
                Err(_) => (false, "panicked".to_string(), Vec::new()),
            };
            models.push(ModelResult {
                model: m.model.name().to_string(),
                success,
                stop,
                metrics,
            });
        }
        Some(RunResult {
            index,
            values,
            models,
        })
    }

    fn fly_model(
        &self,
        one: &Scenario,
        index: usize,
        options: &RunOptions,
    ) -> Result<(StopReason, Vec<f64>), FlightError> {
        let prepared = prepare(one)?;
        let mut sink = MetricSink::new(&self.metrics);
        let interrupt = &options.interrupt;
        let end = match &options.mcap_dir {
            Some(dir) => {
                let path = dir.join(run_log_name(index, one.vehicle.models[0].model.name()));
                let mut log = McapSink::create(&path, one, &prepared)
                    .map_err(|source| FlightError::Log { path, source })?;
                let end = fly(
                    one,
                    &prepared,
                    0,
                    &mut Fanout(vec![&mut sink, &mut log]),
                    interrupt,
                    &mut |_| {},
                );
                log.finish()?;
                end?
            }
            None => fly(one, &prepared, 0, &mut sink, interrupt, &mut |_| {})?,
        };
        let mut values = sink.values();
        if !self.mode_metrics.is_empty() {
            let p = &prepared[0];
            // No trim (a state-mode scenario) or no linear model: the values are undefined.
            let found = p
                .trim
                .as_ref()
                .and_then(|t| linearize(&p.vehicle.aircraft, &p.environment, t).ok())
                .map(|l| modes(&l))
                .unwrap_or_default();
            values.extend(self.mode_metrics.iter().map(|m| m.value(&found)));
        }
        Ok((end.reason, values))
    }

    /// The header line of the results table (with its newline):
    /// `run,<varied paths>,model,success,stop,<metric columns>,<mode metric columns>`.
    pub fn header(&self) -> String {
        let mut header: Vec<String> = vec!["run".into()];
        header.extend(self.paths().iter().map(|p| p.text.clone()));
        header.extend(["model", "success", "stop"].map(String::from));
        header.extend(self.metrics.iter().map(Metric::column));
        header.extend(self.mode_metrics.iter().map(ModeMetric::column));
        let mut line = header.join(",");
        line.push('\n');
        line
    }

    /// The rows of one run (one per model, each with its newline).
    pub fn rows(&self, r: &RunResult) -> String {
        let mut out = String::new();
        let columns = self.metrics.len() + self.mode_metrics.len();
        for m in &r.models {
            let mut row: Vec<String> = vec![r.index.to_string()];
            row.extend(r.values.iter().map(|v| number(*v)));
            row.push(csv_field(&m.model));
            row.push(m.success.to_string());
            row.push(csv_field(&m.stop));
            if m.success {
                row.extend(m.metrics.iter().map(|v| number(*v)));
            } else {
                row.extend((0..columns).map(|_| String::new()));
            }
            out.push_str(&row.join(","));
            out.push('\n');
        }
        out
    }

    /// The results table (CSV): [`Campaign::header`], then [`Campaign::rows`] of each result.
    pub fn csv(&self, results: &[RunResult]) -> String {
        let mut out = self.header();
        for r in results {
            out.push_str(&self.rows(r));
        }
        out
    }
}

/// The shortest text that reads back exactly; empty when undefined (not finite).
fn number(v: f64) -> String {
    if v.is_finite() {
        v.to_string()
    } else {
        String::new()
    }
}

/// RFC 4180 quoting where needed.
fn csv_field(text: &str) -> String {
    if text.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", text.replace('"', "\"\""))
    } else {
        text.to_string()
    }
}

/// Accumulates the metrics of one model's run.
struct MetricSink<'a> {
    metrics: &'a [Metric],
    /// Per metric: x0, max |x − x0|, Σ (x − x0)², last x.
    acc: Vec<(f64, f64, f64, f64)>,
    samples: u64,
}

impl<'a> MetricSink<'a> {
    fn new(metrics: &'a [Metric]) -> Self {
        MetricSink {
            metrics,
            acc: vec![(0.0, 0.0, 0.0, f64::NAN); metrics.len()],
            samples: 0,
        }
    }

    fn values(&self) -> Vec<f64> {
        self.metrics
            .iter()
            .zip(&self.acc)
            .map(|(m, (_, peak, sum2, last))| match m.kind {
                MetricKind::Peak => *peak,
                MetricKind::Rms if self.samples > 0 => (sum2 / self.samples as f64).sqrt(),
                MetricKind::Rms => f64::NAN,
                MetricKind::Final => *last,
            })
            .collect()
    }
}

impl Sink for MetricSink<'_> {
    fn sample(&mut self, _run: usize, r: &VehicleRecord) -> Result<(), SinkError> {
        for (m, a) in self.metrics.iter().zip(&mut self.acc) {
            let x = m.signal.value(r);
            if self.samples == 0 {
                a.0 = x;
            }
            let d = x - a.0;
            a.1 = a.1.max(d.abs());
            a.2 += d * d;
            a.3 = x;
        }
        self.samples += 1;
        Ok(())
    }
}

/// Why one model of one run could not be flown (its `stop` text in the table).
#[derive(Debug, thiserror::Error)]
enum FlightError {
    #[error(transparent)]
    Prepare(#[from] PrepareError),
    #[error("{}: {source}", path.display())]
    Log { path: PathBuf, source: SinkError },
    #[error(transparent)]
    Sink(#[from] SinkError),
    #[error(transparent)]
    Run(#[from] RunError),
}

/// Merges shard result tables (as `csv` writes them) into the table of the unsharded campaign:
/// the headers must agree; rows are ordered by run index (stable, so each run keeps its model
/// order). Errors name the file and line.
pub fn merge_tables(tables: &[(String, String)]) -> Result<String, CampaignError> {
    let mut header: Option<&str> = None;
    let mut rows: Vec<(u64, &str)> = Vec::new();
    for (name, text) in tables {
        let mut lines = text.lines();
        let h = lines
            .next()
            .ok_or_else(|| CampaignError::table(name, None, "empty file"))?;
        match header {
            None => header = Some(h),
            Some(first) if first != h => {
                return Err(CampaignError::table(
                    name,
                    Some(1),
                    format!("the header differs from the first table's ({first})"),
                ));
            }
            Some(_) => {}
        }
        for (i, line) in lines.enumerate() {
            let run = line
                .split(',')
                .next()
                .and_then(|r| r.parse::<u64>().ok())
                .ok_or_else(|| {
                    CampaignError::table(name, Some(i + 2), "the first column is not a run index")
                })?;
            rows.push((run, line));
        }
    }
    let header = header.ok_or_else(|| CampaignError::Shards("no tables to merge".into()))?;
    rows.sort_by_key(|(run, _)| *run);
    if let Some(w) = rows
        .windows(2)
        .find(|w| w[0].0 == w[1].0 && w[0].1 == w[1].1)
    {
        return Err(CampaignError::Shards(format!(
            "run {} appears twice with the same row: overlapping shards?",
            w[0].0
        )));
    }
    let mut out = String::with_capacity(
        rows.iter().map(|(_, l)| l.len() + 1).sum::<usize>() + header.len() + 1,
    );
    out.push_str(header);
    out.push('\n');
    for (_, line) in rows {
        out.push_str(line);
        out.push('\n');
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::field_path::Field;

    fn sweep(min: f64, max: f64, points: usize) -> Sweep {
        Sweep {
            path: FieldPath {
                text: "initial.airspeed_mps".into(),
                field: Field::Airspeed,
            },
            min,
            max,
            points,
        }
    }

    #[test]
    fn linspace_and_order() {
        assert_eq!(sweep(40.0, 60.0, 1).values(), vec![40.0]);
        assert_eq!(sweep(40.0, 60.0, 3).values(), vec![40.0, 50.0, 60.0]);
        let c = Campaign {
            sweeps: vec![sweep(1.0, 2.0, 2), sweep(10.0, 30.0, 3)],
            metrics: Vec::new(),
            shard: Some(Shard::parse("2/4").unwrap()),
            ..Campaign::default()
        };
        assert_eq!(c.run_count(), 6);
        assert_eq!(c.point(0), vec![1.0, 10.0]);
        assert_eq!(c.point(4), vec![2.0, 20.0]);
        assert_eq!(c.indices(), vec![1, 5]);
        assert!(Shard::parse("0/2").is_err() && Shard::parse("3/2").is_err());
        assert_eq!(csv_field("a, b"), "\"a, b\"");
    }
}
