//! A block diagram as a [`Controller`]: blocks read derived signals or other blocks' outputs;
//! some blocks drive control channels (their outputs are added to the pilot's commands).
//!
//! Blocks (u the input, y the output, x the state):
//! - gain: y = k u; sum: y = Σ wᵢ uᵢ; saturation: y = clamp(u, min, max);
//! - first-order lag k/(τs + 1): ẋ = (k u − x)/τ, y = x;
//! - washout (high-pass) τs/(τs + 1): ẋ = (u − x)/τ, y = u − x;
//! - integrator k/s: ẋ = k u, y = x;
//! - rate limit: y = x, ẋ = clamp((u − x)/τ, −R, R) — a first-order follower whose rate is
//!   limited (continuous, so it integrates with the rigid body; τ small against the signal).
//!
//! Lag, integrator and rate limit are strictly proper (no feedthrough): a loop between blocks
//! must pass through one of them, otherwise it is algebraic and [`BlockDiagram::compile`]
//! rejects it. A washout has feedthrough and does not break a loop.
//!
//! Compilation orders the blocks once (strictly proper outputs are states, known first; the
//! rest in topological order), resolves every input to a slot index and lists the signals read.
//! Evaluation is a pass over that flat program: no strings, no allocation.

use crate::error::ModelError;
use crate::feedback::controlled::{
    Controller, ControllerOutput, MAX_BLOCKS, MAX_CHANNELS, MAX_STATES,
};
use crate::feedback::signal::{Signal, SignalSource};

/// Where a block input comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Input {
    Signal(Signal),
    /// The output of block `i` (index into the diagram's blocks).
    Block(usize),
}

/// What a block computes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum BlockKind {
    Gain {
        gain: f64,
    },
    /// y = u: the weighted sum of its inputs (the only kind with more than one input).
    Sum,
    Saturation {
        min: f64,
        max: f64,
    },
    Lag {
        gain: f64,
        time_constant_s: f64,
    },
    Washout {
        time_constant_s: f64,
    },
    Integrator {
        gain: f64,
    },
    RateLimit {
        rate_max_per_s: f64,
        time_constant_s: f64,
    },
}

impl BlockKind {
    /// Whether the block has a state.
    pub fn has_state(&self) -> bool {
        matches!(
            self,
            BlockKind::Lag { .. }
                | BlockKind::Washout { .. }
                | BlockKind::Integrator { .. }
                | BlockKind::RateLimit { .. }
        )
    }
    /// Whether the output does not depend on the input at the same instant.
    pub fn strictly_proper(&self) -> bool {
        self.has_state() && !matches!(self, BlockKind::Washout { .. })
    }
}

/// One block: its kind, its weighted inputs (the block's input u is Σ wᵢ uᵢ; one input except
/// in sums), and the channel it drives, if any.
#[derive(Debug, Clone, PartialEq)]
pub struct Block {
    pub kind: BlockKind,
    pub inputs: Vec<(Input, f64)>,
    pub channel: Option<usize>,
}

/// Why a diagram does not compile. Blocks are named by index.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum DiagramError {
    #[error("block {block} needs exactly one input, it has {count}")]
    InputCount { block: usize, count: usize },
    #[error("block {block} has no inputs")]
    NoInputs { block: usize },
    #[error("block {block} reads block {input}, which does not exist")]
    UnknownBlock { block: usize, input: usize },
    #[error("block {block}: {reason}")]
    Parameter { block: usize, reason: String },
    #[error(
        "blocks {blocks:?} form an algebraic loop: a loop must pass through a lag, an integrator or a rate limit (a washout has feedthrough)"
    )]
    AlgebraicLoop { blocks: Vec<usize> },
    #[error("{count} {what}: at most {max} are supported")]
    TooMany {
        what: &'static str,
        count: usize,
        max: usize,
    },
}

/// A compiled input: an index into the signals read or into the block values.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Slot {
    Signal(u8),
    Value(u8),
}

/// A compiled block: its input is Σ wᵢ uᵢ over `terms[start..end]`.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Step {
    block: u8,
    terms: (u16, u16),
    op: Op,
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Op {
    Gain(f64),
    Sum,
    Saturation(f64, f64),
    /// state, gain, 1/τ
    Lag(u8, f64, f64),
    /// state, 1/τ
    Washout(u8, f64),
    /// state, gain
    Integrator(u8, f64),
    /// state, 1/τ, R
    RateLimit(u8, f64, f64),
}

/// A compiled block diagram.
#[derive(Debug, Clone, PartialEq)]
pub struct BlockDiagram {
    signals: Vec<Signal>,
    needs_euler: bool,
    reads_air_angles: bool,
    reads_derivative_signals: bool,
    /// (block, state) of the strictly proper blocks: their outputs are their states.
    state_outputs: Vec<(u8, u8)>,
    /// Feedthrough blocks in topological order, then the strictly proper ones (their state
    /// derivatives, once every value is known).
    program: Vec<Step>,
    terms: Vec<(Slot, f64)>,
    /// (channel, block) pairs.
    drives: Vec<(usize, u8)>,
    channels: Vec<usize>,
    /// Per channel: fed a derivative-dependent signal with no state in between.
    direct: [bool; MAX_CHANNELS],
    /// Per block: its output depends on a derivative-dependent signal with no state in between.
    direct_blocks: Vec<bool>,
    state_count: usize,
    block_count: usize,
}

impl BlockDiagram {
    /// Number of states (lags, washouts, integrators, rate limits).
    pub fn state_count(&self) -> usize {
        self.state_count
    }

    /// Whether `channel`'s command depends on a derivative-dependent signal with no state in
    /// between.
    pub fn direct_derivative_dependence(&self, channel: usize) -> bool {
        self.direct.get(channel).copied().unwrap_or(false)
    }

    /// The channels driven, each once, in block order.
    pub fn channels(&self) -> &[usize] {
        &self.channels
    }

    /// Checks and compiles `blocks`. States are numbered in block order.
    pub fn compile(blocks: &[Block]) -> Result<BlockDiagram, DiagramError> {
        let n = blocks.len();
        if n > MAX_BLOCKS {
            return Err(DiagramError::TooMany {
                what: "blocks",
                count: n,
                max: MAX_BLOCKS,
            });
        }
        let mut state_of = vec![None; n];
        let mut state_count = 0usize;
        for (i, b) in blocks.iter().enumerate() {
            check_parameters(i, b)?;
            if b.kind.has_state() {
                state_of[i] = Some(state_count as u8);
                state_count += 1;
            }
        }
        if state_count > MAX_STATES {
            return Err(DiagramError::TooMany {
                what: "states",
                count: state_count,
                max: MAX_STATES,
            });
        }
        let mut signals: Vec<Signal> = Vec::new();
        for b in blocks {
            for (input, _) in &b.inputs {
                if let Input::Signal(s) = input
                    && !signals.contains(s)
                {
                    signals.push(*s);
                }
            }
        }
        let order = topological_order(blocks)?;

        // Which blocks' outputs depend on a derivative-dependent signal through feedthrough.
        let mut direct_block = vec![false; n];
        for &i in &order {
            let b = &blocks[i];
            direct_block[i] = !b.kind.strictly_proper()
                && b.inputs.iter().any(|(input, _)| match input {
                    Input::Signal(s) => s.depends_on_derivatives(),
                    Input::Block(j) => direct_block[*j],
                });
        }

        let slot = |input: &Input| match input {
            Input::Signal(s) => {
                Slot::Signal(signals.iter().position(|x| x == s).unwrap_or(0) as u8)
            }
            Input::Block(j) => Slot::Value(*j as u8),
        };
        let mut terms: Vec<(Slot, f64)> = Vec::new();
        let mut step_of = |i: usize| {
            let b = &blocks[i];
            let start = terms.len() as u16;
            terms.extend(b.inputs.iter().map(|(input, w)| (slot(input), *w)));
            let state = state_of[i].unwrap_or(0);
            let op = match b.kind {
                BlockKind::Gain { gain } => Op::Gain(gain),
                BlockKind::Sum => Op::Sum,
                BlockKind::Saturation { min, max } => Op::Saturation(min, max),
                BlockKind::Lag {
                    gain,
                    time_constant_s,
                } => Op::Lag(state, gain, 1.0 / time_constant_s),
                BlockKind::Washout { time_constant_s } => Op::Washout(state, 1.0 / time_constant_s),
                BlockKind::Integrator { gain } => Op::Integrator(state, gain),
                BlockKind::RateLimit {
                    rate_max_per_s,
                    time_constant_s,
                } => Op::RateLimit(state, 1.0 / time_constant_s, rate_max_per_s),
            };
            Step {
                block: i as u8,
                terms: (start, terms.len() as u16),
                op,
            }
        };
        let mut program = Vec::with_capacity(n);
        for &i in &order {
            if !blocks[i].kind.strictly_proper() {
                program.push(step_of(i));
            }
        }
        let mut state_outputs = Vec::new();
        for (i, b) in blocks.iter().enumerate() {
            if b.kind.strictly_proper() {
                program.push(step_of(i));
                state_outputs.push((i as u8, state_of[i].unwrap_or(0)));
            }
        }
        let mut drives = Vec::new();
        let mut channels = Vec::new();
        let mut direct = [false; MAX_CHANNELS];
        for (i, b) in blocks.iter().enumerate() {
            if let Some(c) = b.channel {
                if c >= MAX_CHANNELS {
                    return Err(DiagramError::Parameter {
                        block: i,
                        reason: format!("channel index {c} ≥ {MAX_CHANNELS}"),
                    });
                }
                drives.push((c, i as u8));
                if !channels.contains(&c) {
                    channels.push(c);
                }
                direct[c] |= direct_block[i];
            }
        }
        Ok(BlockDiagram {
            needs_euler: signals.iter().any(|s| s.needs_euler()),
            reads_air_angles: signals.iter().any(|s| s.needs_air_angles()),
            reads_derivative_signals: signals.iter().any(|s| s.depends_on_derivatives()),
            signals,
            state_outputs,
            program,
            terms,
            drives,
            channels,
            direct,
            direct_blocks: direct_block,
            state_count,
            block_count: n,
        })
    }

    /// Number of blocks (logged values).
    pub fn block_count(&self) -> usize {
        self.block_count
    }

    /// Whether block `i`'s output depends on a derivative-dependent signal with no state in
    /// between.
    pub fn depends_directly_on_derivatives(&self, block: usize) -> bool {
        self.direct_blocks.get(block).copied().unwrap_or(false)
    }

    /// The signals the diagram reads.
    pub fn signals(&self) -> &[Signal] {
        &self.signals
    }
}

fn check_parameters(i: usize, b: &Block) -> Result<(), DiagramError> {
    let bad = |reason: String| Err(DiagramError::Parameter { block: i, reason });
    let finite = |name: &str, v: f64| -> Result<(), DiagramError> {
        if v.is_finite() {
            Ok(())
        } else {
            bad(format!("{name} must be finite, got {v}"))
        }
    };
    let positive = |name: &str, v: f64| -> Result<(), DiagramError> {
        if v.is_finite() && v > 0.0 {
            Ok(())
        } else {
            bad(format!("{name} must be positive, got {v}"))
        }
    };
    match b.kind {
        BlockKind::Sum if b.inputs.is_empty() => {
            return Err(DiagramError::NoInputs { block: i });
        }
        BlockKind::Sum => {}
        _ if b.inputs.len() != 1 => {
            return Err(DiagramError::InputCount {
                block: i,
                count: b.inputs.len(),
            });
        }
        _ => {}
    }
    for (_, w) in &b.inputs {
        finite("an input weight", *w)?;
    }
    match b.kind {
        BlockKind::Gain { gain } | BlockKind::Integrator { gain } => finite("the gain", gain),
        BlockKind::Sum => Ok(()),
        BlockKind::Saturation { min, max } => {
            if min.is_nan() || max.is_nan() || min >= max {
                bad(format!("min ({min}) must be below max ({max})"))
            } else {
                Ok(())
            }
        }
        BlockKind::Lag {
            gain,
            time_constant_s,
        } => {
            finite("the gain", gain)?;
            positive("the time constant", time_constant_s)
        }
        BlockKind::Washout { time_constant_s } => positive("the time constant", time_constant_s),
        BlockKind::RateLimit {
            rate_max_per_s,
            time_constant_s,
        } => {
            positive("the rate limit", rate_max_per_s)?;
            positive("the time constant", time_constant_s)
        }
    }
}

/// The blocks in an order where every feedthrough input comes first (inputs of strictly proper
/// blocks do not count: their outputs are states). Fails on an unknown block or a loop.
fn topological_order(blocks: &[Block]) -> Result<Vec<usize>, DiagramError> {
    let n = blocks.len();
    for (i, b) in blocks.iter().enumerate() {
        for (input, _) in &b.inputs {
            if let Input::Block(j) = input
                && *j >= n
            {
                return Err(DiagramError::UnknownBlock {
                    block: i,
                    input: *j,
                });
            }
        }
    }
    // Depth-first search with colours: 0 new, 1 on the stack, 2 done.
    let mut colour = vec![0u8; n];
    let mut order = Vec::with_capacity(n);
    fn visit(
        i: usize,
        blocks: &[Block],
        colour: &mut [u8],
        stack: &mut Vec<usize>,
        order: &mut Vec<usize>,
    ) -> Result<(), DiagramError> {
        match colour[i] {
            2 => return Ok(()),
            1 => {
                let from = stack.iter().position(|&b| b == i).unwrap_or(0);
                let mut blocks: Vec<usize> = stack[from..].to_vec();
                blocks.sort_unstable();
                return Err(DiagramError::AlgebraicLoop { blocks });
            }
            _ => {}
        }
        colour[i] = 1;
        stack.push(i);
        if !blocks[i].kind.strictly_proper() {
            for (input, _) in &blocks[i].inputs {
                if let Input::Block(j) = input {
                    visit(*j, blocks, colour, stack, order)?;
                }
            }
        }
        stack.pop();
        colour[i] = 2;
        order.push(i);
        Ok(())
    }
    let mut stack = Vec::new();
    for i in 0..n {
        visit(i, blocks, &mut colour, &mut stack, &mut order)?;
    }
    Ok(order)
}

/// Most distinct signals one diagram reads.
const MAX_SIGNALS: usize = 24;

/// A diagram reads no pilot input (what it drives is added to them).
impl<C> Controller<C> for BlockDiagram {
    type Scratch = ();

    fn state_count(&self) -> usize {
        BlockDiagram::state_count(self)
    }

    fn channels(&self) -> &[usize] {
        BlockDiagram::channels(self)
    }

    fn direct_derivative_dependence(&self, channel: usize) -> bool {
        BlockDiagram::direct_derivative_dependence(self, channel)
    }

    fn reads_air_angles(&self) -> bool {
        self.reads_air_angles
    }

    fn reads_derivative_signals(&self) -> bool {
        self.reads_derivative_signals
    }

    #[inline]
    fn evaluate(
        &self,
        source: &SignalSource<'_>,
        _pilot: &C,
        states: &[f64],
        _scratch: &mut (),
        out: &mut ControllerOutput,
    ) -> Result<(), ModelError> {
        // A scenario without feedback flies an empty diagram: nothing to do.
        if self.block_count == 0 {
            return Ok(());
        }
        let euler = if self.needs_euler {
            source.flight.navigation.euler()
        } else {
            Default::default()
        };
        let mut read = [0.0; MAX_SIGNALS];
        for (r, s) in read.iter_mut().zip(&self.signals) {
            *r = s.value(source, &euler);
        }
        let values = &mut out.values;
        for &(block, state) in &self.state_outputs {
            values[block as usize] = states[state as usize];
        }
        let d = &mut out.state_derivatives;
        for step in &self.program {
            let u: f64 = self.terms[step.terms.0 as usize..step.terms.1 as usize]
                .iter()
                .map(|&(slot, w)| {
                    w * match slot {
                        Slot::Signal(k) => read[k as usize],
                        Slot::Value(k) => values[k as usize],
                    }
                })
                .sum();
            let y = match step.op {
                Op::Gain(k) => k * u,
                Op::Sum => u,
                Op::Saturation(lo, hi) => u.clamp(lo, hi),
                Op::Washout(s, inv_tau) => {
                    let x = states[s as usize];
                    d[s as usize] = (u - x) * inv_tau;
                    u - x
                }
                Op::Lag(s, k, inv_tau) => {
                    let x = states[s as usize];
                    d[s as usize] = (k * u - x) * inv_tau;
                    x
                }
                Op::Integrator(s, k) => {
                    d[s as usize] = k * u;
                    states[s as usize]
                }
                Op::RateLimit(s, inv_tau, rate) => {
                    let x = states[s as usize];
                    d[s as usize] = ((u - x) * inv_tau).clamp(-rate, rate);
                    x
                }
            };
            values[step.block as usize] = y;
        }
        out.channels = [0.0; MAX_CHANNELS];
        for &(channel, block) in &self.drives {
            out.channels[channel] += values[block as usize];
        }
        Ok(())
    }
}
