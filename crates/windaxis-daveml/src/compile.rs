//! Resolution (every reference to an index), topological ordering, and code generation.

use std::collections::HashMap;

use crate::error::{DavemlError, IdKind, Location};
use crate::eval::{Ins, Reg};
use crate::expr::{BinOp, Expr, UnOp, fold, for_each_var};
use crate::interp::{
    GridDim, GriddedFn, Locator, MAX_GRID_DIMS, MAX_UNGRIDDED_DIMS, ScatterDim, UngriddedFn,
};
use crate::parse::{
    BpSource, Extrapolate, Interpolate, RawFile, RawFunction, RawIndep, RawSignal, TableSource,
};
use crate::{CheckCase, CheckSignal, Model, VariableInfo};

enum FnKind {
    Gridded(usize),
    Ungridded(usize),
}

enum Definer {
    Free,
    Calc(Expr),
    Func(usize),
}

pub(crate) fn compile(file: &str, raw: RawFile) -> Result<Model, DavemlError> {
    let RawFile {
        header_name,
        vars,
        bps,
        gridded,
        ungridded,
        functions,
        checks,
        mut warnings,
    } = raw;

    // ---- identifiers --------------------------------------------------------------------
    let mut by_id: HashMap<String, usize> = HashMap::with_capacity(vars.len());
    for (i, v) in vars.iter().enumerate() {
        if let Some(&first) = by_id.get(&v.var_id) {
            return Err(DavemlError::Duplicate {
                at: v.at.clone(),
                element: "variableDef".into(),
                kind: IdKind::Variable,
                id: v.var_id.clone(),
                first_line: vars[first].at.line,
            });
        }
        by_id.insert(v.var_id.clone(), i);
    }
    let mut by_name: HashMap<String, usize> = HashMap::with_capacity(vars.len());
    for (i, v) in vars.iter().enumerate() {
        if let Some(&first) = by_name.get(&v.name) {
            warnings.push(format!(
                "{}: variableDef {:?}: name {:?} is also the name of {:?}; slot_by_name returns \
                 the first",
                v.at, v.var_id, v.name, vars[first].var_id
            ));
        } else {
            by_name.insert(v.name.clone(), i);
        }
    }
    let mut bp_by_id: HashMap<&str, usize> = HashMap::new();
    for (i, b) in bps.iter().enumerate() {
        if let Some(&first) = bp_by_id.get(b.bp_id.as_str()) {
            return Err(DavemlError::Duplicate {
                at: b.at.clone(),
                element: "breakpointDef".into(),
                kind: IdKind::Breakpoint,
                id: b.bp_id.clone(),
                first_line: bps[first].at.line,
            });
        }
        check_breakpoints(&b.values, &b.at, "breakpointDef", &b.bp_id)?;
        bp_by_id.insert(&b.bp_id, i);
    }
    let mut gt_by_id: HashMap<&str, usize> = HashMap::new();
    for (i, g) in gridded.iter().enumerate() {
        if let Some(id) = &g.gt_id {
            if let Some(&first) = gt_by_id.get(id.as_str()) {
                return Err(DavemlError::Duplicate {
                    at: g.at.clone(),
                    element: "griddedTableDef".into(),
                    kind: IdKind::GriddedTable,
                    id: id.clone(),
                    first_line: gridded[first].at.line,
                });
            }
            gt_by_id.insert(id, i);
        }
    }
    let mut ut_by_id: HashMap<&str, usize> = HashMap::new();
    for (i, u) in ungridded.iter().enumerate() {
        if let Some(id) = &u.ut_id {
            if let Some(&first) = ut_by_id.get(id.as_str()) {
                return Err(DavemlError::Duplicate {
                    at: u.at.clone(),
                    element: "ungriddedTableDef".into(),
                    kind: IdKind::UngriddedTable,
                    id: id.clone(),
                    first_line: ungridded[first].at.line,
                });
            }
            ut_by_id.insert(id, i);
        }
    }

    // ---- who defines each variable, and what it depends on ----------------------------------
    let n = vars.len();
    let mut definers: Vec<Definer> = (0..n).map(|_| Definer::Free).collect();
    let mut deps: Vec<Vec<usize>> = vec![Vec::new(); n];
    let mut info: Vec<VariableInfo> = Vec::with_capacity(n);
    let mut initial = Vec::with_capacity(n);
    let mut limits = Vec::with_capacity(n);
    for (i, v) in vars.into_iter().enumerate() {
        if let Some(calc) = v.calculation {
            let mut err = None;
            for_each_var(&calc, &mut |id, at| {
                if err.is_some() {
                    return;
                }
                match by_id.get(id) {
                    Some(&j) => deps[i].push(j),
                    None => {
                        err = Some(DavemlError::UndefinedReference {
                            at: at.clone(),
                            element: "ci".into(),
                            id: Some(v.var_id.clone()),
                            kind: IdKind::Variable,
                            target: id.to_string(),
                        })
                    }
                }
            });
            if let Some(e) = err {
                return Err(e);
            }
            definers[i] = Definer::Calc(fold(calc));
        }
        initial.push(v.initial_value.unwrap_or(0.0));
        limits.push((
            v.min_value.unwrap_or(f64::NEG_INFINITY),
            v.max_value.unwrap_or(f64::INFINITY),
        ));
        info.push(VariableInfo {
            var_id: v.var_id,
            name: v.name,
            units: v.units,
            is_input: v.is_input,
            is_output: v.is_output,
            is_std_aiaa: v.is_std_aiaa,
            initial_value: v.initial_value,
            is_control: v.is_control,
            is_disturbance: v.is_disturbance,
            is_state: v.is_state,
            is_state_deriv: v.is_state_deriv,
            is_computed: false,
            min_value: v.min_value,
            max_value: v.max_value,
            sign: v.sign,
            description: v.description,
        });
    }

    let mut locators = Locators::default();
    let mut tables = Vec::new();
    let mut gridded_fns = Vec::new();
    let mut ungridded_fns = Vec::new();
    let mut fn_kinds = Vec::with_capacity(functions.len());
    for (fi, f) in functions.iter().enumerate() {
        let fid = Some(f.name.clone());
        let out = *by_id
            .get(&f.output_var)
            .ok_or_else(|| DavemlError::UndefinedReference {
                at: f.output_at.clone(),
                element: "dependentVarRef".into(),
                id: fid.clone(),
                kind: IdKind::Variable,
                target: f.output_var.clone(),
            })?;
        match &definers[out] {
            Definer::Free => {}
            Definer::Calc(_) => {
                return Err(DavemlError::Structure {
                    at: f.output_at.clone(),
                    element: "dependentVarRef".into(),
                    id: Some(f.output_var.clone()),
                    reason: format!(
                        "variable is the output of function {:?} but also has a <calculation>",
                        f.name
                    ),
                });
            }
            Definer::Func(other) => {
                return Err(DavemlError::Structure {
                    at: f.output_at.clone(),
                    element: "dependentVarRef".into(),
                    id: Some(f.output_var.clone()),
                    reason: format!(
                        "variable is the output of functions {:?} and {:?}",
                        functions[*other].name, f.name
                    ),
                });
            }
        }
        let mut in_slots = Vec::with_capacity(f.inputs.len());
        for r in &f.inputs {
            let j = *by_id
                .get(&r.var_id)
                .ok_or_else(|| DavemlError::UndefinedReference {
                    at: r.at.clone(),
                    element: "independentVarRef".into(),
                    id: fid.clone(),
                    kind: IdKind::Variable,
                    target: r.var_id.clone(),
                })?;
            if let (Some(lo), Some(hi)) = (r.min, r.max)
                && lo > hi
            {
                return Err(DavemlError::Structure {
                    at: r.at.clone(),
                    element: "independentVarRef".into(),
                    id: fid.clone(),
                    reason: format!("min {lo} is greater than max {hi}"),
                });
            }
            in_slots.push(j);
            deps[out].push(j);
        }
        let kind = match &f.table {
            TableSource::Gridded(t) => {
                let g = build_gridded(
                    &mut locators,
                    &mut tables,
                    f,
                    &in_slots,
                    &gridded[*t],
                    &bps,
                    &bp_by_id,
                )?;
                gridded_fns.push(g);
                FnKind::Gridded(gridded_fns.len() - 1)
            }
            TableSource::GriddedRef { gt_id, at } => {
                let t = *gt_by_id.get(gt_id.as_str()).ok_or_else(|| {
                    DavemlError::UndefinedReference {
                        at: at.clone(),
                        element: "griddedTableRef".into(),
                        id: fid.clone(),
                        kind: IdKind::GriddedTable,
                        target: gt_id.clone(),
                    }
                })?;
                let g = build_gridded(
                    &mut locators,
                    &mut tables,
                    f,
                    &in_slots,
                    &gridded[t],
                    &bps,
                    &bp_by_id,
                )?;
                gridded_fns.push(g);
                FnKind::Gridded(gridded_fns.len() - 1)
            }
            TableSource::Ungridded(t) => {
                ungridded_fns.push(build_ungridded(f, &in_slots, &ungridded[*t])?);
                FnKind::Ungridded(ungridded_fns.len() - 1)
            }
            TableSource::UngriddedRef { ut_id, at } => {
                let t = *ut_by_id.get(ut_id.as_str()).ok_or_else(|| {
                    DavemlError::UndefinedReference {
                        at: at.clone(),
                        element: "ungriddedTableRef".into(),
                        id: fid.clone(),
                        kind: IdKind::UngriddedTable,
                        target: ut_id.clone(),
                    }
                })?;
                ungridded_fns.push(build_ungridded(f, &in_slots, &ungridded[t])?);
                FnKind::Ungridded(ungridded_fns.len() - 1)
            }
        };
        fn_kinds.push(kind);
        definers[out] = Definer::Func(fi);
    }

    // ---- order -------------------------------------------------------------------------------
    let order = topo_order(file, &deps, &info)?;

    // ---- code -------------------------------------------------------------------------------
    let mut cg = Codegen::new(n, &by_id);
    let mut located = vec![false; locators.list.len()];
    for &i in &order {
        let (lo, hi) = limits[i];
        let limited = lo != f64::NEG_INFINITY || hi != f64::INFINITY;
        let mark = cg.depth;
        // A limited variable is computed into a temporary, then clamped into its slot.
        let target = match &definers[i] {
            Definer::Free => {
                // An input: only its limits, if any, are applied.
                if limited {
                    let (lo, hi) = (cg.constant(lo), cg.constant(hi));
                    let d = i as Reg;
                    cg.push(Ins::Clamp { d, src: d, lo, hi });
                }
                continue;
            }
            Definer::Func(fi) => {
                let d = cg.var_target(i, limited);
                match fn_kinds[*fi] {
                    FnKind::Gridded(f) => {
                        // Each shared locator runs once, before the first table that uses it:
                        // every table depends on its inputs, so they are final by then.
                        let g = &gridded_fns[f];
                        for dim in &g.dims {
                            if !located[dim.loc] {
                                located[dim.loc] = true;
                                cg.push(Ins::Locate { l: dim.loc as u32 });
                            }
                        }
                        cg.push(match g.dims.as_slice() {
                            [a] => Ins::Grid1 {
                                d,
                                l: a.loc as u32,
                                at: g.start as u32,
                            },
                            [a, b] if a.bp_len > 1 && b.bp_len > 1 => Ins::Grid2 {
                                d,
                                l0: a.loc as u32,
                                l1: b.loc as u32,
                                at: g.start as u32,
                                stride: a.stride as u32,
                            },
                            _ => Ins::Gridded { d, f: f as u32 },
                        });
                    }
                    FnKind::Ungridded(f) => cg.push(Ins::Ungridded { d, f: f as u32 }),
                }
                d
            }
            Definer::Calc(e) => {
                let d = cg.var_target(i, limited);
                cg.var = i as Reg;
                cg.emit(e, d);
                d
            }
        };
        info[i].is_computed = true;
        if limited {
            let (lo, hi) = (cg.constant(lo), cg.constant(hi));
            cg.push(Ins::Clamp {
                d: i as Reg,
                src: target,
                lo,
                hi,
            });
        }
        cg.depth = mark;
    }
    let program = cg.finish();

    // ---- check data ---------------------------------------------------------------------------
    let resolve = |s: RawSignal| -> CheckSignal {
        let slot = if s.by_name {
            by_name.get(&s.id).or_else(|| by_id.get(&s.id)).copied()
        } else {
            by_id.get(&s.id).copied()
        };
        CheckSignal {
            signal: s.id,
            by_name: s.by_name,
            units: s.units,
            value: s.value,
            tolerance: s.tol,
            slot,
        }
    };
    let checks = checks
        .into_iter()
        .map(|c| CheckCase {
            name: c.name,
            inputs: c.inputs.into_iter().map(resolve).collect(),
            internal_values: c.internal.into_iter().map(resolve).collect(),
            outputs: c.outputs.into_iter().map(resolve).collect(),
        })
        .collect();

    Ok(Model {
        source: file.to_string(),
        header_name,
        vars: info,
        by_id,
        by_name,
        initial,
        program,
        locators: locators.list,
        tables,
        bps: locators.bps,
        gridded: gridded_fns,
        ungridded: ungridded_fns,
        checks,
        warnings,
    })
}

fn check_breakpoints(
    values: &[f64],
    at: &Location,
    element: &str,
    id: &str,
) -> Result<(), DavemlError> {
    if values.is_empty() {
        return Err(DavemlError::Structure {
            at: at.clone(),
            element: element.into(),
            id: Some(id.into()),
            reason: "no breakpoint values".into(),
        });
    }
    for (k, w) in values.windows(2).enumerate() {
        if w[1] <= w[0] {
            return Err(DavemlError::Structure {
                at: at.clone(),
                element: element.into(),
                id: Some(id.into()),
                reason: format!(
                    "breakpoints must be strictly increasing: value #{} ({}) follows {}",
                    k + 2,
                    w[1],
                    w[0]
                ),
            });
        }
    }
    Ok(())
}

fn limits_of(r: &RawIndep) -> (f64, f64) {
    (
        r.min.unwrap_or(f64::NEG_INFINITY),
        r.max.unwrap_or(f64::INFINITY),
    )
}

fn build_gridded(
    locators: &mut Locators,
    tables: &mut Vec<f64>,
    f: &RawFunction,
    in_slots: &[usize],
    table: &crate::parse::RawGridded,
    bps: &[crate::parse::RawBreakpoints],
    bp_by_id: &HashMap<&str, usize>,
) -> Result<GriddedFn, DavemlError> {
    let tid = table.gt_id.clone().or_else(|| Some(f.name.clone()));
    if table.bps.len() != f.inputs.len() {
        return Err(DavemlError::Structure {
            at: f.at.clone(),
            element: "function".into(),
            id: Some(f.name.clone()),
            reason: format!(
                "function has {} independent variable(s) but its table has {} breakpoint set(s)",
                f.inputs.len(),
                table.bps.len()
            ),
        });
    }
    if f.inputs.len() > MAX_GRID_DIMS {
        return Err(DavemlError::Unsupported {
            at: f.at.clone(),
            element: "function".into(),
            id: Some(f.name.clone()),
            feature: format!("gridded table with more than {MAX_GRID_DIMS} dimensions"),
        });
    }
    let mut pool = Vec::new();
    let mut lens = Vec::with_capacity(table.bps.len());
    for src in &table.bps {
        match src {
            BpSource::Ref { bp_id, at } => {
                let b = *bp_by_id.get(bp_id.as_str()).ok_or_else(|| {
                    DavemlError::UndefinedReference {
                        at: at.clone(),
                        element: "bpRef".into(),
                        id: tid.clone(),
                        kind: IdKind::Breakpoint,
                        target: bp_id.clone(),
                    }
                })?;
                pool.extend_from_slice(&bps[b].values);
                lens.push(bps[b].values.len());
            }
            BpSource::Inline(v) => {
                check_breakpoints(v, &f.at, "independentVarPts", &f.name)?;
                pool.extend_from_slice(v);
                lens.push(v.len());
            }
        }
    }
    let expected = lens.iter().try_fold(1usize, |acc, &l| acc.checked_mul(l));
    if expected != Some(table.data.len()) {
        return Err(DavemlError::TableSize {
            at: table.at.clone(),
            element: if table.gt_id.is_some() {
                "griddedTableDef".into()
            } else {
                "dependentVarPts".into()
            },
            id: tid,
            expected: expected.unwrap_or(usize::MAX),
            found: table.data.len(),
            detail: format!(
                "product of breakpoint counts {}",
                lens.iter()
                    .map(usize::to_string)
                    .collect::<Vec<_>>()
                    .join(" x ")
            ),
        });
    }
    let mut dims = Vec::with_capacity(lens.len());
    let mut start = 0;
    let mut stride = table.data.len();
    for (k, (&len, r)) in lens.iter().zip(&f.inputs).enumerate() {
        stride /= len.max(1);
        let (lo, hi) = limits_of(r);
        let discrete = r.interpolate != Interpolate::Linear;
        let loc = locators.intern(
            &pool[start..start + len],
            Locator {
                slot: in_slots[k],
                bp_start: 0,
                bp_len: len,
                lo,
                hi,
                extrap_lo: !discrete
                    && matches!(r.extrapolate, Extrapolate::Min | Extrapolate::Both),
                extrap_hi: !discrete
                    && matches!(r.extrapolate, Extrapolate::Max | Extrapolate::Both),
                mode: r.interpolate,
            },
        );
        dims.push(GridDim {
            loc,
            bp_len: len,
            stride,
        });
        start += len;
    }
    let start = tables.len();
    tables.extend_from_slice(&table.data);
    Ok(GriddedFn { dims, start })
}

/// The model's locators and their breakpoint pool; equal (breakpoints, input, limits, modes)
/// combinations are stored once.
#[derive(Default)]
struct Locators {
    list: Vec<Locator>,
    bps: Vec<f64>,
    by_key: HashMap<LocatorKey, usize>,
}

/// Breakpoint bits, input slot, limit bits, extrapolation below/above, interpolation mode.
type LocatorKey = (Vec<u64>, usize, u64, u64, bool, bool, Interpolate);

impl Locators {
    /// Index of the locator `l` over the breakpoints `bp` (`l.bp_start` is filled in).
    fn intern(&mut self, bp: &[f64], mut l: Locator) -> usize {
        let key = (
            bp.iter().map(|b| b.to_bits()).collect(),
            l.slot,
            l.lo.to_bits(),
            l.hi.to_bits(),
            l.extrap_lo,
            l.extrap_hi,
            l.mode,
        );
        *self.by_key.entry(key).or_insert_with(|| {
            l.bp_start = self.bps.len();
            self.bps.extend_from_slice(bp);
            self.list.push(l);
            self.list.len() - 1
        })
    }
}

fn build_ungridded(
    f: &RawFunction,
    in_slots: &[usize],
    table: &crate::parse::RawUngridded,
) -> Result<UngriddedFn, DavemlError> {
    let n = f.inputs.len();
    let tid = table.ut_id.clone().or_else(|| Some(f.name.clone()));
    if n > MAX_UNGRIDDED_DIMS {
        return Err(DavemlError::Unsupported {
            at: f.at.clone(),
            element: "function".into(),
            id: Some(f.name.clone()),
            feature: format!("ungridded table with more than {MAX_UNGRIDDED_DIMS} dimensions"),
        });
    }
    if let Some(r) = f
        .inputs
        .iter()
        .find(|r| r.interpolate != Interpolate::Linear)
    {
        return Err(DavemlError::Unsupported {
            at: r.at.clone(),
            element: "independentVarRef".into(),
            id: Some(f.name.clone()),
            feature: "an interpolate attribute other than linear on an ungridded table".into(),
        });
    }
    let mut points: Vec<f64> = Vec::with_capacity(table.points.len() * (n + 1));
    for (p, at) in &table.points {
        if p.len() != n + 1 {
            return Err(DavemlError::TableSize {
                at: at.clone(),
                element: "dataPoint".into(),
                id: tid,
                expected: n + 1,
                found: p.len(),
                detail: format!(
                    "function {:?} has {n} independent variable(s): each dataPoint needs that \
                     many coordinates and one value",
                    f.name
                ),
            });
        }
        points.extend_from_slice(p);
    }
    let row = n + 1;
    if n == 1 {
        let mut pairs: Vec<(f64, f64)> = points.chunks_exact(2).map(|c| (c[0], c[1])).collect();
        pairs.sort_by(|a, b| a.0.total_cmp(&b.0));
        if let Some(w) = pairs.windows(2).find(|w| w[0].0 == w[1].0) {
            return Err(DavemlError::Structure {
                at: table.at.clone(),
                element: "ungriddedTableDef".into(),
                id: tid,
                reason: format!("two data points at the same coordinate {}", w[0].0),
            });
        }
        points = pairs.into_iter().flat_map(|(x, y)| [x, y]).collect();
    }
    let mut dims = Vec::with_capacity(n);
    for (k, r) in f.inputs.iter().enumerate() {
        let (mut lo, mut hi) = limits_of(r);
        let dmin = points
            .chunks_exact(row)
            .map(|p| p[k])
            .fold(f64::INFINITY, f64::min);
        let dmax = points
            .chunks_exact(row)
            .map(|p| p[k])
            .fold(f64::NEG_INFINITY, f64::max);
        if !matches!(r.extrapolate, Extrapolate::Min | Extrapolate::Both) {
            lo = lo.max(dmin);
        }
        if !matches!(r.extrapolate, Extrapolate::Max | Extrapolate::Both) {
            hi = hi.min(dmax);
        }
        let extent = dmax - dmin;
        dims.push(ScatterDim {
            slot: in_slots[k],
            lo,
            hi,
            inv_scale: if extent > 0.0 { 1.0 / extent } else { 1.0 },
        });
    }
    Ok(UngriddedFn { dims, points })
}

/// Depth-first topological order (dependencies first), iterative so that long dependency chains
/// in hostile files cannot overflow the stack. Roots are visited in document order.
fn topo_order(
    file: &str,
    deps: &[Vec<usize>],
    info: &[VariableInfo],
) -> Result<Vec<usize>, DavemlError> {
    let n = deps.len();
    let mut state = vec![0u8; n]; // 0 new, 1 on the stack, 2 done
    let mut order = Vec::with_capacity(n);
    let mut stack: Vec<(usize, usize)> = Vec::new();
    for root in 0..n {
        if state[root] != 0 {
            continue;
        }
        state[root] = 1;
        stack.push((root, 0));
        while let Some(top) = stack.last_mut() {
            let (v, k) = *top;
            if let Some(&w) = deps[v].get(k) {
                top.1 += 1;
                match state[w] {
                    0 => {
                        state[w] = 1;
                        stack.push((w, 0));
                    }
                    1 => {
                        let pos = stack.iter().position(|&(x, _)| x == w).unwrap_or(0);
                        let mut cycle: Vec<String> = stack[pos..]
                            .iter()
                            .map(|&(x, _)| info[x].var_id.clone())
                            .collect();
                        cycle.push(info[w].var_id.clone());
                        return Err(DavemlError::Cycle {
                            file: file.to_string(),
                            cycle,
                        });
                    }
                    _ => {}
                }
            } else {
                state[v] = 2;
                order.push(v);
                stack.pop();
            }
        }
    }
    Ok(order)
}

/// Three-address code generation. Temporaries are allocated like a stack (`depth`) above the
/// variables and constants; their final numbering is known only once all constants are, so
/// they are numbered from `TEMP` here and renumbered in `finish`.
struct Codegen<'a> {
    ins: Vec<Ins>,
    vars: usize,
    consts: Vec<f64>,
    const_by_bits: HashMap<u64, Reg>,
    depth: u32,
    max_depth: u32,
    by_id: &'a HashMap<String, usize>,
    /// The variable being computed (named by a piecewise that finds no branch).
    var: Reg,
}

/// Temporary registers are numbered from here until `finish`.
const TEMP: Reg = 1 << 31;

impl<'a> Codegen<'a> {
    fn new(vars: usize, by_id: &'a HashMap<String, usize>) -> Self {
        Codegen {
            ins: Vec::new(),
            vars,
            consts: Vec::new(),
            const_by_bits: HashMap::new(),
            depth: 0,
            max_depth: 0,
            by_id,
            var: 0,
        }
    }

    fn push(&mut self, i: Ins) {
        self.ins.push(i);
    }

    fn temp(&mut self) -> Reg {
        let t = TEMP + self.depth;
        self.depth += 1;
        self.max_depth = self.max_depth.max(self.depth);
        t
    }

    /// Where variable `i`'s value is computed: its slot, or for a limited variable a temporary
    /// that a `Clamp` then copies, limited, into the slot.
    fn var_target(&mut self, i: usize, limited: bool) -> Reg {
        if limited { self.temp() } else { i as Reg }
    }

    fn constant(&mut self, c: f64) -> Reg {
        let next = TEMP - 1 - self.consts.len() as Reg;
        let r = *self.const_by_bits.entry(c.to_bits()).or_insert(next);
        if r == next {
            self.consts.push(c);
        }
        r
    }

    fn slot(&self, id: &str) -> Reg {
        // Every reference was resolved before code generation.
        self.by_id.get(id).map_or(0, |&s| s as Reg)
    }

    /// The register holding `e`: a variable's slot or a constant directly, otherwise a new
    /// temporary computed here.
    fn operand(&mut self, e: &Expr) -> Reg {
        match e {
            Expr::Const(c) => self.constant(*c),
            Expr::Var { id, .. } => self.slot(id),
            e => {
                let t = self.temp();
                self.emit(e, t);
                t
            }
        }
    }

    /// Compute `e` into register `d`.
    fn emit(&mut self, e: &Expr, d: Reg) {
        let mark = self.depth;
        match e {
            Expr::Const(_) | Expr::Var { .. } => {
                let a = self.operand(e);
                self.push(Ins::Move { d, a });
            }
            Expr::Un(UnOp::Neg, a) => {
                let a = self.operand(a);
                self.push(Ins::Neg { d, a });
            }
            Expr::Un(op, a) => {
                let a = self.operand(a);
                self.push(Ins::Un { op: *op, d, a });
            }
            Expr::Bin(op, l, r) => {
                // c + a·b as one instruction; addition commutes exactly, so the product may be
                // either operand.
                let product = match op {
                    BinOp::Add => as_mul(r)
                        .map(|m| (l, m))
                        .or_else(|| as_mul(l).map(|m| (r, m))),
                    _ => None,
                };
                if let Some((c, (ma, mb))) = product {
                    let c = self.operand(c);
                    let a = self.operand(ma);
                    let b = self.operand(mb);
                    self.push(Ins::MulAdd { d, c, a, b });
                } else {
                    let a = self.operand(l);
                    let b = self.operand(r);
                    self.push(match op {
                        BinOp::Add => Ins::Add { d, a, b },
                        BinOp::Sub => Ins::Sub { d, a, b },
                        BinOp::Mul => Ins::Mul { d, a, b },
                        BinOp::Div => Ins::Div { d, a, b },
                        op => Ins::Bin { op: *op, d, a, b },
                    });
                }
            }
            Expr::Piecewise { pieces, otherwise } => {
                if let ([(value, cond)], Some(other)) = (pieces.as_slice(), otherwise)
                    && let Expr::Bin(cmp, x, y) = cond
                    && is_comparison(*cmp)
                    && is_plain(value)
                    && is_plain(other)
                {
                    let x = self.operand(x);
                    let y = self.operand(y);
                    let a = self.operand(value);
                    let b = self.operand(other);
                    self.push(Ins::Select {
                        cmp: *cmp,
                        d,
                        x,
                        y,
                        a,
                        b,
                    });
                } else {
                    self.emit_piecewise(pieces, otherwise.as_deref(), d);
                }
            }
        }
        self.depth = mark;
    }

    fn emit_piecewise(&mut self, pieces: &[(Expr, Expr)], otherwise: Option<&Expr>, d: Reg) {
        let mut to_end = Vec::with_capacity(pieces.len());
        for (value, cond) in pieces {
            let mark = self.depth;
            // The jump past this piece; its target is known once the value is emitted.
            let skip = match cond {
                Expr::Bin(cmp, x, y) if is_comparison(*cmp) => {
                    let (x, y) = (self.operand(x), self.operand(y));
                    Ins::JumpUnless {
                        cmp: *cmp,
                        x,
                        y,
                        t: 0,
                    }
                }
                c => Ins::JumpIfZero {
                    c: self.operand(c),
                    t: 0,
                },
            };
            let jump = self.ins.len();
            self.push(skip);
            self.depth = mark;
            self.emit(value, d);
            to_end.push(self.ins.len());
            self.push(Ins::Jump { t: 0 });
            self.ins[jump] = retarget(skip, self.ins.len() as u32);
        }
        match otherwise {
            Some(o) => self.emit(o, d),
            None => self.push(Ins::NoBranch { var: self.var }),
        }
        let end = self.ins.len() as u32;
        for j in to_end {
            self.ins[j] = Ins::Jump { t: end };
        }
    }

    /// Number the registers `[variables | constants | temporaries]`; returns the program.
    fn finish(self) -> Compiled {
        let k = self.consts.len() as Reg;
        let vars = self.vars as Reg;
        let map = |r: Reg| -> Reg {
            if r >= TEMP {
                vars + k + (r - TEMP)
            } else if r >= TEMP - k {
                vars + (TEMP - 1 - r)
            } else {
                r
            }
        };
        let ins = self
            .ins
            .into_iter()
            .map(|i| match i {
                Ins::Move { d, a } => Ins::Move {
                    d: map(d),
                    a: map(a),
                },
                Ins::Add { d, a, b } => Ins::Add {
                    d: map(d),
                    a: map(a),
                    b: map(b),
                },
                Ins::Sub { d, a, b } => Ins::Sub {
                    d: map(d),
                    a: map(a),
                    b: map(b),
                },
                Ins::Mul { d, a, b } => Ins::Mul {
                    d: map(d),
                    a: map(a),
                    b: map(b),
                },
                Ins::Div { d, a, b } => Ins::Div {
                    d: map(d),
                    a: map(a),
                    b: map(b),
                },
                Ins::MulAdd { d, c, a, b } => Ins::MulAdd {
                    d: map(d),
                    c: map(c),
                    a: map(a),
                    b: map(b),
                },
                Ins::Neg { d, a } => Ins::Neg {
                    d: map(d),
                    a: map(a),
                },
                Ins::Un { op, d, a } => Ins::Un {
                    op,
                    d: map(d),
                    a: map(a),
                },
                Ins::Bin { op, d, a, b } => Ins::Bin {
                    op,
                    d: map(d),
                    a: map(a),
                    b: map(b),
                },
                Ins::Select { cmp, d, x, y, a, b } => Ins::Select {
                    cmp,
                    d: map(d),
                    x: map(x),
                    y: map(y),
                    a: map(a),
                    b: map(b),
                },
                Ins::JumpUnless { cmp, x, y, t } => Ins::JumpUnless {
                    cmp,
                    x: map(x),
                    y: map(y),
                    t,
                },
                Ins::JumpIfZero { c, t } => Ins::JumpIfZero { c: map(c), t },
                Ins::Gridded { d, f } => Ins::Gridded { d: map(d), f },
                Ins::Grid1 { d, l, at } => Ins::Grid1 { d: map(d), l, at },
                Ins::Grid2 {
                    d,
                    l0,
                    l1,
                    at,
                    stride,
                } => Ins::Grid2 {
                    d: map(d),
                    l0,
                    l1,
                    at,
                    stride,
                },
                Ins::Ungridded { d, f } => Ins::Ungridded { d: map(d), f },
                Ins::Clamp { d, src, lo, hi } => Ins::Clamp {
                    d: map(d),
                    src: map(src),
                    lo: map(lo),
                    hi: map(hi),
                },
                i @ (Ins::Jump { .. } | Ins::NoBranch { .. } | Ins::Locate { .. }) => i,
            })
            .collect();
        Compiled {
            ins,
            consts: self.consts,
            temps: self.max_depth as usize,
        }
    }
}

/// The generated program: instructions, the constants (registers after the variables) and the
/// number of temporaries (after the constants).
#[derive(Debug, Clone)]
pub(crate) struct Compiled {
    pub ins: Vec<Ins>,
    pub consts: Vec<f64>,
    pub temps: usize,
}

/// A conditional jump `j` with its target set to `t`.
fn retarget(j: Ins, t: u32) -> Ins {
    match j {
        Ins::JumpUnless { cmp, x, y, .. } => Ins::JumpUnless { cmp, x, y, t },
        Ins::JumpIfZero { c, .. } => Ins::JumpIfZero { c, t },
        other => other,
    }
}

/// The operands of a product.
fn as_mul(e: &Expr) -> Option<(&Expr, &Expr)> {
    match e {
        Expr::Bin(BinOp::Mul, a, b) => Some((a, b)),
        _ => None,
    }
}

fn is_comparison(op: BinOp) -> bool {
    matches!(
        op,
        BinOp::Eq | BinOp::Neq | BinOp::Gt | BinOp::Geq | BinOp::Lt | BinOp::Leq
    )
}

/// A constant or a variable: free to evaluate, cannot fail.
fn is_plain(e: &Expr) -> bool {
    matches!(e, Expr::Const(_) | Expr::Var { .. })
}
