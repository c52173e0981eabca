//! Scripted input signals: step, pulse, doublet, 3-2-1-1, ramp, sine, frequency sweep (chirp),
//! and sums of these. Values switch at t ≥ t_b (a component is on from its start, inclusive, to
//! its end, exclusive), so a fixed-step run whose breakpoints are on the grid sees each change at
//! the step that starts there.

use std::f64::consts::TAU;

/// One signal component, SI (amplitudes in rad for surfaces, fraction for the throttle).
#[derive(Debug, Clone, PartialEq)]
pub enum Component {
    Step {
        start_s: f64,
        amplitude: f64,
    },
    Pulse {
        start_s: f64,
        width_s: f64,
        amplitude: f64,
    },
    /// +A for `width_s`, then −A for `width_s`.
    Doublet {
        start_s: f64,
        width_s: f64,
        amplitude: f64,
    },
    /// +A for 3 units, −A for 2, +A for 1, −A for 1.
    ThreeTwoOneOne {
        start_s: f64,
        unit_s: f64,
        amplitude: f64,
    },
    /// 0 → A linearly over `duration_s`, then held at A.
    Ramp {
        start_s: f64,
        duration_s: f64,
        amplitude: f64,
    },
    /// A sin(2π f (t − start) + φ) from `start_s` for `duration_s` (None: to the end).
    Sine {
        start_s: f64,
        duration_s: Option<f64>,
        amplitude: f64,
        frequency_hz: f64,
        phase_rad: f64,
    },
    /// A sin(φ(t)) with the frequency swept linearly (or exponentially) from f0 to f1 over `duration_s`.
    Chirp {
        start_s: f64,
        duration_s: f64,
        amplitude: f64,
        start_frequency_hz: f64,
        end_frequency_hz: f64,
        logarithmic: bool,
    },
}

/// 3-2-1-1 switching pattern in units and signs.
const THREE_TWO_ONE_ONE: [(f64, f64); 4] = [(3.0, 1.0), (2.0, -1.0), (1.0, 1.0), (1.0, -1.0)];

#[inline]
fn within(t: f64, start: f64, end: f64) -> bool {
    t >= start && t < end
}

impl Component {
    pub fn start_s(&self) -> f64 {
        match *self {
            Component::Step { start_s, .. }
            | Component::Pulse { start_s, .. }
            | Component::Doublet { start_s, .. }
            | Component::ThreeTwoOneOne { start_s, .. }
            | Component::Ramp { start_s, .. }
            | Component::Sine { start_s, .. }
            | Component::Chirp { start_s, .. } => start_s,
        }
    }

    /// The time after which the component no longer changes (None: never, for an endless sine).
    pub fn end_s(&self) -> Option<f64> {
        Some(match *self {
            Component::Step { start_s, .. } => start_s,
            Component::Pulse {
                start_s, width_s, ..
            } => start_s + width_s,
            Component::Doublet {
                start_s, width_s, ..
            } => start_s + 2.0 * width_s,
            Component::ThreeTwoOneOne {
                start_s, unit_s, ..
            } => start_s + 7.0 * unit_s,
            Component::Ramp {
                start_s,
                duration_s,
                ..
            } => start_s + duration_s,
            Component::Sine {
                start_s,
                duration_s,
                ..
            } => start_s + duration_s?,
            Component::Chirp {
                start_s,
                duration_s,
                ..
            } => start_s + duration_s,
        })
    }

    #[inline]
    pub fn value(&self, t: f64) -> f64 {
        match *self {
            Component::Step { start_s, amplitude } => {
                if t >= start_s {
                    amplitude
                } else {
                    0.0
                }
            }
            Component::Pulse {
                start_s,
                width_s,
                amplitude,
            } => {
                if within(t, start_s, start_s + width_s) {
                    amplitude
                } else {
                    0.0
                }
            }
            Component::Doublet {
                start_s,
                width_s,
                amplitude,
            } => {
                if within(t, start_s, start_s + width_s) {
                    amplitude
                } else if within(t, start_s + width_s, start_s + 2.0 * width_s) {
                    -amplitude
                } else {
                    0.0
                }
            }
            Component::ThreeTwoOneOne {
                start_s,
                unit_s,
                amplitude,
            } => {
                let mut edge = start_s;
                for (units, sign) in THREE_TWO_ONE_ONE {
                    let next = edge + units * unit_s;
                    if within(t, edge, next) {
                        return sign * amplitude;
                    }
                    edge = next;
                }
                0.0
            }
            Component::Ramp {
                start_s,
                duration_s,
                amplitude,
            } => {
                if t < start_s {
                    0.0
                } else if t >= start_s + duration_s {
                    amplitude
                } else {
                    amplitude * (t - start_s) / duration_s
                }
            }
            Component::Sine {
                start_s,
                duration_s,
                amplitude,
                frequency_hz,
                phase_rad,
            } => {
                let end = duration_s.map_or(f64::INFINITY, |d| start_s + d);
                if within(t, start_s, end) {
                    amplitude * (TAU * frequency_hz * (t - start_s) + phase_rad).sin()
                } else {
                    0.0
                }
            }
            Component::Chirp {
                start_s,
                duration_s,
                amplitude,
                start_frequency_hz: f0,
                end_frequency_hz: f1,
                logarithmic,
            } => {
                if !within(t, start_s, start_s + duration_s) {
                    return 0.0;
                }
                let tau = t - start_s;
                // Phase = 2π ∫ f dt.
                let phase = if logarithmic && f0 > 0.0 && f1 > 0.0 && f0 != f1 {
                    let k = (f1 / f0).ln() / duration_s;
                    TAU * f0 * ((k * tau).exp() - 1.0) / k
                } else {
                    TAU * (f0 * tau + 0.5 * (f1 - f0) / duration_s * tau * tau)
                };
                amplitude * phase.sin()
            }
        }
    }

    /// Times where the signal jumps or kinks.
    pub fn breakpoints_s(&self, out: &mut Vec<f64>) {
        match *self {
            Component::Step { start_s, .. } => out.push(start_s),
            Component::Pulse {
                start_s, width_s, ..
            } => out.extend([start_s, start_s + width_s]),
            Component::Doublet {
                start_s, width_s, ..
            } => out.extend([start_s, start_s + width_s, start_s + 2.0 * width_s]),
            Component::ThreeTwoOneOne {
                start_s, unit_s, ..
            } => out.extend([0.0, 3.0, 5.0, 6.0, 7.0].map(|u| start_s + u * unit_s)),
            Component::Ramp {
                start_s,
                duration_s,
                ..
            } => out.extend([start_s, start_s + duration_s]),
            Component::Sine {
                start_s,
                duration_s,
                ..
            } => {
                out.push(start_s);
                if let Some(d) = duration_s {
                    out.push(start_s + d);
                }
            }
            Component::Chirp {
                start_s,
                duration_s,
                ..
            } => out.extend([start_s, start_s + duration_s]),
        }
    }
}

/// When a signal's switches act (docs/scenario-format.md, "When an input acts").
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Switch {
    /// From t ≥ t_b: the sample at t_b and the fixed step starting there see the new value.
    #[default]
    At,
    /// From t > t_b: the sample at t_b and the fixed step starting there still see the old
    /// value (the signal is left-continuous at its switches).
    After,
}

/// A sum of components.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Signal {
    pub components: Vec<Component>,
    pub switch: Switch,
}

impl Signal {
    #[inline]
    pub fn value(&self, t: f64) -> f64 {
        // Left-continuous: the value just before t, which differs from the value at t only at a
        // switch time (every component is continuous from the right elsewhere).
        let t = match self.switch {
            Switch::At => t,
            Switch::After => t.next_down(),
        };
        self.components.iter().map(|c| c.value(t)).sum()
    }

    pub fn breakpoints_s(&self) -> Vec<f64> {
        let mut out = Vec::new();
        for c in &self.components {
            c.breakpoints_s(&mut out);
        }
        out.sort_by(f64::total_cmp);
        out.dedup();
        out
    }

    pub fn is_empty(&self) -> bool {
        self.components.is_empty()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shapes_match_their_definitions() {
        let d = Component::Doublet {
            start_s: 1.0,
            width_s: 0.5,
            amplitude: 2.0,
        };
        assert_eq!(
            [0.99, 1.0, 1.49, 1.5, 1.99, 2.0].map(|t| d.value(t)),
            [0.0, 2.0, 2.0, -2.0, -2.0, 0.0]
        );
        let s = Component::ThreeTwoOneOne {
            start_s: 0.0,
            unit_s: 1.0,
            amplitude: 1.0,
        };
        assert_eq!(
            [0.5, 2.9, 3.0, 4.9, 5.0, 6.0, 6.9, 7.0].map(|t| s.value(t)),
            [1.0, 1.0, -1.0, -1.0, 1.0, -1.0, -1.0, 0.0]
        );
        let r = Component::Ramp {
            start_s: 2.0,
            duration_s: 4.0,
            amplitude: 8.0,
        };
        assert_eq!(
            [1.0, 3.0, 6.0, 10.0].map(|t| r.value(t)),
            [0.0, 2.0, 8.0, 8.0]
        );
        let sine = Component::Sine {
            start_s: 1.0,
            duration_s: None,
            amplitude: 3.0,
            frequency_hz: 0.25,
            phase_rad: 0.0,
        };
        assert!(
            (sine.value(2.0) - 3.0).abs() < 1e-15,
            "quarter period after the start"
        );
    }

    #[test]
    fn chirp_instantaneous_frequency_is_swept() {
        // The phase derivative (numerically) equals 2π f(t), f linear from f0 to f1.
        let c = Component::Chirp {
            start_s: 0.0,
            duration_s: 10.0,
            amplitude: 1.0,
            start_frequency_hz: 0.1,
            end_frequency_hz: 2.1,
            logarithmic: false,
        };
        let phase = |t: f64| {
            let tau = t;
            TAU * (0.1 * tau + 0.5 * 2.0 / 10.0 * tau * tau)
        };
        for t in [0.5, 5.0, 9.5] {
            let h = 1e-6;
            let f = (phase(t + h) - phase(t - h)) / (2.0 * h) / TAU;
            assert!((f - (0.1 + 0.2 * t)).abs() < 1e-6);
            assert!((c.value(t) - phase(t).sin()).abs() < 1e-12);
        }
        let log = Component::Chirp {
            start_s: 0.0,
            duration_s: 10.0,
            amplitude: 1.0,
            start_frequency_hz: 0.1,
            end_frequency_hz: 10.0,
            logarithmic: true,
        };
        // Exponential sweep: f(t) = f0 (f1/f0)^(t/T); check the phase rate at the end.
        let h = 1e-5;
        let t = 9.9;
        let p = |t: f64| {
            let k = (100.0f64).ln() / 10.0;
            TAU * 0.1 * ((k * t).exp() - 1.0) / k
        };
        assert!(
            ((p(t + h) - p(t - h)) / (2.0 * h) / TAU - 0.1 * 100f64.powf(t / 10.0)).abs() < 1e-4
        );
        assert!((log.value(t) - p(t).sin()).abs() < 1e-12);
    }

    #[test]
    fn sums_and_breakpoints() {
        let mut components = step_and_pulse();
        components.push(Component::Doublet {
            start_s: 1.0,
            width_s: 0.5,
            amplitude: 2.0,
        });
        let s = Signal {
            components,
            switch: Switch::At,
        };
        assert!((s.value(1.1) - 3.1).abs() < 1e-15);
        assert_eq!(s.breakpoints_s(), vec![0.0, 1.0, 1.25, 1.5, 2.0]);
    }

    /// A step of 0.1 at 0 s and a pulse of 1 from 1 s to 1.25 s.
    fn step_and_pulse() -> Vec<Component> {
        vec![
            Component::Step {
                start_s: 0.0,
                amplitude: 0.1,
            },
            Component::Pulse {
                start_s: 1.0,
                width_s: 0.25,
                amplitude: 1.0,
            },
        ]
    }

    /// `switch = "after"`: at each switch time the old value, just after it the new one; in
    /// between the two conventions agree.
    #[test]
    fn after_is_left_continuous_at_the_switches() {
        let components = step_and_pulse();
        let at = Signal {
            components: components.clone(),
            switch: Switch::At,
        };
        let after = Signal {
            components,
            switch: Switch::After,
        };
        assert_eq!((at.value(0.0), after.value(0.0)), (0.1, 0.0));
        assert_eq!((at.value(1.0), after.value(1.0)), (1.1, 0.1));
        assert_eq!((at.value(1.25), after.value(1.25)), (0.1, 1.1));
        assert_eq!(at.value(1.1), after.value(1.1));
        assert_eq!(at.breakpoints_s(), after.breakpoints_s());
    }
}
