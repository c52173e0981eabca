//! The compiled program: one flat list of three-address instructions over a register file
//! `[variables | constants | temporaries]`, the variables in dependency order. Each variable's
//! last instruction writes its slot directly, so a whole file runs in one dispatch loop with
//! no operand stack and no per-variable step.

use crate::expr::{BinOp, UnOp, apply_bin, apply_un};
use crate::interp::{GriddedFn, Located, Locator, UngriddedFn, lerp1, lerp2};

/// Index into the register file.
pub(crate) type Reg = u32;

#[derive(Debug, Clone, Copy)]
pub(crate) enum Ins {
    Move {
        d: Reg,
        a: Reg,
    },
    Add {
        d: Reg,
        a: Reg,
        b: Reg,
    },
    Sub {
        d: Reg,
        a: Reg,
        b: Reg,
    },
    Mul {
        d: Reg,
        a: Reg,
        b: Reg,
    },
    Div {
        d: Reg,
        a: Reg,
        b: Reg,
    },
    /// `d = c + a·b` (an addition one of whose operands is a product: the bulk of build-up
    /// equations and gain sums). Two roundings, as the expression tree has.
    MulAdd {
        d: Reg,
        c: Reg,
        a: Reg,
        b: Reg,
    },
    Neg {
        d: Reg,
        a: Reg,
    },
    Un {
        op: UnOp,
        d: Reg,
        a: Reg,
    },
    Bin {
        op: BinOp,
        d: Reg,
        a: Reg,
        b: Reg,
    },
    /// `d = if cmp(x, y) { a } else { b }`: a one-piece piecewise whose values are plain
    /// operands, so evaluating both eagerly changes nothing.
    Select {
        cmp: BinOp,
        d: Reg,
        x: Reg,
        y: Reg,
        a: Reg,
        b: Reg,
    },
    /// Jump to `t` unless `cmp(x, y)` holds.
    JumpUnless {
        cmp: BinOp,
        x: Reg,
        y: Reg,
        t: u32,
    },
    /// Jump to `t` if the register is zero (false).
    JumpIfZero {
        c: Reg,
        t: u32,
    },
    Jump {
        t: u32,
    },
    /// A piecewise without otherwise where no condition held, computing variable `var`.
    NoBranch {
        var: Reg,
    },
    /// Index and fraction of one (breakpoint set, input) pair, shared by every table using it.
    Locate {
        l: u32,
    },
    Gridded {
        d: Reg,
        f: u32,
    },
    /// A 1-D table at `at` in the table pool, its input located by `l`.
    Grid1 {
        d: Reg,
        l: u32,
        at: u32,
    },
    /// A 2-D table (both dimensions with two or more breakpoints) at `at`, first dimension's
    /// stride `stride`.
    Grid2 {
        d: Reg,
        l0: u32,
        l1: u32,
        at: u32,
        stride: u32,
    },
    Ungridded {
        d: Reg,
        f: u32,
    },
    /// `d = clamp(src, lo, hi)` (minValue/maxValue); `lo`, `hi` are registers.
    Clamp {
        d: Reg,
        src: Reg,
        lo: Reg,
        hi: Reg,
    },
}

/// Everything an evaluation reads besides the workspace.
pub(crate) struct Program<'a> {
    pub ins: &'a [Ins],
    /// Registers below this are variables: their values are checked for being finite.
    pub vars: usize,
    pub locators: &'a [Locator],
    pub bps: &'a [f64],
    pub gridded: &'a [GriddedFn],
    /// The data of every gridded table.
    pub tables: &'a [f64],
    pub ungridded: &'a [UngriddedFn],
}

/// Why an evaluation stopped (mapped to `EvalError` with names by the caller).
pub(crate) enum Fault {
    NonFinite { var: usize, value: f64 },
    NoBranch { var: usize },
}

/// A comparison operator as a predicate (same results as `apply_bin(..) != 0.0`).
#[inline]
pub(crate) fn compare(op: BinOp, a: f64, b: f64) -> bool {
    match op {
        BinOp::Eq => a == b,
        BinOp::Neq => a != b,
        BinOp::Gt => a > b,
        BinOp::Geq => a >= b,
        BinOp::Lt => a < b,
        BinOp::Leq => a <= b,
        op => apply_bin(op, a, b) != 0.0,
    }
}

/// Run the program over `regs` (variables already holding the inputs, constants loaded).
/// A variable that comes out non-finite stops the run before its slot is written.
#[inline]
pub(crate) fn run(p: &Program, regs: &mut [f64], locs: &mut [Located]) -> Result<(), Fault> {
    let mut pc = 0usize;
    while let Some(&ins) = p.ins.get(pc) {
        pc += 1;
        let r = &*regs;
        let (d, v) = match ins {
            Ins::Move { d, a } => (d, r[a as usize]),
            Ins::Add { d, a, b } => (d, r[a as usize] + r[b as usize]),
            Ins::Sub { d, a, b } => (d, r[a as usize] - r[b as usize]),
            Ins::Mul { d, a, b } => (d, r[a as usize] * r[b as usize]),
            Ins::Div { d, a, b } => (d, r[a as usize] / r[b as usize]),
            Ins::MulAdd { d, c, a, b } => (d, r[c as usize] + r[a as usize] * r[b as usize]),
            Ins::Neg { d, a } => (d, -r[a as usize]),
            Ins::Un { op, d, a } => (d, apply_un(op, r[a as usize])),
            Ins::Bin { op, d, a, b } => (d, apply_bin(op, r[a as usize], r[b as usize])),
            Ins::Select { cmp, d, x, y, a, b } => {
                let s = if compare(cmp, r[x as usize], r[y as usize]) {
                    a
                } else {
                    b
                };
                (d, r[s as usize])
            }
            Ins::JumpUnless { cmp, x, y, t } => {
                if !compare(cmp, r[x as usize], r[y as usize]) {
                    pc = t as usize;
                }
                continue;
            }
            Ins::JumpIfZero { c, t } => {
                if r[c as usize] == 0.0 {
                    pc = t as usize;
                }
                continue;
            }
            Ins::Jump { t } => {
                pc = t as usize;
                continue;
            }
            Ins::NoBranch { var } => return Err(Fault::NoBranch { var: var as usize }),
            Ins::Locate { l } => {
                let l = l as usize;
                locs[l] = p.locators[l].locate(p.bps, r, locs[l].i);
                continue;
            }
            Ins::Gridded { d, f } => (d, p.gridded[f as usize].eval(p.tables, locs)),
            Ins::Grid1 { d, l, at } => (d, lerp1(&p.tables[at as usize..], locs[l as usize])),
            Ins::Grid2 {
                d,
                l0,
                l1,
                at,
                stride,
            } => {
                let (a, b) = (locs[l0 as usize], locs[l1 as usize]);
                let stride = stride as usize;
                let base = at as usize + a.i * stride + b.i;
                (d, lerp2(p.tables, base, stride, a.t, b.t))
            }
            Ins::Ungridded { d, f } => (d, p.ungridded[f as usize].eval(r)),
            Ins::Clamp { d, src, lo, hi } => {
                let v = r[src as usize];
                // Explicit comparisons so that NaN is not limited away.
                let v = if v < r[lo as usize] {
                    r[lo as usize]
                } else if v > r[hi as usize] {
                    r[hi as usize]
                } else {
                    v
                };
                (d, v)
            }
        };
        let d = d as usize;
        if d < p.vars && !v.is_finite() {
            return Err(Fault::NonFinite { var: d, value: v });
        }
        regs[d] = v;
    }
    Ok(())
}
