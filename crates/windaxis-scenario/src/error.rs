//! File errors: every problem with a file names the file, the line and column (1-based), the
//! field path (`aero.Cn.r1_per_rad.value`, `geometry.span_ft`, `aero.CL.alpha_per_rad.values[2]`)
//! and the reason.

use std::fmt;
use std::ops::Range;
use std::path::Path;

use nalgebra::Vector3;
use toml::Spanned;
use toml::de::{DeTable, DeValue};

/// A problem with a file.
///
/// Displayed as `FILE:LINE:COLUMN: FIELD: REASON`. Line and column are 1-based (the column counts
/// characters, not bytes); both are 0 when the error has no position in the text (the file could
/// not be read). When no field can be named (an unreadable file, a TOML syntax error at the top
/// level) `field` is empty and the Display omits it: `FILE:LINE:COLUMN: REASON`.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub struct FileError {
    pub file: String,
    pub line: usize,
    pub column: usize,
    /// Dotted path of the offending key; array elements as `[i]` (0-based).
    pub field: String,
    pub reason: String,
}

impl fmt::Display for FileError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}:{}:{}: ", self.file, self.line, self.column)?;
        if !self.field.is_empty() {
            write!(f, "{}: ", self.field)?;
        }
        f.write_str(&self.reason)
    }
}

impl FileError {
    /// An error without a position in the text (e.g. the file could not be read).
    pub fn unpositioned(file: &str, field: &str, reason: impl Into<String>) -> Self {
        FileError {
            file: file.to_owned(),
            line: 0,
            column: 0,
            field: field.to_owned(),
            reason: reason.into(),
        }
    }
}

/// The largest scenario, aircraft or sweep file read: a mistaken or hostile input (`/dev/zero`,
/// a multi-gigabyte log given as a scenario) is refused instead of read until memory runs out.
pub const MAX_TEXT_FILE_BYTES: u64 = 16 * 1024 * 1024;

/// The text of a file of at most [`MAX_TEXT_FILE_BYTES`].
pub fn read_limited(path: &Path) -> std::io::Result<String> {
    use std::io::Read;
    let mut text = String::new();
    std::fs::File::open(path)?
        .take(MAX_TEXT_FILE_BYTES + 1)
        .read_to_string(&mut text)?;
    if text.len() as u64 > MAX_TEXT_FILE_BYTES {
        return Err(std::io::Error::new(
            std::io::ErrorKind::InvalidData,
            format!(
                "larger than {} MiB, the limit for scenario, aircraft and sweep files",
                MAX_TEXT_FILE_BYTES / (1024 * 1024)
            ),
        ));
    }
    Ok(text)
}

/// The text of a file, or a FileError naming it.
pub(crate) fn read_text(path: &Path) -> Result<String, FileError> {
    read_limited(path).map_err(|e| {
        FileError::unpositioned(
            &path.display().to_string(),
            "",
            format!("cannot read the file: {e}"),
        )
    })
}

/// 1-based line and column (in characters) of byte offset `offset` of `text`.
pub(crate) fn line_column(text: &str, offset: usize) -> (usize, usize) {
    let mut offset = offset.min(text.len());
    while !text.is_char_boundary(offset) {
        offset -= 1;
    }
    let before = &text[..offset];
    let line = before.matches('\n').count() + 1;
    let line_start = before.rfind('\n').map_or(0, |i| i + 1);
    let column = text[line_start..offset].chars().count() + 1;
    (line, column)
}

/// An optional finite number × `factor` (e.g. degrees to rad), `default` when absent.
pub(crate) fn optional(
    at: &At<'_>,
    key: &'static str,
    n: &Option<Num>,
    factor: f64,
    default: f64,
) -> Result<f64, FileError> {
    match n {
        Some(n) => at.scaled(key, n.span(), at.finite(key, n)?, factor),
        None => Ok(default),
    }
}

/// A number for messages: rounded to 9 decimals, shortest decimal (`1.01`, not
/// `1.0100000000000002`; `-30`, not `-29.999999999999996`).
pub(crate) fn rounded(x: f64) -> String {
    let r = (x * 1e9).round() / 1e9;
    format!("{}", if r.is_finite() { r } else { x })
}

/// The first given key (in file order) of `keys`, with its span.
pub(crate) fn first_given(
    keys: &[(&'static str, Option<Range<usize>>)],
) -> Option<(&'static str, Range<usize>)> {
    keys.iter()
        .filter_map(|(k, s)| s.clone().map(|s| (*k, s)))
        .min_by_key(|(_, s)| s.start)
}

pub(crate) fn span_of<T>(v: &Option<Spanned<T>>) -> Option<Range<usize>> {
    v.as_ref().map(|s| s.span())
}

/// Where errors of one text go: the file name and the text (for positions).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Context<'a> {
    pub file: &'a str,
    pub text: &'a str,
}

impl Context<'_> {
    pub fn error(&self, field: &str, span: Range<usize>, reason: impl Into<String>) -> FileError {
        let (line, column) = line_column(self.text, span.start);
        FileError {
            file: self.file.to_owned(),
            line,
            column,
            field: field.to_owned(),
            reason: reason.into(),
        }
    }

    /// Turns a serde/TOML error into a [`FileError`]: the field path is recovered from the
    /// error's span (the deserializer reports unknown keys at the key, missing keys at the
    /// table, wrong types at the value); unknown keys get the accepted spellings suggested.
    pub fn toml_error(&self, e: &toml::de::Error) -> FileError {
        let span = e.span().unwrap_or(0..0);
        let message = e.message().trim_end();
        // Syntax errors leave a partial document: it still names the enclosing key.
        let (root, syntax_errors) = DeTable::parse_recoverable(self.text);
        let mut field = field_at(&root, &span, self.text);
        let reason = if let Some(name) = quoted_after(message, "missing field ") {
            field = join(&field, name);
            format!("missing field `{name}`")
        } else if let Some(name) = quoted_after(message, "unknown field ") {
            unknown_field_reason(name, message)
        } else if let Some(name) = quoted_after(message, "unknown variant ") {
            format!("unknown value `{name}`{}", expected_part(message))
        } else if syntax_errors.is_empty() {
            message
                .replace("expected f64", "expected a number")
                .replace("expected i64", "expected an integer")
        } else {
            format!("invalid TOML: {message}")
        };
        self.error(&field, span, reason)
    }
}

pub(crate) fn join(prefix: &str, key: &str) -> String {
    if prefix.is_empty() {
        key.to_owned()
    } else {
        format!("{prefix}.{key}")
    }
}

/// The name in backticks right after `prefix` at the start of `message`.
fn quoted_after<'m>(message: &'m str, prefix: &str) -> Option<&'m str> {
    let rest = message.strip_prefix(prefix)?.strip_prefix('`')?;
    rest.find('`').map(|end| &rest[..end])
}

/// `, expected …` of a serde message (empty if absent).
fn expected_part(message: &str) -> &str {
    message.find(", expected").map_or("", |i| &message[i..])
}

/// The backticked names after "expected" in a serde "unknown field" message.
fn expected_names(message: &str) -> Vec<&str> {
    let Some(i) = message.find("expected") else {
        return Vec::new();
    };
    message[i..].split('`').skip(1).step_by(2).collect()
}

/// "unknown field `span_furlongs`; accepted spellings: `span_m`, `span_ft`".
fn unknown_field_reason(name: &str, message: &str) -> String {
    let accepted = expected_names(message);
    if accepted.is_empty() {
        return format!("unknown field `{name}` (this table takes no keys)");
    }
    let list = |names: &[&str]| {
        names
            .iter()
            .map(|n| format!("`{n}`"))
            .collect::<Vec<_>>()
            .join(", ")
    };
    let similar = suggestions(name, &accepted);
    if similar.is_empty() {
        format!(
            "unknown field `{name}`; accepted keys here: {}",
            list(&accepted)
        )
    } else if similar.iter().all(|s| same_stem(name, s)) {
        format!(
            "unknown field `{name}` (unknown unit or spelling); accepted spellings: {}",
            list(&similar)
        )
    } else {
        format!("unknown field `{name}`; did you mean {}?", list(&similar))
    }
}

/// The length of the common prefix of `a` and `b` up to and including its last `_`: the shared
/// quantity stem of `span_ft` and `span_furlongs` is `span_`.
fn stem_length(a: &str, b: &str) -> usize {
    let common = a.bytes().zip(b.bytes()).take_while(|(x, y)| x == y).count();
    a[..common].rfind('_').map_or(0, |i| i + 1)
}

fn same_stem(a: &str, b: &str) -> bool {
    stem_length(a, b) > 0
}

/// Accepted keys that share the longest quantity stem with `name`, else those within a small
/// edit distance.
pub(crate) fn suggestions<'a>(name: &str, accepted: &[&'a str]) -> Vec<&'a str> {
    let best = accepted
        .iter()
        .map(|a| stem_length(name, a))
        .max()
        .unwrap_or(0);
    if best > 0 {
        return accepted
            .iter()
            .copied()
            .filter(|a| stem_length(name, a) == best)
            .collect();
    }
    let limit = (name.chars().count() / 3).clamp(1, 3);
    let mut close: Vec<(usize, &str)> = accepted
        .iter()
        .map(|a| (edit_distance(name, a), *a))
        .filter(|(d, _)| *d <= limit)
        .collect();
    close.sort_by_key(|(d, _)| *d);
    close.into_iter().map(|(_, a)| a).collect()
}

/// Levenshtein distance (characters).
fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut diagonal = row[0];
        row[0] = i + 1;
        for (j, cb) in b.iter().enumerate() {
            let above = row[j + 1];
            row[j + 1] = (above + 1)
                .min(row[j] + 1)
                .min(diagonal + usize::from(ca != *cb));
            diagonal = above;
        }
    }
    row[b.len()]
}

/// One node of the parsed document: its path, the span of its key and of its value.
struct Node {
    path: String,
    key: Range<usize>,
    value: Range<usize>,
}

fn collect_table(table: &DeTable<'_>, prefix: &str, out: &mut Vec<Node>) {
    for (k, v) in table.iter() {
        let path = join(prefix, k.get_ref());
        out.push(Node {
            path: path.clone(),
            key: k.span(),
            value: v.span(),
        });
        collect_value(v, &path, out);
    }
}

fn collect_value(v: &Spanned<DeValue<'_>>, path: &str, out: &mut Vec<Node>) {
    match v.get_ref() {
        DeValue::Table(t) => collect_table(t, path, out),
        DeValue::Array(a) => {
            for (i, e) in a.iter().enumerate() {
                let p = format!("{path}[{i}]");
                out.push(Node {
                    path: p.clone(),
                    key: e.span(),
                    value: e.span(),
                });
                collect_value(e, &p, out);
            }
        }
        _ => {}
    }
}

/// The span of the key at `path` (dotted, array elements as `[i]`) in `text`, if the (possibly
/// partial) document has it. Dotted keys, quoted keys with dots and sub-tables give the same
/// path: `"aero.Cn.r2_per_rad" = 1`, `aero.Cn.r2_per_rad = 1` and `[aero.Cn] r2_per_rad = 1`.
pub(crate) fn key_span(text: &str, path: &str) -> Option<Range<usize>> {
    let (root, _) = DeTable::parse_recoverable(text);
    let mut nodes = Vec::new();
    collect_table(root.get_ref(), "", &mut nodes);
    nodes.into_iter().find(|n| n.path == path).map(|n| n.key)
}

/// The path of the key or value an error span points at.
fn field_at(root: &Spanned<DeTable<'_>>, span: &Range<usize>, text: &str) -> String {
    let mut nodes = Vec::new();
    collect_table(root.get_ref(), "", &mut nodes);
    if let Some(n) = nodes.iter().find(|n| n.key == *span || n.value == *span) {
        return n.path.clone();
    }
    if span.is_empty() {
        // Missing keys of the top level are reported at 0..0.
        return String::new();
    }
    if let Some(n) = nodes
        .iter()
        .filter(|n| n.value.start <= span.start && span.end <= n.value.end)
        .min_by_key(|n| n.value.len())
    {
        return n.path.clone();
    }
    // Not in the (partial) document, e.g. a duplicate key: the table whose `[header]` comes
    // last before the error, plus the key at the error if it is one.
    let on_header_line = |offset: usize| {
        let start = text[..offset.min(text.len())]
            .rfind('\n')
            .map_or(0, |i| i + 1);
        text[start..].trim_start().starts_with('[')
    };
    let table = nodes
        .iter()
        .filter(|n| n.value.start <= span.start && on_header_line(n.value.start))
        .max_by_key(|n| n.value.start)
        .map(|n| n.path.clone())
        .unwrap_or_default();
    let at = text.get(span.clone()).unwrap_or("");
    if !at.is_empty()
        && at
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-')
    {
        join(&table, at)
    } else {
        table
    }
}

// ---------------------------------------------------------------------------------------------
// Validation helpers shared by the file formats: a table being validated (`At`), unit
// spellings, numbers, vectors, names.

pub(crate) type Num = Spanned<f64>;
pub(crate) type NumArray = Spanned<Vec<Spanned<f64>>>;
pub(crate) type Str = Spanned<String>;

/// A table being validated: where its errors go.
#[derive(Clone)]
pub(crate) struct At<'a> {
    pub ctx: Context<'a>,
    pub path: String,
    pub span: Range<usize>,
}

/// A value given under one of several unit spellings, converted to SI.
pub(crate) struct Given {
    pub value: f64,
    /// As written in the file (for messages).
    pub written: f64,
    pub key: &'static str,
    pub span: Range<usize>,
}

pub(crate) fn spelling_list(keys: &[&str]) -> String {
    let quoted: Vec<String> = keys.iter().map(|k| format!("`{k}`")).collect();
    match quoted.len() {
        0 => String::new(),
        1 => quoted[0].clone(),
        n => format!("{} or {}", quoted[..n - 1].join(", "), quoted[n - 1]),
    }
}

/// A 3-vector as given: SI value, key, span.
pub(crate) type GivenVector = (Vector3<f64>, &'static str, Range<usize>);

impl<'a> At<'a> {
    /// Checks a file's `schema_version` (against `expected`) and non-empty `name`.
    pub(crate) fn check_header(
        &self,
        schema_version: &Spanned<i64>,
        expected: i64,
        kind: &str,
        name: &Spanned<String>,
    ) -> Result<(), FileError> {
        if *schema_version.get_ref() != expected {
            return Err(self.err(
                "schema_version",
                schema_version.span(),
                format!("unsupported schema version {} (this windaxis reads {kind} files of version {expected})", schema_version.get_ref()),
            ));
        }
        if name.get_ref().trim().is_empty() {
            return Err(self.err("name", name.span(), "the name must not be empty"));
        }
        Ok(())
    }

    pub(crate) fn new(ctx: Context<'a>, path: &str, span: Range<usize>) -> Self {
        At {
            ctx,
            path: path.to_owned(),
            span,
        }
    }

    pub(crate) fn child(&self, key: &str, span: Range<usize>) -> At<'a> {
        At {
            ctx: self.ctx,
            path: join(&self.path, key),
            span,
        }
    }

    pub(crate) fn err(
        &self,
        key: &str,
        span: Range<usize>,
        reason: impl Into<String>,
    ) -> FileError {
        self.ctx.error(&join(&self.path, key), span, reason)
    }

    /// The error `reason(key)` at the first of `keys` given (in file order), for keys that do
    /// not belong where they are; `Ok` when none is given.
    pub(crate) fn refuse_given(
        &self,
        keys: &[(&'static str, Option<Range<usize>>)],
        reason: impl FnOnce(&str) -> String,
    ) -> Result<(), FileError> {
        match first_given(keys) {
            Some((key, span)) => Err(self.err(key, span, reason(key))),
            None => Ok(()),
        }
    }

    /// An error about the table itself (reported at its header or opening brace).
    pub(crate) fn err_here(&self, reason: impl Into<String>) -> FileError {
        self.ctx.error(&self.path, self.span.clone(), reason)
    }

    pub(crate) fn missing(&self, key: &str, alternatives: &[&str]) -> FileError {
        let reason = if alternatives.len() <= 1 {
            format!("missing field `{key}`")
        } else {
            format!(
                "missing field `{key}` (give one of {})",
                spelling_list(alternatives)
            )
        };
        self.ctx
            .error(&join(&self.path, key), self.span.clone(), reason)
    }

    pub(crate) fn finite(&self, key: &str, n: &Num) -> Result<f64, FileError> {
        let v = *n.get_ref();
        if v.is_finite() {
            Ok(v)
        } else {
            Err(self.err(key, n.span(), format!("{v} is not a finite number")))
        }
    }

    pub(crate) fn finite_array(&self, key: &str, a: &NumArray) -> Result<Vec<f64>, FileError> {
        a.get_ref()
            .iter()
            .enumerate()
            .map(|(i, n)| {
                let v = *n.get_ref();
                if v.is_finite() {
                    Ok(v)
                } else {
                    Err(self.err(
                        &format!("{key}[{i}]"),
                        n.span(),
                        format!("{v} is not a finite number"),
                    ))
                }
            })
            .collect()
    }

    /// `v · factor`, which must stay finite (1e308 ft/s² is not a number in SI).
    pub(crate) fn scaled(
        &self,
        key: &str,
        span: Range<usize>,
        v: f64,
        factor: f64,
    ) -> Result<f64, FileError> {
        let x = v * factor;
        if x.is_finite() {
            Ok(x)
        } else {
            Err(self.err(
                key,
                span,
                format!("{v:?} is out of range after conversion to SI"),
            ))
        }
    }

    /// At most one of the spellings (key, value, factor to SI); `required`: exactly one.
    pub(crate) fn one_of(
        &self,
        alternatives: &[(&'static str, &Option<Num>, f64)],
        required: bool,
    ) -> Result<Option<Given>, FileError> {
        let keys: Vec<&str> = alternatives.iter().map(|a| a.0).collect();
        let mut given: Vec<(&'static str, &Num, f64)> = alternatives
            .iter()
            .filter_map(|(k, v, f)| v.as_ref().map(|n| (*k, n, *f)))
            .collect();
        // Report a second spelling where it is in the file (the later of the two).
        given.sort_by_key(|(_, n, _)| n.span().start);
        match given.as_slice() {
            [] if required => Err(self.missing(keys[0], &keys)),
            [] => Ok(None),
            [(key, n, factor)] => Ok(Some(Given {
                value: self.scaled(key, n.span(), self.finite(key, n)?, *factor)?,
                written: *n.get_ref(),
                key,
                span: n.span(),
            })),
            [(first, ..), (second, n, _), ..] => Err(self.err(
                second,
                n.span(),
                format!(
                    "both `{first}` and `{second}` given; give exactly one of {}",
                    spelling_list(&keys)
                ),
            )),
        }
    }

    pub(crate) fn required(
        &self,
        alternatives: &[(&'static str, &Option<Num>, f64)],
    ) -> Result<Given, FileError> {
        let keys: Vec<&str> = alternatives.iter().map(|a| a.0).collect();
        self.one_of(alternatives, true)?
            .ok_or_else(|| self.missing(keys[0], &keys))
    }

    pub(crate) fn positive(&self, g: &Given, what: &str) -> Result<f64, FileError> {
        if g.value > 0.0 {
            Ok(g.value)
        } else {
            Err(self.err(
                g.key,
                g.span.clone(),
                format!("{what} must be positive, got {}", g.written),
            ))
        }
    }

    pub(crate) fn positive_num(
        &self,
        key: &'static str,
        n: &Num,
        what: &str,
    ) -> Result<f64, FileError> {
        let g = Given {
            value: self.finite(key, n)?,
            written: *n.get_ref(),
            key,
            span: n.span(),
        };
        self.positive(&g, what)
    }

    /// An optional `[a, b, c]` in degrees (or degrees per second) as radians; zeros when absent.
    pub(crate) fn degrees3(
        &self,
        key: &'static str,
        value: &Option<NumArray>,
        components: &str,
    ) -> Result<Vector3<f64>, FileError> {
        Ok(self
            .vector3(&[(key, value, std::f64::consts::PI / 180.0)], components)?
            .map_or_else(Vector3::zeros, |v| v.0))
    }

    /// A 3-vector under one of several spellings (key, value, factor); None if absent.
    /// `components` names them for messages, e.g. `[x, y, z] (body axes)`.
    pub(crate) fn vector3(
        &self,
        alternatives: &[(&'static str, &Option<NumArray>, f64)],
        components: &str,
    ) -> Result<Option<GivenVector>, FileError> {
        let keys: Vec<&str> = alternatives.iter().map(|a| a.0).collect();
        let mut given: Vec<(&'static str, &NumArray, f64)> = alternatives
            .iter()
            .filter_map(|(k, v, f)| v.as_ref().map(|a| (*k, a, *f)))
            .collect();
        given.sort_by_key(|(_, a, _)| a.span().start);
        match given.as_slice() {
            [] => Ok(None),
            [(key, a, factor)] => {
                let v = self.finite_array(key, a)?;
                if v.len() != 3 {
                    return Err(self.err(
                        key,
                        a.span(),
                        format!("needs 3 components {components}, got {}", v.len()),
                    ));
                }
                Ok(Some((
                    Vector3::new(v[0], v[1], v[2]) * *factor,
                    key,
                    a.span(),
                )))
            }
            [(first, ..), (second, a, _), ..] => Err(self.err(
                second,
                a.span(),
                format!(
                    "both `{first}` and `{second}` given; give exactly one of {}",
                    spelling_list(&keys)
                ),
            )),
        }
    }
}

pub(crate) fn name_of<T: Copy + PartialEq>(
    accepted: &[(T, &str)],
    value: &Str,
    at: &At<'_>,
    key: &str,
) -> Result<T, FileError> {
    accepted
        .iter()
        .find(|(_, n)| n == value.get_ref())
        .map(|(v, _)| *v)
        .ok_or_else(|| {
            let names: Vec<String> = accepted.iter().map(|(_, n)| format!("\"{n}\"")).collect();
            at.err(
                key,
                value.span(),
                format!(
                    "unknown value \"{}\"; accepted: {}",
                    value.get_ref(),
                    names.join(", ")
                ),
            )
        })
}

impl FileError {
    pub(crate) fn with_reason(mut self, reason: String) -> Self {
        self.reason = reason;
        self
    }

    /// The error `reason` at the key `path` (dotted) of a file's `text`, for what is found
    /// after parsing (a step size against the dynamics); at its table's header when the key is
    /// not written (a default), at 1:1 when neither is.
    pub fn at_key(file: &Path, text: &str, path: &str, reason: impl Into<String>) -> FileError {
        let table = path.rsplit_once('.').map(|(t, _)| t);
        let (line, column) = key_span(text, path)
            .or_else(|| table.and_then(|t| key_span(text, t)))
            .map_or((1, 1), |span| line_column(text, span.start));
        FileError {
            file: file.display().to_string(),
            line,
            column,
            field: path.to_string(),
            reason: reason.into(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn positions_are_one_based_characters() {
        let t = "a = 1\nβ = 2\n";
        assert_eq!(line_column(t, 0), (1, 1));
        assert_eq!(line_column(t, 6), (2, 1));
        // "β" is two bytes: the "=" after it is column 3.
        assert_eq!(line_column(t, 9), (2, 3));
    }

    #[test]
    fn suggestions_share_the_stem_or_are_close() {
        let acc = ["span_m", "span_ft", "mean_chord_m", "source"];
        assert_eq!(suggestions("span_furlongs", &acc), ["span_m", "span_ft"]);
        assert_eq!(suggestions("sorce", &acc), ["source"]);
        assert!(suggestions("xyzzy", &acc).is_empty());
        assert_eq!(edit_distance("kitten", "sitting"), 3);
    }
}
