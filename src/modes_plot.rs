//! Plots of a `modes --sweep` (plotters, PNG and SVG): exact vs approximate mode parameters
//! against the first swept field, one column of panels per model. With several sweeps, one set
//! of files per combination of the other swept values (`<name>_<k>.png`, the title says which).

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use plotters::coord::Shift;
use plotters::prelude::*;
use windaxis_scenario::campaign::Sweep;

use crate::Failure;
use windaxis_scenario::modes_sweep::{Point, PointModel};

/// Which value of a compared quantity a series shows.
#[derive(Clone, Copy)]
enum Estimate {
    Exact,
    Literal,
    Paper,
    Traditional,
    Quartic,
}

/// A series' value at one point (None: not defined there).
type Value = Box<dyn Fn(&PointModel) -> Option<f64>>;

/// One series: legend, colour, value at a point.
struct Series {
    label: &'static str,
    color: RGBColor,
    value: Value,
}

struct Panel {
    y_label: &'static str,
    series: Vec<Series>,
}

struct Figure {
    stem: &'static str,
    title: &'static str,
    panels: Vec<Panel>,
}

const EXACT: RGBColor = RGBColor(0, 0, 0);
const LITERAL: RGBColor = RGBColor(31, 119, 180);
const PAPER: RGBColor = RGBColor(44, 160, 44);
const TRADITIONAL: RGBColor = RGBColor(214, 39, 40);
const QUARTIC: RGBColor = RGBColor(148, 103, 189);
const FONT: &str = "sans-serif";

fn quantity(mode: &'static str, q: &'static str, e: Estimate) -> Series {
    let (label, color) = match e {
        Estimate::Exact => ("exact (eigenvalue)", EXACT),
        Estimate::Literal => ("re-derived (N_p2 kept)", LITERAL),
        Estimate::Paper => ("paper, literally (N_p2 dropped)", PAPER),
        Estimate::Traditional => ("traditional (common practice)", TRADITIONAL),
        Estimate::Quartic => ("traditional quartic −a0/a1", QUARTIC),
    };
    Series {
        label,
        color,
        value: Box::new(move |m: &PointModel| {
            let r = m.row(mode, q)?;
            match e {
                Estimate::Exact => r.exact,
                Estimate::Literal => Some(r.literal),
                Estimate::Paper => r.literal_paper,
                Estimate::Traditional => Some(r.traditional),
                Estimate::Quartic => r.traditional_quartic,
            }
        }),
    }
}

fn panel(y_label: &'static str, mode: &'static str, q: &'static str, e: &[Estimate]) -> Panel {
    Panel {
        y_label,
        series: e.iter().map(|&e| quantity(mode, q, e)).collect(),
    }
}

fn figures() -> Vec<Figure> {
    use Estimate::*;
    let lit = [Exact, Literal, Traditional];
    let criterion = |label, color, value: fn(&PointModel) -> Option<f64>| Series {
        label,
        color,
        value: Box::new(value),
    };
    vec![
        Figure {
            stem: "dutch_roll",
            title: "Dutch roll",
            panels: vec![
                panel(
                    "ω_DR (rad/s)",
                    "dutch_roll",
                    "natural_frequency_rps",
                    &[Exact, Literal, Paper, Traditional],
                ),
                panel(
                    "ζ_DR",
                    "dutch_roll",
                    "damping_ratio",
                    &[Exact, Literal, Paper, Traditional],
                ),
            ],
        },
        Figure {
            stem: "roll",
            title: "Roll mode",
            panels: vec![panel("λ_roll (1/s)", "roll", "eigenvalue_per_s", &lit)],
        },
        Figure {
            stem: "spiral",
            title: "Spiral mode",
            panels: vec![panel(
                "λ_spiral (1/s)",
                "spiral",
                "eigenvalue_per_s",
                &[Exact, Literal, Paper, Traditional, Quartic],
            )],
        },
        Figure {
            stem: "short_period",
            title: "Short period",
            panels: vec![
                panel(
                    "ω_sp (rad/s)",
                    "short_period",
                    "natural_frequency_rps",
                    &lit,
                ),
                panel("ζ_sp", "short_period", "damping_ratio", &lit),
            ],
        },
        Figure {
            stem: "phugoid",
            title: "Phugoid",
            panels: vec![
                panel("ω_ph (rad/s)", "phugoid", "natural_frequency_rps", &lit),
                panel("ζ_ph", "phugoid", "damping_ratio", &lit),
            ],
        },
        Figure {
            stem: "trim_controls",
            title: "Trim controls (a turn's: what holds it)",
            panels: vec![
                Panel {
                    y_label: "rudder (deg)",
                    series: vec![criterion("trim", EXACT, |m| Some(m.trim_controls_deg[2]))],
                },
                Panel {
                    y_label: "aileron (deg)",
                    series: vec![criterion("trim", EXACT, |m| Some(m.trim_controls_deg[1]))],
                },
                Panel {
                    y_label: "elevator (deg)",
                    series: vec![criterion("trim", EXACT, |m| Some(m.trim_controls_deg[0]))],
                },
            ],
        },
        Figure {
            stem: "dutch_roll_criteria",
            title: "Directional criteria vs exact ω²_DR T_f² = ω²_DR I_zz/(qbar S b)",
            panels: vec![Panel {
                y_label: "non-dimensional",
                series: vec![
                    criterion("exact ω²_DR T_f²", EXACT, |m| {
                        m.directional.omega2_exact_nd
                    }),
                    criterion("C_nβ − (C_lβ/C_lp2)(C_np2 − κ)", LITERAL, |m| {
                        Some(m.directional.stiffness)
                    }),
                    criterion("C_nβ + κ C_lβ/C_lp2 (paper)", PAPER, |m| {
                        Some(m.directional.stiffness_paper)
                    }),
                    criterion("C_nβ,dyn (Eq. 57)", TRADITIONAL, |m| {
                        Some(m.directional.cn_beta_dyn)
                    }),
                ],
            }],
        },
    ]
}

fn register_font() -> Result<(), Failure> {
    static REGISTERED: OnceLock<bool> = OnceLock::new();
    let ok = *REGISTERED.get_or_init(|| {
        plotters::style::register_font(FONT, FontStyle::Normal, dejavu::sans::regular()).is_ok()
    });
    if ok {
        Ok(())
    } else {
        Err(Failure::run(
            "internal error: the embedded DejaVu Sans font does not load",
        ))
    }
}

/// (lo, hi) of the finite values, padded by 5 % (a degenerate range gets a small width).
fn range(values: impl Iterator<Item = f64>) -> Option<(f64, f64)> {
    let (lo, hi) = values
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        });
    if !lo.is_finite() {
        return None;
    }
    // A spread at round-off level (a quantity the swept field cannot move) is drawn flat, not
    // stretched over the whole axis as if it varied.
    let pad = if hi - lo > 1e-6 * lo.abs().max(hi.abs()) {
        0.05 * (hi - lo)
    } else {
        (0.05 * lo.abs()).max(1e-6)
    };
    Some((lo - pad, hi + pad))
}

/// The corner of a panel with the fewest data points under it (the legend goes there).
fn legend_corner(
    x: &[f64],
    series: &[Vec<Option<f64>>],
    (x0, x1): (f64, f64),
    (y0, y1): (f64, f64),
) -> SeriesLabelPosition {
    let corners = [
        (SeriesLabelPosition::UpperLeft, false, true),
        (SeriesLabelPosition::UpperRight, true, true),
        (SeriesLabelPosition::LowerLeft, false, false),
        (SeriesLabelPosition::LowerRight, true, false),
    ];
    let count = |right: bool, upper: bool| {
        series
            .iter()
            .flat_map(|ys| x.iter().zip(ys))
            .filter_map(|(xv, y)| Some(((xv - x0) / (x1 - x0), (y.as_ref()? - y0) / (y1 - y0))))
            .filter(|(u, v)| {
                (if right { *u > 0.5 } else { *u < 0.5 })
                    && (if upper { *v > 0.6 } else { *v < 0.4 })
            })
            .count()
    };
    corners
        .into_iter()
        .min_by_key(|(_, right, upper)| count(*right, *upper))
        .map(|(corner, _, _)| corner)
        .expect("four corners")
}

/// One figure's drawing: rows = panels, columns = models.
fn draw<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    figure: &Figure,
    title: &str,
    x_label: &str,
    x: &[f64],
    models: &[(&str, Vec<Option<&PointModel>>)],
) -> Result<(), String> {
    let e = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    root.fill(&WHITE).map_err(e)?;
    let body = root.titled(title, (FONT, 22)).map_err(e)?;
    let areas = body.split_evenly((figure.panels.len(), models.len()));
    let (x0, x1) = range(x.iter().copied()).unwrap_or((0.0, 1.0));
    for (i, p) in figure.panels.iter().enumerate() {
        for (j, (model, points)) in models.iter().enumerate() {
            let area = &areas[i * models.len() + j];
            let values = |s: &Series| -> Vec<Option<f64>> {
                points
                    .iter()
                    .map(|m| m.and_then(|m| (s.value)(m)).filter(|v| v.is_finite()))
                    .collect()
            };
            let all: Vec<Vec<Option<f64>>> = p.series.iter().map(values).collect();
            let (y0, y1) = range(all.iter().flatten().flatten().copied()).unwrap_or((0.0, 1.0));
            let mut chart = ChartBuilder::on(area)
                .caption(format!("{model} model"), (FONT, 16))
                .margin(12)
                .x_label_area_size(40)
                .y_label_area_size(70)
                .build_cartesian_2d(x0..x1, y0..y1)
                .map_err(e)?;
            chart
                .configure_mesh()
                .x_desc(x_label)
                .y_desc(p.y_label)
                .light_line_style(RGBColor(236, 236, 236))
                .label_style((FONT, 13))
                .axis_desc_style((FONT, 14))
                .draw()
                .map_err(e)?;
            for (s, ys) in p.series.iter().zip(&all) {
                // The exact value is drawn first and wider, so it shows under a close estimate.
                let width = if s.color == EXACT { 5 } else { 2 };
                let style = ShapeStyle::from(&s.color).stroke_width(width);
                // A missing value (no trim, no such root) breaks the line.
                let mut runs: Vec<Vec<(f64, f64)>> = vec![Vec::new()];
                for (xv, y) in x.iter().zip(ys) {
                    match y {
                        Some(y) => runs.last_mut().expect("one run").push((*xv, *y)),
                        None if !runs.last().expect("one run").is_empty() => runs.push(Vec::new()),
                        None => {}
                    }
                }
                let mut labelled = false;
                for run in runs.into_iter().filter(|r| !r.is_empty()) {
                    let drawn = chart
                        .draw_series(LineSeries::new(run.clone(), style))
                        .map_err(e)?;
                    if !labelled {
                        let color = s.color;
                        drawn.label(s.label).legend(move |(lx, ly)| {
                            PathElement::new(vec![(lx, ly), (lx + 20, ly)], color.stroke_width(2))
                        });
                        labelled = true;
                    }
                    chart
                        .draw_series(run.iter().map(|&pt| Circle::new(pt, 3, s.color.filled())))
                        .map_err(e)?;
                }
            }
            chart
                .configure_series_labels()
                .position(legend_corner(x, &all, (x0, x1), (y0, y1)))
                .label_font((FONT, 12))
                .background_style(WHITE.mix(0.85))
                .border_style(BLACK)
                .draw()
                .map_err(e)?;
        }
    }
    root.present().map_err(e)
}

/// Whether [`write_all`] may write a file of this name: `<figure stem>[_<k>].png|svg`.
pub fn writes(name: &str) -> bool {
    let Some(base) = name
        .strip_suffix(".png")
        .or_else(|| name.strip_suffix(".svg"))
    else {
        return false;
    };
    figures().iter().any(|f| {
        base.strip_prefix(f.stem).is_some_and(|rest| {
            rest.is_empty()
                || rest
                    .strip_prefix('_')
                    .is_some_and(|k| !k.is_empty() && k.bytes().all(|b| b.is_ascii_digit()))
        })
    })
}

/// Writes every figure (PNG and SVG) into `dir`; returns the files written.
pub fn write_all(dir: &Path, sweeps: &[Sweep], points: &[Point]) -> Result<Vec<PathBuf>, Failure> {
    register_font()?;
    std::fs::create_dir_all(dir).map_err(|e| Failure::input(format!("{}: {e}", dir.display())))?;
    let Some(first) = sweeps.first() else {
        return Ok(Vec::new());
    };
    // The first sweep varies slowest: a slice with the other sweeps fixed is every `inner`-th point.
    let inner: usize = sweeps[1..].iter().map(|s| s.points).product();
    let mut written = Vec::new();
    for k in 0..inner {
        let slice: Vec<&Point> = points.iter().skip(k).step_by(inner).collect();
        let x: Vec<f64> = slice.iter().map(|p| p.values[0]).collect();
        let fixed: Vec<String> = sweeps[1..]
            .iter()
            .zip(&slice.first().map_or(&[][..], |p| &p.values[1..]).to_vec())
            .map(|(s, v)| format!("{} = {v}", s.path.text))
            .collect();
        let model_names: Vec<&str> = slice
            .first()
            .map(|p| p.models.iter().map(|(n, _)| *n).collect())
            .unwrap_or_default();
        let models: Vec<(&str, Vec<Option<&PointModel>>)> = model_names
            .iter()
            .enumerate()
            .map(|(j, n)| {
                (
                    *n,
                    slice.iter().map(|p| p.models[j].1.as_ref().ok()).collect(),
                )
            })
            .collect();
        let suffix = if inner == 1 {
            String::new()
        } else {
            format!("_{}", k + 1)
        };
        for figure in figures() {
            let title = if fixed.is_empty() {
                figure.title.to_string()
            } else {
                format!("{} ({})", figure.title, fixed.join(", "))
            };
            let size = (
                600 * models.len().max(1) as u32,
                60 + 380 * figure.panels.len() as u32,
            );
            let png = dir.join(format!("{}{suffix}.png", figure.stem));
            let svg = dir.join(format!("{}{suffix}.svg", figure.stem));
            let fail = |p: &Path, e: String| Failure::input(format!("{}: {e}", p.display()));
            draw(
                &BitMapBackend::new(&png, size).into_drawing_area(),
                &figure,
                &title,
                &first.path.text,
                &x,
                &models,
            )
            .map_err(|e| fail(&png, e))?;
            draw(
                &SVGBackend::new(&svg, size).into_drawing_area(),
                &figure,
                &title,
                &first.path.text,
                &x,
                &models,
            )
            .map_err(|e| fail(&svg, e))?;
            written.push(png);
            written.push(svg);
        }
    }
    Ok(written)
}
