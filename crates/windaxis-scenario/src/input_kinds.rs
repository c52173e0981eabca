//! The input-signal kinds of docs/scenario-format.md (`[[inputs]]`): the kind names, each kind's
//! required and optional keys, building the [`Component`] and checking its breakpoints against
//! the RK4 grid. What an entry drives (a channel, a variable) and its amplitude's unit are
//! [`crate::inputs_file`]'s.

use std::ops::Range;

use windaxis_core::integrate::fixed::{FixedStep, GridError};

use crate::error::{At, FileError, Num, Str, line_column, name_of, optional, rounded, span_of};
use crate::signals::{Component, Signal, Switch};
use crate::units::RAD_PER_DEG;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Kind {
    Step,
    Pulse,
    Doublet,
    ThreeTwoOneOne,
    Ramp,
    Sine,
    Chirp,
}

/// An input kind: its name, required and optional keys (besides the target, `kind` and the
/// amplitude), and the key whose value sets the breakpoints after the start.
#[derive(Debug, Clone, Copy)]
struct KindSpec {
    kind: Kind,
    name: &'static str,
    required: &'static [&'static str],
    optional: &'static [&'static str],
    size_key: &'static str,
}

const fn spec(
    kind: Kind,
    name: &'static str,
    required: &'static [&'static str],
    optional: &'static [&'static str],
    size_key: &'static str,
) -> KindSpec {
    KindSpec {
        kind,
        name,
        required,
        optional,
        size_key,
    }
}

const KINDS: [KindSpec; 7] = [
    spec(Kind::Step, "step", &["start_s"], &[], "start_s"),
    spec(
        Kind::Pulse,
        "pulse",
        &["start_s", "width_s"],
        &[],
        "width_s",
    ),
    spec(
        Kind::Doublet,
        "doublet",
        &["start_s", "width_s"],
        &[],
        "width_s",
    ),
    spec(
        Kind::ThreeTwoOneOne,
        "3-2-1-1",
        &["start_s", "unit_s"],
        &[],
        "unit_s",
    ),
    spec(
        Kind::Ramp,
        "ramp",
        &["start_s", "duration_s"],
        &[],
        "duration_s",
    ),
    spec(
        Kind::Sine,
        "sine",
        &["start_s", "frequency_hz"],
        &["duration_s", "phase_deg"],
        "duration_s",
    ),
    spec(
        Kind::Chirp,
        "chirp",
        &[
            "start_s",
            "duration_s",
            "start_frequency_hz",
            "end_frequency_hz",
        ],
        &["sweep"],
        "duration_s",
    ),
];

/// The kind keys of one entry, borrowed from its parser's raw table (each parser keeps its own
/// serde struct: serde cannot flatten spanned fields under `deny_unknown_fields`).
pub(crate) struct KindKeys<'a> {
    pub kind: &'a Option<Str>,
    pub start_s: &'a Option<Num>,
    pub width_s: &'a Option<Num>,
    pub unit_s: &'a Option<Num>,
    pub duration_s: &'a Option<Num>,
    pub frequency_hz: &'a Option<Num>,
    pub phase_deg: &'a Option<Num>,
    pub start_frequency_hz: &'a Option<Num>,
    pub end_frequency_hz: &'a Option<Num>,
    pub sweep: &'a Option<Str>,
    pub switch: &'a Option<Str>,
}

impl KindKeys<'_> {
    fn number(&self, key: &str) -> Option<&Num> {
        match key {
            "start_s" => self.start_s.as_ref(),
            "width_s" => self.width_s.as_ref(),
            "unit_s" => self.unit_s.as_ref(),
            "duration_s" => self.duration_s.as_ref(),
            "frequency_hz" => self.frequency_hz.as_ref(),
            "phase_deg" => self.phase_deg.as_ref(),
            "start_frequency_hz" => self.start_frequency_hz.as_ref(),
            "end_frequency_hz" => self.end_frequency_hz.as_ref(),
            _ => None,
        }
    }

    /// The kind-specific keys, with their spans when given.
    fn spans(&self) -> [(&'static str, Option<Range<usize>>); 9] {
        [
            ("start_s", span_of(self.start_s)),
            ("width_s", span_of(self.width_s)),
            ("unit_s", span_of(self.unit_s)),
            ("duration_s", span_of(self.duration_s)),
            ("frequency_hz", span_of(self.frequency_hz)),
            ("phase_deg", span_of(self.phase_deg)),
            ("start_frequency_hz", span_of(self.start_frequency_hz)),
            ("end_frequency_hz", span_of(self.end_frequency_hz)),
            ("sweep", span_of(self.sweep)),
        ]
    }
}

/// What an entry drives, as its messages name it.
pub(crate) struct Target<'a> {
    /// The key naming it: `channel`, `variable`.
    pub key: &'static str,
    /// Its name: `rudder`, `altitudeMslCommand`.
    pub name: &'a str,
    /// The amplitude's key: `amplitude_deg`, `amplitude`.
    pub amplitude_key: &'static str,
}

/// Validates an entry's kind and kind keys into a [`Component`] of amplitude `amplitude()` (the
/// caller's, in its units; called once the keys fit the kind), on the RK4 `grid` when given.
pub(crate) fn validate_kind(
    at: &At<'_>,
    keys: &KindKeys<'_>,
    target: &Target<'_>,
    amplitude: impl FnOnce() -> Result<f64, FileError>,
    grid: Option<&FixedStep>,
) -> Result<Component, FileError> {
    let KindSpec {
        kind,
        name: kind_name,
        required,
        optional: optional_keys,
        size_key,
    } = match keys.kind {
        Some(k) => {
            let names: [(usize, &str); KINDS.len()] = std::array::from_fn(|i| (i, KINDS[i].name));
            KINDS[name_of(&names, k, at, "kind")?]
        }
        None => {
            let kind_names: Vec<String> = KINDS.iter().map(|k| format!("\"{}\"", k.name)).collect();
            return Err(at.missing("kind", &[]).with_reason(format!(
                "missing field `kind` (one of {})",
                kind_names.join(", ")
            )));
        }
    };
    let own: Vec<&str> = required
        .iter()
        .chain(optional_keys)
        .copied()
        .chain([target.amplitude_key])
        .collect();
    // Keys of other kinds, in file order.
    let foreign: Vec<(&'static str, Option<Range<usize>>)> = keys
        .spans()
        .into_iter()
        .filter(|(k, _)| !own.contains(k))
        .collect();
    at.refuse_given(&foreign, |key| {
        format!(
            "`{key}` does not belong to kind = \"{kind_name}\" (its keys: `{}`, `kind`, {})",
            target.key,
            backticked(&own)
        )
    })?;
    let amplitude = amplitude()?;
    for key in required {
        if keys.number(key).is_none() {
            let needed: Vec<&str> = required
                .iter()
                .copied()
                .chain([target.amplitude_key])
                .collect();
            return Err(at.missing(key, &[]).with_reason(format!(
                "missing field `{key}`: kind = \"{kind_name}\" needs {}",
                backticked(&needed)
            )));
        }
    }
    let get = |key: &'static str| keys.number(key).ok_or_else(|| at.missing(key, &[]));
    let positive = |key: &'static str, what: &str| at.positive_num(key, get(key)?, what);
    let start_s = non_negative(at, "start_s", get("start_s")?, "the start time")?;
    let component = match kind {
        Kind::Step => Component::Step { start_s, amplitude },
        Kind::Pulse => Component::Pulse {
            start_s,
            width_s: positive("width_s", "the pulse width")?,
            amplitude,
        },
        Kind::Doublet => Component::Doublet {
            start_s,
            width_s: positive("width_s", "the half width")?,
            amplitude,
        },
        Kind::ThreeTwoOneOne => Component::ThreeTwoOneOne {
            start_s,
            unit_s: positive("unit_s", "the unit")?,
            amplitude,
        },
        Kind::Ramp => Component::Ramp {
            start_s,
            duration_s: positive("duration_s", "the rise time")?,
            amplitude,
        },
        Kind::Sine => Component::Sine {
            start_s,
            duration_s: keys
                .duration_s
                .as_ref()
                .map(|n| at.positive_num("duration_s", n, "the duration"))
                .transpose()?,
            amplitude,
            frequency_hz: positive("frequency_hz", "the frequency")?,
            phase_rad: optional(at, "phase_deg", keys.phase_deg, RAD_PER_DEG, 0.0)?,
        },
        Kind::Chirp => {
            let logarithmic = match keys.sweep {
                Some(s) => name_of(&[(false, "linear"), (true, "logarithmic")], s, at, "sweep")?,
                None => false,
            };
            let mut frequencies = [0.0; 2];
            for (f, key) in frequencies
                .iter_mut()
                .zip(["start_frequency_hz", "end_frequency_hz"])
            {
                *f = if logarithmic {
                    at.positive_num(key, get(key)?, "a logarithmic sweep's frequency")?
                } else {
                    non_negative(at, key, get(key)?, "the frequency")?
                };
            }
            Component::Chirp {
                start_s,
                duration_s: positive("duration_s", "the sweep length")?,
                amplitude,
                start_frequency_hz: frequencies[0],
                end_frequency_hz: frequencies[1],
                logarithmic,
            }
        }
    };
    if let Some(grid) = grid {
        let mut breakpoints = Vec::new();
        component.breakpoints_s(&mut breakpoints);
        if let Err(GridError::BreakpointOffGrid {
            time_s,
            step_s,
            nearest_below_s,
            nearest_above_s,
        }) = grid.check_breakpoints(&breakpoints)
        {
            // Blame the start if it is off the grid, else the key that sets the later edges.
            let key = if grid.check_breakpoints(&[start_s]).is_err() {
                "start_s"
            } else {
                size_key
            };
            let span = keys.number(key).map_or(at.span.clone(), |n| n.span());
            let (line, _) = line_column(at.ctx.text, at.span.start);
            return Err(at.err(
                key,
                span,
                format!(
                    "the {kind_name} on {} of {} (line {line}) switches at t = {} s, which is not on the {} s step grid of integrator = \"rk4\"; nearest valid times are {} s and {} s",
                    target.name,
                    at.path,
                    rounded(time_s),
                    rounded(step_s),
                    rounded(nearest_below_s),
                    rounded(nearest_above_s)
                ),
            ));
        }
    }
    Ok(component)
}

fn non_negative(at: &At<'_>, key: &'static str, n: &Num, what: &str) -> Result<f64, FileError> {
    let v = at.finite(key, n)?;
    if v >= 0.0 {
        Ok(v)
    } else {
        Err(at.err(
            key,
            n.span(),
            format!("{what} must not be negative, got {v}"),
        ))
    }
}

/// `a`, `b`, `c` (backticked, comma-separated).
fn backticked(keys: &[&str]) -> String {
    keys.iter()
        .map(|k| format!("`{k}`"))
        .collect::<Vec<_>>()
        .join(", ")
}

/// Adds an entry's component to the signal of its channel or variable, with the entry's
/// `switch` ("at" by default); the entries on one channel or variable must agree on it (the
/// signal is evaluated once for all of them).
pub(crate) fn add_component(
    at: &At<'_>,
    keys: &KindKeys<'_>,
    target: &Target<'_>,
    signal: &mut Signal,
    component: Component,
) -> Result<(), FileError> {
    let switch = match keys.switch {
        Some(s) => name_of(
            &[(Switch::At, "at"), (Switch::After, "after")],
            s,
            at,
            "switch",
        )?,
        None => Switch::At,
    };
    if !signal.components.is_empty() && signal.switch != switch {
        let name = |s: Switch| if s == Switch::At { "at" } else { "after" };
        let (key, span) = match keys.switch {
            Some(s) => ("switch", s.span()),
            None => (
                "kind",
                keys.kind.as_ref().map_or(at.span.clone(), |k| k.span()),
            ),
        };
        return Err(at.err(
            key,
            span,
            format!(
                "switch = \"{}\" differs from the earlier inputs on {} (\"{}\"): every input on one {} switches the same way",
                name(switch),
                target.name,
                name(signal.switch),
                target.key
            ),
        ));
    }
    signal.switch = switch;
    signal.components.push(component);
    Ok(())
}
