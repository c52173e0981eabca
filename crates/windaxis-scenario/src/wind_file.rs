//! The `[wind]` table of scenario files (docs/scenario-format.md, "`[wind]`"): a steady wind or
//! a wind tabulated against altitude, `[wind.turbulence]` (Dryden / von Kármán) and
//! `[[wind.gusts]]` (1 − cos), validated and converted to a [`WindField`] in SI.

use std::ops::Range;

use nalgebra::Vector3;
use serde::Deserialize;
use toml::Spanned;
use windaxis_core::wind::intensity::{Severity, intensities};
use windaxis_core::wind::{
    AltitudeTable, DiscreteGust, GustShape, GustStart, LayeredWind, Turbulence, TurbulenceModel,
    TurbulenceSpec, WindField,
};

use crate::error::{At, FileError, Num, NumArray, Str, name_of, spelling_list};
use crate::scenario::{Initial, Simulation};
use crate::units::{FOOT_M, KNOT_MPS, RAD_PER_DEG};

/// Default turbulence generation grid, s.
pub const DEFAULT_TURBULENCE_STEP_S: f64 = 0.01;
const FOOT_PER_S_MPS: f64 = FOOT_M;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct WindRaw {
    velocity_ned_mps: Option<NumArray>,
    velocity_ned_fps: Option<NumArray>,
    from_deg: Option<Num>,
    speed_mps: Option<Num>,
    speed_fps: Option<Num>,
    speed_kt: Option<Num>,
    altitude_table: Option<Spanned<AltitudeTableRaw>>,
    turbulence: Option<Spanned<TurbulenceRaw>>,
    gusts: Option<Vec<Spanned<GustRaw>>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct AltitudeTableRaw {
    altitude_m: Option<NumArray>,
    altitude_ft: Option<NumArray>,
    north_mps: Option<NumArray>,
    north_fps: Option<NumArray>,
    north_kt: Option<NumArray>,
    east_mps: Option<NumArray>,
    east_fps: Option<NumArray>,
    east_kt: Option<NumArray>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct TurbulenceRaw {
    model: Str,
    severity: Option<Str>,
    probability_of_exceedance: Option<Num>,
    sigma_mps: Option<NumArray>,
    sigma_fps: Option<NumArray>,
    scale_length_m: Option<NumArray>,
    scale_length_ft: Option<NumArray>,
    wind_speed_20ft_mps: Option<Num>,
    wind_speed_20ft_kt: Option<Num>,
    seed: Option<Spanned<i64>>,
    rotational: Option<bool>,
    altitude_m: Option<Num>,
    altitude_ft: Option<Num>,
    airspeed_mps: Option<Num>,
    airspeed_fps: Option<Num>,
    airspeed_kt: Option<Num>,
    span_m: Option<Num>,
    span_ft: Option<Num>,
    heading_deg: Option<Num>,
    time_step_s: Option<Num>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct GustRaw {
    amplitude_mps: Option<Num>,
    amplitude_fps: Option<Num>,
    amplitude_kt: Option<Num>,
    length_m: Option<Num>,
    length_ft: Option<Num>,
    direction_ned: Option<NumArray>,
    shape: Option<Str>,
    start_s: Option<Num>,
    start_distance_m: Option<Num>,
    start_distance_ft: Option<Num>,
}

/// What the rest of the scenario tells the wind: defaults of the turbulence and gust fields.
/// `None`: the field must be given (the scenario kind has no such value).
#[derive(Debug, Clone, Copy, Default)]
pub struct WindContext {
    /// The run's duration (turbulence is generated for it).
    pub duration_s: Option<f64>,
    /// Initial airspeed, altitude, heading; the aircraft's span.
    pub airspeed_mps: Option<f64>,
    pub altitude_m: Option<f64>,
    pub heading_rad: Option<f64>,
    pub span_m: Option<f64>,
}

impl WindContext {
    /// The defaults a flat-Earth scenario gives: its initial condition, duration and span.
    pub fn of(initial: &Initial, simulation: &Simulation, span_m: f64) -> Self {
        // An explicit state's speed is relative to the Earth: the air-relative speed depends on
        // the wind being built.
        let (airspeed_mps, altitude_m) = (initial.speed_mps(), initial.position().altitude_m);
        let heading_rad = match initial {
            Initial::Trim { target, .. } => target.heading_rad,
            Initial::State { state, .. } => state.euler.yaw_rad,
        };
        WindContext {
            duration_s: Some(simulation.duration_s),
            airspeed_mps: (airspeed_mps > 0.0).then_some(airspeed_mps),
            altitude_m: Some(altitude_m),
            heading_rad: Some(heading_rad),
            span_m: Some(span_m),
        }
    }
}

/// (sin, cos) of an angle in degrees, exact at multiples of 90°.
fn sin_cos_deg(deg: f64) -> (f64, f64) {
    let r = deg.rem_euclid(360.0);
    match r {
        0.0 => (0.0, 1.0),
        90.0 => (1.0, 0.0),
        180.0 => (0.0, -1.0),
        270.0 => (-1.0, 0.0),
        _ => (r * RAD_PER_DEG).sin_cos(),
    }
}

/// `[wind]` → the wind field. Calm, `Steady` for the steady forms alone, `Layered` otherwise.
pub(crate) fn validate_wind(
    top: &At<'_>,
    raw: &Spanned<WindRaw>,
    context: &WindContext,
) -> Result<WindField, FileError> {
    let at = top.child("wind", raw.span());
    let r = raw.get_ref();
    let steady = validate_steady(&at, r)?;
    let table = r
        .altitude_table
        .as_ref()
        .map(|t| validate_table(&at, t))
        .transpose()?;
    if let (Some(_), Some((key, span))) = (&table, &steady.1) {
        return Err(at.err(
            key,
            span.clone(),
            format!("`{key}` and [wind.altitude_table] both given: give the mean wind either as a steady wind or as a table against altitude"),
        ));
    }
    let gusts = r
        .gusts
        .iter()
        .flatten()
        .enumerate()
        .map(|(i, g)| validate_gust(&at, i, g, context))
        .collect::<Result<Vec<_>, _>>()?;
    let turbulence = r
        .turbulence
        .as_ref()
        .map(|t| validate_turbulence(&at, t, context))
        .transpose()?;
    if steady.1.is_none() && table.is_none() && gusts.is_empty() && turbulence.is_none() {
        return Err(at.err_here(
            "an empty [wind]: give `velocity_ned_mps`/`velocity_ned_fps`, or `from_deg` with `speed_mps`/`speed_fps`/`speed_kt`, [wind.altitude_table], [wind.turbulence] or [[wind.gusts]] (leave [wind] out for calm air)",
        ));
    }
    if table.is_none() && gusts.is_empty() && turbulence.is_none() {
        return Ok(WindField::Steady {
            velocity_ned_mps: steady.0,
        });
    }
    Ok(WindField::Layered(Box::new(LayeredWind {
        steady_ned_mps: steady.0,
        altitude_table: table,
        gusts,
        turbulence,
    })))
}

/// A key and where it is in the file.
type KeyAt = (&'static str, Range<usize>);

/// The steady wind (zero if not given) and the key it was given by.
fn validate_steady(at: &At<'_>, r: &WindRaw) -> Result<(Vector3<f64>, Option<KeyAt>), FileError> {
    let velocity = at.vector3(
        &[
            ("velocity_ned_mps", &r.velocity_ned_mps, 1.0),
            ("velocity_ned_fps", &r.velocity_ned_fps, FOOT_M),
        ],
        "[north, east, down]",
    )?;
    // One list of spellings for parsing and for every message that names them.
    let speeds = [
        ("speed_mps", &r.speed_mps, 1.0),
        ("speed_fps", &r.speed_fps, FOOT_M),
        ("speed_kt", &r.speed_kt, KNOT_MPS),
    ];
    let speed_keys: Vec<&str> = speeds.iter().map(|s| s.0).collect();
    let speed = at.one_of(&speeds, false)?;
    match (velocity, &r.from_deg, speed) {
        (Some((v, key, span)), None, None) => Ok((v, Some((key, span)))),
        (Some((_, given, given_span)), from, speed) => {
            let (key, span) = match (from, speed) {
                (Some(f), _) => ("from_deg", f.span()),
                (None, Some(s)) => (s.key, s.span),
                (None, None) => (given, given_span),
            };
            Err(at.err(
                key,
                span,
                format!("`{given}` and `{key}` both given: give the wind as `velocity_ned_mps`/`velocity_ned_fps` or as `from_deg` with `speed_mps`/`speed_fps`/`speed_kt`"),
            ))
        }
        (None, Some(from), Some(speed)) => {
            let direction = at.finite("from_deg", from)?;
            if speed.value < 0.0 {
                return Err(at.err(
                    speed.key,
                    speed.span,
                    format!("the wind speed must not be negative, got {}", speed.written),
                ));
            }
            // Blowing from ψ is moving towards ψ + 180°.
            let (sin, cos) = sin_cos_deg(direction);
            Ok((
                Vector3::new(-speed.value * cos, -speed.value * sin, 0.0),
                Some(("from_deg", from.span())),
            ))
        }
        (None, Some(_), None) => Err(at.missing(speed_keys[0], &speed_keys).with_reason(format!(
            "missing field `{}`: `from_deg` needs the wind speed (give one of {})",
            speed_keys[0],
            spelling_list(&speed_keys)
        ))),
        (None, None, Some(_)) => Err(at.missing("from_deg", &[]).with_reason(
            "missing field `from_deg`: a wind speed needs the true direction it blows from"
                .to_owned(),
        )),
        (None, None, None) => Ok((Vector3::zeros(), None)),
    }
}

/// Exactly one of several spellings of an array, converted to SI.
fn one_array(
    at: &At<'_>,
    alternatives: &[(&'static str, &Option<NumArray>, f64)],
) -> Result<(Vec<f64>, &'static str, Range<usize>), FileError> {
    let keys: Vec<&str> = alternatives.iter().map(|a| a.0).collect();
    let mut given: Vec<(&'static str, &NumArray, f64)> = alternatives
        .iter()
        .filter_map(|(k, v, f)| v.as_ref().map(|a| (*k, a, *f)))
        .collect();
    given.sort_by_key(|(_, a, _)| a.span().start);
    match given.as_slice() {
        [] => Err(at.missing(keys[0], &keys)),
        [(key, a, factor)] => Ok((
            at.finite_array(key, a)?
                .into_iter()
                .map(|v| v * factor)
                .collect(),
            key,
            a.span(),
        )),
        [(first, ..), (second, a, _), ..] => Err(at.err(
            second,
            a.span(),
            format!("both `{first}` and `{second}` given; give exactly one"),
        )),
    }
}

fn validate_table(
    wind: &At<'_>,
    raw: &Spanned<AltitudeTableRaw>,
) -> Result<AltitudeTable, FileError> {
    let at = wind.child("altitude_table", raw.span());
    let r = raw.get_ref();
    let (h, h_key, h_span) = one_array(
        &at,
        &[
            ("altitude_m", &r.altitude_m, 1.0),
            ("altitude_ft", &r.altitude_ft, FOOT_M),
        ],
    )?;
    let (north, n_key, n_span) = one_array(
        &at,
        &[
            ("north_mps", &r.north_mps, 1.0),
            ("north_fps", &r.north_fps, FOOT_PER_S_MPS),
            ("north_kt", &r.north_kt, KNOT_MPS),
        ],
    )?;
    let (east, e_key, e_span) = one_array(
        &at,
        &[
            ("east_mps", &r.east_mps, 1.0),
            ("east_fps", &r.east_fps, FOOT_PER_S_MPS),
            ("east_kt", &r.east_kt, KNOT_MPS),
        ],
    )?;
    if h.len() < 2 {
        return Err(at.err(
            h_key,
            h_span,
            format!("the table needs at least 2 altitudes, got {}", h.len()),
        ));
    }
    for (key, span, len) in [(n_key, n_span, north.len()), (e_key, e_span, east.len())] {
        if len != h.len() {
            return Err(at.err(
                key,
                span,
                format!("{len} values for {} altitudes (`{h_key}`)", h.len()),
            ));
        }
    }
    if let Some(i) = (1..h.len()).find(|&i| h[i] <= h[i - 1]) {
        let span = r
            .altitude_m
            .as_ref()
            .or(r.altitude_ft.as_ref())
            .map_or(h_span.clone(), |a| a.get_ref()[i].span());
        return Err(at.err(
            &format!("{h_key}[{i}]"),
            span,
            "the altitudes must increase strictly",
        ));
    }
    AltitudeTable::new(h, &north, &east).map_err(|e| at.err(h_key, h_span, e.to_string()))
}

/// A default from the scenario, or an error naming the key that must then be given.
fn from_context(
    at: &At<'_>,
    given: Option<f64>,
    default: Option<f64>,
    key: &str,
    alternatives: &[&str],
) -> Result<f64, FileError> {
    given.or(default).ok_or_else(|| {
        at.missing(key, alternatives).with_reason(format!(
            "missing field `{key}`: this scenario has no initial value to default it to"
        ))
    })
}

fn validate_turbulence(
    wind: &At<'_>,
    raw: &Spanned<TurbulenceRaw>,
    context: &WindContext,
) -> Result<Turbulence, FileError> {
    let at = wind.child("turbulence", raw.span());
    let r = raw.get_ref();
    let model = name_of(
        &[
            (TurbulenceModel::Dryden, "dryden"),
            (TurbulenceModel::VonKarman, "von_karman"),
        ],
        &r.model,
        &at,
        "model",
    )?;
    let duration_s = context.duration_s.ok_or_else(|| {
        at.err_here("turbulence is not available in this kind of scenario (no trimmed flight to generate it for)")
    })?;
    let altitude_m = at
        .one_of(
            &[
                ("altitude_m", &r.altitude_m, 1.0),
                ("altitude_ft", &r.altitude_ft, FOOT_M),
            ],
            false,
        )?
        .map(|g| g.value);
    let altitude_m = from_context(
        &at,
        altitude_m,
        context.altitude_m,
        "altitude_m",
        &["altitude_m", "altitude_ft"],
    )?;
    let airspeed = at.one_of(
        &[
            ("airspeed_mps", &r.airspeed_mps, 1.0),
            ("airspeed_fps", &r.airspeed_fps, FOOT_M),
            ("airspeed_kt", &r.airspeed_kt, KNOT_MPS),
        ],
        false,
    )?;
    let airspeed_mps = match airspeed {
        Some(g) => at.positive(&g, "the airspeed")?,
        None => from_context(
            &at,
            None,
            context.airspeed_mps,
            "airspeed_mps",
            &["airspeed_mps", "airspeed_fps", "airspeed_kt"],
        )?,
    };
    let span = at.one_of(
        &[("span_m", &r.span_m, 1.0), ("span_ft", &r.span_ft, FOOT_M)],
        false,
    )?;
    let span_m = match span {
        Some(g) => at.positive(&g, "the span")?,
        None => from_context(&at, None, context.span_m, "span_m", &["span_m", "span_ft"])?,
    };
    let heading_rad = match &r.heading_deg {
        Some(h) => at.finite("heading_deg", h)? * RAD_PER_DEG,
        None => from_context(&at, None, context.heading_rad, "heading_deg", &[])?,
    };
    let time_step_s = match &r.time_step_s {
        Some(n) => at.positive_num("time_step_s", n, "the turbulence time step")?,
        None => DEFAULT_TURBULENCE_STEP_S,
    };
    let seed = match &r.seed {
        Some(s) if *s.get_ref() < 0 => {
            return Err(at.err(
                "seed",
                s.span(),
                format!("the seed is an integer ≥ 0, got {}", s.get_ref()),
            ));
        }
        Some(s) => *s.get_ref() as u64,
        None => 0,
    };

    let (sigma_mps, scale_length_m) = intensity_fields(&at, r, model, altitude_m)?;
    let spec = TurbulenceSpec {
        model,
        sigma_mps,
        scale_length_m,
        airspeed_mps,
        span_m,
        rotational: r.rotational.unwrap_or(true),
        heading_rad,
        seed,
        time_step_s,
    };
    Turbulence::new(spec, duration_s).map_err(|e| at.err_here(e.to_string()))
}

/// σ and L: from `severity`, `probability_of_exceedance` or explicit `sigma_*` + `scale_length_*`.
fn intensity_fields(
    at: &At<'_>,
    r: &TurbulenceRaw,
    model: TurbulenceModel,
    altitude_m: f64,
) -> Result<(Vector3<f64>, Vector3<f64>), FileError> {
    let sigma = at.vector3(
        &[
            ("sigma_mps", &r.sigma_mps, 1.0),
            ("sigma_fps", &r.sigma_fps, FOOT_M),
        ],
        "[u, v, w]",
    )?;
    let length = at.vector3(
        &[
            ("scale_length_m", &r.scale_length_m, 1.0),
            ("scale_length_ft", &r.scale_length_ft, FOOT_M),
        ],
        "[u, v, w]",
    )?;
    let w20 = at.one_of(
        &[
            ("wind_speed_20ft_mps", &r.wind_speed_20ft_mps, 1.0),
            ("wind_speed_20ft_kt", &r.wind_speed_20ft_kt, KNOT_MPS),
        ],
        false,
    )?;
    let severity = match (&r.severity, &r.probability_of_exceedance) {
        (Some(s), None) => Some((
            name_of(
                &[
                    (Severity::Light, "light"),
                    (Severity::Moderate, "moderate"),
                    (Severity::Severe, "severe"),
                ],
                s,
                at,
                "severity",
            )?,
            "severity",
            s.span(),
        )),
        (None, Some(p)) => {
            let v = at.finite("probability_of_exceedance", p)?;
            if !(1e-6..=0.2).contains(&v) {
                return Err(at.err(
                    "probability_of_exceedance",
                    p.span(),
                    format!("the probability of exceedance must lie in [1e-6, 0.2] (the chart's range), got {v}"),
                ));
            }
            Some((
                Severity::ProbabilityOfExceedance(v),
                "probability_of_exceedance",
                p.span(),
            ))
        }
        (Some(_), Some(p)) => {
            return Err(at.err(
                "probability_of_exceedance",
                p.span(),
                "both `severity` and `probability_of_exceedance` given; give one",
            ));
        }
        (None, None) => None,
    };
    match (severity, sigma, length) {
        (Some((severity, key, span)), None, None) => {
            if let Some(g) = &w20 {
                at.positive(g, "the wind speed at 20 ft")?;
            }
            intensities(model, altitude_m, severity, w20.map(|g| g.value))
                .map_err(|e| at.err(key, span, e.to_string()))
        }
        (Some(_), Some((_, key, span)), _) | (Some(_), None, Some((_, key, span))) => {
            Err(at.err(
                key,
                span,
                format!("`{key}` and a severity both given: give `severity` (or `probability_of_exceedance`) or explicit `sigma_*` with `scale_length_*`"),
            ))
        }
        (None, Some((s, s_key, s_span)), Some((l, l_key, l_span))) => {
            if let Some(g) = &w20 {
                return Err(at.err(
                    g.key,
                    g.span.clone(),
                    "the wind speed at 20 ft only sets the intensities of a `severity`; explicit `sigma_*` are given",
                ));
            }
            if let Some(i) = (0..3).find(|&i| s[i] < 0.0) {
                return Err(at.err(
                    s_key,
                    s_span,
                    format!("intensity {i} is negative ({})", s[i]),
                ));
            }
            if let Some(i) = (0..3).find(|&i| l[i] <= 0.0) {
                return Err(at.err(
                    l_key,
                    l_span,
                    format!("scale length {i} must be positive, got {}", l[i]),
                ));
            }
            Ok((s, l))
        }
        (None, Some(_), None) => Err(at.missing("scale_length_m", &["scale_length_m", "scale_length_ft"])),
        (None, None, Some(_)) => Err(at.missing("sigma_mps", &["sigma_mps", "sigma_fps"])),
        (None, None, None) => Err(at.missing("severity", &[]).with_reason(
            "missing field `severity`: give `severity`, `probability_of_exceedance`, or `sigma_*` with `scale_length_*`".to_owned(),
        )),
    }
}

fn validate_gust(
    wind: &At<'_>,
    index: usize,
    raw: &Spanned<GustRaw>,
    context: &WindContext,
) -> Result<DiscreteGust, FileError> {
    let at = wind.child(&format!("gusts[{index}]"), raw.span());
    let r = raw.get_ref();
    let amplitude_mps = at
        .required(&[
            ("amplitude_mps", &r.amplitude_mps, 1.0),
            ("amplitude_fps", &r.amplitude_fps, FOOT_M),
            ("amplitude_kt", &r.amplitude_kt, KNOT_MPS),
        ])?
        .value;
    let length = at.required(&[
        ("length_m", &r.length_m, 1.0),
        ("length_ft", &r.length_ft, FOOT_M),
    ])?;
    let length_m = at.positive(&length, "the gust length")?;
    let (direction, d_key, d_span) = at
        .vector3(
            &[("direction_ned", &r.direction_ned, 1.0)],
            "[north, east, down]",
        )?
        .ok_or_else(|| at.missing("direction_ned", &[]))?;
    let norm = direction.norm();
    if norm == 0.0 {
        return Err(at.err(d_key, d_span, "the direction must not be the zero vector"));
    }
    let shape = match &r.shape {
        Some(s) => name_of(
            &[(GustShape::Full, "full"), (GustShape::Ramp, "ramp")],
            s,
            &at,
            "shape",
        )?,
        None => GustShape::Full,
    };
    let distance = at.one_of(
        &[
            ("start_distance_m", &r.start_distance_m, 1.0),
            ("start_distance_ft", &r.start_distance_ft, FOOT_M),
        ],
        false,
    )?;
    let start = match (&r.start_s, distance) {
        (Some(t), None) => {
            let start_s = at.finite("start_s", t)?;
            if start_s < 0.0 {
                return Err(at.err(
                    "start_s",
                    t.span(),
                    format!("the start must be ≥ 0, got {start_s}"),
                ));
            }
            let airspeed_mps = from_context(&at, None, context.airspeed_mps, "start_distance_m", &[])
                .map_err(|e| e.with_reason("a gust started at a time needs the initial airspeed; start it at `start_distance_m` instead".to_owned()))?;
            GustStart::Time {
                start_s,
                airspeed_mps,
            }
        }
        (None, Some(d)) => {
            let heading = from_context(&at, None, context.heading_rad, d.key, &[])?;
            GustStart::Position {
                track_ned: Vector3::new(heading.cos(), heading.sin(), 0.0),
                distance_m: d.value,
            }
        }
        (Some(t), Some(d)) => {
            let span = if d.span.start > t.span().start {
                d.span
            } else {
                t.span()
            };
            return Err(at.err(
                d.key,
                span,
                format!(
                    "both `start_s` and `{}` given; start the gust at a time or at a distance",
                    d.key
                ),
            ));
        }
        (None, None) => {
            return Err(at.missing(
                "start_s",
                &["start_s", "start_distance_m", "start_distance_ft"],
            ));
        }
    };
    Ok(DiscreteGust {
        amplitude_mps,
        length_m,
        direction_ned: direction / norm,
        shape,
        start,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exact_sines_at_right_angles() {
        assert_eq!(sin_cos_deg(270.0), (-1.0, 0.0));
        assert_eq!(sin_cos_deg(-90.0), (-1.0, 0.0));
        assert_eq!(sin_cos_deg(450.0), (1.0, 0.0));
        let (s, c) = sin_cos_deg(30.0);
        assert!((s - 0.5).abs() < 1e-15 && (c - 0.75f64.sqrt()).abs() < 1e-15);
    }
}
