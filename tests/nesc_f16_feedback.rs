//! A scenario's `[[feedback]]` blocks and a DAVE-ML control law in one loop, on one controller
//! seam: NESC case 13.3 (the F-16 with F16_control.dml turning from 45° to 60°) with a yaw
//! damper block adding 0.5°/(°/s) of body yaw rate to `rudderDeflection` flies the same
//! trajectory as the same case whose F16_control.dml has that term written into its rudder
//! equation (an independent implementation of the same damper: DAVE-ML MathML instead of a
//! block), and a visibly different one from the case without it.

mod common;

use std::path::Path;

use common::{CaseTable, nesc_dir, root, run_case, scratch, windaxis};

const CASE: &str = "scenarios/nesc/atmos_13p3_subsonic_heading_change_f16.toml";
const CONTROL: &str = "models/F16_package/F16_S119_source/F16_control.dml";
/// The damper gain, deg of rudder per deg/s of yaw rate.
const GAIN: f64 = 0.5;

/// Writes the scenario `text` and flies it.
fn fly(nesc: &Path, name: &str, text: &str) -> CaseTable {
    let path = scratch("nesc-feedback", &format!("{name}.toml"));
    std::fs::write(&path, text).unwrap();
    run_case(nesc, &path, "nesc-feedback", name)
}

/// max over rows of |a − b| / (1 + max |b| of the column), and that column.
fn worst(a: &CaseTable, b: &CaseTable) -> (f64, String) {
    assert_eq!(a.names, b.names);
    assert_eq!(a.rows.len(), b.rows.len());
    let mut w = (0.0, String::new());
    for (k, name) in a.names.iter().enumerate() {
        let scale = 1.0 + b.rows.iter().fold(0.0_f64, |m, r| m.max(r[k].abs()));
        for (ra, rb) in a.rows.iter().zip(&b.rows) {
            let d = (ra[k] - rb[k]).abs() / scale;
            if d > w.0 {
                w = (d, name.clone());
            }
        }
    }
    w
}

#[test]
fn feedback_block_on_a_daveml_vehicle_equals_the_same_damper_in_the_control_law() {
    let Some(nesc) = nesc_dir() else { return };
    let case = std::fs::read_to_string(root().join(CASE)).unwrap();
    let with_block = format!(
        "{case}\n[[feedback]]\nname = \"yaw_damper\"\nkind = \"gain\"\ninput = \"r_dps\"\ngain = {GAIN}\nchannel = \"rudderDeflection\"\n"
    );

    // F16_control.dml's rudder: rdr = −30·totPedal + 0.008·ail; add GAIN·(180/π)·rb (rb in rad/s).
    let law = std::fs::read_to_string(nesc.join(CONTROL)).unwrap();
    let rudder_term = "<cn>0.008</cn>\n            <ci>ail</ci>\n          </apply>\n";
    assert!(
        law.contains(rudder_term),
        "F16_control.dml's rudder equation changed"
    );
    let damped_law = law.replacen(
        rudder_term,
        &format!(
            "{rudder_term}          <apply><times/><cn>{}</cn><ci>rb</ci></apply>\n",
            GAIN * 180.0 / std::f64::consts::PI
        ),
        1,
    );
    let law_path = scratch("nesc-feedback", "F16_control_yaw_damper.dml");
    std::fs::write(&law_path, damped_law).unwrap();
    let in_law = case.replacen(CONTROL, &law_path.display().to_string(), 1);

    let block = fly(&nesc, "block", &with_block);
    let law = fly(&nesc, "law", &in_law);
    let plain = fly(&nesc, "plain", &case);

    // The block's output is a CSV column: the gain times the yaw rate relative to the air
    // (the Earth rate removed), close to the inertial yaw rate column.
    let damper = block
        .names
        .iter()
        .position(|n| n == "feedback.yaw_damper")
        .unwrap();
    let r = block
        .names
        .iter()
        .position(|n| n == "bodyAngularRateWrtEi_deg_s_Yaw")
        .unwrap();
    for row in &block.rows {
        assert!(
            (row[damper] - GAIN * row[r]).abs() < 0.01,
            "{} vs {}",
            row[damper],
            row[r]
        );
    }
    let mcap = std::fs::read(scratch("nesc-feedback", "block.mcap")).unwrap();
    assert!(
        mcap.windows(16).any(|w| w == b"/daveml/feedback"),
        "no feedback topic in the MCAP"
    );
    let block = CaseTable {
        names: block.names[..damper].to_vec(),
        rows: block.rows.iter().map(|r| r[..damper].to_vec()).collect(),
    };
    let (same, column) = worst(&block, &law);
    assert!(same < 1e-10, "block vs law differ by {same:e} in {column}");
    let (effect, column) = worst(&block, &plain);
    assert!(
        effect > 1e-3,
        "the damper changed nothing ({effect:e} in {column})"
    );
}

/// A block's `channel` on a DAVE-ML vehicle is checked against the files' free variables and
/// reported at that key (exit 2).
#[test]
fn feedback_channel_naming_no_free_variable_is_an_error_at_the_key() {
    let Some(nesc) = nesc_dir() else { return };
    let case = std::fs::read_to_string(root().join(CASE)).unwrap();
    let lines = case.lines().count();
    let text = format!(
        "{case}\n[[feedback]]\nname = \"yd\"\nkind = \"gain\"\ninput = \"r_dps\"\ngain = 0.5\nchannel = \"noSuchRudder\"\n"
    );
    let path = scratch("nesc-feedback", "bad_channel.toml");
    std::fs::write(&path, text).unwrap();
    let out = windaxis()
        .current_dir(root())
        .env("WINDAXIS_NESC_DIR", &nesc)
        .arg("validate")
        .arg(&path)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    let expected = format!(
        "{}:{}:11: feedback[0].channel: `noSuchRudder` names no free variable",
        path.display(),
        lines + 7
    );
    assert!(
        stderr.contains(&expected),
        "expected `{expected}` in: {stderr}"
    );
}
