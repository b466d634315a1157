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

/// `(what, text to find in the paper file, replacement, expected message fragments)`.
const CASES: &[(&str, &str, &str, &[&str])] = &[
    ("zero platform mass", "mass = 1821.55", "mass = 0.0", &["robot.toml: platform.mass = 0", "a mass > 0"]),
    ("negative cylinder mass", "mass = 5.32", "mass = -5.32", &["cylinder.mass = -5.32", "> 0"]),
    ("negative com offset", "com_from_tip = 0.141", "com_from_tip = -0.1", &["piston.com_from_tip = -0.1", ">= 0"]),
    ("negative inertia", "inertia_transverse = 0.048", "inertia_transverse = -0.048", &["cylinder.inertia_transverse = -0.048"]),
    ("axial above twice transverse", "inertia_axial = 0.0004", "inertia_axial = 0.05", &["piston.inertia_axial = 0.05", "<= 2 x piston.inertia_transverse"]),
    ("non-finite gravity", "gravity = [0.0, 0.0, -9.81]", "gravity = [0.0, nan, -9.81]", &["gravity[2] = NaN", "a finite number"]),
    ("infinite leg coordinate", "base = [0.0, -2.1, 1.336]", "base = [0.0, -inf, 1.336]", &["leg[1].base[2] = -inf", "finite"]),
    ("asymmetric inertia", "[0.0, 840.0, -1070.0]", "[0.0, 840.0, -1000.0]", &["platform.inertia[2,3] = -1000", "symmetric"]),
    ("not positive definite", "[3760.0, 0.0, 0.0], [0.0, 840.0, -1070.0]", "[-3760.0, 0.0, 0.0], [0.0, 840.0, -1070.0]", &["platform.inertia", "positive definite"]),
    ("triangle inequality", "[[3760.0, 0.0, 0.0]", "[[9760.0, 0.0, 0.0]", &["platform.inertia", "triangle inequality"]),
    ("geometry a2y != a3y", "base = [0.208, 2.135, 0.03]", "base = [0.208, 2.136, 0.03]", &["leg[3].base[2] = 2.136", "leg[2].base[2] = 2.135"]),
    ("geometry b2y != b3y", "platform = [0.208, 2.057, -0.056]", "platform = [0.208, 2.05, -0.056]", &["leg[3].platform[2] = 2.05"]),
    ("geometry b2z != b3z", "platform = [0.208, 2.057, -0.056]", "platform = [0.208, 2.057, -0.05]", &["leg[3].platform[3] = -0.05"]),
    ("unknown key", "mass = 2.52", "mass = 2.52\ncolour = 1.0", &["piston.colour", "no such key"]),
    ("missing key", "com_from_base = 0.17", "", &["cylinder.com_from_base = missing", "required"]),
    ("wrong type", "mass = 2.52", "mass = \"heavy\"", &["piston.mass = \"heavy\"", "a number, found a string"]),
    ("short vector", "external_force = [0.0, 0.0, 0.0]", "external_force = [0.0, 0.0]", &["platform.external_force", "an array of 3 numbers"]),
    ("ragged matrix", "[0.0, -1070.0, 3027.0]]", "[0.0, -1070.0]]", &["platform.inertia[3]", "a row of 3 numbers"]),
    // The [limits] table (MODEL.md section 14).
    ("leg length min >= max", "leg_length = [0.30, 0.60]", "leg_length = [0.60, 0.30]", &["limits.leg_length[2] = 0.3", "> limits.leg_length[1] = 0.6 (min < max)"]),
    ("leg length min = max", "leg_length = [0.30, 0.60]", "leg_length = [0.30, 0.30]", &["limits.leg_length[2] = 0.3", "min < max"]),
    ("leg length min <= 0", "leg_length = [0.30, 0.60]", "leg_length = [-0.1, 0.60]", &["limits.leg_length[1] = -0.1", "a length > 0"]),
    ("leg length not finite", "leg_length = [0.30, 0.60]", "leg_length = [0.30, inf]", &["limits.leg_length[2] = inf", "a finite number"]),
    ("leg length wrong type", "leg_length = [0.30, 0.60]", "leg_length = 0.3", &["limits.leg_length = 0.3", "an array [min, max] of 2 numbers"]),
    ("leg length not a number", "leg_length = [0.30, 0.60]", "leg_length = [0.30, \"long\"]", &["limits.leg_length[2] = \"long\"", "a number, found a string"]),
    ("home legs outside the range", "leg_length = [0.30, 0.60]", "leg_length = [0.20, 0.435]", &["limits.home = [0.516, 0, 0] (leg 1 length 0.437", "inside limits.leg_length = [0.2, 0.435] m"]),
    ("z min >= max", "leg_length = [0.30, 0.60]", "leg_length = [0.30, 0.60]\nz = [0.6, 0.4]", &["limits.z[2] = 0.4", "> limits.z[1] = 0.6"]),
    ("beta min = +inf", "leg_length = [0.30, 0.60]", "leg_length = [0.30, 0.60]\nbeta = [inf, inf]", &["limits.beta[1] = inf", "the lower bound"]),
    ("gamma max NaN", "leg_length = [0.30, 0.60]", "leg_length = [0.30, 0.60]\ngamma = [-0.1, nan]", &["limits.gamma[2] = NaN", "the upper bound"]),
    ("home outside z", "leg_length = [0.30, 0.60]", "leg_length = [0.30, 0.60]\nz = [0.3, 0.5]", &["limits.home[1] = 0.516", "inside limits.z = [0.3, 0.5]"]),
    ("home outside gamma", "leg_length = [0.30, 0.60]", "leg_length = [0.30, 0.60]\nhome = [0.516, 0.0, 0.02]\ngamma = [-0.01, 0.01]", &["limits.home[3] = 0.02", "inside limits.gamma"]),
    ("home not finite", "leg_length = [0.30, 0.60]", "leg_length = [0.30, 0.60]\nhome = [0.516, nan, 0.0]", &["limits.home[2] = NaN", "a finite number"]),
    ("home wrong length", "leg_length = [0.30, 0.60]", "leg_length = [0.30, 0.60]\nhome = [0.516, 0.0]", &["limits.home", "an array [z, beta, gamma] of 3 numbers"]),
    ("negative ratio", "leg_length = [0.30, 0.60]", "leg_length = [0.30, 0.60]\ndet_ja_ratio = -0.05", &["limits.det_ja_ratio = -0.05", "a ratio in (0, 1]"]),
    ("zero ratio", "leg_length = [0.30, 0.60]", "leg_length = [0.30, 0.60]\ndet_ja_ratio = 0", &["limits.det_ja_ratio = 0", "a ratio in (0, 1]"]),
    ("ratio above one", "leg_length = [0.30, 0.60]", "leg_length = [0.30, 0.60]\ndet_ja_ratio = 1.5", &["limits.det_ja_ratio = 1.5", "(0, 1]"]),
    ("ratio wrong type", "leg_length = [0.30, 0.60]", "leg_length = [0.30, 0.60]\ndet_ja_ratio = true", &["limits.det_ja_ratio = true", "a number, found a boolean"]),
    // The [hydraulics] table (MODEL.md section 12).
    ("rod not below bore", "[limits]", "[hydraulics]\nbore_diameter = 0.1\nrod_diameter = 0.1\n[limits]", &["hydraulics.rod_diameter = 0.1", "< hydraulics.bore_diameter = 0.1"]),
    ("non-positive bore", "[limits]", "[hydraulics]\nbore_diameter = -0.1\nrod_diameter = 0.05\n[limits]", &["hydraulics.bore_diameter = -0.1", "a finite diameter > 0"]),
    ("zero rod", "[limits]", "[hydraulics]\nbore_diameter = 0.1\nrod_diameter = 0.0\n[limits]", &["hydraulics.rod_diameter = 0", "> 0"]),
    ("negative return pressure", "[limits]", "[hydraulics]\nbore_diameter = 0.1\nrod_diameter = 0.05\nreturn_pressure = -1e5\n[limits]", &["hydraulics.return_pressure = -100000", "a finite pressure >= 0"]),
    ("infinite supply pressure", "[limits]", "[hydraulics]\nbore_diameter = 0.1\nrod_diameter = 0.05\nsupply_pressure = inf\n[limits]", &["hydraulics.supply_pressure = inf", "a finite pressure"]),
    ("missing bore", "[limits]", "[hydraulics]\nrod_diameter = 0.05\n[limits]", &["hydraulics.bore_diameter = missing", "required"]),
    ("hydraulics wrong type", "[limits]", "[hydraulics]\nbore_diameter = \"wide\"\nrod_diameter = 0.05\n[limits]", &["hydraulics.bore_diameter = \"wide\"", "a number, found a string"]),
    ("unknown hydraulics key", "[limits]", "[hydraulics]\nbore_diameter = 0.1\nrod_diameter = 0.05\npump = 1.0\n[limits]", &["hydraulics.pump", "no such key"]),
    ("unknown limit", "leg_length = [0.30, 0.60]", "leg_length = [0.30, 0.60]\nstroke = 1.0", &["limits.stroke", "no such key"]),
];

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
