//! Every validation rule, one line per case: an edit of the paper's file and the key path
//! (and a piece of the expectation) that the message must name.

use rps3_model::{Format, LoadError, ParamFile, Params, PAPER_TOML};

fn errors_of(text: &str, format: Format) -> Vec<String> {
    match Params::parse(text, format, "robot.toml") {
        Ok(_) => vec![],
        Err(LoadError::Invalid(e)) => e.0.iter().map(|e| e.to_string()).collect(),
        Err(other) => vec![other.to_string()],
    }
}

// `CASES`: every rule's case, shared with the C runtime's differential test
// (tests/tests/c_fmu_checks.rs).
include!("../../tests/fixtures/validation_cases.rs");

#[test]
fn each_rule_names_its_key() {
    for (what, find, replace, fragments) in CASES {
        assert!(PAPER_TOML.contains(find), "{what}: the paper file has no {find:?}");
        let errors = errors_of(&PAPER_TOML.replacen(find, replace, 1), Format::Toml);
        assert_eq!(errors.len(), 1, "{what}: expected one error, got {errors:#?}");
        for f in *fragments {
            assert!(errors[0].contains(f), "{what}: {:?} does not mention {f:?}", errors[0]);
        }
    }
}

#[test]
fn all_problems_reported_at_once() {
    let text = PAPER_TOML
        .replacen("mass = 1821.55", "mass = -1.0", 1)
        .replacen("com_from_base = 0.17", "com_from_base = -0.17", 1)
        .replacen("base = [0.208, 2.135, 0.03]", "base = [0.208, 2.2, 0.03]", 1);
    let errors = errors_of(&text, Format::Toml);
    assert_eq!(errors.len(), 3, "{errors:#?}");
    let structural = PAPER_TOML.replacen("mass = 2.52", "mass = true\nextra = 1", 1).replacen("inertia_axial = 0.0028\n", "", 1);
    assert_eq!(errors_of(&structural, Format::Toml).len(), 3);
}

#[test]
fn leg_count() {
    let two_legs = PAPER_TOML.rsplitn(2, "[[leg]]").nth(1).unwrap().to_string();
    let errors = errors_of(&two_legs, Format::Toml);
    assert!(errors.iter().any(|e| e.contains("leg = 2 [[leg]] entries: expected exactly 3")), "{errors:#?}");
}

#[test]
fn syntax_errors_name_line_and_column() {
    let text = PAPER_TOML.replacen("mass = 5.32", "mass = = 5.32", 1);
    let errors = errors_of(&text, Format::Toml);
    let line = PAPER_TOML.lines().position(|l| l.starts_with("mass = 5.32")).unwrap() + 1;
    assert!(errors[0].starts_with(&format!("robot.toml:{line}:")), "{errors:?}");
    assert!(errors[0].contains("malformed TOML"), "{errors:?}");
    let json = errors_of("{\"gravity\": [0, 0,", Format::Json);
    assert!(json[0].starts_with("robot.toml:1:") && json[0].contains("malformed JSON"), "{json:?}");
}

#[test]
fn json_and_toml_round_trip() {
    let p = Params::paper();
    let from_toml = Params::parse(&p.get().to_toml_string(), Format::Toml, "t").unwrap();
    let from_json = Params::parse(&p.get().to_json_string(), Format::Json, "j").unwrap();
    assert_eq!(from_toml, p);
    assert_eq!(from_json, p);
    let json_errors = errors_of(&p.get().to_json_string().replacen("1821.55", "-2.0", 1), Format::Json);
    assert_eq!(json_errors, ["robot.toml: platform.mass = -2: expected a mass > 0"]);
}

#[test]
fn flat_layout_round_trip_and_validation() {
    let p = Params::paper();
    let a = p.to_array();
    assert_eq!(Params::from_arrays(&a, &p.limits_array()).unwrap(), p);
    assert_eq!(a[rps3_model::param_index("leg[2].platform[1]").unwrap()], -0.208);
    let mut bad = a;
    bad[rps3_model::param_index("piston.mass").unwrap()] = 0.0;
    let e = Params::from_array(&bad).unwrap_err();
    assert_eq!(e.to_string(), "<parameters>: piston.mass = 0: expected a mass > 0");
}

#[test]
fn files_on_disk() {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../params");
    assert_eq!(Params::load(format!("{dir}/paper.toml")).unwrap(), Params::paper());
    let missing = Params::load("/nonexistent/robot.toml").unwrap_err().to_string();
    assert!(missing.starts_with("/nonexistent/robot.toml: cannot read"), "{missing}");
    let ext = Params::load(format!("{dir}/paper.yaml")).unwrap_err().to_string();
    assert!(ext.contains("expected a .toml or .json"), "{ext}");
    let _: &ParamFile = Params::paper().get();
}

#[test]
fn embedded_default_equals_the_shipped_file() {
    let file = Params::parse(PAPER_TOML, Format::Toml, "params/paper.toml").unwrap();
    assert_eq!(file, Params::paper());
    assert_eq!(file.to_array(), rps3_model::PAPER_FLAT);
}

#[test]
fn limits_defaults_follow_section_14() {
    // Without [limits]: leg_length = [0.5 l_min(home), 2 l_max(home)], home (0.516, 0, 0),
    // det_ja_ratio 0.05, no coordinate ranges.
    let without = PAPER_TOML.split("\n[limits]").next().unwrap();
    let p = Params::parse(without, Format::Toml, "robot.toml").unwrap();
    let l = p.limits();
    // At the home pose (gamma = 0) leg 1 is 0.437 m and legs 2 and 3 are 0.430 m (at t = 0
    // of the paper trajectory, gamma = 0.03, MODEL.md section 9 has 0.369 and 0.492 m).
    let home = rps3_model::home_pose(&p.to_array(), &[0.516, 0.0, 0.0]);
    let (lo, hi) = (home.leg_len[0].min(home.leg_len[1]), home.leg_len[0].max(home.leg_len[1]));
    assert_eq!(l.leg_length, [0.5 * lo, 2.0 * hi]);
    assert!((lo - 0.430).abs() < 1e-3 && (hi - 0.437).abs() < 1e-3, "{lo} {hi}");
    assert_eq!(l.home, [0.516, 0.0, 0.0]);
    assert_eq!(l.det_ja_ratio, 0.05);
    assert_eq!(l.z, [f64::NEG_INFINITY, f64::INFINITY]);
    // The embedded paper default: leg_length = [0.30, 0.60].
    assert_eq!(Params::paper().limits().leg_length, [0.30, 0.60]);
    assert_eq!(Params::paper().limits_array(), rps3_model::PAPER_LIMITS);
    // Given in JSON, same rules.
    let json = Params::paper().get().to_json_string().replacen("0.3,", "0.7,", 1);
    let errors = errors_of(&json, Format::Json);
    assert!(errors.iter().any(|e| e.contains("limits.leg_length[2] = 0.6")), "{errors:#?}");
}

#[test]
fn home_determinant_is_positive_and_known() {
    // det JA at the home pose sets the branch; the paper robot's is about +1.80 m^2.
    let ws = *Params::paper().workspace();
    assert!((ws.det_ja_home - 1.7985).abs() < 1e-3, "{}", ws.det_ja_home);
}

#[test]
fn workspace_messages_name_the_limit_and_values() {
    let ws = *Params::paper().workspace();
    let msg = |q: [f64; 3], l: [f64; 3], d: f64| ws.check(&q, &l, d).unwrap_err().to_string();
    assert_eq!(
        msg([0.516, 0.0, 0.0], [0.4, 0.027, 0.4], 1.8),
        "leg 2 length 0.027 m is below limits.leg_length min 0.3 m"
    );
    assert_eq!(msg([0.516, 0.0, 0.0], [0.4, 0.4, 0.61], 1.8), "leg 3 length 0.61 m is above limits.leg_length max 0.6 m");
    assert!(msg([0.516, 0.0, 0.0], [0.4, 0.4, 0.4], 0.05 * ws.det_ja_home * 0.6)
        .starts_with("det JA / det JA(home) = 0.03"));
    assert!(msg([0.516, 0.0, 0.0], [0.4, 0.4, 0.4], -0.2).contains("on another assembly branch"));
    assert!(ws.check(&[0.516, 0.0, 0.0], &[0.4, 0.4, 0.4], f64::NAN).is_err());
    assert!(ws.check(&[f64::NAN, 0.0, 0.0], &[0.4, 0.4, 0.4], 1.8).is_err());
    assert!(ws.check(&[0.516, 0.0, 0.0], &[0.4, 0.4, 0.4], 1.8).is_ok());
    assert!(ws.holds(&[0.516, 0.0, 0.0], &[0.4, 0.4, 0.4], 1.8));
    assert!(!ws.holds(&[0.516, 0.0, 0.0], &[0.4, f64::NAN, 0.4], 1.8));
    let ranged = Params::parse(
        &PAPER_TOML.replacen("leg_length = [0.30, 0.60]", "leg_length = [0.30, 0.60]\nz = [0.4, 0.6]\nbeta = [-0.1, 0.1]", 1),
        Format::Toml,
        "r.toml",
    )
    .unwrap();
    let ws = *ranged.workspace();
    let e = ws.check(&[0.3, 0.0, 0.0], &[0.4; 3], 1.8).unwrap_err().to_string();
    assert_eq!(e, "z = 0.3 m is below limits.z min 0.4 m");
    let e = ws.check(&[0.5, 0.2, 0.0], &[0.4; 3], 1.8).unwrap_err().to_string();
    assert_eq!(e, "beta = 0.2 rad is above limits.beta max 0.1 rad");
}

#[test]
fn a_singular_home_is_refused() {
    // The paper robot's singular pose near z = 0.0615 m, by bisection on det JA.
    let flat = Params::paper().to_array();
    let det = |z: f64| rps3_model::home_pose(&flat, &[z, 0.0, 0.0]).det_ja;
    let (mut lo, mut hi) = (0.05, 0.07);
    assert!(det(lo).signum() != det(hi).signum());
    for _ in 0..80 {
        let mid = 0.5 * (lo + hi);
        if det(mid).signum() == det(lo).signum() { lo = mid } else { hi = mid }
    }
    let text = PAPER_TOML.replacen("leg_length = [0.30, 0.60]", &format!("leg_length = [0.001, 0.60]\nhome = [{lo}, 0.0, 0.0]"), 1);
    let errors = errors_of(&text, Format::Toml);
    assert_eq!(errors.len(), 1, "{errors:#?}");
    assert!(errors[0].contains(&format!("limits.home = [{lo}, 0, 0]")) && errors[0].contains("away from singular poses"), "{errors:?}");
}

#[test]
fn limits_must_be_a_table() {
    let text = format!("limits = 3\n{}", PAPER_TOML.split("\n[limits]").next().unwrap());
    assert_eq!(errors_of(&text, Format::Toml), ["robot.toml: limits = 3: expected a table, found a number"]);
}

#[test]
fn hydraulics_table_round_trips_and_defaults() {
    let text = PAPER_TOML.replacen("[limits]", "[hydraulics]\nbore_diameter = 0.1\nrod_diameter = 0.056\n[limits]", 1);
    let p = Params::parse(&text, Format::Toml, "h.toml").unwrap();
    let h = *p.hydraulics().unwrap();
    assert_eq!((h.bore_diameter, h.rod_diameter, h.return_pressure, h.supply_pressure), (0.1, 0.056, 0.0, None));
    assert_eq!(Params::parse(&p.get().to_toml_string(), Format::Toml, "t").unwrap(), p);
    assert_eq!(Params::parse(&p.get().to_json_string(), Format::Json, "j").unwrap(), p);
    assert!(Params::paper().hydraulics().is_none());
}
