//! Where a model's data stop responding to an input: outside the breakpoints of a table that
//! does not extrapolate there, or beyond an independentVarRef `min`/`max`, a table holds its
//! end value. A trim whose unknown sits there is a property of that hold, not of the data.

use crate::{Model, Workspace};

/// A table input whose value in a workspace lies where the model holds its tables.
#[derive(Debug, Clone, PartialEq)]
pub struct HeldInput {
    /// The input's slot (index in [`Model::variables`]).
    pub slot: usize,
    /// Its value, in the file's units.
    pub value: f64,
    /// The range over which every table it indexes responds to it (file's units).
    pub lo: f64,
    pub hi: f64,
}

impl Model {
    /// The range of `slot` over which every table indexed by it responds: the intersection of
    /// each table's breakpoint range (open on a side it extrapolates) and its `min`/`max`
    /// limits. `(−∞, ∞)` when no table holds it.
    pub fn data_range(&self, slot: usize) -> (f64, f64) {
        let gridded = self.locators.iter().filter(|l| l.slot == slot).map(|l| {
            let first = self.bps[l.bp_start];
            let last = self.bps[l.bp_start + l.bp_len - 1];
            (
                if l.extrap_lo { l.lo } else { l.lo.max(first) },
                if l.extrap_hi { l.hi } else { l.hi.min(last) },
            )
        });
        let scattered = self
            .ungridded
            .iter()
            .flat_map(|f| &f.dims)
            .filter(|d| d.slot == slot)
            .map(|d| (d.lo, d.hi));
        gridded
            .chain(scattered)
            .fold((f64::NEG_INFINITY, f64::INFINITY), |(lo, hi), (a, b)| {
                (lo.max(a), hi.min(b))
            })
    }

    /// The table inputs whose values in `ws` (after [`Model::evaluate`]) lie outside their
    /// [`Model::data_range`], each once, in slot order.
    pub fn held_inputs(&self, ws: &Workspace) -> Vec<HeldInput> {
        let mut slots: Vec<usize> = self
            .locators
            .iter()
            .map(|l| l.slot)
            .chain(
                self.ungridded
                    .iter()
                    .flat_map(|f| f.dims.iter().map(|d| d.slot)),
            )
            .collect();
        slots.sort_unstable();
        slots.dedup();
        slots
            .into_iter()
            .filter_map(|slot| {
                let (lo, hi) = self.data_range(slot);
                let value = ws.get(slot);
                (value < lo || value > hi).then_some(HeldInput {
                    slot,
                    value,
                    lo,
                    hi,
                })
            })
            .collect()
    }
}
