//! `rpsgen solve` end to end: output, plot, and one clear error line for each kind of bad
//! input, with the previous output left intact.

mod common;
use common::*;

use rps3_model::{paper_state, Params, State};

const TRAJ_HEADER: &str = "t,z,beta,gamma,zd,betad,gammad,zdd,betadd,gammadd";

/// Relative agreement of the generated kernels with the reference.
const GENERATED_TOL: f64 = 1e-10;

fn assert_close(got: f64, want: f64, tol: f64, what: &str) {
    let err = (got - want).abs() / want.abs().max(1.0);
    assert!(err <= tol, "{what}: {got:?} vs {want:?} (relative {err:e})");
}

fn first_force(csv: &str) -> f64 {
    csv.lines().nth(1).unwrap().split(',').nth(1).unwrap().parse().unwrap()
}

#[test]
fn paper_output_round_trips_the_reference_exactly() {
    let (ok, out, err) = rpsgen(&["solve", "--engine", "reference", "--paper", "--t-end", "2", "--dt", "0.5"]);
    assert!(ok, "{err}");
    let mut lines = out.lines();
    assert!(lines.next().unwrap().starts_with("t,F1,F2,F3,L1,L2,L3,Ld1,Ld2,Ld3,x,y,detJA"));
    let rows: Vec<Vec<f64>> = lines.map(|l| l.split(',').map(|v| v.parse().unwrap()).collect()).collect();
    assert_eq!(rows.len(), 5);
    for row in &rows {
        let want = rps3_reference::inverse_dynamics(&Params::paper(), &paper_state(row[0])).unwrap();
        let want = [want.force[0], want.force[1], want.force[2], want.leg_len[0], want.leg_len[1],
            want.leg_len[2], want.leg_rate[0], want.leg_rate[1], want.leg_rate[2], want.x, want.y, want.det_ja];
        assert_eq!(row[1..13], want, "t = {}", row[0]);
    }
    // MODEL.md section 9 at t = 2.
    assert!((rows[4][1] - 8473.619479031).abs() < 1e-8 * 8473.6);

    // The default engine is the generated one; it agrees with the reference to 1e-10.
    let (ok, generated, err) = rpsgen(&["solve", "--paper", "--t-end", "2", "--dt", "0.5"]);
    assert!(ok, "{err}");
    for (g, r) in generated.lines().zip(out.lines()).skip(1) {
        for (k, (a, b)) in g.split(',').zip(r.split(',')).enumerate() {
            let (a, b): (f64, f64) = (a.parse().unwrap(), b.parse().unwrap());
            assert!((a - b).abs() <= GENERATED_TOL * b.abs().max(1.0), "column {k}: {a} vs {b}");
        }
    }
}

#[test]
fn trajectory_columns_in_any_order_and_extra_columns() {
    let dir = tempfile::tempdir().unwrap();
    let s = paper_state(1.0);
    let a = s.to_array();
    let text = format!(
        "note,gammadd,betadd,zdd,gammad,betad,zd,gamma,beta,z,t\nx,{},{},{},{},{},{},{},{},{},1.0\n",
        a[8], a[7], a[6], a[5], a[4], a[3], a[2], a[1], a[0]
    );
    let traj = write(dir.path(), "t.csv", &text);
    let (ok, out, err) = rpsgen(&["solve", "--trajectory", &traj]);
    assert!(ok, "{err}");
    let want = rps3_reference::inverse_dynamics(&Params::paper(), &s).unwrap().force[0];
    assert_close(first_force(&out), want, GENERATED_TOL, "F1");
}

#[test]
fn plot_and_params_file() {
    let dir = tempfile::tempdir().unwrap();
    let svg = dir.path().join("f.svg");
    let csv = dir.path().join("f.csv");
    let h2 = concat!(env!("CARGO_MANIFEST_DIR"), "/../params/h2.toml");
    let (ok, _, err) = rpsgen(&["solve", "--paper", "--params", h2, "--output", csv.to_str().unwrap(), "--plot", svg.to_str().unwrap()]);
    assert!(ok, "{err}");
    let svg = std::fs::read_to_string(svg).unwrap();
    for label in ["time t (s)", "driving force (N)", "F1 (leg 1)", "F3 (leg 3)"] {
        assert!(svg.contains(label), "the plot lacks {label:?}");
    }
    let csv = std::fs::read_to_string(csv).unwrap();
    assert_eq!(csv.lines().count(), 2002);
    let want = rps3_reference::inverse_dynamics(&Params::load(h2).unwrap(), &paper_state(0.0)).unwrap();
    assert_close(first_force(&csv), want.force[0], GENERATED_TOL, "h2 F1");
}

/// The paper robot's singular pose below the workspace (det JA changes sign near z = 0.061 m;
/// its legs are far below limits.leg_length, so the workspace check refuses it first),
/// found by bisection on the reference chain.
fn singular_state() -> State {
    let det = |z: f64| {
        let s = State { q: [z, 0.0, 0.0], ..State::default() };
        rps3_reference::Chain::evaluate(&Params::paper(), &s, rps3_reference::Loads::All).det_ja
    };
    let (mut lo, mut hi) = (0.05, 0.07);
    assert!(det(lo) < 0.0 && det(hi) > 0.0);
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if det(mid) < 0.0 { lo = mid } else { hi = mid }
    }
    assert!(det(lo).abs() < rps3_model::DET_JA_MIN);
    State { q: [lo, 0.0, 0.0], ..State::default() }
}

/// `(what, trajectory file text, fragments the one error line must contain)`.
fn bad_trajectories() -> Vec<(&'static str, String, Vec<&'static str>)> {
    let good = |s: State| {
        let a = s.to_array();
        format!("0.0,{}", a.map(|v| v.to_string()).join(","))
    };
    let row = good(paper_state(0.0));
    vec![
        ("empty file", String::new(), vec![":1: empty file", "header"]),
        ("missing columns", "t,z,beta,gamma,zd,betad,gammad\n".into(), vec![":1: missing column(s) zdd, betadd, gammadd"]),
        ("non-numeric cell", format!("{TRAJ_HEADER}\n{row}\n{}\n", row.replacen("0.516", "abc", 1)), vec![":3: column 2 (z): \"abc\" is not a number"]),
        ("short row", format!("{TRAJ_HEADER}\n{row}\n0.1,0.5\n"), vec![":3: 2 cells, expected 10"]),
        ("NaN", format!("{TRAJ_HEADER}\n{}\n", row.replacen("0.03", "NaN", 1)), vec![":2: column 4 (gamma): NaN is not finite"]),
        ("infinity", format!("{TRAJ_HEADER}\n{}\n", row.replacen("0.516", "inf", 1)), vec![":2: column 2 (z): inf is not finite"]),
        ("singular pose", format!("{TRAJ_HEADER}\n{row}\n{}\n", good(singular_state())), vec![":3: t = 0 s: leg 1 length 0.08", "is below limits.leg_length min 0.3 m"]),
        ("duplicate column", "t,z,z,beta,gamma,zd,betad,gammad,zdd,betadd,gammadd\n".to_string(), vec![":1: column 'z' appears twice"]),
    ]
}

#[test]
fn bad_trajectories_fail_with_one_line_and_keep_the_old_output() {
    let dir = tempfile::tempdir().unwrap();
    let output = dir.path().join("out.csv");
    std::fs::write(&output, "previous good output\n").unwrap();
    for (what, text, fragments) in bad_trajectories() {
        let traj = write(dir.path(), "bad.csv", &text);
        let (ok, stdout, err) = rpsgen(&["solve", "--trajectory", &traj, "--output", output.to_str().unwrap()]);
        assert!(!ok, "{what}: accepted");
        assert!(stdout.is_empty(), "{what}: wrote to stdout");
        assert_eq!(err.lines().count(), 1, "{what}: {err}");
        assert!(err.starts_with(&format!("rpsgen: error: {traj}:")), "{what}: {err}");
        for f in fragments {
            assert!(err.contains(f), "{what}: {err:?} lacks {f:?}");
        }
        assert_eq!(std::fs::read_to_string(&output).unwrap(), "previous good output\n", "{what}");
    }
    let leftovers: Vec<_> = std::fs::read_dir(dir.path()).unwrap().map(|e| e.unwrap().file_name()).collect();
    assert_eq!(leftovers.len(), 2, "temporary files left behind: {leftovers:?}");
}

#[test]
fn bad_files_and_arguments() {
    let dir = tempfile::tempdir().unwrap();
    let bad_params = write(dir.path(), "robot.toml", &rps3_model::PAPER_TOML.replacen("mass = 2.52", "mass = -2.52", 1));
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (vec!["solve", "--trajectory", "/nonexistent/t.csv"], "/nonexistent/t.csv: cannot read the trajectory"),
        (vec!["solve", "--paper", "--params", "/nonexistent/p.toml"], "/nonexistent/p.toml: cannot read the parameter file"),
        (vec!["solve", "--paper", "--params", &bad_params], "robot.toml: piston.mass = -2.52: expected a mass > 0"),
        (vec!["solve", "--paper", "--dt", "0"], "--dt 0: expected a positive number"),
        (vec!["solve", "--paper", "--output", "/nonexistent/dir/o.csv"], "/nonexistent/dir/o.csv: cannot create"),
    ];
    for (args, want) in cases {
        let (ok, _, err) = rpsgen(&args);
        assert!(!ok, "{args:?} accepted");
        assert!(err.contains(want), "{args:?}: {err:?} lacks {want:?}");
        assert!(!err.contains("panicked"), "{err}");
    }
    let (ok, _, err) = rpsgen(&["solve"]);
    assert!(!ok && err.contains("--trajectory") && err.contains("--paper"), "{err}");
}

/// Errors come in row order across the pipeline's chunks (4096 rows each): the earliest bad
/// line is named, whether it is a malformed cell or a singular pose.
#[test]
fn first_error_in_row_order_across_chunks() {
    let dir = tempfile::tempdir().unwrap();
    let good = paper_state(0.0).to_array().map(|v| v.to_string()).join(",");
    let bad_pose = singular_state().to_array().map(|v| v.to_string()).join(",");
    let mut rows: Vec<String> = (0..10_000).map(|_| format!("0.0,{good}")).collect();
    rows[6_000] = format!("0.0,{bad_pose}"); // line 6002
    rows[9_000] = "0.0,oops,0,0,0,0,0,0,0,0".into(); // line 9002
    let traj = write(dir.path(), "long.csv", &format!("{TRAJ_HEADER}\n{}\n", rows.join("\n")));
    let (ok, _, err) = rpsgen(&["solve", "--trajectory", &traj]);
    assert!(!ok);
    assert!(err.contains("long.csv:6002: t = 0 s: leg 1 length"), "{err}");
    rows[6_000] = format!("0.0,{good}");
    rows[2_000] = "0.0,oops,0,0,0,0,0,0,0,0".into(); // line 2002, before the pose of line 9002
    rows[9_000] = format!("0.0,{bad_pose}");
    let traj = write(dir.path(), "long.csv", &format!("{TRAJ_HEADER}\n{}\n", rows.join("\n")));
    let (ok, _, err) = rpsgen(&["solve", "--trajectory", &traj]);
    assert!(!ok);
    assert!(err.contains("long.csv:2002: column 2 (z): \"oops\" is not a number"), "{err}");
    for engine in ["reference", "generated"] {
        rows[2_000] = format!("0.0,{good}");
        let traj = write(dir.path(), "long.csv", &format!("{TRAJ_HEADER}\n{}\n", rows.join("\n")));
        let (ok, _, err) = rpsgen(&["solve", "--engine", engine, "--trajectory", &traj]);
        assert!(!ok && err.contains("long.csv:9002: t = 0 s: leg 1 length"), "{engine}: {err}");
    }
}

/// A paper trajectory that leaves the robot's workspace (MODEL.md section 14) stops at the
/// first refused row, names the time and the limit, and writes nothing.
#[test]
fn leaving_the_workspace_stops_the_run_and_names_the_limit() {
    let dir = tempfile::tempdir().unwrap();
    let text = rps3_model::PAPER_TOML.replacen("leg_length = [0.30, 0.60]", "leg_length = [0.30, 0.60]\nbeta = [-0.02, 0.02]", 1);
    let params = write(dir.path(), "tilt.toml", &text);
    let output = dir.path().join("out.csv");
    for engine in ["generated", "reference"] {
        let (ok, stdout, err) = rpsgen(&["solve", "--paper", "--engine", engine, "--params", &params, "--output", output.to_str().unwrap()]);
        assert!(!ok && stdout.is_empty(), "{engine}: accepted");
        // beta = 0.03 sin t passes 0.02 first at t = asin(2/3) = 0.7297 s: the row t = 0.73.
        assert_eq!(err.lines().count(), 1, "{err}");
        assert!(err.contains("paper trajectory at t = 0.73 s: beta = 0.0200"), "{engine}: {err}");
        assert!(err.contains("rad is above limits.beta max 0.02 rad"), "{engine}: {err}");
        assert!(!output.exists(), "{engine}: wrote an output file");
    }
}
