//! What a DAVE-ML vehicle scenario flies: the vehicle with its feedback blocks, the dynamics
//! on the scenario's Earth model and the schedule of its driven variables. Shared by the trim
//! and the run driver.

use windaxis_core::atmosphere::UsStandard1976;
use windaxis_core::earth::Earth;
use windaxis_core::feedback::{BlockDiagram, Controlled, ControlledDetail, MAX_STATES};
use windaxis_core::record::Record;
use windaxis_core::vehicle::{AircraftDynamics, ControlSchedule};
use windaxis_daveml::vehicle::{DavemlDetail, DavemlVehicle, DrivenInputs, EXTRA_STATES};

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
