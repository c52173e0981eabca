//! `[[inputs]]` of every scenario (docs/scenario-format.md, `[[inputs]]`): one table for both
//! vehicle kinds, validated into [`Input`]s, one per target with its entries summed. An entry
//! drives an aircraft file's control `channel` (amplitude in degrees, the throttle's as a
//! fraction) or a DAVE-ML vehicle's `variable` (amplitude in the variable's own units); the kinds
//! and their keys are [`crate::input_kinds`]'s.

use serde::Deserialize;
use toml::Spanned;
use windaxis_aero::actuator::Channel;
use windaxis_core::integrate::fixed::FixedStep;

use crate::error::{At, FileError, Num, Str, name_of};
use crate::input_kinds::{KindKeys, Target, add_component, validate_kind};
use crate::scenario::{Input, InputTarget, VehicleKind};
use crate::signals::Signal;
use crate::units::RAD_PER_DEG;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct InputRaw {
    channel: Option<Str>,
    pub(crate) variable: Option<Str>,
    kind: Option<Str>,
    start_s: Option<Num>,
    amplitude_deg: Option<Num>,
    amplitude: Option<Num>,
    width_s: Option<Num>,
    unit_s: Option<Num>,
    duration_s: Option<Num>,
    frequency_hz: Option<Num>,
    phase_deg: Option<Num>,
    start_frequency_hz: Option<Num>,
    end_frequency_hz: Option<Num>,
    sweep: Option<Str>,
    switch: Option<Str>,
}

impl InputRaw {
    fn kind_keys(&self) -> KindKeys<'_> {
        KindKeys {
            kind: &self.kind,
            start_s: &self.start_s,
            width_s: &self.width_s,
            unit_s: &self.unit_s,
            duration_s: &self.duration_s,
            frequency_hz: &self.frequency_hz,
            phase_deg: &self.phase_deg,
            start_frequency_hz: &self.start_frequency_hz,
            end_frequency_hz: &self.end_frequency_hz,
            sweep: &self.sweep,
            switch: &self.switch,
        }
    }
}

/// `[[inputs]]` of a scenario whose vehicle is of `kind`, on the RK4 `grid` when given.
pub(crate) fn validate_inputs(
    top: &At<'_>,
    raw: &Option<Vec<Spanned<InputRaw>>>,
    kind: VehicleKind,
    grid: Option<&FixedStep>,
) -> Result<Vec<Input>, FileError> {
    let mut out: Vec<Input> = Vec::new();
    for (i, entry) in raw.iter().flatten().enumerate() {
        let at = top.child(&format!("inputs[{i}]"), entry.span());
        let r = entry.get_ref();
        let target = match kind {
            VehicleKind::AircraftFile(_) => InputTarget::Channel(channel_of(&at, r)?),
            VehicleKind::Daveml => InputTarget::Variable(variable_of(&at, r)?),
        };
        let messages = match &target {
            InputTarget::Channel(c) => Target {
                key: "channel",
                name: c.name(),
                amplitude_key: amplitude_key(*c),
            },
            InputTarget::Variable(v) => Target {
                key: "variable",
                name: v,
                amplitude_key: "amplitude",
            },
        };
        let amplitude = || match &target {
            InputTarget::Channel(c) => channel_amplitude(&at, r, *c),
            InputTarget::Variable(v) => variable_amplitude(&at, r, v),
        };
        let component = validate_kind(&at, &r.kind_keys(), &messages, amplitude, grid)?;
        let index = match out.iter().position(|d| d.target == target) {
            Some(k) => k,
            None => {
                out.push(Input {
                    target: target.clone(),
                    signal: Signal::default(),
                });
                out.len() - 1
            }
        };
        add_component(
            &at,
            &r.kind_keys(),
            &messages,
            &mut out[index].signal,
            component,
        )?;
    }
    Ok(out)
}

fn channel_of(at: &At<'_>, r: &InputRaw) -> Result<Channel, FileError> {
    if let Some(v) = &r.variable {
        return Err(at.err(
            "variable",
            v.span(),
            "`variable` drives a DAVE-ML vehicle's variable; an aircraft file's inputs drive a `channel`",
        ));
    }
    let channels = Channel::ALL.map(|c| (c, c.name()));
    match &r.channel {
        Some(c) => name_of(&channels, c, at, "channel"),
        None => {
            let names: Vec<String> = channels.iter().map(|(_, n)| format!("\"{n}\"")).collect();
            Err(at.missing("channel", &[]).with_reason(format!(
                "missing field `channel` (one of {})",
                names.join(", ")
            )))
        }
    }
}

fn variable_of(at: &At<'_>, r: &InputRaw) -> Result<String, FileError> {
    if let Some(c) = &r.channel {
        return Err(at.err(
            "channel",
            c.span(),
            "`channel` drives an aircraft file's control channel; a DAVE-ML vehicle's inputs drive a `variable` (the S-119 `name` or `file:varID` of a free variable)",
        ));
    }
    match &r.variable {
        Some(v) => Ok(v.get_ref().clone()),
        None => Err(at.missing("variable", &[]).with_reason(
            "missing field `variable` (the S-119 `name` or `file:varID` of a free variable)"
                .to_owned(),
        )),
    }
}

fn amplitude_key(channel: Channel) -> &'static str {
    if channel == Channel::Throttle {
        "amplitude"
    } else {
        "amplitude_deg"
    }
}

/// The amplitude in SI: its unit follows the channel.
fn channel_amplitude(at: &At<'_>, r: &InputRaw, channel: Channel) -> Result<f64, FileError> {
    let channel_name = channel.name();
    match (channel, &r.amplitude_deg, &r.amplitude) {
        (Channel::Throttle, Some(d), _) => Err(at.err(
            "amplitude_deg",
            d.span(),
            "a throttle input takes `amplitude` (a fraction of full throttle), not `amplitude_deg`",
        )),
        (_, _, Some(a)) if channel != Channel::Throttle => Err(at.err(
            "amplitude",
            a.span(),
            format!("a {channel_name} input takes `amplitude_deg` (degrees); `amplitude` (a fraction) is for the throttle"),
        )),
        (Channel::Throttle, None, Some(a)) => at.finite("amplitude", a),
        (_, Some(d), None) => at.scaled(
            "amplitude_deg",
            d.span(),
            at.finite("amplitude_deg", d)?,
            RAD_PER_DEG,
        ),
        _ => {
            let key = amplitude_key(channel);
            Err(at.missing(key, &[]).with_reason(format!(
                "missing field `{key}`: a {channel_name} input needs its amplitude"
            )))
        }
    }
}

/// In the variable's own units, added to it as is: no conversion.
fn variable_amplitude(at: &At<'_>, r: &InputRaw, variable: &str) -> Result<f64, FileError> {
    if let Some(d) = &r.amplitude_deg {
        return Err(at.err(
            "amplitude_deg",
            d.span(),
            format!("an input on the DAVE-ML variable {variable} takes `amplitude`, in the variable's own units"),
        ));
    }
    match &r.amplitude {
        Some(a) => at.finite("amplitude", a),
        None => Err(at.missing("amplitude", &[]).with_reason(format!(
            "missing field `amplitude`: an input on {variable} needs its amplitude"
        ))),
    }
}
