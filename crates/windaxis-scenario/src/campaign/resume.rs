//! Resuming a campaign: which runs an existing results table already holds.
//!
//! While a campaign runs, its table holds the header and each finished run's rows, written in one
//! piece per run, in completion order. A table cut short (Ctrl-C, a killed job) may end in a torn
//! line or a run with only some of its models; those are dropped and flown again. Every kept row
//! is checked against the campaign (header, run index in the shard, the run's varied values, the
//! model order), so a table of another campaign (other ranges, another seed) is refused rather
//! than mixed in.

use std::collections::{BTreeMap, BTreeSet};

use super::{Campaign, CampaignError, number};

/// The finished runs of a table.
#[derive(Debug, Clone, PartialEq)]
pub struct Finished {
    pub runs: BTreeSet<usize>,
    /// The header and the rows of the finished runs, in the table's order: the table to
    /// continue from.
    pub table: String,
    /// Rows dropped (torn or of unfinished runs).
    pub dropped_rows: usize,
}

impl Campaign {
    /// Reads a (possibly partial) results table `text` of this campaign (`file` names it in
    /// errors; `models` are the scenario's model names in order).
    pub fn finished_runs(
        &self,
        text: &str,
        models: &[&str],
        file: &str,
    ) -> Result<Finished, CampaignError> {
        let header = self.header();
        if text.is_empty() {
            return Ok(Finished {
                runs: BTreeSet::new(),
                table: header,
                dropped_rows: 0,
            });
        }
        let first = text.split_inclusive('\n').next().unwrap_or("");
        if first.trim_end_matches('\n') != header.trim_end_matches('\n') {
            return Err(CampaignError::table(
                file,
                Some(1),
                format!(
                    "the header is not this campaign's (expected `{}`): not a table of this campaign",
                    header.trim_end()
                ),
            ));
        }
        let values_count = self.paths().len();
        let mut runs: BTreeMap<usize, Vec<(usize, &str)>> = BTreeMap::new();
        let mut order: Vec<usize> = Vec::new();
        let mut dropped = 0;
        for (n, line) in text.split_inclusive('\n').enumerate().skip(1) {
            let line_no = n + 1;
            let Some(row) = line.strip_suffix('\n') else {
                dropped += 1; // torn last line
                continue;
            };
            // The run, value and model columns are never quoted (only `stop` can be).
            let fields: Vec<&str> = row.splitn(values_count + 3, ',').collect();
            let bad = |why: String| {
                CampaignError::table(
                    file,
                    Some(line_no),
                    format!("{why}: not a table of this campaign"),
                )
            };
            if fields.len() < values_count + 3 {
                return Err(bad("too few columns".into()));
            }
            let run: usize = fields[0]
                .parse()
                .map_err(|_| bad(format!("`{}` is not a run index", fields[0])))?;
            if run >= self.run_count() || self.shard.is_some_and(|s| !s.contains(run)) {
                return Err(bad(format!(
                    "run {run} is not a run of this campaign or shard"
                )));
            }
            let expected = self.point(run);
            for ((path, want), got) in self.paths().iter().zip(&expected).zip(&fields[1..]) {
                if number(*want) != *got {
                    return Err(bad(format!(
                        "run {run} has {} = {got}, this campaign's run {run} has {}",
                        path.text,
                        number(*want)
                    )));
                }
            }
            let entry = runs.entry(run).or_default();
            if entry.is_empty() {
                order.push(run);
            }
            entry.push((line_no, row));
        }
        let mut table = header;
        let mut finished = BTreeSet::new();
        for run in order {
            let rows = &runs[&run];
            let names: Vec<&str> = rows
                .iter()
                .map(|(_, r)| r.split(',').nth(values_count + 1).unwrap_or(""))
                .collect();
            if names.len() > models.len() || !models.starts_with(&names) {
                return Err(CampaignError::table(
                    file,
                    Some(rows[0].0),
                    format!(
                        "run {run} has the models {names:?}, the scenario flies {models:?} (a run appears twice?): not a table of this campaign"
                    ),
                ));
            }
            if names.len() < models.len() {
                dropped += rows.len();
                continue;
            }
            finished.insert(run);
            for (_, r) in rows {
                table.push_str(r);
                table.push('\n');
            }
        }
        Ok(Finished {
            runs: finished,
            table,
            dropped_rows: dropped,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::campaign::{Shard, Sweep};
    use crate::field_path::{Field, FieldPath};

    /// Runs 0..3 at airspeeds 40, 45, 50, shard 1/1 or as given.
    fn campaign(shard: Option<Shard>) -> Campaign {
        Campaign {
            sweeps: vec![Sweep {
                path: FieldPath {
                    text: "initial.airspeed_mps".into(),
                    field: Field::Airspeed,
                },
                min: 40.0,
                max: 50.0,
                points: 3,
            }],
            shard,
            ..Campaign::default()
        }
    }

    const MODELS: [&str; 2] = ["corrected", "legacy"];

    #[test]
    fn keeps_whole_runs_drops_partial_and_torn_ones() {
        let c = campaign(None);
        let text = "run,initial.airspeed_mps,model,success,stop\n\
                    2,50,corrected,true,completed\n2,50,legacy,true,completed\n\
                    0,40,corrected,false,\"no trim: stall, α > 20°\"\n0,40,legacy,false,x\n\
                    1,45,corrected,true,completed\n1,45,leg";
        let f = c.finished_runs(text, &MODELS, "t.csv").unwrap();
        assert_eq!(f.runs.iter().copied().collect::<Vec<_>>(), vec![0, 2]);
        assert_eq!(f.dropped_rows, 2);
        assert_eq!(f.table.lines().count(), 5);
        assert!(f.table.ends_with("0,40,legacy,false,x\n"));
    }

    #[test]
    fn refuses_rows_of_another_campaign() {
        let c = campaign(None);
        let h = "run,initial.airspeed_mps,model,success,stop\n";
        for (body, needle) in [
            (
                "1,46,corrected,true,completed\n",
                "initial.airspeed_mps = 46",
            ),
            ("3,50,corrected,true,completed\n", "run 3 is not a run"),
            (
                "1,45,corrected,true,a\n1,45,legacy,true,a\n1,45,corrected,true,a\n",
                "appears twice",
            ),
            ("x,45,corrected,true,a\n", "not a run index"),
        ] {
            let e = c
                .finished_runs(&format!("{h}{body}"), &MODELS, "t.csv")
                .unwrap_err();
            let CampaignError::Table { file, line, reason } = &e else {
                panic!("{e:?}");
            };
            assert!(
                reason.contains(needle) && file == "t.csv" && line.is_some(),
                "{e}"
            );
        }
        let e = c
            .finished_runs("run,model\n", &MODELS, "t.csv")
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("t.csv:1: the header"), "{e}");
        // A shard's table holds only its runs.
        let shard = campaign(Some(Shard { k: 2, n: 2 }));
        let e = shard
            .finished_runs(&format!("{h}0,40,corrected,true,a\n"), &MODELS, "t.csv")
            .unwrap_err()
            .to_string();
        assert!(e.contains("shard"), "{e}");
    }
}
