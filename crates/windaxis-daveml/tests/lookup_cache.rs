//! Table look-ups remember the last interval in the workspace, and tables over the same
//! breakpoint set and input share one search. Whatever the workspace remembers, results must
//! equal those of a fresh workspace bit for bit: at interval edges, exactly on breakpoints, and
//! extrapolating on both sides.
//!
//! Expected values are computed by hand in the comments from the DAVE-ML 2.0 reference
//! semantics (`independentVarRef` extrapolate neither/both; linear interpolation).

use windaxis_daveml::Model;

/// Breakpoints XB = [0, 1, 3, 6] shared by three functions of one input: `fn_both`
/// (extrapolate both, data 0 10 30 60 = 10·x), `fn_hold` (extrapolate neither, data 1 2 4 8)
/// and `fn_2d` over (XB, YB) with YB = [0, 10] (data x + y/10 at the grid points,
/// extrapolate both on x). `u` is computed (2·x) and is the input of `fn_u` over XB.
fn model() -> Model {
    let xml = r#"<DAVEfunc xmlns="http://daveml.org/2010/DAVEML">
  <variableDef name="x" varID="x" units="nd"><isInput/></variableDef>
  <variableDef name="y" varID="y" units="nd"><isInput/></variableDef>
  <variableDef name="u" varID="u" units="nd">
    <calculation><math><apply><times/><cn>2</cn><ci>x</ci></apply></math></calculation>
  </variableDef>
  <variableDef name="both" varID="both" units="nd"><isOutput/></variableDef>
  <variableDef name="hold" varID="hold" units="nd"><isOutput/></variableDef>
  <variableDef name="grid" varID="grid" units="nd"><isOutput/></variableDef>
  <variableDef name="fu" varID="fu" units="nd"><isOutput/></variableDef>
  <breakpointDef bpID="XB"><bpVals>0 1 3 6</bpVals></breakpointDef>
  <breakpointDef bpID="YB"><bpVals>0 10</bpVals></breakpointDef>
  <function name="fn_both">
    <independentVarRef varID="x" extrapolate="both"/>
    <dependentVarRef varID="both"/>
    <functionDefn><griddedTableDef>
      <breakpointRefs><bpRef bpID="XB"/></breakpointRefs>
      <dataTable>0 10 30 60</dataTable>
    </griddedTableDef></functionDefn>
  </function>
  <function name="fn_hold">
    <independentVarRef varID="x"/>
    <dependentVarRef varID="hold"/>
    <functionDefn><griddedTableDef>
      <breakpointRefs><bpRef bpID="XB"/></breakpointRefs>
      <dataTable>1 2 4 8</dataTable>
    </griddedTableDef></functionDefn>
  </function>
  <function name="fn_2d">
    <independentVarRef varID="x" extrapolate="both"/>
    <independentVarRef varID="y"/>
    <dependentVarRef varID="grid"/>
    <functionDefn><griddedTableDef>
      <breakpointRefs><bpRef bpID="XB"/><bpRef bpID="YB"/></breakpointRefs>
      <dataTable>0 1  1 2  3 4  6 7</dataTable>
    </griddedTableDef></functionDefn>
  </function>
  <function name="fn_u">
    <independentVarRef varID="u" extrapolate="both"/>
    <dependentVarRef varID="fu"/>
    <functionDefn><griddedTableDef>
      <breakpointRefs><bpRef bpID="XB"/></breakpointRefs>
      <dataTable>0 10 30 60</dataTable>
    </griddedTableDef></functionDefn>
  </function>
</DAVEfunc>"#;
    Model::from_str(xml, "lookup_cache.dml").unwrap_or_else(|e| panic!("{e}"))
}

const OUTPUTS: [&str; 4] = ["both", "hold", "grid", "fu"];

fn outputs(m: &Model, ws: &windaxis_daveml::Workspace) -> [u64; 4] {
    OUTPUTS.map(|o| ws.get(m.slot_by_var_id(o).unwrap()).to_bits())
}

/// Inputs at every breakpoint, one ulp either side, mid-points and far outside both ends.
fn probes() -> Vec<f64> {
    let mut x = vec![-5.0, -1.0, 0.5, 2.0, 4.5, 7.0, 20.0];
    for b in [0.0_f64, 1.0, 3.0, 6.0] {
        x.extend([b, b.next_down(), b.next_up()]);
    }
    x
}

#[test]
fn a_reused_workspace_gives_the_fresh_workspace_results() {
    let m = model();
    let (sx, sy) = (
        m.slot_by_var_id("x").unwrap(),
        m.slot_by_var_id("y").unwrap(),
    );
    let xs = probes();
    // Forward, backward and jumping orders: the remembered interval is right, next door, or far.
    let mut order: Vec<f64> = xs.clone();
    order.extend(xs.iter().rev());
    order.extend(xs.iter().step_by(3));
    order.extend(xs.iter().skip(1).step_by(2));
    let mut reused = m.workspace();
    for (k, &x) in order.iter().enumerate() {
        let y = [0.0, 2.5, 10.0, -3.0, 14.0][k % 5];
        let mut fresh = m.workspace();
        for ws in [&mut reused, &mut fresh] {
            ws.set(sx, x);
            ws.set(sy, y);
            m.evaluate(ws).unwrap_or_else(|e| panic!("{e}"));
        }
        assert_eq!(
            outputs(&m, &reused),
            outputs(&m, &fresh),
            "x = {x}, y = {y}"
        );
    }
}

#[test]
fn shared_breakpoints_keep_each_function_s_own_extrapolation() {
    let m = model();
    let (sx, sy) = (
        m.slot_by_var_id("x").unwrap(),
        m.slot_by_var_id("y").unwrap(),
    );
    let mut ws = m.workspace();
    let mut at = |x: f64, y: f64| {
        ws.set(sx, x);
        ws.set(sy, y);
        m.evaluate(&mut ws).unwrap_or_else(|e| panic!("{e}"));
        OUTPUTS.map(|o| ws.get(m.slot_by_var_id(o).unwrap()))
    };
    // x = 2, y = 5: both = 20 (10·x); hold = 2 + 0.5·(4 − 2) = 3; grid: at x = 2 (half-way
    // 1 → 3) rows 1 2 and 3 4 give 2 3, at y = 5 half-way: 2.5; u = 4: 30 + (1/3)·30 = 40.
    assert_eq!(at(2.0, 5.0), [20.0, 3.0, 2.5, 40.0]);
    // x = −1 (below): both extrapolates to −10, hold holds 1; grid row at x: 0 1 extrapolated
    // with slope 1 per x: −1 0 → y = 5: −0.5; u = −2: −20.
    assert_eq!(at(-1.0, 5.0), [-10.0, 1.0, -0.5, -20.0]);
    // x = 8 (above): both = 80 (slope 10 over 3 → 6), hold holds 8; grid: 6 7 + 2·1 = 8 9 →
    // 8.5; u = 16: 60 + (10/3)·30 = 160.
    assert_eq!(at(8.0, 5.0), [80.0, 8.0, 8.5, 160.0]);
    // Exactly on the breakpoint 3 (start of the last interval but one): both 30, hold 4;
    // grid 3 4 → 3.5; u = 6 is the last breakpoint: 60.
    assert_eq!(at(3.0, 5.0), [30.0, 4.0, 3.5, 60.0]);
    // Exactly on the last breakpoint from above and the first from below.
    assert_eq!(at(6.0, 0.0), [60.0, 8.0, 6.0, 120.0]);
    assert_eq!(at(0.0, 10.0), [0.0, 1.0, 1.0, 0.0]);
}
