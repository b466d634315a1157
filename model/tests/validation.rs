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
    assert_eq!(Params::from_array(&a).unwrap(), p);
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
