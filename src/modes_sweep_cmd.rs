//! `windaxis modes --sweep`: the command around the sweep of modes (src/modes_sweep.rs):
//! outputs checked first, the points computed, then the table, the CSV and the plots
//! (src/modes_plot.rs).

use std::path::Path;
use std::time::Instant;

use windaxis_scenario::campaign::{Campaign, Sweep};

use crate::Failure;
use crate::modes_cmd::TrimChange;
use crate::modes_sweep::{base_scenario, csv, print_table};
use crate::vehicle::ModelSelection;
use windaxis_scenario::modes_sweep::compute;

pub fn run(
    path: &Path,
    condition: &TrimChange,
    model: &ModelSelection,
    sweeps: &[String],
    csv_path: Option<&Path>,
    plot_dir: Option<&Path>,
) -> Result<(), Failure> {
    let base = base_scenario(path, condition)?;
    let mut plan = crate::outputs::Plan::new();
    plan.input("the aircraft or scenario file", path)
        .input("its aircraft file", &base.vehicle.aircraft_path);
    if let Some(p) = csv_path {
        plan.output("--csv", p, crate::outputs::Kind::File);
    }
    if let Some(dir) = plot_dir {
        plan.output(
            "--plot-dir",
            dir,
            crate::outputs::Kind::Dir {
                writes: crate::modes_plot::writes,
            },
        );
    }
    plan.check()?;
    let sweeps = sweeps
        .iter()
        .map(|spec| Sweep::parse(spec, &base))
        .collect::<Result<Vec<_>, _>>()
        .map_err(Failure::input)?;
    let campaign = Campaign {
        sweeps,
        ..Campaign::default()
    };
    campaign.check().map_err(Failure::input)?;
    let start = Instant::now();
    let points = compute(&base, &campaign, &model.0);
    let wall = start.elapsed().as_secs_f64();
    if let Some(p) = csv_path {
        if let Some(dir) = p.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir)
                .map_err(|e| Failure::input(format!("{}: {e}", dir.display())))?;
        }
        windaxis_scenario::file_write::write_atomically(p, &csv(&campaign.sweeps, &points))
            .map_err(|e| Failure::run(e.to_string()))?;
    }
    if let Some(dir) = plot_dir {
        let written = crate::modes_plot::write_all(dir, &campaign.sweeps, &points)?;
        eprintln!("wrote {} plot files into {}", written.len(), dir.display());
    }
    // Printed after the files are written: a reader that closes stdout early (`| head`) ends
    // the program there (main's closed-stdout rule) with the files complete.
    print_table(&campaign.sweeps, &points);
    let failed = points
        .iter()
        .flat_map(|p| &p.models)
        .filter(|(_, r)| r.is_err())
        .count();
    eprintln!(
        "{} points × {} models, {failed} without modes, {wall:.2} s wall ({} threads)",
        points.len(),
        model.0.len(),
        rayon::current_num_threads()
    );
    Ok(())
}
