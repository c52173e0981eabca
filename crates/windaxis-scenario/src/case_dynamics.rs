//! What a DAVE-ML vehicle scenario flies: the vehicle with its feedback blocks, the dynamics
//! on the scenario's Earth model, the schedule of its driven variables, and the rigid-body
//! state of a geodetic initial condition. Shared by the trim and the run driver.

use nalgebra::{Matrix3, Vector3};
use windaxis_core::atmosphere::UsStandard1976;
use windaxis_core::attitude::quaternion_from_euler;
use windaxis_core::earth::Earth;
use windaxis_core::earth::geodetic::ned_from_ecef;
use windaxis_core::feedback::{BlockDiagram, Controlled, ControlledDetail, MAX_STATES};
use windaxis_core::record::Record;
use windaxis_core::state::RigidBodyState;
use windaxis_core::vehicle::{AircraftDynamics, ControlSchedule};
use windaxis_daveml::vehicle::{DavemlDetail, DavemlVehicle, DrivenInputs, EXTRA_STATES};

use crate::daveml_scenario::{GeodeticInitial, InitialVelocity};
use crate::signals::Signal;

/// A DAVE-ML vehicle (its control law on the controller seam) with the scenario's
/// `[[feedback]]` blocks on the same seam around it.
pub type CaseVehicle = Controlled<DavemlVehicle, BlockDiagram>;

/// The dynamics a DAVE-ML scenario flies.
pub type CaseDynamics = AircraftDynamics<Earth, UsStandard1976, CaseVehicle, DrivenSchedule>;

/// States of a DAVE-ML vehicle run: the rigid body, the vehicle's extra states and room for
/// the feedback blocks' states.
pub const CASE_STATES: usize = 13 + EXTRA_STATES + MAX_STATES;

/// A record of a DAVE-ML vehicle run.
pub type CaseRecord = Record<ControlledDetail<DavemlDetail>>;

/// The scenario's time signals on DAVE-ML variables, in the order the vehicle was told.
#[derive(Debug, Clone, Default)]
pub struct DrivenSchedule {
    signals: Vec<Signal>,
    breakpoints_s: Vec<f64>,
}

impl DrivenSchedule {
    pub fn new(signals: Vec<Signal>) -> Self {
        Self::with_breakpoints(signals, &[])
    }

    /// The signals, with more times at which the vehicle's inputs switch (feed starts).
    pub fn with_breakpoints(signals: Vec<Signal>, more_s: &[f64]) -> Self {
        let mut breakpoints_s: Vec<f64> = signals.iter().flat_map(Signal::breakpoints_s).collect();
        breakpoints_s.extend_from_slice(more_s);
        breakpoints_s.sort_by(f64::total_cmp);
        breakpoints_s.dedup();
        DrivenSchedule {
            signals,
            breakpoints_s,
        }
    }
}

impl ControlSchedule<DrivenInputs> for DrivenSchedule {
    #[inline]
    fn controls(&self, t_s: f64) -> DrivenInputs {
        let mut v = DrivenInputs {
            time_s: t_s,
            ..DrivenInputs::default()
        };
        for (slot, s) in v.signals.iter_mut().zip(&self.signals) {
            *slot = s.value(t_s);
        }
        v
    }
    fn breakpoints_s(&self) -> &[f64] {
        &self.breakpoints_s
    }
}

/// A local NED frame at a point: ECEF → NED there, and the point's ECEF position.
pub type LocalOrigin = (Matrix3<f64>, Vector3<f64>);

/// The rigid-body state of a geodetic initial condition on any of the Earth models, and (round
/// Earth) the initial point's NED axes and ECEF position.
pub fn initial_rigid(
    earth: &Earth,
    init: &GeodeticInitial,
) -> (RigidBodyState, Option<LocalOrigin>) {
    match earth {
        Earth::Round(round) => {
            let velocity_ned = match init.velocity {
                InitialVelocity::Ned(v) => v,
                InitialVelocity::Body(v) => quaternion_from_euler(&init.euler) * v,
            };
            let rigid = round.initial_state(
                0.0,
                &init.position,
                &velocity_ned,
                &init.euler,
                &init.body_rates_rps,
                init.rates_relative_to,
            );
            let ecef = round.ellipsoid.ecef_from_geodetic(&init.position);
            let ned = ned_from_ecef(init.position.latitude_rad, init.position.longitude_rad);
            (rigid, Some((ned, ecef)))
        }
        Earth::Flat(_) => {
            let attitude = quaternion_from_euler(&init.euler);
            let velocity_body = match init.velocity {
                InitialVelocity::Ned(v) => attitude.inverse() * v,
                InitialVelocity::Body(v) => v,
            };
            let rigid = RigidBodyState {
                position_m: Vector3::new(0.0, 0.0, -init.position.altitude_m),
                velocity_mps: velocity_body,
                attitude: *attitude.quaternion(),
                // On the flat Earth the Earth is the inertial frame (and NED does not turn).
                angular_rate_rps: init.body_rates_rps,
            };
            (rigid, None)
        }
    }
}
