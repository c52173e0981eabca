//! Fuzz targets: each parser of a file a user hands windaxis, as a function of raw bytes that
//! must return (an error is a fine outcome) and never panic, hang or run out of memory.
//!
//! The same functions are driven by AFL++ (`tools/fuzz`, coverage-guided, on stable Rust through
//! cargo-afl) and by the test command, which replays the committed corpus and every regression
//! input and mutates the corpus for a short, seeded pass (`tests/smoke.rs`).

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use windaxis_daveml::Model;
use windaxis_scenario::Scenario;
use windaxis_scenario::campaign::file as sweep_file;
use windaxis_scenario::campaign::identity::{CampaignIdentity, ShardTable, check_merge};
use windaxis_scenario::campaign::merge_tables;

/// One fuzzed parser.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Target {
    /// An aircraft file: parsed, validated, compiled into its derivative model.
    Aircraft,
    /// A scenario file (its aircraft file resolved from `scenarios/`): parsed, validated,
    /// every model set trimmed and its step size checked, as `windaxis validate` does.
    Scenario,
    /// A sweep file, checked against a shipped scenario.
    SweepFile,
    /// `windaxis merge`'s inputs: NUL-separated (campaign identity, shard table) pairs.
    Merge,
    /// A DAVE-ML file: parsed, compiled, evaluated at inputs across and beyond any table, and
    /// its check cases run.
    Daveml,
}

impl Target {
    pub const ALL: [Target; 5] = [
        Target::Aircraft,
        Target::Scenario,
        Target::SweepFile,
        Target::Merge,
        Target::Daveml,
    ];

    /// The name used on the command line and for the corpus folder.
    pub fn name(self) -> &'static str {
        match self {
            Target::Aircraft => "aircraft",
            Target::Scenario => "scenario",
            Target::SweepFile => "sweep_file",
            Target::Merge => "merge",
            Target::Daveml => "daveml",
        }
    }

    pub fn from_name(name: &str) -> Option<Target> {
        Target::ALL.into_iter().find(|t| t.name() == name)
    }

    /// Feeds `data` to the parser. Loaders read files as UTF-8 text, so other bytes are a read
    /// error before any parser sees them.
    pub fn run(self, data: &[u8]) {
        let Ok(text) = std::str::from_utf8(data) else {
            return;
        };
        match self {
            Target::Aircraft => aircraft(text),
            Target::Scenario => scenario(text),
            Target::SweepFile => sweep(text),
            Target::Merge => merge(text),
            Target::Daveml => daveml(text),
        }
    }
}

/// The repository's `scenarios/` folder, where a fuzzed scenario's `aircraft = "aircraft/…"`
/// resolves to the shipped aircraft files.
pub fn scenarios_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios")
}

fn aircraft(text: &str) {
    if let Ok(spec) = windaxis_scenario::parse_aircraft(text, "fuzz.toml") {
        let _ = spec.build();
    }
}

fn scenario(text: &str) {
    let path = scenarios_dir().join("fuzz.toml");
    if let Ok(s) = windaxis_scenario::parse_scenario(text, &path) {
        let _ = windaxis_scenario::run::prepare(&s);
    }
}

fn sweep(text: &str) {
    static BASE: OnceLock<Scenario> = OnceLock::new();
    let base = BASE.get_or_init(|| {
        windaxis_scenario::load_scenario(&scenarios_dir().join("c172_turn_entry.toml"))
            .expect("the shipped main-job scenario loads")
    });
    let _ = sweep_file::parse(text, "fuzz.toml", base);
}

fn merge(text: &str) {
    let parts: Vec<&str> = text.split('\0').collect();
    let tables: Vec<(String, String)> = parts
        .iter()
        .skip(1)
        .step_by(2)
        .enumerate()
        .map(|(i, t)| (format!("shard{i}.csv"), (*t).to_owned()))
        .collect();
    let _ = merge_tables(&tables);
    let identities: Result<Vec<CampaignIdentity>, _> = parts
        .iter()
        .step_by(2)
        .map(|t| CampaignIdentity::parse(t, "fuzz.campaign.toml"))
        .collect();
    if let Ok(identities) = identities {
        let shards: Vec<ShardTable> = identities
            .iter()
            .zip(&tables)
            .map(|(identity, (name, text))| ShardTable {
                name,
                identity,
                text,
            })
            .collect();
        let _ = check_merge(&shards);
    }
}

/// Values an input takes: inside, on and far beyond any breakpoint range a file is likely to
/// have, and the extremes of f64.
const DAVEML_PROBES: [f64; 7] = [0.0, 0.5, -1.0, 30.0, -1.0e4, 1.0e9, f64::MAX];

fn daveml(text: &str) {
    let Ok(model) = Model::from_str(text, "fuzz.dml") else {
        return;
    };
    let inputs: Vec<usize> = model.inputs().map(|(slot, _)| slot).collect();
    let mut ws = model.workspace();
    for k in 0..DAVEML_PROBES.len() {
        model.reset(&mut ws);
        // Different inputs get different probes, so the tables see mixed corners.
        for (j, &slot) in inputs.iter().enumerate() {
            ws.set(slot, DAVEML_PROBES[(k + j) % DAVEML_PROBES.len()]);
        }
        let _ = model.evaluate(&mut ws);
    }
    for case in model.check_cases() {
        let _ = model.run_check_case(case);
    }
}
