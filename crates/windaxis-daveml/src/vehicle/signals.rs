//! The signals the simulator provides to DAVE-ML inputs, by AIAA S-119 standard name.

use windaxis_core::attitude::EulerAngles;
use windaxis_core::vehicle::FlightCondition;

/// Signals the simulator provides to DAVE-ML inputs, by S-119 standard name.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SimSignal {
    TrueAirspeed,
    AngleOfAttack,
    AngleOfSideslip,
    BodyRateRoll,
    BodyRatePitch,
    BodyRateYaw,
    Mach,
    DynamicPressure,
    AltitudeMsl,
    SpeedOfSound,
    AirDensity,
    AmbientPressure,
    AmbientTemperature,
    EquivalentAirspeed,
    EulerRoll,
    EulerPitch,
    EulerYaw,
    Latitude,
    Longitude,
    LateralDeviation,
}

/// Sea-level density of the equivalent airspeed, kg/m³ (US 1976).
pub const SEA_LEVEL_DENSITY_KG_M3: f64 = 1.225;

/// Extra states of a DAVE-ML vehicle (after the 13 rigid-body states).
pub const EXTRA_STATES: usize = 1;
/// The extra state holding the lateral deviation from the course line, m.
pub const LATERAL_DEVIATION_STATE: usize = 0;

impl SimSignal {
    /// S-119 standard names, with the SI unit the value is produced in.
    pub const ALL: [(SimSignal, &'static str, &'static str); 20] = [
        (SimSignal::TrueAirspeed, "trueAirspeed", "m_s"),
        (SimSignal::AngleOfAttack, "angleOfAttack", "rad"),
        (SimSignal::AngleOfSideslip, "angleOfSideslip", "rad"),
        (SimSignal::BodyRateRoll, "bodyAngularRate_Roll", "rad_s"),
        (SimSignal::BodyRatePitch, "bodyAngularRate_Pitch", "rad_s"),
        (SimSignal::BodyRateYaw, "bodyAngularRate_Yaw", "rad_s"),
        (SimSignal::Mach, "mach", "nd"),
        (SimSignal::DynamicPressure, "dynamicPressure", "Pa"),
        (SimSignal::AltitudeMsl, "altitudeMsl", "m"),
        (SimSignal::SpeedOfSound, "speedOfSound", "m_s"),
        (SimSignal::AirDensity, "airDensity", "kg_m3"),
        (SimSignal::AmbientPressure, "ambientPressure", "Pa"),
        (SimSignal::AmbientTemperature, "ambientTemperature", "K"),
        (SimSignal::EquivalentAirspeed, "equivalentAirspeed", "m_s"),
        (SimSignal::EulerRoll, "eulerAngle_Roll", "rad"),
        (SimSignal::EulerPitch, "eulerAngle_Pitch", "rad"),
        (SimSignal::EulerYaw, "eulerAngle_Yaw", "rad"),
        (SimSignal::Latitude, "geLatitude", "rad"),
        (SimSignal::Longitude, "geLongitude", "rad"),
        (SimSignal::LateralDeviation, "lateralDeviationError", "m"),
    ];

    pub fn by_name(name: &str) -> Option<SimSignal> {
        Self::ALL
            .iter()
            .find(|(_, n, _)| n.eq_ignore_ascii_case(name))
            .map(|(s, _, _)| *s)
    }

    pub fn needs_euler(self) -> bool {
        matches!(
            self,
            SimSignal::EulerRoll | SimSignal::EulerPitch | SimSignal::EulerYaw
        )
    }

    pub fn needs_air_angles(self) -> bool {
        matches!(self, SimSignal::AngleOfAttack | SimSignal::AngleOfSideslip)
    }

    /// The signal's value; `euler` holds this evaluation's Euler angles when a feed reads them.
    #[inline]
    pub fn value(self, f: &FlightCondition<'_>, euler: &EulerAngles) -> f64 {
        let a = f.air;
        match self {
            SimSignal::TrueAirspeed => a.airspeed_mps,
            SimSignal::AngleOfAttack => a.alpha_rad,
            SimSignal::AngleOfSideslip => a.beta_rad,
            SimSignal::BodyRateRoll => f.omega_air_body_rps.x,
            SimSignal::BodyRatePitch => f.omega_air_body_rps.y,
            SimSignal::BodyRateYaw => f.omega_air_body_rps.z,
            SimSignal::Mach => a.mach,
            SimSignal::DynamicPressure => a.dynamic_pressure_pa,
            SimSignal::AltitudeMsl => f.navigation.altitude_m,
            SimSignal::SpeedOfSound => a.speed_of_sound_mps,
            SimSignal::AirDensity => a.density_kg_m3,
            SimSignal::AmbientPressure => a.pressure_pa,
            SimSignal::AmbientTemperature => a.temperature_k,
            SimSignal::EquivalentAirspeed => {
                a.airspeed_mps * (a.density_kg_m3 / SEA_LEVEL_DENSITY_KG_M3).sqrt()
            }
            SimSignal::EulerRoll => euler.roll_rad,
            SimSignal::EulerPitch => euler.pitch_rad,
            SimSignal::EulerYaw => euler.yaw_rad,
            SimSignal::Latitude => f.navigation.latitude_rad,
            SimSignal::Longitude => f.navigation.longitude_rad,
            SimSignal::LateralDeviation => f.extra_states[LATERAL_DEVIATION_STATE],
        }
    }
}
