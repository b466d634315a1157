//! `rpsgen solve --outputs`: every group's columns agree with the reference solver, and bad
//! requests get one clear error line and no output file.

mod common;
use common::*;

use rps3_model::{paper_state, Format, Params, PAPER_TOML};

const HYDRAULICS: &str = "[hydraulics]\nbore_diameter = 0.1\nrod_diameter = 0.056\nreturn_pressure = 3e5\nsupply_pressure = 2.1e7\n";

fn with_hydraulics(extra: &str) -> String {
    PAPER_TOML.replacen("[limits]", &format!("{extra}[limits]"), 1)
}

#[test]
fn every_group_agrees_with_the_reference() {
    let dir = tempfile::tempdir().unwrap();
    let params = write(dir.path(), "hyd.toml", &with_hydraulics(HYDRAULICS));
    let p = Params::load(&params).unwrap();
    for engine in ["generated", "reference"] {
        let (ok, out, err) =
            rpsgen(&["solve", "--paper", "--t-end", "3", "--dt", "0.05", "--params", &params, "--outputs", "all", "--engine", engine]);
        assert!(ok, "{err}");
        let mut lines = out.lines();
        let header: Vec<&str> = lines.next().unwrap().split(',').collect();
        let want_header: Vec<&str> = std::iter::once("t").chain(rps3_model::OUTPUTS.iter().map(|o| o.name)).collect();
        assert_eq!(header, want_header, "all groups, with the margins (a supply pressure is given)");
        let mut rows = 0;
        for line in lines {
            let v: Vec<f64> = line.split(',').map(|x| x.parse().unwrap()).collect();
            let want = rps3_reference::design_outputs(&p, &paper_state(v[0])).unwrap().to_array();
            for (k, def) in rps3_model::OUTPUTS.iter().enumerate() {
                let (got, w) = (v[1 + k], def.of(&want));
                let scale = match def.group {
                    rps3_model::Group::Motion => w.abs().max(1e-3),
                    _ => rps3_model::OUTPUTS.iter().filter(|o| o.group == def.group && o.unit == def.unit).map(|o| o.of(&want).abs()).fold(1.0, f64::max),
                };
                assert!((got - w).abs() <= 1e-9 * scale, "{engine}, t = {}: {} = {got} vs {w}", v[0], def.name);
            }
            rows += 1;
        }
        assert_eq!(rows, 61);
    }
    // One group at a time: its columns only, in registry order.
    for (group, first, count) in [("reactions", "fS1x", 27), ("hydraulics", "p1", 15), ("motion", "F1", 17)] {
        let (ok, out, err) = rpsgen(&["solve", "--paper", "--t-end", "0", "--params", &params, "--outputs", group]);
        assert!(ok, "{err}");
        let header: Vec<&str> = out.lines().next().unwrap().split(',').collect();
        assert_eq!((header[1], header.len() - 1), (first, count), "{group}");
    }
}

#[test]
fn margins_only_with_a_supply_pressure_and_units_are_si() {
    let dir = tempfile::tempdir().unwrap();
    let params = write(dir.path(), "h.toml", &with_hydraulics("[hydraulics]\nbore_diameter = 0.1\nrod_diameter = 0.056\n"));
    let (ok, out, err) = rpsgen(&["solve", "--paper", "--t-end", "0", "--params", &params, "--outputs", "hydraulics"]);
    assert!(ok, "{err}");
    let mut lines = out.lines();
    assert_eq!(lines.next().unwrap(), "t,p1,p2,p3,side1,side2,side3,Q1,Q2,Q3,P1,P2,P3");
    let v: Vec<f64> = lines.next().unwrap().split(',').map(|x| x.parse().unwrap()).collect();
    // Static-ish: F1 = 8603.86 N on a 0.1 m bore with no return pressure is 1.0955e6 Pa on
    // the cap side.
    let f1 = rps3_reference::inverse_dynamics(&Params::parse(&std::fs::read_to_string(&params).unwrap(), Format::Toml, "h").unwrap(), &paper_state(0.0)).unwrap().force[0];
    assert!((v[1] - f1 / (std::f64::consts::PI * 0.01 / 4.0)).abs() < 1e-6 * v[1] && v[4] == 1.0, "{v:?}");
}

#[test]
fn bad_outputs_get_one_line_and_no_file() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out.csv");
    let params = write(dir.path(), "h.toml", &with_hydraulics(HYDRAULICS));
    let cases: [(&[&str], &str); 4] = [
        (&["--outputs", "motion,joints"], "unknown group \"joints\": expected a comma-separated list of motion, reactions, hydraulics, all"),
        (&["--outputs", ""], "unknown group \"\""),
        (&["--outputs", "hydraulics"], "the hydraulic quantities need a [hydraulics] table in the embedded paper robot's parameters (give --params FILE)"),
        (&["--outputs", "reactions,hydraulics", "--params", "PARAMS_NO_TABLE"], "need a [hydraulics] table in"),
    ];
    let plain = write(dir.path(), "plain.toml", PAPER_TOML);
    for (extra, want) in cases {
        let mut args = vec!["solve", "--paper", "--output", out.to_str().unwrap()];
        args.extend(extra.iter().map(|a| if *a == "PARAMS_NO_TABLE" { plain.as_str() } else { a }));
        let (ok, stdout, err) = rpsgen(&args);
        assert!(!ok && stdout.is_empty() && err.lines().count() == 1, "{args:?}: {err}");
        assert!(err.contains(want), "{args:?}: {err:?} lacks {want:?}");
        assert!(!out.exists(), "{args:?} wrote an output file");
    }
    let _ = params;
}

#[test]
fn the_plot_has_one_panel_per_group_and_is_well_formed() {
    let dir = tempfile::tempdir().unwrap();
    let params = write(dir.path(), "h.toml", &with_hydraulics(HYDRAULICS));
    let svg = dir.path().join("p.svg");
    let (ok, _, err) = rpsgen(&["solve", "--paper", "--t-end", "2", "--params", &params, "--outputs", "all", "--plot", svg.to_str().unwrap()]);
    assert!(ok, "{err}");
    let text = std::fs::read_to_string(&svg).unwrap();
    for label in ["driving force (N)", "spherical joint load |f_S| (N)", "load pressure (MPa)"] {
        assert!(text.contains(label), "no panel {label}");
    }
    assert!(text.starts_with("<svg") && text.trim_end().ends_with("</svg>"));
    assert!(!text.contains("NaN"));
}
