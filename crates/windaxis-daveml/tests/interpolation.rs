//! Table look-up: hand-computed multilinear interpolation, extrapolation and interpolation
//! modes, table forms, and variable limits.
//!
//! Sources: the semantics are those of the DAVE-ML 2.0 reference (daveml.org/DTDs/2p0/Ref):
//! `independentVarRef` (extrapolate neither/min/max/both, default neither = hold the end value;
//! min/max attributes limit the input; interpolate discrete/floor/ceiling/linear),
//! `griddedTableDef` (data listed with the last breakpoint changing fastest), `variableDef`
//! (minValue/maxValue are limiters). Expected values are computed by hand in the comments.

use windaxis_daveml::Model;

/// Variables x, y, z (inputs) and f (output of a function); `body` holds breakpoints and the
/// function.
fn model(body: &str) -> Model {
    let xml = format!(
        r#"<DAVEfunc xmlns="http://daveml.org/2010/DAVEML">
  <variableDef name="x" varID="x" units="nd"><isInput/></variableDef>
  <variableDef name="y" varID="y" units="nd"><isInput/></variableDef>
  <variableDef name="z" varID="z" units="nd"><isInput/></variableDef>
  <variableDef name="f" varID="f" units="nd"><isOutput/></variableDef>
  {body}
</DAVEfunc>"#
    );
    Model::from_str(&xml, "interp_test.dml").unwrap_or_else(|e| panic!("{e}"))
}

fn at(m: &Model, x: f64, y: f64, z: f64) -> f64 {
    let mut ws = m.workspace();
    ws.set(m.slot_by_var_id("x").unwrap(), x);
    ws.set(m.slot_by_var_id("y").unwrap(), y);
    ws.set(m.slot_by_var_id("z").unwrap(), z);
    m.evaluate(&mut ws).unwrap_or_else(|e| panic!("{e}"));
    ws.get(m.slot_by_var_id("f").unwrap())
}

/// x breakpoints [0, 10], y breakpoints [0, 1, 2]; rows are x, columns y:
///   x = 0:  1 2 4
///   x = 10: 3 5 9
fn bilinear(x_attrs: &str, y_attrs: &str) -> Model {
    model(&format!(
        r#"<breakpointDef bpID="XB"><bpVals>0, 10</bpVals></breakpointDef>
  <breakpointDef bpID="YB"><bpVals>0 1 2</bpVals></breakpointDef>
  <function name="F">
    <independentVarRef varID="x" {x_attrs}/>
    <independentVarRef varID="y" {y_attrs}/>
    <dependentVarRef varID="f"/>
    <functionDefn><griddedTableDef gtID="T">
      <breakpointRefs><bpRef bpID="XB"/><bpRef bpID="YB"/></breakpointRefs>
      <dataTable> 1, 2, 4, <!-- x = 0 --> 3, 5, 9 <!-- x = 10 --> </dataTable>
    </griddedTableDef></functionDefn>
  </function>"#
    ))
}

#[test]
fn bilinear_hand_computed() {
    let m = bilinear("", "");
    // At (2.5, 1.5): along y at x=0: 2 + 0.5·(4−2) = 3; at x=10: 5 + 0.5·(9−5) = 7;
    // along x: 3 + 0.25·(7−3) = 4.
    assert_eq!(at(&m, 2.5, 1.5, 0.0), 4.0);
    // Grid points are reproduced exactly.
    for (x, y, v) in [
        (0.0, 0.0, 1.0),
        (0.0, 2.0, 4.0),
        (10.0, 1.0, 5.0),
        (10.0, 2.0, 9.0),
    ] {
        assert_eq!(at(&m, x, y, 0.0), v);
    }
    // On an edge: (5, 0) → (1 + 3)/2 = 2.
    assert_eq!(at(&m, 5.0, 0.0, 0.0), 2.0);
}

#[test]
fn extrapolate_neither_holds_the_end_values() {
    let m = bilinear(r#"extrapolate="neither""#, "");
    // Default and "neither": the input is held at the end breakpoints.
    assert_eq!(at(&m, -5.0, 0.0, 0.0), 1.0);
    assert_eq!(at(&m, 20.0, 5.0, 0.0), 9.0);
    assert_eq!(at(&m, -1.0, 1.5, 0.0), 3.0);
}

#[test]
fn extrapolate_min_max_both() {
    // Along x at y = 0 the slope is (3 − 1)/10 = 0.2 per unit.
    let both = bilinear(r#"extrapolate="both""#, "");
    assert!((at(&both, -5.0, 0.0, 0.0) - 0.0).abs() < 1e-15); // 1 − 5·0.2
    assert!((at(&both, 20.0, 0.0, 0.0) - 5.0).abs() < 1e-15); // 3 + 10·0.2
    let min = bilinear(r#"extrapolate="min""#, "");
    assert!((at(&min, -5.0, 0.0, 0.0) - 0.0).abs() < 1e-15);
    assert_eq!(at(&min, 20.0, 0.0, 0.0), 3.0);
    let max = bilinear(r#"extrapolate="max""#, "");
    assert_eq!(at(&max, -5.0, 0.0, 0.0), 1.0);
    assert!((at(&max, 20.0, 0.0, 0.0) - 5.0).abs() < 1e-15);
    // y extrapolated above: at x = 0 the last y slope is 4 − 2 = 2 per unit → 4 + 2 = 6 at y = 3.
    let yb = bilinear("", r#"extrapolate="both""#);
    assert_eq!(at(&yb, 0.0, 3.0, 0.0), 6.0);
}

#[test]
fn independent_var_min_max_limit_the_input_even_when_extrapolating() {
    let m = bilinear(r#"min="2" max="8" extrapolate="both""#, "");
    // x = −5 is limited to 2: 1 + 0.2·2 = 1.4; x = 20 to 8: 1 + 0.2·8 = 2.6 (at y = 0).
    assert!((at(&m, -5.0, 0.0, 0.0) - 1.4).abs() < 1e-15);
    assert!((at(&m, 20.0, 0.0, 0.0) - 2.6).abs() < 1e-15);
}

fn one_d(interp: &str) -> Model {
    model(&format!(
        r#"<breakpointDef bpID="B"><bpVals>0 1 2</bpVals></breakpointDef>
  <griddedTableDef gtID="T1"><breakpointRefs><bpRef bpID="B"/></breakpointRefs>
    <dataTable>10 20 40</dataTable></griddedTableDef>
  <function name="G"><independentVarRef varID="x" {interp}/><dependentVarRef varID="f"/>
    <functionDefn><griddedTableRef gtID="T1"/></functionDefn></function>"#
    ))
}

#[test]
fn interpolate_modes() {
    let lin = one_d("");
    assert_eq!(at(&lin, 0.25, 0.0, 0.0), 12.5);
    let disc = one_d(r#"interpolate="discrete""#);
    assert_eq!(at(&disc, 0.49, 0.0, 0.0), 10.0);
    assert_eq!(at(&disc, 0.5, 0.0, 0.0), 20.0); // mid-point rounds up
    assert_eq!(at(&disc, 1.7, 0.0, 0.0), 40.0);
    let floor = one_d(r#"interpolate="floor""#);
    assert_eq!(at(&floor, 0.99, 0.0, 0.0), 10.0);
    assert_eq!(at(&floor, 1.0, 0.0, 0.0), 20.0);
    assert_eq!(at(&floor, 1.5, 0.0, 0.0), 20.0);
    assert_eq!(at(&floor, 2.0, 0.0, 0.0), 40.0);
    let ceil = one_d(r#"interpolate="ceiling""#);
    assert_eq!(at(&ceil, 0.0, 0.0, 0.0), 10.0);
    assert_eq!(at(&ceil, 0.01, 0.0, 0.0), 20.0);
    assert_eq!(at(&ceil, 1.0, 0.0, 0.0), 20.0);
    assert_eq!(at(&ceil, 1.2, 0.0, 0.0), 40.0);
    // Discrete modes never extrapolate.
    let disc_both = one_d(r#"interpolate="discrete" extrapolate="both""#);
    assert_eq!(at(&disc_both, 9.0, 0.0, 0.0), 40.0);
}

/// Multilinear interpolation reproduces any multi-affine function exactly; f = 1 + 2x + 3y − 4z
/// + xy on a 3 × 2 × 4 grid with uneven spacing, at off-grid points.
#[test]
fn trilinear_reproduces_multiaffine_function() {
    let xb = [0.0, 1.0, 3.0];
    let yb = [-1.0, 2.0];
    let zb = [0.0, 0.5, 2.0, 10.0];
    let f = |x: f64, y: f64, z: f64| 1.0 + 2.0 * x + 3.0 * y - 4.0 * z + x * y;
    let mut data = Vec::new();
    for &x in &xb {
        for &y in &yb {
            for &z in &zb {
                data.push(format!("{}", f(x, y, z)));
            }
        }
    }
    let list = |v: &[f64]| {
        v.iter()
            .map(|x| x.to_string())
            .collect::<Vec<_>>()
            .join(" ")
    };
    let m = model(&format!(
        r#"<breakpointDef bpID="X"><bpVals>{}</bpVals></breakpointDef>
  <breakpointDef bpID="Y"><bpVals>{}</bpVals></breakpointDef>
  <breakpointDef bpID="Z"><bpVals>{}</bpVals></breakpointDef>
  <function name="H">
    <independentVarRef varID="x"/><independentVarRef varID="y"/><independentVarRef varID="z"/>
    <dependentVarRef varID="f"/>
    <functionDefn><griddedTableDef><breakpointRefs><bpRef bpID="X"/><bpRef bpID="Y"/><bpRef bpID="Z"/></breakpointRefs>
      <dataTable>{}</dataTable></griddedTableDef></functionDefn>
  </function>"#,
        list(&xb),
        list(&yb),
        list(&zb),
        data.join(", ")
    ));
    for &(x, y, z) in &[
        (0.3, 0.1, 0.2),
        (2.9, 1.9, 7.5),
        (1.0, -1.0, 0.5),
        (2.0, 0.0, 1.0),
    ] {
        let got = at(&m, x, y, z);
        assert!(
            (got - f(x, y, z)).abs() < 1e-12,
            "({x},{y},{z}): {got} vs {}",
            f(x, y, z)
        );
    }
}

#[test]
fn simple_function_with_inline_points() {
    let m = model(
        r#"<function name="S">
    <independentVarPts varID="x" extrapolate="both">0 2 4</independentVarPts>
    <dependentVarPts varID="f">0 4 6</dependentVarPts>
  </function>"#,
    );
    assert_eq!(at(&m, 1.0, 0.0, 0.0), 2.0);
    assert_eq!(at(&m, 3.0, 0.0, 0.0), 5.0);
    assert_eq!(at(&m, 6.0, 0.0, 0.0), 8.0); // 6 + 2 units · last slope (6 − 4)/(4 − 2) = 1
}

#[test]
fn ungridded_one_dimension_is_piecewise_linear() {
    // Points given out of order on purpose.
    let m = model(
        r#"<ungriddedTableDef utID="U"><dataPoint>2, 40</dataPoint><dataPoint>0, 10</dataPoint>
      <dataPoint>1, 20</dataPoint></ungriddedTableDef>
  <function name="U1"><independentVarRef varID="x"/><dependentVarRef varID="f"/>
    <functionDefn><ungriddedTableRef utID="U"/></functionDefn></function>"#,
    );
    assert_eq!(at(&m, 0.5, 0.0, 0.0), 15.0);
    assert_eq!(at(&m, 1.5, 0.0, 0.0), 30.0);
    assert_eq!(at(&m, 5.0, 0.0, 0.0), 40.0); // held (extrapolate neither)
}

/// Scattered 2-D data sampled from the affine g = 3 + 2x − y: the look-up passes through the data
/// points and reproduces the affine function between them.
#[test]
fn ungridded_two_dimensions_reproduces_affine_data() {
    let g = |x: f64, y: f64| 3.0 + 2.0 * x - y;
    let pts = [
        (0.0, 0.0),
        (1.0, 0.2),
        (0.3, 1.0),
        (1.2, 1.1),
        (0.6, 0.5),
        (2.0, -0.5),
    ];
    let dp: String = pts
        .iter()
        .map(|&(x, y)| format!("<dataPoint>{x} {y} {}</dataPoint>", g(x, y)))
        .collect();
    let m = model(&format!(
        r#"<function name="U2"><independentVarRef varID="x"/><independentVarRef varID="y"/>
    <dependentVarRef varID="f"/><functionDefn><ungriddedTableDef>{dp}</ungriddedTableDef></functionDefn></function>"#
    ));
    for &(x, y) in &pts {
        assert_eq!(at(&m, x, y, 0.0), g(x, y));
    }
    for &(x, y) in &[(0.5, 0.5), (1.0, 1.0), (0.1, 0.05)] {
        assert!((at(&m, x, y, 0.0) - g(x, y)).abs() < 1e-9);
    }
}

/// minValue/maxValue limit the final value of computed and free variables (DAVE-ML 2.0
/// variableDef: "a one- or two-sided limiter function downstream of any specified calculation,
/// input signal, or initial value").
#[test]
fn variable_limits() {
    let xml = r#"<DAVEfunc xmlns="http://daveml.org/2010/DAVEML">
  <variableDef name="u" varID="u" units="nd" minValue="0.5"><isInput/></variableDef>
  <variableDef name="v" varID="v" units="nd" minValue="-5" maxValue="8">
    <calculation><math><apply><times/><cn>10</cn><ci>u</ci></apply></math></calculation>
    <isOutput/></variableDef>
</DAVEfunc>"#;
    let m = Model::from_str(xml, "limits.dml").unwrap();
    let (u, v) = (
        m.slot_by_var_id("u").unwrap(),
        m.slot_by_var_id("v").unwrap(),
    );
    let mut ws = m.workspace();
    ws.set(u, 0.0);
    m.evaluate(&mut ws).unwrap();
    assert_eq!(ws.get(u), 0.5); // input limited in place
    assert_eq!(ws.get(v), 5.0); // 10·0.5
    ws.set(u, 0.7);
    m.evaluate(&mut ws).unwrap();
    assert_eq!(ws.get(v), 7.0); // inside the limits
    ws.set(u, 0.9);
    m.evaluate(&mut ws).unwrap();
    assert_eq!(ws.get(v), 8.0); // 9 limited to 8
}

/// `Model::data_range` and `held_inputs`: where the tables stop responding to an input (the
/// DAVE-ML semantics above: held outside the breakpoints unless extrapolated, limited by
/// `min`/`max`), hand-derived from the breakpoints [0, 10] and [0, 2].
#[test]
fn the_data_range_is_where_the_tables_respond() {
    let m = bilinear("", "");
    let (sx, sy) = (
        m.slot_by_var_id("x").unwrap(),
        m.slot_by_var_id("y").unwrap(),
    );
    assert_eq!(m.data_range(sx), (0.0, 10.0));
    assert_eq!(m.data_range(sy), (0.0, 2.0));
    // Extrapolated above, with a max limit: responds up to the limit; held below 0.
    let m = bilinear(r#"extrapolate="max" max="25""#, r#"extrapolate="both""#);
    assert_eq!(m.data_range(sx), (0.0, 25.0));
    assert_eq!(m.data_range(sy), (f64::NEG_INFINITY, f64::INFINITY));
    // A min limit inside the breakpoints narrows the range.
    let m = bilinear(r#"min="2""#, "");
    assert_eq!(m.data_range(sx), (2.0, 10.0));
    // An input no table reads is never held.
    assert_eq!(
        m.data_range(m.slot_by_var_id("z").unwrap()),
        (f64::NEG_INFINITY, f64::INFINITY)
    );
    let held = |x: f64, y: f64| {
        let m = bilinear("", "");
        let mut ws = m.workspace();
        ws.set(sx, x);
        ws.set(sy, y);
        m.evaluate(&mut ws).unwrap();
        m.held_inputs(&ws)
            .into_iter()
            .map(|h| (h.slot, h.value, h.lo, h.hi))
            .collect::<Vec<_>>()
    };
    assert!(held(10.0, 0.0).is_empty(), "the end breakpoints are inside");
    assert_eq!(held(12.0, 1.0), vec![(sx, 12.0, 0.0, 10.0)]);
    assert_eq!(
        held(-1.0, 3.0),
        vec![(sx, -1.0, 0.0, 10.0), (sy, 3.0, 0.0, 2.0)]
    );
}
