//! The identity of a campaign, written next to its results table as `<table>.campaign.toml`
//! (docs/scenario-format.md, "Sweeps"): what the table is a part of. `windaxis merge` checks
//! that its shard tables are of one campaign (the same scenario and aircraft text, the same
//! sweeps, Monte Carlo definition and metrics, the same seed and shard count), that every
//! shard is there exactly once and is complete; `--resume` checks that the table it continues
//! is of the campaign it is asked to fly.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::{Campaign, CampaignError, Shard};
use crate::scenario::Scenario;

/// The schema of the identity file.
pub const IDENTITY_SCHEMA: &str = "windaxis.campaign.v1";

/// `<table>.campaign.toml`.
pub fn identity_path(table: &Path) -> PathBuf {
    let mut s = table.as_os_str().to_owned();
    s.push(".campaign.toml");
    PathBuf::from(s)
}

/// 64-bit FNV-1a (Fowler–Noll–Vo; offset basis and prime from the published parameters): a
/// content fingerprint, not a cryptographic hash.
fn fnv1a64(parts: &[&[u8]]) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for part in parts {
        for &b in *part {
            h ^= u64::from(b);
            h = h.wrapping_mul(0x0000_0100_0000_01b3);
        }
        // A separator, so ("ab", "c") and ("a", "bc") differ.
        h ^= 0xff;
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    format!("fnv1a64:{h:016x}")
}

/// What a results table belongs to.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CampaignIdentity {
    pub schema: String,
    /// The scenario file's name (for messages; not compared).
    pub scenario: String,
    /// Fingerprint of the scenario's and its aircraft file's text.
    pub scenario_hash: String,
    /// Fingerprint of the sweeps, the Monte Carlo definition (samples, varied fields) and the
    /// metrics (the table's header).
    pub definition_hash: String,
    /// The Monte Carlo seed, when there is one.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub seed: Option<u64>,
    /// Runs of the whole campaign (all shards).
    pub runs: usize,
    /// `K/N` (`1/1` unsharded).
    pub shard: String,
    /// The models flown at each run, in order, comma-separated.
    pub models: String,
}

impl CampaignIdentity {
    pub fn of(c: &Campaign, s: &Scenario) -> CampaignIdentity {
        let sweeps: Vec<(&str, f64, f64, usize)> = c
            .sweeps
            .iter()
            .map(|w| (w.path.text.as_str(), w.min, w.max, w.points))
            .collect();
        let monte_carlo = c.monte_carlo.as_ref().map(|m| (m.runs, &m.vary));
        let definition = format!("{}|{sweeps:?}|{monte_carlo:?}", c.header());
        let shard = c.shard.unwrap_or(Shard { k: 1, n: 1 });
        CampaignIdentity {
            schema: IDENTITY_SCHEMA.into(),
            scenario: s
                .path
                .file_name()
                .map_or(String::new(), |n| n.to_string_lossy().into_owned()),
            scenario_hash: fnv1a64(&[s.text.as_bytes(), s.vehicle.aircraft_text.as_bytes()]),
            definition_hash: fnv1a64(&[definition.as_bytes()]),
            seed: c.monte_carlo.as_ref().map(|m| m.seed),
            runs: c.run_count(),
            shard: format!("{}/{}", shard.k, shard.n),
            models: s
                .vehicle
                .models
                .iter()
                .map(|m| m.model.name())
                .collect::<Vec<_>>()
                .join(","),
        }
    }

    /// The file's text.
    pub fn to_text(&self, table: &str) -> String {
        format!(
            "# The campaign the results table {table} belongs to (written by `windaxis sweep`;\n# read by `windaxis merge` and `windaxis sweep --resume`). Keep it next to the table.\n{}",
            toml::to_string(self).expect("plain strings and integers")
        )
    }

    pub fn parse(text: &str, file: &str) -> Result<CampaignIdentity, CampaignError> {
        let id: CampaignIdentity = toml::from_str(text).map_err(|e| {
            CampaignError::table(file, None, format!("not a campaign identity: {e}"))
        })?;
        if id.schema != IDENTITY_SCHEMA {
            return Err(CampaignError::table(
                file,
                None,
                format!("schema `{}`, expected `{IDENTITY_SCHEMA}`", id.schema),
            ));
        }
        id.shard_k_n().ok_or_else(|| {
            CampaignError::table(file, None, format!("shard `{}` is not K/N", id.shard))
        })?;
        Ok(id)
    }

    fn shard_k_n(&self) -> Option<(usize, usize)> {
        let (k, n) = self.shard.split_once('/')?;
        let (k, n) = (k.parse().ok()?, n.parse().ok()?);
        (1 <= k && k <= n).then_some((k, n))
    }

    /// The first way `other` is of another campaign than `self`, if any ("… (other's vs
    /// self's)").
    pub fn difference(&self, other: &CampaignIdentity) -> Option<String> {
        let (_, n) = self.shard_k_n()?;
        let (_, m) = other.shard_k_n()?;
        if self.scenario_hash != other.scenario_hash {
            Some(format!(
                "another scenario or aircraft file content ({} {} vs {} {})",
                other.scenario, other.scenario_hash, self.scenario, self.scenario_hash
            ))
        } else if self.definition_hash != other.definition_hash || self.runs != other.runs {
            Some(format!(
                "another sweep / Monte Carlo definition or metrics ({} runs, {} vs {} runs, {})",
                other.runs, other.definition_hash, self.runs, self.definition_hash
            ))
        } else if self.seed != other.seed {
            let seed = |s: Option<u64>| s.map_or("none".to_string(), |s| s.to_string());
            Some(format!(
                "another seed ({} vs {})",
                seed(other.seed),
                seed(self.seed)
            ))
        } else if n != m {
            Some(format!("another shard count ({m} vs {n})"))
        } else if self.models != other.models {
            Some(format!(
                "other models ({} vs {})",
                other.models, self.models
            ))
        } else {
            None
        }
    }
}

/// One shard table to merge: its name, its identity, its text.
pub struct ShardTable<'a> {
    pub name: &'a str,
    pub identity: &'a CampaignIdentity,
    pub text: &'a str,
}

/// Checks that `tables` are the shards of one campaign, each exactly once and complete (every
/// run of the shard, with every model); returns the identity of the merged (unsharded) table.
pub fn check_merge(tables: &[ShardTable<'_>]) -> Result<CampaignIdentity, CampaignError> {
    let first = tables
        .first()
        .ok_or_else(|| CampaignError::Shards("no tables to merge".into()))?;
    let mut seen: BTreeMap<usize, &str> = BTreeMap::new();
    let models = first.identity.models.split(',').count();
    for t in tables {
        if let Some(why) = first.identity.difference(t.identity) {
            return Err(CampaignError::table(
                t.name,
                None,
                format!("not a shard of the campaign of {}: {why}", first.name),
            ));
        }
        let (k, n) = t.identity.shard_k_n().expect("checked when parsed");
        if let Some(other) = seen.insert(k, t.name) {
            return Err(CampaignError::Shards(format!(
                "shard {k}/{n} is given twice ({other} and {})",
                t.name
            )));
        }
        // Rows per run in this table.
        let mut rows: BTreeMap<usize, usize> = BTreeMap::new();
        for (i, line) in t.text.lines().enumerate().skip(1) {
            let run = line
                .split(',')
                .next()
                .and_then(|r| r.parse::<usize>().ok())
                .ok_or_else(|| {
                    CampaignError::table(t.name, Some(i + 1), "the first column is not a run index")
                })?;
            if run % n != k - 1 || run >= t.identity.runs {
                return Err(CampaignError::table(
                    t.name,
                    Some(i + 1),
                    format!(
                        "run {run} is not a run of shard {k}/{n} of {} runs",
                        t.identity.runs
                    ),
                ));
            }
            *rows.entry(run).or_default() += 1;
        }
        // Every row is a run of this shard (checked above), so the shard is complete when it
        // has as many fully-rowed runs as the shard has runs. Counted, not listed: `runs` comes
        // from a file and may be huge.
        let expected = t.identity.runs.saturating_sub(k - 1).div_ceil(n);
        let complete = rows.values().filter(|&&r| r == models).count();
        if complete != expected {
            // Found within the first complete + 1 runs of the shard.
            let missing = (k - 1..t.identity.runs)
                .step_by(n)
                .find(|r| rows.get(r) != Some(&models))
                .unwrap_or(0);
            return Err(CampaignError::table(
                t.name,
                None,
                format!(
                    "shard {k}/{n} is incomplete: {complete} of its {expected} runs are finished (run {missing} is not); finish it with `windaxis sweep … --shard {k}/{n} --resume`"
                ),
            ));
        }
    }
    let (_, n) = first.identity.shard_k_n().expect("checked when parsed");
    if let Some(k) = (1..=n).find(|k| !seen.contains_key(k)) {
        return Err(CampaignError::Shards(format!(
            "shard {k}/{n} is missing ({} of {n} shard tables given)",
            seen.len()
        )));
    }
    let mut merged = first.identity.clone();
    merged.shard = "1/1".into();
    Ok(merged)
}
