//! A DAVE-ML control law (F16_control.dml, F16_gnc.dml: files that compute what later files
//! read and no loads themselves) on the core controller seam, [`Controller`]: it reads
//! simulator signals and the scenario's time signals and commands the vehicle's inputs it
//! feeds, like a scenario's block diagram commands an aircraft's channels.

use windaxis_core::error::ModelError;
use windaxis_core::feedback::{Controller, ControllerOutput, SignalSource};

use super::DrivenInputs;
use super::chain::{Chain, Tap};
use crate::Workspace;

/// The law's files and, per command channel, the output that drives it.
#[derive(Debug, Clone, Default)]
pub struct DavemlLaw {
    pub(crate) chain: Chain,
    /// `commands[c]` feeds channel c (SI).
    pub(crate) commands: Vec<Tap>,
    channels: Vec<usize>,
}

/// The law's workspaces, kept in the record.
#[derive(Debug, Clone, Default)]
pub struct LawWorkspaces(Vec<Workspace>);

impl LawWorkspaces {
    /// One per law file, in order, as of the last evaluation.
    pub fn workspaces(&self) -> &[Workspace] {
        &self.0
    }
}

impl DavemlLaw {
    pub(crate) fn new(chain: Chain, commands: Vec<Tap>) -> DavemlLaw {
        DavemlLaw {
            channels: (0..commands.len()).collect(),
            chain,
            commands,
        }
    }
}

impl Controller<DrivenInputs> for DavemlLaw {
    type Scratch = LawWorkspaces;

    fn state_count(&self) -> usize {
        0
    }

    fn channels(&self) -> &[usize] {
        &self.channels
    }

    /// No simulator signal of a DAVE-ML file depends on the derivatives (none offers α̇ or β̇).
    fn direct_derivative_dependence(&self, _channel: usize) -> bool {
        false
    }

    fn reads_air_angles(&self) -> bool {
        self.chain.reads_air_angles
    }

    fn reads_derivative_signals(&self) -> bool {
        false
    }

    #[inline]
    fn evaluate(
        &self,
        source: &SignalSource<'_>,
        pilot: &DrivenInputs,
        _states: &[f64],
        scratch: &mut LawWorkspaces,
        out: &mut ControllerOutput,
    ) -> Result<(), ModelError> {
        if self.chain.models.is_empty() {
            return Ok(());
        }
        if scratch.0.len() != self.chain.models.len() {
            scratch.0 = self.chain.workspaces();
        }
        self.chain.evaluate(source.flight, pilot, &mut scratch.0)?;
        for (c, tap) in self.commands.iter().enumerate() {
            out.channels[c] = tap.read(&scratch.0);
        }
        Ok(())
    }
}
