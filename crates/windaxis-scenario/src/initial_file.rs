//! `[initial]` of every scenario (docs/scenario-format.md, `[initial]`): one table for both
//! vehicle kinds, validated into an [`Initial`]. What differs by kind is said here and only here:
//! the default mode (an aircraft file trims, a DAVE-ML vehicle starts from a state), the control
//! positions (an aircraft file's channels; a DAVE-ML vehicle's controls are its variables), turns
//! (the aircraft trim's; a DAVE-ML trim is wings level) and whether a state needs a velocity (a
//! derivative model needs airspeed).

use serde::Deserialize;
use toml::Spanned;
use windaxis_aero::model::Controls;
use windaxis_analysis::trim::{TrimTarget, Turn};
use windaxis_core::attitude::EulerAngles;
use windaxis_core::earth::geodetic::Geodetic;
use windaxis_core::earth::{Earth, RatesRelativeTo};

use crate::error::{At, FileError, Num, NumArray, Str, name_of, optional, span_of};
use crate::initial::{Initial, InitialVelocity, StartState};
use crate::scenario::VehicleKind;
use crate::units::{FOOT_M, KNOT_MPS, RAD_PER_DEG};

/// Largest accepted |bank| of a trimmed turn, deg (the trim's own limit).
pub const MAX_TRIM_BANK_DEG: f64 = 80.0;
/// A trim's |flight-path angle| must be below this, deg.
pub const FLIGHT_PATH_LIMIT_DEG: f64 = 90.0;
/// Largest accepted |heading| of a trim, deg.
pub const MAX_HEADING_DEG: f64 = 360.0;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct InitialRaw {
    pub(crate) mode: Option<Str>,
    latitude_deg: Option<Num>,
    longitude_deg: Option<Num>,
    altitude_m: Option<Num>,
    altitude_ft: Option<Num>,
    airspeed_mps: Option<Num>,
    airspeed_fps: Option<Num>,
    airspeed_kt: Option<Num>,
    flight_path_deg: Option<Num>,
    bank_deg: Option<Num>,
    turn_rate_dps: Option<Num>,
    heading_deg: Option<Num>,
    velocity_ned_mps: Option<NumArray>,
    velocity_ned_fps: Option<NumArray>,
    velocity_body_mps: Option<NumArray>,
    velocity_body_fps: Option<NumArray>,
    euler_deg: Option<NumArray>,
    body_rates_dps: Option<NumArray>,
    body_rates_relative_to: Option<Str>,
    elevator_deg: Option<Num>,
    aileron_deg: Option<Num>,
    rudder_deg: Option<Num>,
    flap_deg: Option<Num>,
    throttle: Option<Num>,
}

const RATE_FRAMES: [(RatesRelativeTo, &str); 3] = [
    (RatesRelativeTo::Earth, "earth"),
    (RatesRelativeTo::Inertial, "inertial"),
    (RatesRelativeTo::Ned, "ned"),
];

impl InitialRaw {
    fn trim_keys(&self) -> [(&'static str, Option<std::ops::Range<usize>>); 7] {
        [
            ("airspeed_mps", span_of(&self.airspeed_mps)),
            ("airspeed_fps", span_of(&self.airspeed_fps)),
            ("airspeed_kt", span_of(&self.airspeed_kt)),
            ("flight_path_deg", span_of(&self.flight_path_deg)),
            ("bank_deg", span_of(&self.bank_deg)),
            ("turn_rate_dps", span_of(&self.turn_rate_dps)),
            ("heading_deg", span_of(&self.heading_deg)),
        ]
    }

    fn control_keys(&self) -> [(&'static str, Option<std::ops::Range<usize>>); 5] {
        [
            ("elevator_deg", span_of(&self.elevator_deg)),
            ("aileron_deg", span_of(&self.aileron_deg)),
            ("rudder_deg", span_of(&self.rudder_deg)),
            ("flap_deg", span_of(&self.flap_deg)),
            ("throttle", span_of(&self.throttle)),
        ]
    }

    fn state_keys(&self) -> Vec<(&'static str, Option<std::ops::Range<usize>>)> {
        let mut keys = vec![
            ("velocity_ned_mps", span_of(&self.velocity_ned_mps)),
            ("velocity_ned_fps", span_of(&self.velocity_ned_fps)),
            ("velocity_body_mps", span_of(&self.velocity_body_mps)),
            ("velocity_body_fps", span_of(&self.velocity_body_fps)),
            ("euler_deg", span_of(&self.euler_deg)),
            ("body_rates_dps", span_of(&self.body_rates_dps)),
            (
                "body_rates_relative_to",
                span_of(&self.body_rates_relative_to),
            ),
        ];
        keys.extend(self.control_keys());
        keys
    }
}

/// `[initial]` of a scenario whose vehicle is of `kind`, over `earth`.
pub(crate) fn validate_initial(
    top: &At<'_>,
    raw: &Spanned<InitialRaw>,
    kind: VehicleKind,
    earth: &Earth,
) -> Result<Initial, FileError> {
    let at = top.child("initial", raw.span());
    let r = raw.get_ref();
    let aircraft = matches!(kind, VehicleKind::AircraftFile(_));
    let trim = match &r.mode {
        Some(m) => name_of(&[(true, "trim"), (false, "state")], m, &at, "mode")?,
        None => aircraft,
    };
    if !aircraft {
        at.refuse_given(&r.control_keys(), |key| format!("`{key}` is a control position of an aircraft file; a DAVE-ML vehicle's controls are its variables: set them in [vehicle.set] or drive them with [[inputs]] (`variable = ...`)"))?;
        at.refuse_given(&[
            ("bank_deg", span_of(&r.bank_deg)),
            ("turn_rate_dps", span_of(&r.turn_rate_dps)),
        ], |key| format!("`{key}` sets a trimmed turn, which the trim of an aircraft file solves; a DAVE-ML trim is steady wings-level flight (airspeed, heading, flight-path angle)"))?;
    }
    let (latitude_rad, longitude_rad) = validate_position(&at, r, earth)?;
    let altitude_m = at
        .required(&[
            ("altitude_m", &r.altitude_m, 1.0),
            ("altitude_ft", &r.altitude_ft, FOOT_M),
        ])?
        .value;
    let defaulted = if r.mode.is_none() {
        " (the default)"
    } else {
        ""
    };
    if trim {
        at.refuse_given(&r.state_keys(), |key| format!("`{key}` belongs to mode = \"state\"; this [initial] is mode = \"trim\"{defaulted}, whose state follows from the trim: add mode = \"state\" to give an explicit state, or remove `{key}`"))?;
        return Ok(Initial::Trim {
            latitude_rad,
            longitude_rad,
            target: validate_trim(&at, r, altitude_m)?,
        });
    }
    let controls = if aircraft { ", control positions" } else { "" };
    at.refuse_given(&r.trim_keys(), |key| format!("`{key}` belongs to mode = \"trim\"; this [initial] is mode = \"state\"{defaulted}, which takes `altitude_m`/`altitude_ft`, `latitude_deg`/`longitude_deg` (a round Earth), `velocity_ned_*` or `velocity_body_*`, `euler_deg`, `body_rates_dps`{controls} and `body_rates_relative_to`"))?;
    let velocity = validate_velocity(&at, r, aircraft)?;
    let euler = at.degrees3("euler_deg", &r.euler_deg, "[roll, pitch, yaw]")?;
    let body_rates_rps = at.degrees3("body_rates_dps", &r.body_rates_dps, "[p, q, r]")?;
    let rates_relative_to = match &r.body_rates_relative_to {
        Some(s) => name_of(&RATE_FRAMES, s, &at, "body_rates_relative_to")?,
        // An aircraft file's rates were relative to local NED before the frame could be named
        // (zero rates: steady wings-level flight); the NESC cases' default is the Earth.
        None if aircraft => RatesRelativeTo::Ned,
        None => RatesRelativeTo::Earth,
    };
    Ok(Initial::State {
        state: StartState {
            position: Geodetic {
                latitude_rad,
                longitude_rad,
                altitude_m,
            },
            velocity,
            euler: EulerAngles {
                roll_rad: euler.x,
                pitch_rad: euler.y,
                yaw_rad: euler.z,
            },
            body_rates_rps,
            rates_relative_to,
        },
        controls: validate_controls(&at, r)?,
    })
}

/// `latitude_deg`/`longitude_deg`: where a run over a round Earth starts (default 0, 0);
/// refused over the flat Earth, whose map origin is `[output] reference_latitude_deg`.
fn validate_position(at: &At<'_>, r: &InitialRaw, earth: &Earth) -> Result<(f64, f64), FileError> {
    if matches!(earth, Earth::Flat(_)) {
        at.refuse_given(&[
            ("latitude_deg", span_of(&r.latitude_deg)),
            ("longitude_deg", span_of(&r.longitude_deg)),
        ], |key| format!("`{key}` places the start on a round Earth ([earth] model = \"sphere\", \"rotating_sphere\" or \"wgs84\"); over the flat Earth the map's origin is [output] reference_latitude_deg/reference_longitude_deg"))?;
        return Ok((0.0, 0.0));
    }
    Ok((
        limited_angle(at, "latitude_deg", &r.latitude_deg, 90.0)?,
        limited_angle(at, "longitude_deg", &r.longitude_deg, 180.0)?,
    ))
}

/// An optional angle within ±`limit_deg`, rad (0 when absent).
fn limited_angle(
    at: &At<'_>,
    key: &'static str,
    n: &Option<Num>,
    limit_deg: f64,
) -> Result<f64, FileError> {
    let Some(n) = n else { return Ok(0.0) };
    let deg = at.finite(key, n)?;
    if deg.abs() > limit_deg {
        return Err(at.err(
            key,
            n.span(),
            format!("within [−{limit_deg}°, {limit_deg}°], got {deg}"),
        ));
    }
    Ok(deg * RAD_PER_DEG)
}

/// The trim condition: airspeed, flight-path angle, heading and (aircraft files) a turn.
fn validate_trim(at: &At<'_>, r: &InitialRaw, altitude_m: f64) -> Result<TrimTarget, FileError> {
    let airspeed = at.required(&[
        ("airspeed_mps", &r.airspeed_mps, 1.0),
        ("airspeed_fps", &r.airspeed_fps, FOOT_M),
        ("airspeed_kt", &r.airspeed_kt, KNOT_MPS),
    ])?;
    let airspeed_mps = at.positive(&airspeed, "the airspeed")?;
    let flight_path_rad = match &r.flight_path_deg {
        Some(n) => {
            let v = at.finite("flight_path_deg", n)?;
            if v.abs() >= FLIGHT_PATH_LIMIT_DEG {
                return Err(at.err(
                    "flight_path_deg",
                    n.span(),
                    format!(
                        "the flight-path angle must be within (−{FLIGHT_PATH_LIMIT_DEG}°, {FLIGHT_PATH_LIMIT_DEG}°), got {v}"
                    ),
                ));
            }
            v * RAD_PER_DEG
        }
        None => 0.0,
    };
    let heading_rad = limited_angle(at, "heading_deg", &r.heading_deg, MAX_HEADING_DEG)?;
    let turn = match (&r.bank_deg, &r.turn_rate_dps) {
        (Some(b), Some(t)) => {
            let (key, span) = if b.span().start > t.span().start {
                ("bank_deg", b.span())
            } else {
                ("turn_rate_dps", t.span())
            };
            return Err(at.err(
                key,
                span,
                "both `bank_deg` and `turn_rate_dps` given: a coordinated turn is set by its bank angle or by its turn rate; give one",
            ));
        }
        (Some(b), None) => {
            let v = at.finite("bank_deg", b)?;
            if v.abs() >= MAX_TRIM_BANK_DEG {
                return Err(at.err(
                    "bank_deg",
                    b.span(),
                    format!("|bank| must be below {MAX_TRIM_BANK_DEG}°, got {v}"),
                ));
            }
            Turn::Bank {
                bank_rad: v * RAD_PER_DEG,
            }
        }
        (None, Some(t)) => Turn::Rate {
            turn_rate_rps: at.finite("turn_rate_dps", t)? * RAD_PER_DEG,
        },
        (None, None) => Turn::Straight,
    };
    Ok(TrimTarget {
        airspeed_mps,
        altitude_m,
        flight_path_rad,
        heading_rad,
        turn,
    })
}

/// The velocity relative to the Earth, in NED or body axes (not both). Neither: at rest, which
/// an aircraft file's model cannot fly (it needs airspeed), so there it is missing.
fn validate_velocity(
    at: &At<'_>,
    r: &InitialRaw,
    aircraft: bool,
) -> Result<InitialVelocity, FileError> {
    let ned = at.vector3(
        &[
            ("velocity_ned_mps", &r.velocity_ned_mps, 1.0),
            ("velocity_ned_fps", &r.velocity_ned_fps, FOOT_M),
        ],
        "[north, east, down]",
    )?;
    let body = at.vector3(
        &[
            ("velocity_body_mps", &r.velocity_body_mps, 1.0),
            ("velocity_body_fps", &r.velocity_body_fps, FOOT_M),
        ],
        "[u, v, w] (body axes)",
    )?;
    match (ned, body) {
        (Some(_), Some((_, key, span))) => Err(at.err(
            key,
            span,
            "give the velocity once: in NED (`velocity_ned_*`) or in body axes (`velocity_body_*`)",
        )),
        (Some((v, ..)), None) => Ok(InitialVelocity::Ned(v)),
        (None, Some((v, ..))) => Ok(InitialVelocity::Body(v)),
        (None, None) if aircraft => Err(at.missing(
            "velocity_body_mps",
            &[
                "velocity_body_mps",
                "velocity_body_fps",
                "velocity_ned_mps",
                "velocity_ned_fps",
            ],
        )),
        (None, None) => Ok(InitialVelocity::Ned(nalgebra::Vector3::zeros())),
    }
}

/// An aircraft file's control positions (default 0; throttle 0…1); all zero for a DAVE-ML
/// vehicle, where they are refused.
fn validate_controls(at: &At<'_>, r: &InitialRaw) -> Result<Controls, FileError> {
    let throttle = match &r.throttle {
        Some(n) => {
            let v = at.finite("throttle", n)?;
            if !(0.0..=1.0).contains(&v) {
                return Err(at.err(
                    "throttle",
                    n.span(),
                    format!("the throttle is a fraction 0…1, got {v}"),
                ));
            }
            v
        }
        None => 0.0,
    };
    Ok(Controls {
        elevator_rad: optional(at, "elevator_deg", &r.elevator_deg, RAD_PER_DEG, 0.0)?,
        aileron_rad: optional(at, "aileron_deg", &r.aileron_deg, RAD_PER_DEG, 0.0)?,
        rudder_rad: optional(at, "rudder_deg", &r.rudder_deg, RAD_PER_DEG, 0.0)?,
        flap_rad: optional(at, "flap_deg", &r.flap_deg, RAD_PER_DEG, 0.0)?,
        throttle,
    })
}
