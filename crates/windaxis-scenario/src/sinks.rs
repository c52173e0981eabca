//! Sinks of a scenario's runs: the MCAP log (Foxglove, Rerun), a CSV table, and in-memory series
//! of a few signals for `compare`'s metrics.

use std::collections::BTreeMap;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use nalgebra::Vector3;
use windaxis_aero::data::{ForceAxes, ModelKind, coefficient_name};
use windaxis_core::earth::Earth;
use windaxis_core::record::Record;
use windaxis_core::wind::WindField;
use windaxis_log::gust::GustSample;
use windaxis_log::{
    CoefficientSample, EventLevel, LogSettings, McapLog, RunId, RunInfo, StateSample,
};

use crate::feedback_file::FEEDBACK_SIGNAL_PREFIX;
use crate::file_write::WriteError;
use crate::outputs::{Output, VehicleRecord};
use crate::run::{PreparedModel, Sink, SinkError, StopReason, log_decimation};
use crate::scenario::{Initial, Integrator, Scenario};

/// Mean Earth radius for placing the flat-Earth NED origin on the map, m.
const MAP_EARTH_RADIUS_M: f64 = 6_371_008.8;

/// The log sample of a record. Over the flat Earth, latitude and longitude put the NED
/// position on a sphere around the scenario's map reference point (small-offset approximation,
/// for the map only; `map_reference_deg`); over a round Earth (`None`) they are the record's.
pub fn state_sample(r: &VehicleRecord, map_reference_deg: Option<(f64, f64)>) -> StateSample {
    let n = &r.navigation;
    let c = &r.detail.coefficients;
    let (latitude_deg, longitude_deg) = match map_reference_deg {
        Some((lat0_deg, lon0_deg)) => (
            lat0_deg + (n.position_ned_m.x / MAP_EARTH_RADIUS_M).to_degrees(),
            lon0_deg
                + (n.position_ned_m.y / (MAP_EARTH_RADIUS_M * lat0_deg.to_radians().cos()))
                    .to_degrees(),
        ),
        None => (n.latitude_rad.to_degrees(), n.longitude_rad.to_degrees()),
    };
    let mut sample = motion_sample(r, &n.position_ned_m, latitude_deg, longitude_deg);
    for (i, s) in sample.coefficients.iter_mut().enumerate() {
        *s = CoefficientSample {
            total: c.total[i],
            static_part: c.static_part[i],
            rate_part_1: c.rate_1[i],
            rate_part_2: c.rate_2[i],
        };
    }
    let controls = &r.detail.controls;
    sample.elevator_rad = controls.elevator_rad;
    sample.aileron_rad = controls.aileron_rad;
    sample.rudder_rad = controls.rudder_rad;
    sample.flap_rad = controls.flap_rad;
    sample.throttle = controls.throttle;
    sample.thrust_n = r.detail.thrust_n;
    sample
}

/// The part of a log sample every vehicle has: air data, rates, attitude, position (given:
/// each Earth model places a vehicle on the viewers' local frame and map its own way), velocity,
/// load factor. Controls, thrust and coefficients are left at zero.
pub fn motion_sample<D>(
    r: &Record<D>,
    position_ned_m: &Vector3<f64>,
    latitude_deg: f64,
    longitude_deg: f64,
) -> StateSample {
    let n = &r.navigation;
    let q = nalgebra::UnitQuaternion::from_matrix(&n.body_from_ned.transpose());
    let (chi, gamma, mu) =
        crate::outputs::wind_axis_euler(&n.body_from_ned, r.air.alpha_rad, r.air.beta_rad);
    StateSample {
        time_s: r.time_s,
        airspeed_mps: r.air.airspeed_mps,
        alpha_rad: r.air.alpha_rad,
        beta_rad: r.air.beta_rad,
        alpha_dot_rps: r.alpha_dot_rps,
        beta_dot_rps: r.beta_dot_rps,
        mach: r.air.mach,
        dynamic_pressure_pa: r.air.dynamic_pressure_pa,
        p_rps: r.omega_air_body_rps.x,
        q_rps: r.omega_air_body_rps.y,
        r_rps: r.omega_air_body_rps.z,
        p_w_rps: r.omega_wind_wind_rps.x,
        q_w_rps: r.omega_wind_wind_rps.y,
        r_w_rps: r.omega_wind_wind_rps.z,
        roll_rad: r.euler.roll_rad,
        pitch_rad: r.euler.pitch_rad,
        yaw_rad: r.euler.yaw_rad,
        attitude_wxyz: [q.w, q.i, q.j, q.k],
        position_ned_m: (*position_ned_m).into(),
        velocity_ned_mps: n.velocity_ned_mps.into(),
        altitude_m: n.altitude_m,
        latitude_deg,
        longitude_deg,
        load_factor: r.load_factor_body.into(),
        chi_rad: chi,
        gamma_rad: gamma,
        mu_rad: mu,
        p_w_body_rps: r.omega_wind_body_rps.x,
        q_w_body_rps: r.omega_wind_body_rps.y,
        r_w_body_rps: r.omega_wind_body_rps.z,
        ..StateSample::default()
    }
}

fn force_axes(m: &PreparedModel) -> ForceAxes {
    m.vehicle.aircraft.aero.data().force_axes
}

/// The run settings written as MCAP metadata and printed by `run`.
pub fn run_settings(s: &Scenario) -> BTreeMap<String, String> {
    let mut m = BTreeMap::new();
    m.insert("scenario".into(), s.name.clone());
    m.insert("scenario_file".into(), s.path.display().to_string());
    m.insert(
        "aircraft_file".into(),
        s.vehicle.aircraft_path.display().to_string(),
    );
    m.insert("duration_s".into(), s.simulation.duration_s.to_string());
    match &s.simulation.integrator {
        Integrator::Rk4 { step_s } => {
            m.insert("integrator".into(), "rk4".into());
            m.insert("step_s".into(), step_s.to_string());
            let (k, rounded) = log_decimation(*step_s, s.output.log_rate_hz);
            m.insert("log_every_steps".into(), k.to_string());
            m.insert(
                "log_rate_hz".into(),
                (1.0 / (k as f64 * step_s)).to_string(),
            );
            if rounded {
                m.insert(
                    "log_rate_note".into(),
                    format!(
                        "requested {} Hz rounded to every {k} steps",
                        s.output.log_rate_hz
                    ),
                );
            }
        }
        Integrator::Adaptive(a) => {
            m.insert("integrator".into(), "adaptive (Dormand–Prince 5(4))".into());
            m.insert(
                "relative_tolerance".into(),
                a.relative_tolerance.to_string(),
            );
            m.insert(
                "absolute_tolerance".into(),
                a.absolute_tolerance.to_string(),
            );
            m.insert("log_rate_hz".into(), s.output.log_rate_hz.to_string());
        }
    }
    m.insert(
        "models".into(),
        s.vehicle
            .models
            .iter()
            .map(|r| r.model.name())
            .collect::<Vec<_>>()
            .join(","),
    );
    for r in &s.vehicle.models {
        m.insert(
            format!("model_set.{}", r.model.name()),
            r.model.summary().to_string(),
        );
    }
    m.insert(
        "initial".into(),
        match &s.initial {
            Initial::Trim { target, .. } => format!("trim: {:?}", target),
            Initial::State { .. } => "explicit state".into(),
        },
    );
    m
}

/// The MCAP sink.
pub struct McapSink {
    log: McapLog,
    runs: Vec<RunId>,
    /// The map's reference point over the flat Earth (`None`: the records' own position).
    map_reference_deg: Option<(f64, f64)>,
    /// Scheduled events (input start and end), latest first; written when the runs reach their
    /// time so the `/events` channel stays in time order.
    scheduled: Vec<(f64, String)>,
    /// Log `/<run>/gust` (the scenario's wind has gusts, turbulence or an altitude table).
    gusts: bool,
    /// The scenario's feedback block names: `/<run>/feedback` is logged when there are any.
    feedback: Vec<String>,
}

impl McapSink {
    pub fn create(
        path: &Path,
        s: &Scenario,
        models: &[PreparedModel],
    ) -> Result<McapSink, SinkError> {
        let mut log = McapLog::create(
            path,
            LogSettings {
                start_time_unix_ns: s.simulation.start_time_unix_ns,
                scene_every: 10,
            },
        )?;
        let runs = models
            .iter()
            .map(|m| {
                let axes = force_axes(m);
                log.add_run(RunInfo {
                    name: m.choice.name().to_string(),
                    model: match m.vehicle.aircraft.aero.data().kind {
                        ModelKind::Corrected => windaxis_log::ModelKind::Corrected,
                        ModelKind::Legacy => windaxis_log::ModelKind::Legacy,
                    },
                    coefficient_names: std::array::from_fn(|i| {
                        coefficient_name(i, axes).to_string()
                    }),
                    description: m.description.clone(),
                })
            })
            .collect();
        log.attach(&file_name(&s.path), "application/toml", s.text.as_bytes())?;
        log.attach(
            &file_name(&s.vehicle.aircraft_path),
            "application/toml",
            s.vehicle.aircraft_text.as_bytes(),
        )?;
        log.metadata("windaxis.run", &run_settings(s))?;
        let mut models_meta = BTreeMap::new();
        for m in models {
            models_meta.insert(m.choice.name().to_string(), m.description.clone());
        }
        log.metadata("windaxis.models", &models_meta)?;
        for m in models {
            if let Some(p) = &m.trim {
                let text = format!(
                    "{} trim: α {:.3}°, β {:.3}°, θ {:.3}°, φ {:.3}°, elevator {:.3}°, aileron {:.3}°, rudder {:.3}°, throttle {:.4}; largest residual {:.1e}",
                    m.choice.name(),
                    p.alpha_rad.to_degrees(),
                    p.beta_rad.to_degrees(),
                    p.pitch_rad.to_degrees(),
                    p.bank_rad.to_degrees(),
                    p.controls.elevator_rad.to_degrees(),
                    p.controls.aileron_rad.to_degrees(),
                    p.controls.rudder_rad.to_degrees(),
                    p.controls.throttle,
                    p.residuals.iter().fold(0.0f64, |a, r| a.max(r.abs()))
                );
                log.log_event(0.0, EventLevel::Info, &text)?;
            }
        }
        let mut scheduled = Vec::new();
        for (channel, signal) in [
            ("elevator", &s.vehicle.inputs.elevator),
            ("aileron", &s.vehicle.inputs.aileron),
            ("rudder", &s.vehicle.inputs.rudder),
            ("flap", &s.vehicle.inputs.flap),
            ("throttle", &s.vehicle.inputs.throttle),
        ] {
            for c in &signal.components {
                scheduled.push((c.start_s(), format!("input start on {channel}: {c:?}")));
                if let Some(end) = c
                    .end_s()
                    .filter(|&t| t > c.start_s() && t <= s.simulation.duration_s)
                {
                    scheduled.push((end, format!("input end on {channel}")));
                }
            }
        }
        scheduled.sort_by(|a, b| b.0.total_cmp(&a.0));
        Ok(McapSink {
            log,
            runs,
            map_reference_deg: match s.earth {
                Earth::Flat(_) => Some((
                    s.output.reference_latitude_deg,
                    s.output.reference_longitude_deg,
                )),
                Earth::Round(_) => None,
            },
            scheduled,
            gusts: matches!(s.wind, WindField::Layered(_)),
            feedback: s.feedback.names.clone(),
        })
    }

    /// Writes the scheduled events up to `time_s`.
    fn flush_events(&mut self, time_s: f64) -> Result<(), SinkError> {
        while self.scheduled.last().is_some_and(|(t, _)| *t <= time_s) {
            let (t, text) = self.scheduled.pop().expect("checked");
            self.log.log_event(t, EventLevel::Info, &text)?;
        }
        Ok(())
    }

    pub fn finish(self) -> Result<PathBuf, SinkError> {
        self.log.finish().map_err(SinkError::from)
    }
}

fn file_name(p: &Path) -> String {
    p.file_name().map_or_else(
        || p.display().to_string(),
        |n| n.to_string_lossy().into_owned(),
    )
}

impl Sink for McapSink {
    fn sample(&mut self, run: usize, r: &VehicleRecord) -> Result<(), SinkError> {
        self.flush_events(r.time_s)?;
        let s = state_sample(r, self.map_reference_deg);
        self.log.log_state(self.runs[run], &s)?;
        if self.gusts {
            self.log.log_gust(self.runs[run], &gust_sample(r))?;
        }
        if !self.feedback.is_empty() {
            let values = &r.detail.controller.values[..self.feedback.len()];
            self.log
                .log_feedback(self.runs[run], r.time_s, &self.feedback, values)?;
        }
        Ok(())
    }

    fn end(&mut self, run: usize, time_s: f64, reason: &StopReason) -> Result<(), SinkError> {
        let level = match reason {
            StopReason::Completed => EventLevel::Info,
            StopReason::Event(_) | StopReason::Interrupted => EventLevel::Warning,
            StopReason::Failed(_) => EventLevel::Error,
        };
        let name = self
            .log
            .run_name(self.runs[run])
            .unwrap_or("run")
            .to_string();
        self.log
            .log_event(
                time_s,
                level,
                &format!("{name}: {reason} at t = {time_s:.3} s"),
            )
            .map_err(SinkError::from)
    }
}

/// A CSV table of every signal, one row per logged record, the model in the first column.
/// Written to `<path>.tmp` and renamed by [`CsvSink::finish`].
pub struct CsvSink {
    out: BufWriter<std::fs::File>,
    tmp: PathBuf,
    path: PathBuf,
    names: Vec<String>,
    columns: Vec<Output>,
}

impl CsvSink {
    pub fn create(path: &Path, models: &[PreparedModel]) -> Result<CsvSink, SinkError> {
        let axes = models.first().map_or(ForceAxes::LiftDrag, force_axes);
        let mut columns = Output::all();
        let feedback: &[String] = models.first().map_or(&[], |m| &m.feedback.names);
        columns.extend((0..feedback.len()).map(Output::Feedback));
        // A device or FIFO is written in place (a rename would replace the node).
        let tmp = if windaxis_log::is_special_file(path) {
            path.to_path_buf()
        } else {
            let mut tmp = path.as_os_str().to_owned();
            tmp.push(".tmp");
            PathBuf::from(tmp)
        };
        let file = if tmp == path {
            std::fs::OpenOptions::new().write(true).open(&tmp)
        } else {
            std::fs::File::create(&tmp)
        }
        .map_err(|e| WriteError::new(&tmp, "cannot create", e))?;
        let mut out = BufWriter::new(file);
        let header: Vec<String> = std::iter::once("model".to_string())
            .chain(columns.iter().map(|c| match c {
                Output::Feedback(i) => format!("{FEEDBACK_SIGNAL_PREFIX}{}", feedback[*i]),
                c => c.name(axes),
            }))
            .collect();
        writeln!(out, "{}", header.join(","))
            .map_err(|e| WriteError::new(&tmp, "cannot write", e))?;
        Ok(CsvSink {
            out,
            tmp,
            path: path.to_path_buf(),
            names: models.iter().map(|m| m.choice.name().to_string()).collect(),
            columns,
        })
    }

    pub fn finish(mut self) -> Result<PathBuf, SinkError> {
        if let Err(e) = self.out.flush() {
            // A half-written table helps no one (a full disk): the .tmp goes.
            if self.tmp != self.path {
                let _ = std::fs::remove_file(&self.tmp);
            }
            return Err(WriteError::new(&self.tmp, "cannot write", e).into());
        }
        if self.tmp != self.path {
            std::fs::rename(&self.tmp, &self.path).map_err(|e| {
                WriteError::new(
                    &self.tmp,
                    format!("cannot rename it to {}", self.path.display()),
                    e,
                )
            })?;
        }
        Ok(self.path)
    }
}

impl Sink for CsvSink {
    fn sample(&mut self, run: usize, r: &VehicleRecord) -> Result<(), SinkError> {
        let error = |e| WriteError::new(&self.tmp, "cannot write", e);
        write!(self.out, "{}", self.names[run]).map_err(error)?;
        for c in &self.columns {
            write!(self.out, ",{}", c.value(r)).map_err(error)?;
        }
        Ok(writeln!(self.out).map_err(error)?)
    }
}

/// Time series of a few signals per run (for `compare`).
#[derive(Debug, Clone, Default)]
pub struct Series {
    pub signals: Vec<Output>,
    /// Per run: time and one value per signal, per sample.
    pub runs: Vec<Vec<(f64, Vec<f64>)>>,
}

impl Series {
    pub fn new(signals: Vec<Output>, runs: usize) -> Self {
        Series {
            signals,
            runs: vec![Vec::new(); runs],
        }
    }
}

impl Sink for Series {
    fn sample(&mut self, run: usize, r: &VehicleRecord) -> Result<(), SinkError> {
        self.runs[run].push((r.time_s, self.signals.iter().map(|s| s.value(r)).collect()));
        Ok(())
    }
}

/// The `/<run>/gust` sample of a record.
fn gust_sample(r: &VehicleRecord) -> GustSample {
    let w = &r.wind;
    GustSample {
        time_s: r.time_s,
        velocity_ned_mps: w.gust_velocity_ned_mps.into(),
        rate_ned_mps2: w.gust_time_rate_ned_mps2.into(),
        rotation_body_rps: (r.navigation.omega_body_wrt_earth_rps - r.omega_air_body_rps).into(),
        wind_ned_mps: w.velocity_ned_mps.into(),
    }
}

/// Several sinks as one.
pub struct Fanout<'a>(pub Vec<&'a mut dyn Sink>);

impl Sink for Fanout<'_> {
    fn sample(&mut self, run: usize, r: &VehicleRecord) -> Result<(), SinkError> {
        for s in &mut self.0 {
            s.sample(run, r)?;
        }
        Ok(())
    }
    fn end(&mut self, run: usize, time_s: f64, reason: &StopReason) -> Result<(), SinkError> {
        for s in &mut self.0 {
            s.end(run, time_s, reason)?;
        }
        Ok(())
    }
}
