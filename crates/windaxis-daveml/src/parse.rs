//! XML → intermediate representation. Nothing here is resolved: references are still strings.

use roxmltree::{Document, Node};

use crate::error::{DavemlError, Location};
use crate::expr::{BinOp, Expr, UnOp};

/// Deepest MathML nesting accepted (guards the recursive descent against hostile input).
const MAX_EXPR_DEPTH: usize = 200;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Extrapolate {
    Neither,
    Min,
    Max,
    Both,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub(crate) enum Interpolate {
    Linear,
    /// Nearest breakpoint; an exact mid-point goes to the upper one.
    Discrete,
    /// Hold the value of the breakpoint at or below the input.
    Floor,
    /// Take the value of the breakpoint at or above the input.
    Ceiling,
}

pub(crate) struct RawVar {
    pub var_id: String,
    pub name: String,
    pub units: String,
    pub sign: Option<String>,
    pub description: String,
    pub initial_value: Option<f64>,
    pub min_value: Option<f64>,
    pub max_value: Option<f64>,
    pub is_input: bool,
    pub is_control: bool,
    pub is_disturbance: bool,
    pub is_state: bool,
    pub is_state_deriv: bool,
    pub is_output: bool,
    pub is_std_aiaa: bool,
    pub calculation: Option<Expr>,
    pub at: Location,
}

pub(crate) struct RawBreakpoints {
    pub bp_id: String,
    pub values: Vec<f64>,
    pub at: Location,
}

pub(crate) enum BpSource {
    Ref { bp_id: String, at: Location },
    Inline(Vec<f64>),
}

pub(crate) struct RawGridded {
    pub gt_id: Option<String>,
    pub bps: Vec<BpSource>,
    pub data: Vec<f64>,
    pub at: Location,
}

pub(crate) struct RawUngridded {
    pub ut_id: Option<String>,
    /// Each point: one coordinate per independent variable, then the dependent value.
    pub points: Vec<(Vec<f64>, Location)>,
    pub at: Location,
}

pub(crate) enum TableSource {
    /// Index into `RawFile::gridded`.
    Gridded(usize),
    GriddedRef {
        gt_id: String,
        at: Location,
    },
    /// Index into `RawFile::ungridded`.
    Ungridded(usize),
    UngriddedRef {
        ut_id: String,
        at: Location,
    },
}

pub(crate) struct RawIndep {
    pub var_id: String,
    pub min: Option<f64>,
    pub max: Option<f64>,
    pub extrapolate: Extrapolate,
    pub interpolate: Interpolate,
    pub at: Location,
}

pub(crate) struct RawFunction {
    pub name: String,
    pub inputs: Vec<RawIndep>,
    pub output_var: String,
    pub output_at: Location,
    pub table: TableSource,
    pub at: Location,
}

pub(crate) struct RawSignal {
    /// `signalName`, `signalID` or `varID`, whichever is present.
    pub id: String,
    /// True when the signal was named by `signalName` (the S-119 `name`), false for a varID.
    pub by_name: bool,
    pub units: Option<String>,
    pub value: f64,
    pub tol: Option<f64>,
}

pub(crate) struct RawCheck {
    pub name: String,
    pub inputs: Vec<RawSignal>,
    pub internal: Vec<RawSignal>,
    pub outputs: Vec<RawSignal>,
}

#[derive(Default)]
pub(crate) struct RawFile {
    pub header_name: Option<String>,
    pub vars: Vec<RawVar>,
    pub bps: Vec<RawBreakpoints>,
    pub gridded: Vec<RawGridded>,
    pub ungridded: Vec<RawUngridded>,
    pub functions: Vec<RawFunction>,
    pub checks: Vec<RawCheck>,
    pub warnings: Vec<String>,
}

pub(crate) struct Ctx<'a, 'i> {
    pub file: &'a str,
    pub doc: &'a Document<'i>,
    /// Byte offset of the start of every line (roxmltree's `text_pos_at` rescans the text from
    /// the start on each call, which is quadratic over a file).
    line_starts: Vec<usize>,
    /// Last computed (byte offset, line index, column in chars): locations are mostly asked
    /// for in document order, so columns are counted incrementally, which keeps files written
    /// on one very long line linear too.
    cursor: std::cell::Cell<(usize, usize, usize)>,
}

impl<'a, 'i> Ctx<'a, 'i> {
    pub fn new(file: &'a str, doc: &'a Document<'i>) -> Self {
        let text = doc.input_text();
        let mut line_starts = vec![0];
        line_starts.extend(text.match_indices('\n').map(|(i, _)| i + 1));
        Ctx {
            file,
            doc,
            line_starts,
            cursor: std::cell::Cell::new((0, 0, 0)),
        }
    }

    pub fn loc(&self, node: Node) -> Location {
        let pos = node.range().start;
        let line = self.line_starts.partition_point(|&s| s <= pos).max(1) - 1;
        let text = self.doc.input_text();
        let (cpos, cline, ccol) = self.cursor.get();
        let (from, col0) = if cline == line && cpos <= pos {
            (cpos, ccol)
        } else {
            (self.line_starts[line], 0)
        };
        let column = col0
            + text
                .get(from..pos)
                .map_or(pos - from, |s| s.chars().count());
        self.cursor.set((pos, line, column));
        Location {
            file: self.file.to_string(),
            line: line as u32 + 1,
            column: column as u32 + 1,
        }
    }

    fn structure(&self, node: Node, id: Option<&str>, reason: impl Into<String>) -> DavemlError {
        DavemlError::Structure {
            at: self.loc(node),
            element: node.tag_name().name().to_string(),
            id: id.map(str::to_string),
            reason: reason.into(),
        }
    }

    fn unsupported(&self, node: Node, id: Option<&str>, feature: impl Into<String>) -> DavemlError {
        DavemlError::Unsupported {
            at: self.loc(node),
            element: node.tag_name().name().to_string(),
            id: id.map(str::to_string),
            feature: feature.into(),
        }
    }

    fn bad_number(
        &self,
        node: Node,
        id: Option<&str>,
        text: &str,
        reason: impl Into<String>,
    ) -> DavemlError {
        DavemlError::BadNumber {
            at: self.loc(node),
            element: node.tag_name().name().to_string(),
            id: id.map(str::to_string),
            text: text.to_string(),
            reason: reason.into(),
        }
    }

    fn required_attr<'n>(
        &self,
        node: Node<'n, '_>,
        attr: &str,
        id: Option<&str>,
    ) -> Result<&'n str, DavemlError> {
        node.attribute(attr).ok_or_else(|| {
            self.structure(node, id, format!("missing mandatory attribute {attr:?}"))
        })
    }
}

/// Element children only (no text, comments, processing instructions).
pub(crate) fn elements<'a, 'i>(node: Node<'a, 'i>) -> impl Iterator<Item = Node<'a, 'i>> {
    node.children().filter(Node::is_element)
}

fn child<'a, 'i>(node: Node<'a, 'i>, name: &str) -> Option<Node<'a, 'i>> {
    elements(node).find(|c| c.tag_name().name() == name)
}

/// All text below `node` (comments skipped), text nodes separated by a space so that a comment
/// between two numbers does not glue them together.
pub(crate) fn text_of(node: Node) -> String {
    let mut s = String::new();
    for t in node.descendants().filter(Node::is_text) {
        if let Some(x) = t.text() {
            s.push_str(x);
            s.push(' ');
        }
    }
    s
}

/// Why a text is not a strict number (the reason inside a [`DavemlError::BadNumber`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
pub(crate) enum NumberError {
    #[error("empty")]
    Empty,
    #[error("not a decimal number")]
    NotDecimal,
    #[error("not finite")]
    NotFinite,
}

/// Strict number: a decimal floating-point literal, finite.
pub(crate) fn parse_f64_strict(text: &str) -> Result<f64, NumberError> {
    let t = text.trim();
    if t.is_empty() {
        return Err(NumberError::Empty);
    }
    // Rust accepts "inf", "NaN", "infinity"; S-119 data must be finite numbers.
    if !t
        .bytes()
        .all(|b| b.is_ascii_digit() || matches!(b, b'.' | b'-' | b'+' | b'e' | b'E'))
    {
        return Err(NumberError::NotDecimal);
    }
    let v: f64 = t.parse().map_err(|_| NumberError::NotDecimal)?;
    if !v.is_finite() {
        return Err(NumberError::NotFinite);
    }
    Ok(v)
}

/// A comma- and/or white-space-separated list of numbers.
fn parse_list(ctx: &Ctx, node: Node, id: Option<&str>) -> Result<Vec<f64>, DavemlError> {
    let text = text_of(node);
    let mut out = Vec::new();
    for tok in text
        .split(|c: char| c == ',' || c.is_whitespace())
        .filter(|t| !t.is_empty())
    {
        let v = parse_f64_strict(tok)
            .map_err(|reason| ctx.bad_number(node, id, tok, format!("in number list: {reason}")))?;
        out.push(v);
    }
    Ok(out)
}

fn num_attr_strict(
    ctx: &Ctx,
    node: Node,
    attr: &str,
    id: Option<&str>,
) -> Result<Option<f64>, DavemlError> {
    match node.attribute(attr) {
        None => Ok(None),
        Some(text) => parse_f64_strict(text).map(Some).map_err(|reason| {
            ctx.bad_number(node, id, text, format!("attribute {attr}: {reason}"))
        }),
    }
}

/// `initialValue`, `minValue`, `maxValue`: a number, or — a quirk of
/// orbital_sphere_inertia.dml, which writes `initialValue="(2/5)&#960;"` — a constant arithmetic
/// expression over numbers, `π`/`pi`, `+ - * /` and parentheses (juxtaposition multiplies).
/// Such expressions are evaluated and reported in the model's warnings.
fn num_attr_lenient(
    ctx: &Ctx,
    node: Node,
    attr: &str,
    id: &str,
    warnings: &mut Vec<String>,
) -> Result<Option<f64>, DavemlError> {
    let Some(text) = node.attribute(attr) else {
        return Ok(None);
    };
    match parse_f64_strict(text) {
        Ok(v) => Ok(Some(v)),
        Err(strict_reason) => match const_arith(text) {
            Some(v) if v.is_finite() => {
                warnings.push(format!(
                    "{}: variableDef {id:?}: {attr}={text:?} is an arithmetic expression, not a \
                     number; evaluated to {v}",
                    ctx.loc(node)
                ));
                Ok(Some(v))
            }
            _ => Err(ctx.bad_number(
                node,
                Some(id),
                text,
                format!("attribute {attr}: {strict_reason}"),
            )),
        },
    }
}

/// Tiny recursive-descent evaluator for constant arithmetic (see [`num_attr_lenient`]).
fn const_arith(text: &str) -> Option<f64> {
    struct P<'a> {
        s: &'a [u8],
        i: usize,
    }
    impl P<'_> {
        fn ws(&mut self) {
            while self.i < self.s.len() && self.s[self.i].is_ascii_whitespace() {
                self.i += 1;
            }
        }
        fn peek(&mut self) -> Option<u8> {
            self.ws();
            self.s.get(self.i).copied()
        }
        fn starts_factor(&mut self) -> bool {
            match self.peek() {
                Some(c) => c.is_ascii_digit() || c == b'.' || c == b'(' || c == 0xCF || c == b'p',
                None => false,
            }
        }
        fn expr(&mut self, depth: u32) -> Option<f64> {
            if depth > 64 {
                return None;
            }
            let mut v = self.term(depth)?;
            loop {
                match self.peek() {
                    Some(b'+') => {
                        self.i += 1;
                        v += self.term(depth)?;
                    }
                    Some(b'-') => {
                        self.i += 1;
                        v -= self.term(depth)?;
                    }
                    _ => return Some(v),
                }
            }
        }
        fn term(&mut self, depth: u32) -> Option<f64> {
            let mut v = self.factor(depth)?;
            loop {
                match self.peek() {
                    Some(b'*') => {
                        self.i += 1;
                        v *= self.factor(depth)?;
                    }
                    Some(b'/') => {
                        self.i += 1;
                        v /= self.factor(depth)?;
                    }
                    _ if self.starts_factor() => v *= self.factor(depth)?,
                    _ => return Some(v),
                }
            }
        }
        fn factor(&mut self, depth: u32) -> Option<f64> {
            match self.peek()? {
                b'-' => {
                    self.i += 1;
                    Some(-self.factor(depth + 1)?)
                }
                b'+' => {
                    self.i += 1;
                    self.factor(depth + 1)
                }
                b'(' => {
                    self.i += 1;
                    let v = self.expr(depth + 1)?;
                    if self.peek()? != b')' {
                        return None;
                    }
                    self.i += 1;
                    Some(v)
                }
                // U+03C0 GREEK SMALL LETTER PI is 0xCF 0x80 in UTF-8.
                0xCF if self.s.get(self.i + 1) == Some(&0x80) => {
                    self.i += 2;
                    Some(std::f64::consts::PI)
                }
                b'p' if self.s.get(self.i + 1) == Some(&b'i') => {
                    self.i += 2;
                    Some(std::f64::consts::PI)
                }
                c if c.is_ascii_digit() || c == b'.' => {
                    let start = self.i;
                    while self.i < self.s.len()
                        && (self.s[self.i].is_ascii_digit() || self.s[self.i] == b'.')
                    {
                        self.i += 1;
                    }
                    if self.i < self.s.len() && matches!(self.s[self.i], b'e' | b'E') {
                        let save = self.i;
                        self.i += 1;
                        if self.i < self.s.len() && matches!(self.s[self.i], b'+' | b'-') {
                            self.i += 1;
                        }
                        let ds = self.i;
                        while self.i < self.s.len() && self.s[self.i].is_ascii_digit() {
                            self.i += 1;
                        }
                        if self.i == ds {
                            self.i = save;
                        }
                    }
                    std::str::from_utf8(&self.s[start..self.i])
                        .ok()?
                        .parse()
                        .ok()
                }
                _ => None,
            }
        }
    }
    let mut p = P {
        s: text.as_bytes(),
        i: 0,
    };
    let v = p.expr(0)?;
    p.ws();
    if p.i == p.s.len() { Some(v) } else { None }
}

/// Parse a whole DAVE-ML document.
pub(crate) fn parse_document(ctx: &Ctx) -> Result<RawFile, DavemlError> {
    let root = ctx.doc.root_element();
    if root.tag_name().name() != "DAVEfunc" {
        return Err(ctx.structure(
            root,
            None,
            "root element must be <DAVEfunc> (this is not a DAVE-ML file)",
        ));
    }
    let mut file = RawFile::default();
    for node in elements(root) {
        match node.tag_name().name() {
            "fileHeader" => file.header_name = node.attribute("name").map(str::to_string),
            "variableDef" => {
                let v = parse_variable(ctx, node, &mut file.warnings)?;
                file.vars.push(v);
            }
            "breakpointDef" => {
                let bp_id = ctx.required_attr(node, "bpID", None)?.to_string();
                let vals = child(node, "bpVals")
                    .ok_or_else(|| ctx.structure(node, Some(&bp_id), "missing <bpVals>"))?;
                let values = parse_list(ctx, vals, Some(&bp_id))?;
                file.bps.push(RawBreakpoints {
                    bp_id,
                    values,
                    at: ctx.loc(node),
                });
            }
            "griddedTableDef" => {
                let t = parse_gridded(ctx, node)?;
                file.gridded.push(t);
            }
            "ungriddedTableDef" => {
                let t = parse_ungridded(ctx, node)?;
                file.ungridded.push(t);
            }
            "function" => {
                let f = parse_function(ctx, node, &mut file)?;
                file.functions.push(f);
            }
            "checkData" => {
                for shot in elements(node) {
                    match shot.tag_name().name() {
                        "staticShot" => file.checks.push(parse_static_shot(ctx, shot)?),
                        "provenance" | "provenanceRef" | "description" => {}
                        other => {
                            return Err(ctx.unsupported(
                                shot,
                                None,
                                format!("<{other}> in <checkData> (only staticShot is read)"),
                            ));
                        }
                    }
                }
            }
            "provenance" | "provenanceDef" | "description" => {}
            other => {
                return Err(ctx.unsupported(
                    node,
                    None,
                    format!("top-level element <{other}> is not part of DAVE-ML 2.0 DAVEfunc"),
                ));
            }
        }
    }
    Ok(file)
}

fn parse_variable(
    ctx: &Ctx,
    node: Node,
    warnings: &mut Vec<String>,
) -> Result<RawVar, DavemlError> {
    let var_id = ctx.required_attr(node, "varID", None)?.trim().to_string();
    if var_id.is_empty() {
        return Err(ctx.structure(node, None, "empty varID"));
    }
    let id = Some(var_id.as_str());
    let name = ctx.required_attr(node, "name", id)?.to_string();
    // S-119 makes `units` mandatory; several real files omit it on flags, so accept absence as
    // dimensionless.
    let units = node.attribute("units").unwrap_or("").to_string();
    let initial_value = num_attr_lenient(ctx, node, "initialValue", &var_id, warnings)?;
    let min_value = num_attr_lenient(ctx, node, "minValue", &var_id, warnings)?;
    let max_value = num_attr_lenient(ctx, node, "maxValue", &var_id, warnings)?;
    if let (Some(lo), Some(hi)) = (min_value, max_value)
        && lo > hi
    {
        return Err(ctx.structure(
            node,
            id,
            format!("minValue {lo} is greater than maxValue {hi}"),
        ));
    }
    let mut v = RawVar {
        var_id: var_id.clone(),
        name,
        units,
        sign: node.attribute("sign").map(str::to_string),
        description: String::new(),
        initial_value,
        min_value,
        max_value,
        is_input: false,
        is_control: false,
        is_disturbance: false,
        is_state: false,
        is_state_deriv: false,
        is_output: false,
        is_std_aiaa: false,
        calculation: None,
        at: ctx.loc(node),
    };
    for c in elements(node) {
        match c.tag_name().name() {
            "description" => {
                v.description = text_of(c).split_whitespace().collect::<Vec<_>>().join(" ")
            }
            "isInput" => v.is_input = true,
            "isControl" => v.is_control = true,
            "isDisturbance" => v.is_disturbance = true,
            "isState" => v.is_state = true,
            "isStateDeriv" => v.is_state_deriv = true,
            "isOutput" => v.is_output = true,
            "isStdAIAA" => v.is_std_aiaa = true,
            "provenance" | "provenanceRef" | "uncertainty" => {}
            "calculation" => {
                if v.calculation.is_some() {
                    return Err(ctx.structure(c, id, "more than one <calculation>"));
                }
                let math = child(c, "math")
                    .ok_or_else(|| ctx.structure(c, id, "<calculation> without <math>"))?;
                let mut exprs = elements(math);
                let first = exprs
                    .next()
                    .ok_or_else(|| ctx.structure(math, id, "empty <math>"))?;
                if let Some(extra) = exprs.next() {
                    return Err(ctx.structure(
                        extra,
                        id,
                        "<math> must contain exactly one expression",
                    ));
                }
                v.calculation = Some(parse_expr(ctx, first, &var_id, 0)?);
            }
            other => {
                return Err(ctx.unsupported(c, id, format!("<{other}> inside <variableDef>")));
            }
        }
    }
    Ok(v)
}

fn parse_gridded(ctx: &Ctx, node: Node) -> Result<RawGridded, DavemlError> {
    let gt_id = node.attribute("gtID").map(str::to_string);
    let id = gt_id.as_deref().or(node.attribute("name"));
    let refs = child(node, "breakpointRefs")
        .ok_or_else(|| ctx.structure(node, id, "missing <breakpointRefs>"))?;
    let mut bps = Vec::new();
    for r in elements(refs) {
        if r.tag_name().name() != "bpRef" {
            return Err(ctx.structure(r, id, "only <bpRef> may appear in <breakpointRefs>"));
        }
        bps.push(BpSource::Ref {
            bp_id: ctx.required_attr(r, "bpID", id)?.to_string(),
            at: ctx.loc(r),
        });
    }
    let table =
        child(node, "dataTable").ok_or_else(|| ctx.structure(node, id, "missing <dataTable>"))?;
    let data = parse_list(ctx, table, id)?;
    Ok(RawGridded {
        gt_id,
        bps,
        data,
        at: ctx.loc(node),
    })
}

fn parse_ungridded(ctx: &Ctx, node: Node) -> Result<RawUngridded, DavemlError> {
    let ut_id = node.attribute("utID").map(str::to_string);
    let id = ut_id.as_deref().or(node.attribute("name"));
    let mut points = Vec::new();
    for p in elements(node).filter(|c| c.tag_name().name() == "dataPoint") {
        points.push((parse_list(ctx, p, id)?, ctx.loc(p)));
    }
    if points.is_empty() {
        return Err(ctx.structure(node, id, "ungriddedTableDef without <dataPoint>"));
    }
    Ok(RawUngridded {
        ut_id,
        points,
        at: ctx.loc(node),
    })
}

fn parse_extrapolate(ctx: &Ctx, node: Node, id: &str) -> Result<Extrapolate, DavemlError> {
    Ok(match node.attribute("extrapolate").map(str::trim) {
        None | Some("neither") => Extrapolate::Neither,
        Some("min") => Extrapolate::Min,
        Some("max") => Extrapolate::Max,
        Some("both") => Extrapolate::Both,
        Some(other) => {
            return Err(ctx.structure(
                node,
                Some(id),
                format!("extrapolate={other:?} is not one of neither, min, max, both"),
            ));
        }
    })
}

fn parse_interpolate(ctx: &Ctx, node: Node, id: &str) -> Result<Interpolate, DavemlError> {
    Ok(match node.attribute("interpolate").map(str::trim) {
        None | Some("linear") => Interpolate::Linear,
        Some("discrete") => Interpolate::Discrete,
        Some("floor") => Interpolate::Floor,
        Some("ceiling") => Interpolate::Ceiling,
        Some(s @ ("quadraticSpline" | "cubicSpline")) => {
            return Err(ctx.unsupported(node, Some(id), format!("interpolate={s:?}")));
        }
        Some(other) => {
            return Err(ctx.structure(
                node,
                Some(id),
                format!(
                    "interpolate={other:?} is not one of discrete, floor, ceiling, linear, \
                     quadraticSpline, cubicSpline"
                ),
            ));
        }
    })
}

fn parse_function(ctx: &Ctx, node: Node, file: &mut RawFile) -> Result<RawFunction, DavemlError> {
    let name = node.attribute("name").unwrap_or("").to_string();
    let fid = name.as_str();
    let mut inputs = Vec::new();
    let mut output: Option<(String, Location)> = None;
    let mut table: Option<TableSource> = None;
    // Simple form: independentVarPts + dependentVarPts.
    let mut simple_bps: Vec<Vec<f64>> = Vec::new();
    let mut simple_data: Option<Vec<f64>> = None;
    for c in elements(node) {
        match c.tag_name().name() {
            "description" | "provenance" | "provenanceRef" => {}
            "independentVarRef" | "independentVarPts" => {
                let var_id = ctx.required_attr(c, "varID", Some(fid))?.trim().to_string();
                let (min, max) = if c.tag_name().name() == "independentVarRef" {
                    (
                        num_attr_strict(ctx, c, "min", Some(fid))?,
                        num_attr_strict(ctx, c, "max", Some(fid))?,
                    )
                } else {
                    simple_bps.push(parse_list(ctx, c, Some(fid))?);
                    (None, None)
                };
                inputs.push(RawIndep {
                    extrapolate: parse_extrapolate(ctx, c, fid)?,
                    interpolate: parse_interpolate(ctx, c, fid)?,
                    var_id,
                    min,
                    max,
                    at: ctx.loc(c),
                });
            }
            "dependentVarRef" | "dependentVarPts" => {
                if output.is_some() {
                    return Err(ctx.structure(c, Some(fid), "more than one dependent variable"));
                }
                let var_id = ctx.required_attr(c, "varID", Some(fid))?.trim().to_string();
                if c.tag_name().name() == "dependentVarPts" {
                    simple_data = Some(parse_list(ctx, c, Some(fid))?);
                }
                output = Some((var_id, ctx.loc(c)));
            }
            "functionDefn" => {
                for t in elements(c) {
                    let src = match t.tag_name().name() {
                        "griddedTableDef" => {
                            file.gridded.push(parse_gridded(ctx, t)?);
                            TableSource::Gridded(file.gridded.len() - 1)
                        }
                        "griddedTableRef" => TableSource::GriddedRef {
                            gt_id: ctx.required_attr(t, "gtID", Some(fid))?.to_string(),
                            at: ctx.loc(t),
                        },
                        "ungriddedTableDef" => {
                            file.ungridded.push(parse_ungridded(ctx, t)?);
                            TableSource::Ungridded(file.ungridded.len() - 1)
                        }
                        "ungriddedTableRef" => TableSource::UngriddedRef {
                            ut_id: ctx.required_attr(t, "utID", Some(fid))?.to_string(),
                            at: ctx.loc(t),
                        },
                        "description" | "provenance" | "provenanceRef" => continue,
                        other => {
                            return Err(ctx.unsupported(
                                t,
                                Some(fid),
                                format!("<{other}> inside <functionDefn>"),
                            ));
                        }
                    };
                    if table.is_some() {
                        return Err(ctx.structure(
                            t,
                            Some(fid),
                            "more than one table in <functionDefn>",
                        ));
                    }
                    table = Some(src);
                }
            }
            other => {
                return Err(ctx.unsupported(c, Some(fid), format!("<{other}> inside <function>")));
            }
        }
    }
    let (output_var, output_at) = output
        .ok_or_else(|| ctx.structure(node, Some(fid), "function without a dependent variable"))?;
    if inputs.is_empty() {
        return Err(ctx.structure(node, Some(fid), "function without an independent variable"));
    }
    let table = match (table, simple_data) {
        (Some(t), None) => t,
        (None, Some(data)) => {
            if simple_bps.len() != inputs.len() {
                return Err(ctx.structure(
                    node,
                    Some(fid),
                    "dependentVarPts requires every independent variable to be an \
                     independentVarPts",
                ));
            }
            file.gridded.push(RawGridded {
                gt_id: None,
                bps: simple_bps.into_iter().map(BpSource::Inline).collect(),
                data,
                at: ctx.loc(node),
            });
            TableSource::Gridded(file.gridded.len() - 1)
        }
        (Some(_), Some(_)) => {
            return Err(ctx.structure(
                node,
                Some(fid),
                "function has both dependentVarPts and a functionDefn",
            ));
        }
        (None, None) => {
            return Err(ctx.structure(
                node,
                Some(fid),
                "function has neither a functionDefn nor dependentVarPts",
            ));
        }
    };
    Ok(RawFunction {
        name,
        inputs,
        output_var,
        output_at,
        table,
        at: ctx.loc(node),
    })
}

fn parse_signals(ctx: &Ctx, node: Node, shot: &str) -> Result<Vec<RawSignal>, DavemlError> {
    let mut out = Vec::new();
    for s in elements(node) {
        if s.tag_name().name() != "signal" {
            continue;
        }
        let mut id: Option<(String, bool)> = None;
        let mut units = None;
        let mut value = None;
        let mut tol = None;
        for c in elements(s) {
            let text = text_of(c);
            match c.tag_name().name() {
                "signalName" => id = Some((text.trim().to_string(), true)),
                "signalID" | "varID" => id = Some((text.trim().to_string(), false)),
                "signalUnits" => units = Some(text.trim().to_string()),
                "signalValue" => {
                    value = Some(parse_f64_strict(&text).map_err(|r| {
                        ctx.bad_number(c, Some(shot), &text, format!("signalValue: {r}"))
                    })?)
                }
                "tol" => {
                    tol =
                        Some(parse_f64_strict(&text).map_err(|r| {
                            ctx.bad_number(c, Some(shot), &text, format!("tol: {r}"))
                        })?)
                }
                _ => {}
            }
        }
        let (id, by_name) = id.ok_or_else(|| {
            ctx.structure(
                s,
                Some(shot),
                "signal without signalName, signalID or varID",
            )
        })?;
        let value =
            value.ok_or_else(|| ctx.structure(s, Some(shot), "signal without signalValue"))?;
        out.push(RawSignal {
            id,
            by_name,
            units,
            value,
            tol,
        });
    }
    Ok(out)
}

fn parse_static_shot(ctx: &Ctx, node: Node) -> Result<RawCheck, DavemlError> {
    let name = node.attribute("name").unwrap_or("").to_string();
    let mut check = RawCheck {
        name: name.clone(),
        inputs: Vec::new(),
        internal: Vec::new(),
        outputs: Vec::new(),
    };
    for c in elements(node) {
        match c.tag_name().name() {
            "checkInputs" => check.inputs = parse_signals(ctx, c, &name)?,
            "internalValues" => check.internal.extend(parse_signals(ctx, c, &name)?),
            "checkOutputs" => check.outputs = parse_signals(ctx, c, &name)?,
            _ => {}
        }
    }
    Ok(check)
}

// ---------------------------------------------------------------------------------------------
// MathML 2 content markup
// ---------------------------------------------------------------------------------------------

fn parse_expr(ctx: &Ctx, node: Node, var_id: &str, depth: usize) -> Result<Expr, DavemlError> {
    let id = Some(var_id);
    if depth > MAX_EXPR_DEPTH {
        return Err(ctx.structure(
            node,
            id,
            format!("MathML nested deeper than {MAX_EXPR_DEPTH} levels"),
        ));
    }
    match node.tag_name().name() {
        "ci" => {
            let name = text_of(node).trim().to_string();
            if name.is_empty() {
                return Err(ctx.structure(node, id, "empty <ci>"));
            }
            Ok(Expr::Var {
                id: name,
                at: ctx.loc(node),
            })
        }
        "cn" => parse_cn(ctx, node, var_id).map(Expr::Const),
        "pi" => Ok(Expr::Const(std::f64::consts::PI)),
        "exponentiale" => Ok(Expr::Const(std::f64::consts::E)),
        "eulergamma" => Ok(Expr::Const(0.577_215_664_901_532_9)),
        "true" => Ok(Expr::Const(1.0)),
        "false" => Ok(Expr::Const(0.0)),
        "infinity" => Ok(Expr::Const(f64::INFINITY)),
        "piecewise" => parse_piecewise(ctx, node, var_id, depth),
        "semantics" => {
            let first = elements(node)
                .next()
                .ok_or_else(|| ctx.structure(node, id, "empty <semantics>"))?;
            parse_expr(ctx, first, var_id, depth + 1)
        }
        "apply" => parse_apply(ctx, node, var_id, depth),
        other => Err(ctx.unsupported(node, id, format!("MathML element <{other}>"))),
    }
}

fn parse_cn(ctx: &Ctx, node: Node, var_id: &str) -> Result<f64, DavemlError> {
    let id = Some(var_id);
    // Split the text at <sep/> (e-notation, rational).
    let mut parts: Vec<String> = vec![String::new()];
    for c in node.children() {
        if c.is_text() {
            if let (Some(t), Some(last)) = (c.text(), parts.last_mut()) {
                last.push_str(t);
            }
        } else if c.is_element() {
            if c.tag_name().name() == "sep" {
                parts.push(String::new());
            } else {
                return Err(ctx.structure(c, id, "unexpected element inside <cn>"));
            }
        }
    }
    let ty = node.attribute("type").map(str::trim).unwrap_or("real");
    let bad = |text: &str, reason: String| ctx.bad_number(node, id, text, reason);
    let strict = |text: &str| parse_f64_strict(text).map_err(|r| bad(text, format!("<cn>: {r}")));
    let whole = parts.join(" ");
    match ty {
        "real" | "double" | "integer" if parts.len() == 1 => {
            if let Some(base) = node.attribute("base").map(str::trim)
                && base != "10"
            {
                let radix: u32 = base
                    .parse()
                    .ok()
                    .filter(|r| (2..=36).contains(r))
                    .ok_or_else(|| bad(base, "<cn base>: not an integer 2..36".into()))?;
                let t = whole.trim();
                return i64::from_str_radix(t, radix)
                    .map(|v| v as f64)
                    .map_err(|_| bad(t, format!("<cn>: not an integer in base {radix}")));
            }
            strict(&whole)
        }
        "e-notation" if parts.len() == 2 => {
            let m = parts[0].trim();
            let e = parts[1].trim();
            strict(m)?;
            if e.is_empty() || e.parse::<i32>().is_err() {
                return Err(bad(
                    e,
                    "<cn type=\"e-notation\">: exponent is not an integer".into(),
                ));
            }
            strict(&format!("{m}e{e}"))
        }
        "rational" if parts.len() == 2 => {
            let n = strict(&parts[0])?;
            let d = strict(&parts[1])?;
            if d == 0.0 {
                return Err(bad(
                    &whole,
                    "<cn type=\"rational\">: zero denominator".into(),
                ));
            }
            Ok(n / d)
        }
        "constant" => match whole.trim() {
            "π" | "pi" => Ok(std::f64::consts::PI),
            "ⅇ" | "e" => Ok(std::f64::consts::E),
            t => Err(ctx.unsupported(node, id, format!("<cn type=\"constant\"> {t:?}"))),
        },
        "real" | "double" | "integer" | "e-notation" | "rational" => Err(bad(
            &whole,
            format!("<cn type={ty:?}>: wrong number of <sep/>-separated parts"),
        )),
        other => Err(ctx.unsupported(node, id, format!("<cn type={other:?}>"))),
    }
}

fn parse_piecewise(ctx: &Ctx, node: Node, var_id: &str, depth: usize) -> Result<Expr, DavemlError> {
    let id = Some(var_id);
    let mut pieces = Vec::new();
    let mut otherwise = None;
    for c in elements(node) {
        match c.tag_name().name() {
            "piece" => {
                let kids: Vec<Node> = elements(c).collect();
                if kids.len() != 2 {
                    return Err(ctx.structure(
                        c,
                        id,
                        format!(
                            "<piece> needs a value and a condition, found {} elements",
                            kids.len()
                        ),
                    ));
                }
                let value = parse_expr(ctx, kids[0], var_id, depth + 1)?;
                let cond = parse_expr(ctx, kids[1], var_id, depth + 1)?;
                pieces.push((value, cond));
            }
            "otherwise" => {
                if otherwise.is_some() {
                    return Err(ctx.structure(c, id, "more than one <otherwise>"));
                }
                let kids: Vec<Node> = elements(c).collect();
                if kids.len() != 1 {
                    return Err(ctx.structure(c, id, "<otherwise> needs exactly one value"));
                }
                otherwise = Some(Box::new(parse_expr(ctx, kids[0], var_id, depth + 1)?));
            }
            other => {
                return Err(ctx.structure(c, id, format!("<{other}> inside <piecewise>")));
            }
        }
    }
    if pieces.is_empty() && otherwise.is_none() {
        return Err(ctx.structure(node, id, "empty <piecewise>"));
    }
    Ok(Expr::Piecewise { pieces, otherwise })
}

fn parse_apply(ctx: &Ctx, node: Node, var_id: &str, depth: usize) -> Result<Expr, DavemlError> {
    let id = Some(var_id);
    let mut kids = elements(node);
    let op = kids
        .next()
        .ok_or_else(|| ctx.structure(node, id, "empty <apply>"))?;
    let mut degree: Option<Expr> = None;
    let mut logbase: Option<Expr> = None;
    let mut args = Vec::new();
    for k in kids {
        match k.tag_name().name() {
            "degree" | "logbase" => {
                let inner = elements(k)
                    .next()
                    .ok_or_else(|| ctx.structure(k, id, "empty qualifier"))?;
                let e = parse_expr(ctx, inner, var_id, depth + 1)?;
                if k.tag_name().name() == "degree" {
                    degree = Some(e);
                } else {
                    logbase = Some(e);
                }
            }
            _ => args.push(parse_expr(ctx, k, var_id, depth + 1)?),
        }
    }
    let opname = op.tag_name().name();
    let oc = OpCtx {
        ctx,
        op,
        id,
        opname,
    };
    let arity = |n: usize, ok: bool, what: &str| oc.arity(n, ok, what);
    let unary = |u: UnOp, args: Vec<Expr>| oc.unary(u, args);
    let binary = |b: BinOp, args: Vec<Expr>| oc.binary(b, args);
    let fold = |b: BinOp, args: Vec<Expr>, empty: Option<f64>| oc.fold(b, args, empty);
    // Relations are n-ary chains in MathML 2: a < b < c means (a < b) and (b < c).
    let chain = |b: BinOp, args: Vec<Expr>| -> Result<Expr, DavemlError> {
        oc.arity(args.len(), args.len() >= 2, "at least 2")?;
        let mut terms = Vec::new();
        for w in args.windows(2) {
            terms.push(Expr::Bin(b, Box::new(w[0].clone()), Box::new(w[1].clone())));
        }
        oc.fold(BinOp::And, terms, None)
    };
    if degree.is_some() && opname != "root" {
        return Err(ctx.structure(
            op,
            id,
            format!("<degree> is only valid with <root>, not <{opname}>"),
        ));
    }
    if logbase.is_some() && opname != "log" {
        return Err(ctx.structure(
            op,
            id,
            format!("<logbase> is only valid with <log>, not <{opname}>"),
        ));
    }
    match opname {
        "plus" => fold(BinOp::Add, args, Some(0.0)),
        "times" => fold(BinOp::Mul, args, Some(1.0)),
        "minus" => match args.len() {
            1 => unary(UnOp::Neg, args),
            _ => binary(BinOp::Sub, args),
        },
        "divide" => binary(BinOp::Div, args),
        "power" => binary(BinOp::Pow, args),
        "quotient" => binary(BinOp::Quotient, args),
        "rem" => binary(BinOp::Rem, args),
        "max" => fold(BinOp::Max, args, None),
        "min" => fold(BinOp::Min, args, None),
        "abs" => unary(UnOp::Abs, args),
        "floor" => unary(UnOp::Floor, args),
        "ceiling" => unary(UnOp::Ceil, args),
        "sin" => unary(UnOp::Sin, args),
        "cos" => unary(UnOp::Cos, args),
        "tan" => unary(UnOp::Tan, args),
        "sec" => unary(UnOp::Sec, args),
        "csc" => unary(UnOp::Csc, args),
        "cot" => unary(UnOp::Cot, args),
        "arcsin" => unary(UnOp::Asin, args),
        "arccos" => unary(UnOp::Acos, args),
        "arctan" => unary(UnOp::Atan, args),
        "sinh" => unary(UnOp::Sinh, args),
        "cosh" => unary(UnOp::Cosh, args),
        "tanh" => unary(UnOp::Tanh, args),
        "arcsinh" => unary(UnOp::Asinh, args),
        "arccosh" => unary(UnOp::Acosh, args),
        "arctanh" => unary(UnOp::Atanh, args),
        "exp" => unary(UnOp::Exp, args),
        "ln" => unary(UnOp::Ln, args),
        "log" => match logbase {
            None => unary(UnOp::Log10, args),
            Some(b) => {
                arity(args.len(), args.len() == 1, "1")?;
                let x = args
                    .into_iter()
                    .next()
                    .ok_or_else(|| ctx.structure(op, id, "missing argument"))?;
                Ok(Expr::Bin(BinOp::Log, Box::new(b), Box::new(x)))
            }
        },
        "root" => {
            arity(args.len(), args.len() == 1, "1")?;
            let x = args
                .into_iter()
                .next()
                .ok_or_else(|| ctx.structure(op, id, "missing argument"))?;
            Ok(match degree {
                None => Expr::Un(UnOp::Sqrt, Box::new(x)),
                Some(n) => Expr::Bin(BinOp::Root, Box::new(x), Box::new(n)),
            })
        }
        "eq" => chain(BinOp::Eq, args),
        "neq" => binary(BinOp::Neq, args),
        "gt" => chain(BinOp::Gt, args),
        "geq" => chain(BinOp::Geq, args),
        "lt" => chain(BinOp::Lt, args),
        "leq" => chain(BinOp::Leq, args),
        "and" => fold(BinOp::And, args, Some(1.0)),
        "or" => fold(BinOp::Or, args, Some(0.0)),
        "xor" => fold(BinOp::Xor, args, Some(0.0)),
        "not" => unary(UnOp::Not, args),
        "piecewise" => {
            // DAVE-ML files wrap piecewise in an apply: <apply><piecewise>...</piecewise></apply>.
            if !args.is_empty() {
                return Err(ctx.structure(op, id, "<apply><piecewise> takes no arguments"));
            }
            parse_piecewise(ctx, op, var_id, depth + 1)
        }
        "csymbol" => {
            let text = text_of(op).trim().to_string();
            let url = op.attribute("definitionURL").unwrap_or("");
            if text == "atan2" || url.ends_with("#atan2") {
                binary(BinOp::Atan2, args)
            } else {
                Err(ctx.unsupported(
                    op,
                    id,
                    format!(
                        "csymbol {text:?} (definitionURL {url:?}); only atan2 is defined by DAVE-ML"
                    ),
                ))
            }
        }
        other => Err(ctx.unsupported(op, id, format!("MathML operator <{other}>"))),
    }
}

struct OpCtx<'c, 'a, 'i, 'n> {
    ctx: &'c Ctx<'a, 'i>,
    op: Node<'n, 'i>,
    id: Option<&'c str>,
    opname: &'n str,
}

impl OpCtx<'_, '_, '_, '_> {
    fn arity(&self, n: usize, ok: bool, what: &str) -> Result<(), DavemlError> {
        if ok {
            Ok(())
        } else {
            Err(self.ctx.structure(
                self.op,
                self.id,
                format!("<{}> takes {what} argument(s), found {n}", self.opname),
            ))
        }
    }

    fn unary(&self, u: UnOp, args: Vec<Expr>) -> Result<Expr, DavemlError> {
        self.arity(args.len(), args.len() == 1, "1")?;
        match args.into_iter().next() {
            Some(a) => Ok(Expr::Un(u, Box::new(a))),
            None => Err(self.ctx.structure(self.op, self.id, "missing argument")),
        }
    }

    fn binary(&self, b: BinOp, args: Vec<Expr>) -> Result<Expr, DavemlError> {
        self.arity(args.len(), args.len() == 2, "2")?;
        let mut it = args.into_iter();
        match (it.next(), it.next()) {
            (Some(x), Some(y)) => Ok(Expr::Bin(b, Box::new(x), Box::new(y))),
            _ => Err(self.ctx.structure(self.op, self.id, "missing argument")),
        }
    }

    /// Left fold of an n-ary operator; `empty` is its value with no argument.
    fn fold(&self, b: BinOp, args: Vec<Expr>, empty: Option<f64>) -> Result<Expr, DavemlError> {
        let mut it = args.into_iter();
        let Some(first) = it.next() else {
            return empty.map(Expr::Const).ok_or_else(|| {
                self.ctx.structure(
                    self.op,
                    self.id,
                    format!("<{}> needs at least one argument", self.opname),
                )
            });
        };
        Ok(it.fold(first, |acc, x| Expr::Bin(b, Box::new(acc), Box::new(x))))
    }
}
