//! `CampaignSpec`: a campaign assembled from its text specs by the library (what `windaxis
//! sweep` and other front ends give it), with the combinations that cannot be flown refused.
//! Reference values: the product of the sweeps' points and the Monte Carlo samples.

use std::path::Path;

use windaxis_scenario::campaign::{CampaignError, CampaignSpec};
use windaxis_scenario::{Scenario, load_scenario};

fn doublet() -> Scenario {
    load_scenario(
        &Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../../scenarios/dutch_roll_rudder_doublet.toml"),
    )
    .unwrap()
}

fn strings(v: &[&str]) -> Vec<String> {
    v.iter().map(|s| s.to_string()).collect()
}

#[test]
fn a_campaign_is_its_sweeps_times_its_samples() {
    let s = doublet();
    let sweeps = strings(&["initial.airspeed_mps=40:50:3", "initial.altitude_m=0:300:2"]);
    let vary = strings(&["aero.Cn.r2_per_rad=normal:-0.38,0.05"]);
    let metrics = strings(&["beta_deg:peak", "dutch_roll:damping_ratio"]);
    let c = CampaignSpec {
        sweeps: &sweeps,
        vary: &vary,
        metrics: &metrics,
        monte_carlo_runs: Some(4),
        seed: Some(7),
        shard: Some("2/3"),
        ..Default::default()
    }
    .build(&s)
    .unwrap();
    assert_eq!(c.run_count(), 3 * 2 * 4);
    assert_eq!((c.metrics.len(), c.mode_metrics.len()), (1, 1));
    assert_eq!(c.shard.map(|sh| (sh.k, sh.n)), Some((2, 3)));
}

#[test]
fn combinations_that_cannot_be_flown_are_refused() {
    let s = doublet();
    let vary = strings(&["initial.airspeed_mps=uniform:40,50"]);
    let reason = |spec: CampaignSpec| match spec.build(&s) {
        Err(CampaignError::Definition(r)) => r,
        other => panic!("{other:?}"),
    };
    assert!(
        reason(CampaignSpec {
            vary: &vary,
            ..Default::default()
        })
        .contains("--monte-carlo N")
    );
    assert!(
        reason(CampaignSpec {
            vary: &vary,
            monte_carlo_runs: Some(3),
            ..Default::default()
        })
        .contains("--seed S")
    );
    assert!(reason(CampaignSpec::default()).contains("nothing to vary"));
    // A bad spec keeps its text.
    let sweeps = strings(&["initial.airspeed_mps=40:50"]);
    match (CampaignSpec {
        sweeps: &sweeps,
        ..Default::default()
    })
    .build(&s)
    {
        Err(CampaignError::Spec { spec, .. }) => assert_eq!(spec, "initial.airspeed_mps=40:50"),
        other => panic!("{other:?}"),
    }
}
