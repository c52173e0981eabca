//! Speed benchmark of the NESC F-16 (DAVE-ML aero, propulsion, inertia and its SAS/autopilot
//! control law, over the WGS-84 rotating Earth) for the JSBSim comparison
//! (tools/bench_vs_jsbsim.py): the trim of NESC case 13.1 (10 013 ft, 565.7 ft/s, autopilot
//! holding altitude, no command step), N fixed RK4 steps at h = 1/120 s with no output (only
//! the stepping loop timed), a check that altitude and airspeed held, one JSON line.
//! `cargo run --release --example bench_f16 -- [N]` (default 120 000 = 1000 s); needs the NESC
//! files ($WINDAXIS_NESC_DIR, default the repository's data/nesc) and runs from the repository root.

use std::hint::black_box;
use std::path::Path;
use std::time::Instant;

use windaxis_core::dynamics::Dynamics;
use windaxis_core::integrate::rk4_step;
use windaxis_core::record::Evaluation;
use windaxis_core::state::StateVector;
use windaxis_scenario::check_case::{CASE_STATES, CaseDynamics, prepare_case};
use windaxis_scenario::daveml_scenario::load_daveml_scenario;

const SCENARIO: &str = "scenarios/nesc/atmos_13p1_subsonic_altitude_change_f16.toml";
const MAX_ALTITUDE_CHANGE_M: f64 = 3.0;
const MAX_AIRSPEED_CHANGE_MPS: f64 = 0.5;

type State = StateVector<CASE_STATES>;

fn altitude_airspeed(d: &CaseDynamics, x: &State) -> (f64, f64) {
    let mut r = Dynamics::<CASE_STATES>::new_record(d);
    let held = Dynamics::<CASE_STATES>::hold(d, 0.0);
    d.derivatives(0.0, x, &held, &mut r, Evaluation::Sample)
        .expect("the trimmed state evaluates");
    (r.navigation.altitude_m, r.air.airspeed_mps)
}

fn main() {
    let n: u64 = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(120_000);
    let mut s = load_daveml_scenario(Path::new(SCENARIO)).unwrap_or_else(|e| {
        eprintln!("{e}");
        std::process::exit(2)
    });
    s.vehicle.inputs.clear(); // hold the trim: no altitude command step
    let case = prepare_case(&s).unwrap_or_else(|e| {
        eprintln!("{e}");
        std::process::exit(2)
    });
    let d = &case.dynamics;
    let h = 1.0 / 120.0;
    let x0 = case.initial_state;
    let (h0, v0) = altitude_airspeed(d, &x0);
    let mut record = Dynamics::<CASE_STATES>::new_record(d);
    let mut scratch = Dynamics::<CASE_STATES>::new_record(d);
    let mut x: State = x0;
    let mut max_dh: f64 = 0.0;
    let mut max_dv: f64 = 0.0;
    let mut seconds = 0.0;
    let chunk = 1200;
    let mut done = 0;
    while done < n {
        let m = chunk.min(n - done);
        let start = Instant::now();
        for i in done..done + m {
            x = rk4_step(d, i as f64 * h, h, &x, &mut record, &mut scratch)
                .expect("the model stays in range");
        }
        seconds += start.elapsed().as_secs_f64();
        done += m;
        let (alt, v) = (record.navigation.altitude_m, record.air.airspeed_mps);
        max_dh = max_dh.max((alt - h0).abs());
        max_dv = max_dv.max((v - v0).abs());
    }
    black_box(&x);
    if max_dh > MAX_ALTITUDE_CHANGE_M || max_dv > MAX_AIRSPEED_CHANGE_MPS {
        eprintln!(
            "the trim did not hold: altitude change {max_dh} m, airspeed change {max_dv} m/s"
        );
        std::process::exit(1);
    }
    println!(
        "{{\"steps\": {n}, \"seconds\": {seconds}, \"steps_per_second\": {}, \"max_altitude_change_m\": {max_dh}, \"max_airspeed_change_mps\": {max_dv}}}",
        n as f64 / seconds
    );
}
