//! Campaign scaling: a 1000-run sweep (the Dutch-roll scenario, 2 s runs, both models, each
//! trimmed and flown) in a rayon pool of 1 and of 2 threads. The target is a speed-up
//! ≥ 1.8× on 2 cores. Run: `cargo bench --bench campaign` (results in BENCHMARKS.md).

use std::path::Path;

use divan::{Bencher, black_box};
use windaxis_scenario::Scenario;
use windaxis_scenario::campaign::{Campaign, Metric, Sweep};

fn main() {
    divan::main();
}

fn setup() -> (Scenario, Campaign) {
    let path =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/dutch_roll_rudder_doublet.toml");
    let s = windaxis_scenario::load_scenario(&path).expect("the scenario loads");
    let sweeps = [
        "simulation.duration_s=2:2:1",
        "initial.airspeed_mps=44:54:1000",
    ]
    .iter()
    .map(|spec| Sweep::parse(spec, &s).expect("valid sweep"))
    .collect();
    let metrics = Metric::defaults(s.vehicle.aircraft.aero.force_axes);
    let c = Campaign {
        sweeps,
        metrics,
        ..Campaign::default()
    };
    (s, c)
}

#[divan::bench(args = [1, 2], sample_count = 5, sample_size = 1)]
fn sweep_1000_runs(bencher: Bencher, threads: usize) {
    let (s, c) = setup();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .expect("a thread pool");
    bencher.bench(|| {
        let results = pool.install(|| c.run(black_box(&s)));
        assert_eq!(results.len(), 1000);
        assert!(results.iter().all(|r| r.models.iter().all(|m| m.success)));
        results
    });
}
