//! `nesc`: trajectory tables of NASA's NESC 6-DOF check cases (NASA/TM-2015-218675): reading the
//! reference CSVs, writing ours in the same format, and comparing ours with the references.
//!
//! - [`read_reference_csv`] / [`parse_csv`]: a CSV (one header row with the NESC column names, then
//!   one row per sample) as a [`Table`]. The traps of the reference files
//!   (../shared/nesc/README.md) are handled: every SIM has its own header (columns are looked up
//!   by name), SIM 05 repeats `feVelocity_ft_s_Z` as a trailing column (accepted only when equal
//!   to the first one, then dropped), SIM 03 has no attitude columns (a column is simply absent),
//!   a blank or `NaN` cell is a missing value (stored as NaN, never compared as a number).
//! - [`write_csv`]: a [`Table`] in the same format, shortest round-trip decimals (read back
//!   exactly).
//! - [`compare`]: for each variable of ours that a reference has, the max abs difference from each
//!   reference, the consensus references' mutual spread, the tolerance `max(spread, floor)` and a
//!   [`Verdict`], as a [`CaseReport`] (plain text via [`CaseReport::to_text`], JSON via serde).
//!
//! Samples are matched by time, never interpolated: two samples are the same instant when their
//! times agree within [`time_tolerance_s`]. SIM 05 stored its time in single precision
//! (0.009999999776… for 0.01) but its values belong to the nominal instants: interpolating at the
//! stored times would add |v|·δt (7e-4 ft of altitude in case 1, where the consensus spread is 3e-6 ft).
//! Interpolating between 0.1 s samples would add curvature errors (a·h²/8 ≈ 0.04 ft for a falling
//! sphere), above the 0.01 ft floor; so only common instants are compared.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::io::Write;
use std::path::Path;

use serde::Serialize;

use crate::error::FileError;

/// The name of the time column (seconds) in every NESC CSV.
pub const TIME_COLUMN: &str = "time";

/// The consensus references of the NESC report: their mutual spread is the bar.
pub const CONSENSUS_LABELS: [&str; 3] = ["SIM 04", "SIM 05", "SIM 06"];

/// A problem reading, writing or comparing NESC tables.
#[derive(Debug, thiserror::Error)]
pub enum NescError {
    /// A CSV that cannot be read: `FILE:LINE:COLUMN: COLUMN-NAME: REASON` (line and character
    /// column 1-based; 0 when the file itself could not be read).
    #[error(transparent)]
    File(#[from] FileError),
    /// A table that is not a valid trajectory (built in code, not read from a file).
    #[error("invalid table: {0}")]
    Table(String),
    /// The writer failed.
    #[error("writing the CSV: {0}")]
    Io(#[from] std::io::Error),
}

/// A trajectory: a time column and named value columns of the same length.
///
/// `values[c][i]` is column `columns[c]` at `time_s[i]`. Times are finite and strictly
/// increasing; a missing value is NaN (a blank cell in the CSV). Column names are the NESC names
/// with their units (`altitudeMsl_ft`, `eulerAngle_deg_Yaw`), without the time column.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Table {
    pub columns: Vec<String>,
    pub time_s: Vec<f64>,
    pub values: Vec<Vec<f64>>,
}

impl Table {
    /// An empty table with these value columns.
    pub fn new(columns: Vec<String>) -> Table {
        let values = vec![Vec::new(); columns.len()];
        Table {
            columns,
            time_s: Vec::new(),
            values,
        }
    }

    /// Appends one sample. `row` holds one value per column, in column order.
    ///
    /// # Panics
    /// If `row.len()` differs from the number of columns (a programming error, not data).
    pub fn push_row(&mut self, time_s: f64, row: &[f64]) {
        assert_eq!(row.len(), self.columns.len(), "one value per column");
        self.time_s.push(time_s);
        for (column, v) in self.values.iter_mut().zip(row) {
            column.push(*v);
        }
    }

    /// The number of samples.
    pub fn len(&self) -> usize {
        self.time_s.len()
    }

    pub fn is_empty(&self) -> bool {
        self.time_s.is_empty()
    }

    pub fn column_index(&self, name: &str) -> Option<usize> {
        self.columns.iter().position(|c| c == name)
    }

    /// The values of column `name` (one per sample), if the table has it.
    pub fn column(&self, name: &str) -> Option<&[f64]> {
        self.column_index(name).map(|c| self.values[c].as_slice())
    }

    /// Checks the invariants (shape, unique non-empty names, increasing finite times).
    pub fn check(&self) -> Result<(), NescError> {
        let bad = |reason: String| Err(NescError::Table(reason));
        if self.values.len() != self.columns.len() {
            return bad(format!(
                "{} columns named but {} value columns",
                self.columns.len(),
                self.values.len()
            ));
        }
        for (c, name) in self.columns.iter().enumerate() {
            if name.trim().is_empty() || name.contains(',') || name == TIME_COLUMN {
                return bad(format!("column {} has an invalid name `{name}`", c + 1));
            }
            if self.columns[..c].contains(name) {
                return bad(format!("column `{name}` appears twice"));
            }
            if self.values[c].len() != self.time_s.len() {
                return bad(format!(
                    "column `{name}` has {} values for {} times",
                    self.values[c].len(),
                    self.time_s.len()
                ));
            }
        }
        for (i, t) in self.time_s.iter().enumerate() {
            if !t.is_finite() {
                return bad(format!("time {t} at sample {i} is not finite"));
            }
            if i > 0 && *t <= self.time_s[i - 1] {
                return bad(format!(
                    "time {t} at sample {i} is not after {}",
                    self.time_s[i - 1]
                ));
            }
        }
        Ok(())
    }
}

/// A reference trajectory and its label (`SIM 04`).
#[derive(Debug, Clone, PartialEq)]
pub struct Reference {
    pub label: String,
    pub table: Table,
}

impl Reference {
    /// Reads a reference CSV, labelled by its file name ([`label_for`]).
    pub fn read(path: &Path) -> Result<Reference, NescError> {
        Ok(Reference {
            label: label_for(path),
            table: read_reference_csv(path)?,
        })
    }

    /// One of SIM 04, 05, 06, whose mutual spread is the bar.
    pub fn is_consensus(&self) -> bool {
        is_consensus(&self.label)
    }
}

fn is_consensus(label: &str) -> bool {
    CONSENSUS_LABELS.contains(&label)
}

/// The label of a reference file: `Atmos_01_sim_04.csv` → `SIM 04`; any other name → its stem.
pub fn label_for(path: &Path) -> String {
    let stem = path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    match stem.to_ascii_lowercase().rfind("_sim_") {
        Some(i) if !stem[i + 5..].is_empty() => format!("SIM {}", &stem[i + 5..]),
        _ => stem,
    }
}

/// Reads a NESC CSV file.
pub fn read_reference_csv(path: &Path) -> Result<Table, NescError> {
    let file = path.display().to_string();
    let text = std::fs::read_to_string(path)
        .map_err(|e| FileError::unpositioned(&file, "", format!("cannot read: {e}")))?;
    parse_csv(&file, &text)
}

/// Parses the text of a NESC CSV; `file` names it in errors.
pub fn parse_csv(file: &str, text: &str) -> Result<Table, NescError> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let err = |line: usize, column: usize, field: &str, reason: String| {
        NescError::File(FileError {
            file: file.to_owned(),
            line,
            column,
            field: field.to_owned(),
            reason,
        })
    };
    let mut lines = text
        .lines()
        .enumerate()
        .map(|(i, l)| (i + 1, l))
        .filter(|(_, l)| !l.trim().is_empty());
    let Some((header_line, header)) = lines.next() else {
        return Err(err(1, 1, "", "the file is empty (no header row)".into()));
    };
    let names: Vec<(usize, &str)> = cells(header)
        .map(|(col, cell)| (col, cell.trim().trim_matches('"')))
        .collect();
    // What each field of a row becomes.
    enum Field {
        Time,
        Value(usize),
        /// A repeated column: checked against the first occurrence (field index), then dropped.
        Repeat(usize),
    }
    let mut fields = Vec::with_capacity(names.len());
    let mut columns: Vec<String> = Vec::new();
    let mut time_field = None;
    for (f, &(col, name)) in names.iter().enumerate() {
        if name.is_empty() {
            return Err(err(
                header_line,
                col,
                "",
                format!("column {} of the header has no name", f + 1),
            ));
        }
        if let Some(first) = names[..f].iter().position(|(_, n)| *n == name) {
            fields.push(Field::Repeat(first));
        } else if name == TIME_COLUMN {
            time_field = Some(f);
            fields.push(Field::Time);
        } else {
            fields.push(Field::Value(columns.len()));
            columns.push(name.to_owned());
        }
    }
    let Some(time_field) = time_field else {
        return Err(err(
            header_line,
            1,
            "",
            format!("the header has no `{TIME_COLUMN}` column"),
        ));
    };
    let mut table = Table::new(columns);
    let mut raw = vec![0.0; names.len()];
    for (line, row) in lines {
        let mut n = 0;
        for (f, (col, cell)) in cells(row).enumerate() {
            n += 1;
            let Some(&(_, name)) = names.get(f) else {
                continue;
            };
            let cell = cell.trim();
            let v = if cell.is_empty() || cell.eq_ignore_ascii_case("nan") {
                f64::NAN
            } else {
                match cell.parse::<f64>() {
                    Ok(v) if v.is_finite() => v,
                    Ok(_) => {
                        return Err(err(line, col, name, format!("`{cell}` is not finite")));
                    }
                    Err(_) => {
                        return Err(err(line, col, name, format!("`{cell}` is not a number")));
                    }
                }
            };
            if f == time_field {
                if v.is_nan() {
                    return Err(err(line, col, name, "the time is missing".into()));
                }
                if let Some(&previous) = table.time_s.last()
                    && v <= previous
                {
                    return Err(err(
                        line,
                        col,
                        name,
                        format!("time {v} is not after the previous row's {previous}"),
                    ));
                }
            }
            if let Field::Repeat(first) = fields[f] {
                let w = raw[first];
                if !(v == w || (v.is_nan() && w.is_nan())) {
                    return Err(err(
                        line,
                        col,
                        name,
                        format!(
                            "repeats column {} `{name}` but differs from it: {v} vs {w}",
                            first + 1
                        ),
                    ));
                }
            }
            raw[f] = v;
        }
        if n != names.len() {
            return Err(err(
                line,
                1,
                "",
                format!("{n} fields, but the header has {}", names.len()),
            ));
        }
        table.time_s.push(raw[time_field]);
        for (f, field) in fields.iter().enumerate() {
            if let Field::Value(c) = field {
                table.values[*c].push(raw[f]);
            }
        }
    }
    Ok(table)
}

/// The comma-separated cells of a line with the 1-based character column where each starts.
fn cells(line: &str) -> impl Iterator<Item = (usize, &str)> {
    let mut column = 1;
    line.split(',').map(move |cell| {
        let at = column;
        column += cell.chars().count() + 1;
        (at, cell)
    })
}

/// Writes `table` as a NESC CSV: a header `time,<columns>` and one row per sample, every value in
/// its shortest decimal that reads back to the same f64; a missing (NaN) value as a blank cell.
/// Infinite values are refused.
pub fn write_csv<W: Write>(table: &Table, mut writer: W) -> Result<(), NescError> {
    table.check()?;
    for (c, column) in table.values.iter().enumerate() {
        if let Some(i) = column.iter().position(|v| v.is_infinite()) {
            return Err(NescError::Table(format!(
                "column `{}` is {} at time {} s",
                table.columns[c], column[i], table.time_s[i]
            )));
        }
    }
    let mut line = String::from(TIME_COLUMN);
    for name in &table.columns {
        line.push(',');
        line.push_str(name);
    }
    line.push('\n');
    writer.write_all(line.as_bytes())?;
    for (i, t) in table.time_s.iter().enumerate() {
        line.clear();
        // `{:?}` is Rust's shortest round-trip representation (`0.1`, `2.0955646325459316e7`).
        write!(line, "{t:?}").expect("writing to a String");
        for column in &table.values {
            line.push(',');
            if !column[i].is_nan() {
                write!(line, "{:?}", column[i]).expect("writing to a String");
            }
        }
        line.push('\n');
        writer.write_all(line.as_bytes())?;
    }
    writer.flush()?;
    Ok(())
}

/// Unit tokens of the NESC column names (the part after the quantity, joined by `/`).
const UNIT_TOKENS: [&str; 14] = [
    "ft", "ft2", "ft3", "s", "s2", "min", "h", "deg", "rad", "lbf", "ftlbf", "slug", "dgR", "nmi",
];

/// Vector-component suffixes of the NESC column names.
const COMPONENTS: [&str; 9] = ["X", "Y", "Z", "Roll", "Pitch", "Yaw", "L", "M", "N"];

/// The units in a NESC column name: `feVelocity_ft_s_X` → `ft/s`, `aero_bodyMoment_ftlbf_L` →
/// `ftlbf`, `airDensity_slug_ft3` → `slug/ft3`, `mach` → `` (none), `time` → `s`.
pub fn units_of(name: &str) -> String {
    if name == TIME_COLUMN {
        return "s".into();
    }
    let mut tokens: Vec<&str> = name.split('_').collect();
    if tokens.len() > 2 && COMPONENTS.contains(tokens.last().unwrap_or(&"")) {
        tokens.pop();
    }
    // The first token is the quantity (or a prefix such as `aero`); units are the tail of known
    // unit tokens.
    let start = tokens
        .iter()
        .rposition(|t| !UNIT_TOKENS.contains(t))
        .map_or(1, |i| i + 1);
    tokens[start..].join("/")
}

/// Angle columns (units `deg`: Euler angles, longitude, latitude) are compared modulo 360°.
pub fn is_angle(name: &str) -> bool {
    units_of(name) == "deg"
}

/// `a − b`, wrapped to [−180, 180) for angles.
pub fn difference_of(name_is_angle: bool, a: f64, b: f64) -> f64 {
    let d = a - b;
    if name_is_angle {
        (d + 180.0).rem_euclid(360.0) - 180.0
    } else {
        d
    }
}

/// Two sample times are the same instant within this tolerance: 1e-6 relative (at least 1e-6 s).
/// SIM 05's single-precision times are off by at most half an f32 ulp (6e-8 relative), SIM 06's
/// accumulated times by 1.4e-11 s at 30 s; samples are ≥ 0.01 s apart, so no two instants of one
/// table fall within the tolerance of the same time for runs up to 2 000 s.
pub fn time_tolerance_s(t: f64) -> f64 {
    1e-6 * t.abs().max(1.0)
}

/// The largest difference of one column between two tables, over their common instants.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Difference {
    /// |a − b| (angles wrapped) at its largest; `None` when no instant was compared.
    pub max_abs_diff: Option<f64>,
    /// The time of `a` where it occurs.
    pub at_time_s: Option<f64>,
    /// Common instants where both have a value.
    pub samples: usize,
    /// Common instants where `b` has a value but `a` has not (NaN).
    pub missing: usize,
}

/// The max abs difference of column `name` of `a` from that of `b` over the instants they share
/// (matched by time within [`time_tolerance_s`]); `None` if either lacks the column. Instants where
/// `b` has no value are skipped; those where only `a` lacks one are counted as `missing`.
pub fn difference(a: &Table, b: &Table, name: &str) -> Option<Difference> {
    let (va, vb) = (a.column(name)?, b.column(name)?);
    let angle = is_angle(name);
    let mut out = Difference {
        max_abs_diff: None,
        at_time_s: None,
        samples: 0,
        missing: 0,
    };
    let (mut i, mut j) = (0, 0);
    while i < a.time_s.len() && j < b.time_s.len() {
        let (ta, tb) = (a.time_s[i], b.time_s[j]);
        if (ta - tb).abs() <= time_tolerance_s(ta) {
            if !vb[j].is_nan() {
                if va[i].is_nan() {
                    out.missing += 1;
                } else {
                    out.samples += 1;
                    let d = difference_of(angle, va[i], vb[j]).abs();
                    // An infinite value of ours (or inf − inf) is recorded, never skipped.
                    if out.max_abs_diff.is_none_or(|m| d > m || d.is_nan()) {
                        out.max_abs_diff = Some(d);
                        out.at_time_s = Some(ta);
                    }
                }
            }
            i += 1;
            j += 1;
        } else if ta < tb {
            i += 1;
        } else {
            j += 1;
        }
    }
    Some(out)
}

/// 0.01 ft of arc on the WGS-84 equator (a = 20 925 646.32546 ft), in degrees: the latitude and
/// longitude floor, the horizontal counterpart of the 0.01 ft altitude floor.
pub const LAT_LON_FLOOR_DEG: f64 = 0.01 / 20_925_646.325_46 * (180.0 / std::f64::consts::PI);

/// The floor of the tolerance of a column (in its units), below which the references' spread is
/// not taken as the bar.
///
/// Issue #6 sets altitude 0.01 ft, angles 0.01°, body rates 0.001 °/s, velocities 0.01 ft/s; they
/// apply to every column of the same units (positions in ft, speed of sound in ft/s). The others
/// are those floors in other units, or the change they cause rounded up to a power of ten:
///
/// | column | floor | why |
/// |---|---|---|
/// | `latitude_deg`, `longitude_deg` | 2.74e-8 deg | 0.01 ft of arc on the equator ([`LAT_LON_FLOOR_DEG`]) |
/// | `altitudeRateWrtMsl_ft_min` | 0.6 ft/min | 0.01 ft/s |
/// | `trueAirspeed_nmi_h` | 0.005925 nmi/h | 0.01 ft/s (1 nmi = 6 076.115 ft) |
/// | `mach` | 1e-5 | 0.01 ft/s at the speed of sound (≈ 1 000 ft/s) |
/// | `localGravity_ft_s2` | 1e-7 ft/s² | gradient 2g/r ≈ 3.1e-6 s⁻² times 0.01 ft |
/// | `airDensity_slug_ft3` | 1e-9 slug/ft³ | dρ/dh ≈ 7e-8 slug/ft⁴ at sea level times 0.01 ft |
/// | `ambientPressure_lbf_ft2` | 1e-3 lbf/ft² | dp/dh = ρg ≈ 0.077 lbf/ft³ times 0.01 ft |
/// | `ambientTemperature_dgR` | 1e-4 °R | lapse 3.6e-3 °R/ft times 0.01 ft |
/// | `dynamicPressure_lbf_ft2` | 0.01 lbf/ft² | ρV·0.01 ft/s at the F-16 trim (0.0099) |
/// | forces (lbf), moments (ft·lbf) | 1e-3 | drag change of the cannonball (case 9) for 0.01 ft/s |
/// | anything else | 0 | the spread alone (give a floor in [`Floors::overrides`]) |
pub fn default_floor(name: &str) -> f64 {
    match name {
        "latitude_deg" | "longitude_deg" => return LAT_LON_FLOOR_DEG,
        "mach" => return 1e-5,
        "dynamicPressure_lbf_ft2" => return 0.01,
        _ => {}
    }
    match units_of(name).as_str() {
        "ft" | "ft/s" | "deg" => 0.01,
        "deg/s" => 0.001,
        "ft/min" => 0.6,
        "nmi/h" => 0.01 * 3600.0 / 6076.115,
        "ft/s2" => 1e-7,
        "slug/ft3" => 1e-9,
        "lbf/ft2" => 1e-3,
        "dgR" => 1e-4,
        "lbf" | "ftlbf" => 1e-3,
        _ => 0.0,
    }
}

/// How tolerances are formed: tolerance = max((1 + `spread_margin`) · spread, floor), the floor
/// [`default_floor`] unless overridden by column name.
#[derive(Debug, Clone, PartialEq, Default, Serialize)]
pub struct Floors {
    pub overrides: BTreeMap<String, f64>,
    /// Relative margin on the spread (0: the spread itself is the bar). A simulator that agrees
    /// with one consensus reference to δ can be up to spread + δ from another; the margin states
    /// how much of that a scenario accepts.
    pub spread_margin: f64,
}

impl Floors {
    pub fn floor(&self, name: &str) -> f64 {
        self.overrides
            .get(name)
            .copied()
            .unwrap_or_else(|| default_floor(name))
    }
}

/// The difference of ours from one reference, for one variable.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ReferenceDifference {
    pub label: String,
    /// A consensus reference (SIM 04/05/06): judged against the tolerance.
    pub consensus: bool,
    #[serde(flatten)]
    pub difference: Difference,
}

/// The largest difference between two consensus references, for one variable.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Spread {
    pub max_abs_diff: f64,
    pub at_time_s: f64,
    /// The two references' labels.
    pub between: [String; 2],
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Verdict {
    /// Within the tolerance of every consensus reference that has the variable.
    Pass,
    /// Beyond it for one of them, or not comparable (no common instant, or values missing in ours).
    Fail,
    /// No consensus reference has the variable: shown, not judged.
    NotJudged,
}

/// One variable of a check case.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct VariableReport {
    pub name: String,
    pub units: String,
    /// In the order the references were given; only those that have the variable.
    pub per_reference: Vec<ReferenceDifference>,
    /// `None` with fewer than two consensus references having the variable.
    pub spread: Option<Spread>,
    pub floor: f64,
    /// max((1 + margin) · spread, floor).
    pub tolerance: f64,
    pub verdict: Verdict,
}

impl VariableReport {
    pub fn pass(&self) -> bool {
        self.verdict == Verdict::Pass
    }
}

/// A reference as used by a report.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ReferenceInfo {
    pub label: String,
    pub consensus: bool,
    pub samples: usize,
    /// First and last time.
    pub span_s: Option<(f64, f64)>,
}

/// Ours against the references, variable by variable.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CaseReport {
    pub references: Vec<ReferenceInfo>,
    /// In the order of our columns; those a reference has.
    pub variables: Vec<VariableReport>,
    /// Our columns no reference has.
    pub not_in_references: Vec<String>,
    /// Columns of a consensus reference that we lack.
    pub not_in_ours: Vec<String>,
}

/// Compares `ours` with each reference, column by column (see the module documentation).
///
/// The spread of a variable is the largest [`difference`] over pairs of consensus references;
/// its tolerance `max(spread, floor)`; its verdict [`Verdict::Pass`] when, for every consensus
/// reference with the variable, some instant was compared, ours has a value at every compared
/// instant and the max abs difference is within the tolerance.
pub fn compare(
    ours: &Table,
    references: &[Reference],
    floors: &Floors,
) -> Result<CaseReport, NescError> {
    ours.check()?;
    for r in references {
        r.table
            .check()
            .map_err(|e| NescError::Table(format!("reference {}: {e}", r.label)))?;
    }
    let consensus: Vec<&Reference> = references.iter().filter(|r| r.is_consensus()).collect();
    let mut variables = Vec::new();
    let mut not_in_references = Vec::new();
    for name in &ours.columns {
        let per_reference: Vec<ReferenceDifference> = references
            .iter()
            .filter_map(|r| {
                difference(ours, &r.table, name).map(|difference| ReferenceDifference {
                    label: r.label.clone(),
                    consensus: r.is_consensus(),
                    difference,
                })
            })
            .collect();
        if per_reference.is_empty() {
            not_in_references.push(name.clone());
            continue;
        }
        let mut spread: Option<Spread> = None;
        for (k, a) in consensus.iter().enumerate() {
            for b in &consensus[k + 1..] {
                let Some(d) = difference(&a.table, &b.table, name) else {
                    continue;
                };
                if let (Some(m), Some(t)) = (d.max_abs_diff, d.at_time_s)
                    && spread.as_ref().is_none_or(|s| m > s.max_abs_diff)
                {
                    spread = Some(Spread {
                        max_abs_diff: m,
                        at_time_s: t,
                        between: [a.label.clone(), b.label.clone()],
                    });
                }
            }
        }
        let floor = floors.floor(name);
        let tolerance = spread.as_ref().map_or(floor, |s| {
            (s.max_abs_diff * (1.0 + floors.spread_margin)).max(floor)
        });
        let judged: Vec<&ReferenceDifference> =
            per_reference.iter().filter(|r| r.consensus).collect();
        let verdict = if judged.is_empty() {
            Verdict::NotJudged
        } else if judged.iter().all(|r| {
            r.difference.missing == 0 && r.difference.max_abs_diff.is_some_and(|d| d <= tolerance)
        }) {
            Verdict::Pass
        } else {
            Verdict::Fail
        };
        variables.push(VariableReport {
            name: name.clone(),
            units: units_of(name),
            per_reference,
            spread,
            floor,
            tolerance,
            verdict,
        });
    }
    let mut not_in_ours: Vec<String> = Vec::new();
    for r in &consensus {
        for c in &r.table.columns {
            if ours.column_index(c).is_none() && !not_in_ours.contains(c) {
                not_in_ours.push(c.clone());
            }
        }
    }
    let references = references
        .iter()
        .map(|r| ReferenceInfo {
            label: r.label.clone(),
            consensus: r.is_consensus(),
            samples: r.table.len(),
            span_s: r
                .table
                .time_s
                .first()
                .zip(r.table.time_s.last())
                .map(|(a, b)| (*a, *b)),
        })
        .collect();
    Ok(CaseReport {
        references,
        variables,
        not_in_references,
        not_in_ours,
    })
}

impl CaseReport {
    /// At least one variable judged, and none failed.
    pub fn passed(&self) -> bool {
        self.variables.iter().any(VariableReport::pass)
            && !self.variables.iter().any(|v| v.verdict == Verdict::Fail)
    }

    /// The report as an aligned plain-text table: variable, units, max |ours − reference| and the
    /// time of it for each reference, spread, tolerance, verdict; then notes.
    pub fn to_text(&self) -> String {
        let mut header: Vec<String> = vec!["variable".into(), "units".into()];
        for r in &self.references {
            header.push(format!("{}{}", r.label, if r.consensus { "*" } else { "" }));
        }
        header.extend(["spread".into(), "tolerance".into(), "verdict".into()]);
        let mut rows = vec![header];
        for v in &self.variables {
            let mut row = vec![
                v.name.clone(),
                if v.units.is_empty() {
                    "-".into()
                } else {
                    v.units.clone()
                },
            ];
            for r in &self.references {
                let cell = match v.per_reference.iter().find(|d| d.label == r.label) {
                    None => "-".into(),
                    Some(d) => difference_cell(&d.difference),
                };
                row.push(cell);
            }
            row.push(
                v.spread
                    .as_ref()
                    .map_or("-".into(), |s| format!("{:.3e}", s.max_abs_diff)),
            );
            row.push(format!("{:.3e}", v.tolerance));
            row.push(
                match v.verdict {
                    Verdict::Pass => "pass",
                    Verdict::Fail => "FAIL",
                    Verdict::NotJudged => "-",
                }
                .into(),
            );
            rows.push(row);
        }
        let widths: Vec<usize> = (0..rows[0].len())
            .map(|c| rows.iter().map(|r| r[c].chars().count()).max().unwrap_or(0))
            .collect();
        let mut out = String::new();
        for row in &rows {
            let mut line = String::new();
            for (c, cell) in row.iter().enumerate() {
                let pad = widths[c] - cell.chars().count();
                // Text left-aligned, numbers right-aligned.
                if c < 2 {
                    line.push_str(cell);
                    line.extend(std::iter::repeat_n(' ', pad + 2));
                } else {
                    line.extend(std::iter::repeat_n(' ', pad));
                    line.push_str(cell);
                    line.push_str("  ");
                }
            }
            out.push_str(line.trim_end());
            out.push('\n');
        }
        out.push_str(
            "cells: max |ours - reference| @ its time (s), over the instants both have; \
             * consensus reference (judged)\n\
             spread: max difference between consensus references; tolerance = max((1 + margin) spread, floor)\n",
        );
        if !self.not_in_references.is_empty() {
            let _ = writeln!(
                out,
                "in no reference: {}",
                self.not_in_references.join(", ")
            );
        }
        if !self.not_in_ours.is_empty() {
            let _ = writeln!(
                out,
                "in a consensus reference, not ours: {}",
                self.not_in_ours.join(", ")
            );
        }
        let verdict = if self.passed() {
            "pass"
        } else if self.variables.iter().any(|v| v.verdict == Verdict::Fail) {
            "FAIL"
        } else {
            "FAIL (no variable judged: no consensus reference has our columns)"
        };
        let _ = writeln!(out, "verdict: {verdict}");
        out
    }
}

fn difference_cell(d: &Difference) -> String {
    let mut cell = match (d.max_abs_diff, d.at_time_s) {
        (Some(m), Some(t)) => format!("{m:.3e} @ {t:.2}"),
        _ => "no common instant".into(),
    };
    if d.missing > 0 {
        let _ = write!(cell, " ({} missing)", d.missing);
    }
    cell
}

#[cfg(test)]
mod tests {
    use super::*;

    fn table(columns: &[&str], rows: &[(f64, &[f64])]) -> Table {
        let mut t = Table::new(columns.iter().map(|c| c.to_string()).collect());
        for (time, row) in rows {
            t.push_row(*time, row);
        }
        t
    }

    #[test]
    fn angles_wrap_to_the_shorter_way_round() {
        // 359.99° and 0.01° are 0.02° apart, not 359.98°.
        assert!((difference_of(true, 359.99, 0.01) + 0.02).abs() < 1e-9);
        assert!((difference_of(true, 0.01, 359.99) - 0.02).abs() < 1e-9);
        assert_eq!(difference_of(true, -179.0, 179.0), 2.0);
        assert_eq!(difference_of(false, 359.99, 0.01), 359.99 - 0.01);
        let a = table(
            &["eulerAngle_deg_Yaw", "longitude_deg"],
            &[(0.0, &[359.99, -179.995])],
        );
        let b = table(
            &["eulerAngle_deg_Yaw", "longitude_deg"],
            &[(0.0, &[0.01, 179.995])],
        );
        let yaw = difference(&a, &b, "eulerAngle_deg_Yaw").unwrap();
        assert!((yaw.max_abs_diff.unwrap() - 0.02).abs() < 1e-9);
        let lon = difference(&a, &b, "longitude_deg").unwrap();
        assert!((lon.max_abs_diff.unwrap() - 0.01).abs() < 1e-9);
    }

    #[test]
    fn units_come_from_the_names() {
        assert_eq!(units_of("feVelocity_ft_s_X"), "ft/s");
        assert_eq!(units_of("altitudeMsl_ft"), "ft");
        assert_eq!(units_of("eulerAngle_deg_Roll"), "deg");
        assert_eq!(units_of("bodyAngularRateWrtEi_deg_s_Yaw"), "deg/s");
        assert_eq!(units_of("aero_bodyForce_lbf_Y"), "lbf");
        assert_eq!(units_of("aero_bodyMoment_ftlbf_N"), "ftlbf");
        assert_eq!(units_of("airDensity_slug_ft3"), "slug/ft3");
        assert_eq!(units_of("localGravity_ft_s2"), "ft/s2");
        assert_eq!(units_of("altitudeRateWrtMsl_ft_min"), "ft/min");
        assert_eq!(units_of("trueAirspeed_nmi_h"), "nmi/h");
        assert_eq!(units_of("ambientTemperature_dgR"), "dgR");
        assert_eq!(units_of("mach"), "");
        assert!(is_angle("latitude_deg") && !is_angle("altitudeMsl_ft"));
        assert_eq!(default_floor("altitudeMsl_ft"), 0.01);
        assert_eq!(default_floor("bodyAngularRateWrtEi_deg_s_Pitch"), 0.001);
        assert_eq!(default_floor("feVelocity_ft_s_Z"), 0.01);
        assert_eq!(default_floor("eulerAngle_deg_Pitch"), 0.01);
        // 0.01 ft / 20 925 646 ft = 4.779e-10 rad = 2.738e-8 deg.
        assert!((LAT_LON_FLOOR_DEG - 2.738e-8).abs() < 1e-11);
    }

    #[test]
    fn labels_come_from_the_file_names() {
        assert_eq!(label_for(Path::new("d/Atmos_01_sim_04.csv")), "SIM 04");
        assert_eq!(label_for(Path::new("Atmos_13p1_sim_05.csv")), "SIM 05");
        assert_eq!(label_for(Path::new("ours.csv")), "ours");
    }

    #[test]
    fn write_then_read_is_exact() {
        let t = table(
            &["altitudeMsl_ft", "latitude_deg", "mach"],
            &[
                (0.0, &[30000.0, -0.0, f64::NAN]),
                (0.1, &[29999.840024503, 1e-300, 5e-324]),
                (1.0 / 3.0, &[2.0955646325459316e7, f64::MAX, 0.1 + 0.2]),
            ],
        );
        let mut bytes = Vec::new();
        write_csv(&t, &mut bytes).unwrap();
        let text = String::from_utf8(bytes).unwrap();
        assert!(text.starts_with("time,altitudeMsl_ft,latitude_deg,mach\n0.0,30000.0,-0.0,\n"));
        let back = parse_csv("mem", &text).unwrap();
        assert_eq!(back.columns, t.columns);
        for (a, b) in back.time_s.iter().zip(&t.time_s) {
            assert_eq!(a.to_bits(), b.to_bits());
        }
        for (ca, cb) in back.values.iter().zip(&t.values) {
            for (a, b) in ca.iter().zip(cb) {
                assert!(a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan()));
            }
        }
        let mut inf = t.clone();
        inf.values[0][1] = f64::INFINITY;
        assert!(matches!(
            write_csv(&inf, Vec::new()),
            Err(NescError::Table(_))
        ));
    }

    #[test]
    fn errors_name_file_line_column_and_reason() {
        let e = |text: &str| match parse_csv("x.csv", text) {
            Err(NescError::File(e)) => e.to_string(),
            other => panic!("expected a file error, got {other:?}"),
        };
        assert_eq!(
            e("time,altitudeMsl_ft\n0.0,1.0\n0.1,abc\n"),
            "x.csv:3:5: altitudeMsl_ft: `abc` is not a number"
        );
        assert_eq!(
            e("time,altitudeMsl_ft\n0.0,inf\n"),
            "x.csv:2:5: altitudeMsl_ft: `inf` is not finite"
        );
        assert_eq!(
            e("time,a_ft\n0.0,1\n0.0,2\n"),
            "x.csv:3:1: time: time 0 is not after the previous row's 0"
        );
        assert_eq!(
            e("time,a_ft\n0.0\n"),
            "x.csv:2:1: 1 fields, but the header has 2"
        );
        assert_eq!(
            e("a_ft,b_ft\n"),
            "x.csv:1:1: the header has no `time` column"
        );
        assert_eq!(
            e("time,a_ft,,b\n"),
            "x.csv:1:11: column 3 of the header has no name"
        );
        assert_eq!(e("time,a_ft\n,1\n"), "x.csv:2:1: time: the time is missing");
        assert_eq!(
            e("time,v_ft_s_Z,v_ft_s_Z\n0.0,1,1\n0.1,2,2.5\n"),
            "x.csv:3:7: v_ft_s_Z: repeats column 2 `v_ft_s_Z` but differs from it: 2.5 vs 2"
        );
        assert!(e("").contains("empty"));
    }

    #[test]
    fn blank_and_nan_cells_are_missing_values() {
        let t = parse_csv("m", "time,a_ft,b_ft\r\n0.0,,NaN\r\n0.1, 2 ,3\r\n\r\n").unwrap();
        assert!(t.column("a_ft").unwrap()[0].is_nan() && t.column("b_ft").unwrap()[0].is_nan());
        assert_eq!(t.column("a_ft").unwrap()[1], 2.0);
        // A missing value of ours where a consensus reference has one fails the variable.
        let reference = Reference {
            label: "SIM 04".into(),
            table: parse_csv("r", "time,a_ft\n0.0,1\n0.1,2\n").unwrap(),
        };
        let report = compare(&t, &[reference], &Floors::default()).unwrap();
        let a = &report.variables[0];
        assert_eq!(
            (
                a.per_reference[0].difference.samples,
                a.per_reference[0].difference.missing
            ),
            (1, 1)
        );
        assert_eq!(a.verdict, Verdict::Fail);
        assert_eq!(report.not_in_references, ["b_ft"]);
        assert!(!report.passed());
    }

    #[test]
    fn verdicts_use_the_spread_or_the_floor() {
        let col = ["altitudeMsl_ft"];
        let r = |label: &str, h: f64| Reference {
            label: label.into(),
            table: table(&col, &[(0.0, &[100.0]), (0.1, &[h])]),
        };
        let refs = [r("SIM 04", 90.0), r("SIM 05", 90.5), r("SIM 02", 80.0)];
        let ours = table(&col, &[(0.0, &[100.0]), (0.1, &[90.4])]);
        let report = compare(&ours, &refs, &Floors::default()).unwrap();
        let v = &report.variables[0];
        let spread = v.spread.as_ref().unwrap();
        assert_eq!((spread.max_abs_diff, spread.at_time_s), (0.5, 0.1));
        assert_eq!(v.tolerance, 0.5);
        // 0.4 from SIM 04, 0.1 from SIM 05; SIM 02 (10.4 off) is shown, not judged.
        assert_eq!(v.verdict, Verdict::Pass);
        assert!(report.passed());
        let off = table(&col, &[(0.0, &[100.0]), (0.1, &[89.4])]);
        assert!(!compare(&off, &refs, &Floors::default()).unwrap().passed());
        // An infinite value of ours fails, it is not skipped.
        let inf = table(&col, &[(0.0, &[100.0]), (0.1, &[f64::INFINITY])]);
        let report_inf = compare(&inf, &refs, &Floors::default()).unwrap();
        assert_eq!(report_inf.variables[0].verdict, Verdict::Fail);
        // One consensus reference: no spread, the floor is the tolerance.
        let one = compare(&ours, &refs[..1], &Floors::default()).unwrap();
        assert_eq!(
            (
                one.variables[0].spread.is_none(),
                one.variables[0].tolerance
            ),
            (true, 0.01)
        );
        let text = report.to_text();
        assert!(
            text.contains("SIM 04*") && text.contains("4.000e-1 @ 0.10"),
            "{text}"
        );
        assert!(text.lines().nth(1).unwrap().ends_with("pass"), "{text}");
    }
}
