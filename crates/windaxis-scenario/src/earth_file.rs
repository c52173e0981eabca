//! `[earth]` of a scenario (docs/scenario-format.md): flat (with its gravity), a sphere
//! (rotating or not) or WGS-84, read the same way for aircraft-file and DAVE-ML vehicles.

use serde::Deserialize;
use toml::Spanned;
use windaxis_core::earth::round::{
    WGS84_EQUATORIAL_RADIUS_M, WGS84_GM_M3PS2, WGS84_ROTATION_RATE_RPS,
};
use windaxis_core::earth::{Earth, FlatEarth, RoundEarth};
use windaxis_core::gravity::Gravity;

use crate::error::{At, FileError, Num, Str, first_given, name_of, span_of};
use crate::units::FOOT_M;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct EarthRaw {
    model: Str,
    radius_m: Option<Num>,
    radius_ft: Option<Num>,
    gravitational_parameter_m3ps2: Option<Num>,
    gravitational_parameter_ft3ps2: Option<Num>,
    rotation_rate_rps: Option<Num>,
    gravity_mps2: Option<Num>,
    gravity_fps2: Option<Num>,
}

const EARTH_MODELS: [(u8, &str); 4] = [
    (0, "flat"),
    (1, "sphere"),
    (2, "rotating_sphere"),
    (3, "wgs84"),
];

/// `[earth]`: the Earth model a scenario flies over (default: the flat Earth with standard
/// gravity), for both kinds of scenario.
pub(crate) fn validate_earth(
    top: &At<'_>,
    raw: &Option<Spanned<EarthRaw>>,
) -> Result<Earth, FileError> {
    let Some(raw) = raw else {
        return Ok(Earth::Flat(FlatEarth::default()));
    };
    let at = top.child("earth", raw.span());
    let r = raw.get_ref();
    let kind = name_of(&EARTH_MODELS, &r.model, &at, "model")?;
    let sphere_keys = [
        ("radius_m", span_of(&r.radius_m)),
        ("radius_ft", span_of(&r.radius_ft)),
        (
            "gravitational_parameter_m3ps2",
            span_of(&r.gravitational_parameter_m3ps2),
        ),
        (
            "gravitational_parameter_ft3ps2",
            span_of(&r.gravitational_parameter_ft3ps2),
        ),
        ("rotation_rate_rps", span_of(&r.rotation_rate_rps)),
    ];
    let flat_keys = [
        ("gravity_mps2", span_of(&r.gravity_mps2)),
        ("gravity_fps2", span_of(&r.gravity_fps2)),
    ];
    let refuse = |keys: &[(&'static str, Option<std::ops::Range<usize>>)], why: &str| {
        match first_given(keys) {
            Some((key, span)) => Err(at.err(key, span, why.to_string())),
            None => Ok(()),
        }
    };
    match kind {
        0 => {
            refuse(
                &sphere_keys,
                "applies to the round models (`sphere`, `rotating_sphere`), not to model = \"flat\"",
            )?;
            let g = at.one_of(
                &[
                    ("gravity_mps2", &r.gravity_mps2, 1.0),
                    ("gravity_fps2", &r.gravity_fps2, FOOT_M),
                ],
                false,
            )?;
            let gravity = match g {
                Some(g) => Gravity::Constant {
                    acceleration_mps2: at.positive(&g, "gravity")?,
                },
                None => Gravity::default(),
            };
            Ok(Earth::Flat(FlatEarth { gravity }))
        }
        3 => {
            refuse(
                &sphere_keys,
                "model = \"wgs84\" uses the WGS-84 constants (docs/scenario-format.md); give a sphere to change them",
            )?;
            refuse(&flat_keys, "applies to model = \"flat\" only")?;
            Ok(Earth::Round(RoundEarth::WGS84))
        }
        _ => {
            refuse(&flat_keys, "applies to model = \"flat\" only")?;
            let radius_m = match at.one_of(
                &[
                    ("radius_m", &r.radius_m, 1.0),
                    ("radius_ft", &r.radius_ft, FOOT_M),
                ],
                false,
            )? {
                Some(g) => at.positive(&g, "the radius")?,
                None => WGS84_EQUATORIAL_RADIUS_M,
            };
            let gm = match at.one_of(
                &[
                    (
                        "gravitational_parameter_m3ps2",
                        &r.gravitational_parameter_m3ps2,
                        1.0,
                    ),
                    (
                        "gravitational_parameter_ft3ps2",
                        &r.gravitational_parameter_ft3ps2,
                        FOOT_M * FOOT_M * FOOT_M,
                    ),
                ],
                false,
            )? {
                Some(g) => at.positive(&g, "the gravitational parameter")?,
                None => WGS84_GM_M3PS2,
            };
            let rotation = if kind == 1 {
                if let Some(n) = &r.rotation_rate_rps {
                    return Err(at.err(
                        "rotation_rate_rps",
                        n.span(),
                        "model = \"sphere\" does not rotate; use model = \"rotating_sphere\"",
                    ));
                }
                0.0
            } else {
                match &r.rotation_rate_rps {
                    Some(n) => at.finite("rotation_rate_rps", n)?,
                    None => WGS84_ROTATION_RATE_RPS,
                }
            };
            Ok(Earth::Round(RoundEarth::sphere(radius_m, gm, rotation)))
        }
    }
}
