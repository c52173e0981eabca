//! Named output signals read from a run's record: used by stop limits, `compare`'s analysis and
//! the CSV columns. Names carry their units (docs/scenario-format.md, "Signal names").

use windaxis_aero::aircraft::AircraftDetail;
use windaxis_aero::data::{ForceAxes, coefficient_name};
use windaxis_core::feedback::ControlledDetail;
use windaxis_core::record::Record;
use windaxis_daveml::vehicle::DavemlDetail;

/// The record a vehicle run produces (the aircraft's detail and the feedback law's output).
pub type VehicleRecord = Record<ControlledDetail<AircraftDetail>>;

/// Which part of a coefficient.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CoefficientPart {
    Total,
    Static,
    /// "1" terms (corrected) or body-rate terms (legacy).
    One,
    /// "2" terms (corrected) or α̇/β̇ terms (legacy).
    Two,
}

/// A named output signal.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Output {
    Time,
    Airspeed,
    Alpha,
    Beta,
    AlphaDot,
    BetaDot,
    Mach,
    DynamicPressure,
    P,
    Q,
    R,
    PW,
    QW,
    RW,
    /// ω_w in body axes (p, q, r components), so that `r_body_dps − r_w_body_dps` is
    /// `r_minus_r_w_body_dps`.
    WindRateBody(usize),
    RMinusRW,
    /// Wind-axis Euler angles (3-2-1, wind axes relative to NED): heading χ, flight-path
    /// angle γ and bank μ of the air-relative velocity (paper Eq. 19).
    Chi,
    Gamma,
    Mu,
    Roll,
    Pitch,
    Yaw,
    North,
    East,
    Altitude,
    LoadFactor,
    Elevator,
    Aileron,
    Rudder,
    Flap,
    Throttle,
    Thrust,
    /// Wind at the vehicle (mean + gusts + turbulence), NED, m/s.
    Wind(usize),
    /// The gust and turbulence part of the wind, NED, m/s.
    Gust(usize),
    /// The sensed air-mass rotation ω_g = ω_b − ω_air, body axes.
    GustRate(usize),
    Coefficient(usize, CoefficientPart),
    /// The output of `[[feedback]]` block i, in its own units (named `feedback.<block name>`
    /// by the scenario: see [`crate::scenario::Feedback`]).
    Feedback(usize),
}

const PLAIN: [(Output, &str); 43] = [
    (Output::Time, "time_s"),
    (Output::Airspeed, "airspeed_mps"),
    (Output::Alpha, "alpha_deg"),
    (Output::Beta, "beta_deg"),
    (Output::AlphaDot, "alpha_dot_dps"),
    (Output::BetaDot, "beta_dot_dps"),
    (Output::Mach, "mach"),
    (Output::DynamicPressure, "dynamic_pressure_pa"),
    (Output::P, "p_body_dps"),
    (Output::Q, "q_body_dps"),
    (Output::R, "r_body_dps"),
    (Output::PW, "p_w_wind_dps"),
    (Output::QW, "q_w_wind_dps"),
    (Output::RW, "r_w_wind_dps"),
    (Output::WindRateBody(0), "p_w_body_dps"),
    (Output::WindRateBody(1), "q_w_body_dps"),
    (Output::WindRateBody(2), "r_w_body_dps"),
    (Output::RMinusRW, "r_minus_r_w_body_dps"),
    (Output::Chi, "chi_deg"),
    (Output::Gamma, "gamma_deg"),
    (Output::Mu, "mu_deg"),
    (Output::Roll, "roll_deg"),
    (Output::Pitch, "pitch_deg"),
    (Output::Yaw, "yaw_deg"),
    (Output::North, "north_m"),
    (Output::East, "east_m"),
    (Output::Altitude, "altitude_m"),
    (Output::LoadFactor, "load_factor"),
    (Output::Elevator, "elevator_deg"),
    (Output::Aileron, "aileron_deg"),
    (Output::Rudder, "rudder_deg"),
    (Output::Flap, "flap_deg"),
    (Output::Throttle, "throttle"),
    (Output::Thrust, "thrust_n"),
    (Output::Wind(0), "wind_north_mps"),
    (Output::Wind(1), "wind_east_mps"),
    (Output::Wind(2), "wind_down_mps"),
    (Output::Gust(0), "gust_north_mps"),
    (Output::Gust(1), "gust_east_mps"),
    (Output::Gust(2), "gust_down_mps"),
    (Output::GustRate(0), "gust_p_body_dps"),
    (Output::GustRate(1), "gust_q_body_dps"),
    (Output::GustRate(2), "gust_r_body_dps"),
];

/// Older names of rate signals (before every rate signal named its axes), still accepted
/// wherever a signal is named (stop limits, `[analysis]`, metrics); the CSV uses [`PLAIN`]'s.
pub const ALIASES: [(&str, &str); 10] = [
    ("p_dps", "p_body_dps"),
    ("q_dps", "q_body_dps"),
    ("r_dps", "r_body_dps"),
    ("p_w_dps", "p_w_wind_dps"),
    ("q_w_dps", "q_w_wind_dps"),
    ("r_w_dps", "r_w_wind_dps"),
    ("r_minus_r_w_dps", "r_minus_r_w_body_dps"),
    ("gust_p_dps", "gust_p_body_dps"),
    ("gust_q_dps", "gust_q_body_dps"),
    ("gust_r_dps", "gust_r_body_dps"),
];

/// The current name of `name` (itself unless it is one of the [`ALIASES`]).
pub fn canonical_name(name: &str) -> &str {
    ALIASES
        .iter()
        .find(|(old, _)| *old == name)
        .map_or(name, |(_, new)| new)
}

/// The wind-axis Euler angles (χ, γ, μ), rad, of the air-relative velocity at (α, β) for a body
/// whose attitude is `body_from_ned` (C_bn): the 3-2-1 angles of C_nw = C_nb C_bw, where the
/// columns of C_bw are x_w = (cos α cos β, sin β, sin α cos β), y_w = z_w × x_w and
/// z_w = (−sin α, 0, cos α) (physics.md §1).
pub fn wind_axis_euler(
    body_from_ned: &nalgebra::Matrix3<f64>,
    alpha_rad: f64,
    beta_rad: f64,
) -> (f64, f64, f64) {
    let (sa, ca) = alpha_rad.sin_cos();
    let (sb, cb) = beta_rad.sin_cos();
    let c_bw = nalgebra::Matrix3::new(ca * cb, -ca * sb, -sa, sb, cb, 0.0, sa * cb, -sa * sb, ca);
    let e = windaxis_core::attitude::euler_from_matrix(&(body_from_ned.transpose() * c_bw));
    (e.yaw_rad, e.pitch_rad, e.roll_rad)
}

const PARTS: [(CoefficientPart, &str); 4] = [
    (CoefficientPart::Total, ""),
    (CoefficientPart::Static, "_static"),
    (CoefficientPart::One, "_1"),
    (CoefficientPart::Two, "_2"),
];

impl Output {
    /// The signal of `name` for an aircraft whose force coefficients are in `force_axes`.
    pub fn from_name(name: &str, force_axes: ForceAxes) -> Option<Output> {
        let name = canonical_name(name);
        if let Some((o, _)) = PLAIN.iter().find(|(_, n)| *n == name) {
            return Some(*o);
        }
        for i in 0..6 {
            let base = coefficient_name(i, force_axes);
            for (part, suffix) in PARTS {
                if name.strip_prefix(base) == Some(suffix) {
                    return Some(Output::Coefficient(i, part));
                }
            }
        }
        None
    }

    /// Every signal, in CSV column order.
    pub fn all() -> Vec<Output> {
        let mut v: Vec<Output> = PLAIN.iter().map(|(o, _)| *o).collect();
        for i in 0..6 {
            for (part, _) in PARTS {
                v.push(Output::Coefficient(i, part));
            }
        }
        v
    }

    pub fn name(self, force_axes: ForceAxes) -> String {
        match self {
            Output::Feedback(i) => format!("feedback[{i}]"),
            Output::Coefficient(i, part) => {
                let suffix = PARTS
                    .iter()
                    .find(|(p, _)| *p == part)
                    .map_or("", |(_, s)| s);
                format!("{}{suffix}", coefficient_name(i, force_axes))
            }
            plain => PLAIN
                .iter()
                .find(|(o, _)| *o == plain)
                .map_or("?", |(_, n)| n)
                .to_string(),
        }
    }

    /// A list of the accepted names, for error messages.
    pub fn names(force_axes: ForceAxes) -> String {
        Output::all()
            .into_iter()
            .map(|o| o.name(force_axes))
            .collect::<Vec<_>>()
            .join(", ")
    }

    /// The names of the signals every vehicle's record has, for error messages.
    pub fn flight_names() -> String {
        Output::all()
            .into_iter()
            .filter(|o| !o.needs_aircraft())
            .map(|o| o.name(ForceAxes::Body))
            .collect::<Vec<_>>()
            .join(", ")
    }

    /// Whether the signal is a property of an aircraft file's vehicle (its controls, thrust,
    /// coefficient build-up and feedback blocks) rather than of the rigid body, the air and the
    /// wind, which every vehicle's record has ([`Output::flight_value`]).
    pub fn needs_aircraft(self) -> bool {
        matches!(
            self,
            Output::Elevator
                | Output::Aileron
                | Output::Rudder
                | Output::Flap
                | Output::Throttle
                | Output::Thrust
                | Output::Feedback(_)
                | Output::Coefficient(..)
        )
    }

    /// The signal's value in the record of any vehicle; `None` for the signals only an
    /// aircraft file's vehicle has ([`Output::needs_aircraft`]).
    #[inline]
    pub fn flight_value<D>(self, r: &Record<D>) -> Option<f64> {
        let deg = f64::to_degrees;
        Some(match self {
            Output::Time => r.time_s,
            Output::Airspeed => r.air.airspeed_mps,
            Output::Alpha => deg(r.air.alpha_rad),
            Output::Beta => deg(r.air.beta_rad),
            Output::AlphaDot => deg(r.alpha_dot_rps),
            Output::BetaDot => deg(r.beta_dot_rps),
            Output::Mach => r.air.mach,
            Output::DynamicPressure => r.air.dynamic_pressure_pa,
            Output::P => deg(r.omega_air_body_rps.x),
            Output::Q => deg(r.omega_air_body_rps.y),
            Output::R => deg(r.omega_air_body_rps.z),
            Output::PW => deg(r.omega_wind_wind_rps.x),
            Output::QW => deg(r.omega_wind_wind_rps.y),
            Output::RW => deg(r.omega_wind_wind_rps.z),
            Output::WindRateBody(i) => deg(r.omega_wind_body_rps[i]),
            Output::RMinusRW => deg(r.omega_air_body_rps.z - r.omega_wind_body_rps.z),
            Output::Chi | Output::Gamma | Output::Mu => {
                let (chi, gamma, mu) =
                    wind_axis_euler(&r.navigation.body_from_ned, r.air.alpha_rad, r.air.beta_rad);
                deg(match self {
                    Output::Chi => chi,
                    Output::Gamma => gamma,
                    _ => mu,
                })
            }
            Output::Roll => deg(r.euler.roll_rad),
            Output::Pitch => deg(r.euler.pitch_rad),
            Output::Yaw => deg(r.euler.yaw_rad),
            Output::North => r.navigation.position_ned_m.x,
            Output::East => r.navigation.position_ned_m.y,
            Output::Altitude => r.navigation.altitude_m,
            Output::LoadFactor => -r.load_factor_body.z,
            Output::Wind(i) => r.wind.velocity_ned_mps[i],
            Output::Gust(i) => r.wind.gust_velocity_ned_mps[i],
            Output::GustRate(i) => {
                deg(r.navigation.omega_body_wrt_earth_rps[i] - r.omega_air_body_rps[i])
            }
            Output::Elevator
            | Output::Aileron
            | Output::Rudder
            | Output::Flap
            | Output::Throttle
            | Output::Thrust
            | Output::Feedback(_)
            | Output::Coefficient(..) => return None,
        })
    }

    /// The signal's value in the record of an aircraft file's vehicle.
    #[inline]
    pub fn value(self, r: &VehicleRecord) -> f64 {
        let deg = f64::to_degrees;
        let c = &r.detail.controls;
        match self {
            Output::Elevator => deg(c.elevator_rad),
            Output::Aileron => deg(c.aileron_rad),
            Output::Rudder => deg(c.rudder_rad),
            Output::Flap => deg(c.flap_rad),
            Output::Throttle => c.throttle,
            Output::Thrust => r.detail.thrust_n,
            Output::Feedback(i) => r.detail.controller.values[i],
            Output::Coefficient(i, part) => {
                let b = &r.detail.coefficients;
                match part {
                    CoefficientPart::Total => b.total[i],
                    CoefficientPart::Static => b.static_part[i],
                    CoefficientPart::One => b.rate_1[i],
                    CoefficientPart::Two => b.rate_2[i],
                }
            }
            // Every other signal is every vehicle's (the test below keeps the two lists one).
            flight => flight.flight_value(r).unwrap_or(f64::NAN),
        }
    }
}

/// A record that gives the values of the signal catalogue ([`Output`]): what stop rules read.
pub trait Signals {
    /// The value of `o` in the catalogue's units; `None` where the vehicle has no such signal.
    fn signal(&self, o: Output) -> Option<f64>;
}

impl Signals for VehicleRecord {
    fn signal(&self, o: Output) -> Option<f64> {
        Some(o.value(self))
    }
}

impl Signals for Record<ControlledDetail<DavemlDetail>> {
    fn signal(&self, o: Output) -> Option<f64> {
        o.flight_value(self)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The aircraft-only signals are exactly those `flight_value` does not give.
    #[test]
    fn every_signal_is_an_aircraft_signal_or_a_flight_signal() {
        let any_vehicle: Record<()> = Record::default();
        for o in Output::all().into_iter().chain([Output::Feedback(0)]) {
            assert_eq!(
                o.needs_aircraft(),
                o.flight_value(&any_vehicle).is_none(),
                "{o:?}"
            );
        }
    }

    #[test]
    fn names_round_trip() {
        for axes in [ForceAxes::LiftDrag, ForceAxes::Body] {
            for o in Output::all() {
                assert_eq!(Output::from_name(&o.name(axes), axes), Some(o));
            }
        }
        assert_eq!(
            Output::from_name("Cn_1", ForceAxes::Body),
            Some(Output::Coefficient(5, CoefficientPart::One))
        );
        assert_eq!(Output::from_name("CL", ForceAxes::Body), None);
        assert_eq!(Output::from_name("beta", ForceAxes::Body), None);
        for (old, new) in ALIASES {
            let o = Output::from_name(old, ForceAxes::Body).unwrap();
            assert_eq!(o.name(ForceAxes::Body), new);
        }
    }
}
