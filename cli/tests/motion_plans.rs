//! Trajectories as users have them: positions only (`--derive`), point-to-point moves
//! (`--motion`), and spreadsheet CSV (byte-order mark, CRLF, `;` and decimal commas).

mod common;
use common::*;

use std::path::Path;

use rps3_model::{paper_state, Params};

/// The rows of `rpsgen solve` output: every column as numbers.
fn rows(csv: &str) -> Vec<Vec<f64>> {
    csv.lines().skip(1).map(|l| l.split(',').map(|v| v.parse().unwrap()).collect()).collect()
}

/// The paper trajectory's positions only, `t,z,beta,gamma`, every `dt` over 0..=t_end.
fn paper_positions(dt: f64, t_end: f64) -> String {
    let n = (t_end / dt).round() as usize;
    let mut text = String::from("t,z,beta,gamma\n");
    for k in 0..=n {
        let t = k as f64 * dt;
        let q = paper_state(t).q;
        text.push_str(&format!("{t:?},{:?},{:?},{:?}\n", q[0], q[1], q[2]));
    }
    text
}

/// Largest force error of `--derive kind` on the paper trajectory sampled at `dt`, relative
/// to the largest force, against the exact rates; over all rows and over the rows at least
/// 2 s from either end (where the natural end conditions of the spline do not reach).
fn derive_error(dir: &Path, kind: &str, dt: f64) -> (f64, f64) {
    let traj = write(dir, &format!("pos_{kind}_{dt}.csv"), &paper_positions(dt, 20.0));
    let (ok, out, err) = rpsgen(&["solve", "--trajectory", &traj, "--derive", kind]);
    assert!(ok, "{err}");
    let p = Params::paper();
    let (mut all, mut inner, mut scale) = (0.0f64, 0.0f64, 0.0f64);
    for r in rows(&out) {
        let exact = rps3_reference::inverse_dynamics(&p, &paper_state(r[0])).unwrap();
        let e = (0..3).map(|i| (r[1 + i] - exact.force[i]).abs()).fold(0.0, f64::max);
        scale = exact.force.iter().fold(scale, |m, f| m.max(f.abs()));
        all = all.max(e);
        if r[0] >= 2.0 && r[0] <= 18.0 {
            inner = inner.max(e);
        }
    }
    (all / scale, inner / scale)
}

#[test]
fn derive_reproduces_the_exact_forces_and_converges() {
    let dir = tempfile::tempdir().unwrap();
    let mut report = String::new();
    let mut checks = Vec::new();
    for (kind, tol) in [("quintic", 1e-4), ("cubic", 1e-3)] {
        let e: Vec<(f64, f64)> = [0.02, 0.01, 0.005].iter().map(|dt| derive_error(dir.path(), kind, *dt)).collect();
        let order = |a: f64, b: f64| (a / b).log2();
        report.push_str(&format!(
            "{kind}: all rows {:.2e} {:.2e} {:.2e} (orders {:.2}, {:.2}); 2..18 s {:.2e} {:.2e} {:.2e} (orders {:.2}, {:.2})\n",
            e[0].0, e[1].0, e[2].0, order(e[0].0, e[1].0), order(e[1].0, e[2].0),
            e[0].1, e[1].1, e[2].1, order(e[0].1, e[1].1), order(e[1].1, e[2].1),
        ));
        checks.push((kind, tol, e));
    }
    println!("{report}");
    for (kind, tol, e) in checks {
        // dt = 0.01 s: within the tolerance on every row.
        assert!(e[1].0 <= tol, "{kind} at dt = 0.01: {:e} > {tol:e}\n{report}", e[1].0);
        // Halving dt from 0.02 to 0.01 s reduces the error at the spline's order (measured:
        // cubic 2.0, quintic 4.0; the quintic's interior is at rounding level already).
        let (want, got) = (if kind == "cubic" { 1.8 } else { 3.5 }, (e[0].0 / e[1].0).log2());
        assert!(got >= want, "{kind}: order {got}\n{report}");
    }
}

#[test]
fn positions_only_without_derive_names_the_option_and_bad_order_names_the_line() {
    let dir = tempfile::tempdir().unwrap();
    let traj = write(dir.path(), "pos.csv", &paper_positions(0.1, 1.0));
    let (ok, _, err) = rpsgen(&["solve", "--trajectory", &traj]);
    assert!(!ok && err.contains("missing column(s) zd, betad, gammad, zdd, betadd, gammadd"), "{err}");
    assert!(err.contains("--derive cubic|quintic"), "{err}");
    // A row that does not move forward in t.
    let text = paper_positions(0.1, 1.0).replacen("\n0.2,", "\n0.1,", 1);
    let traj = write(dir.path(), "back.csv", &text);
    let out = dir.path().join("out.csv");
    let (ok, _, err) = rpsgen(&["solve", "--trajectory", &traj, "--derive", "quintic", "--output", out.to_str().unwrap()]);
    assert!(!ok && err.contains("back.csv:4: t = 0.1 is not after t = 0.1 of line 3"), "{err}");
    assert!(err.contains("strictly increasing in t"), "{err}");
    assert!(!out.exists());
    // Too few rows for the spline.
    let traj = write(dir.path(), "two.csv", "t,z,beta,gamma\n0,0.516,0,0\n1,0.516,0,0\n");
    let (ok, _, err) = rpsgen(&["solve", "--trajectory", &traj, "--derive", "quintic"]);
    assert!(!ok && err.contains("2 row(s): --derive quintic needs at least 6 rows"), "{err}");
}

#[test]
fn spreadsheet_csv_bom_crlf_semicolons_and_decimal_commas() {
    let dir = tempfile::tempdir().unwrap();
    let p = Params::paper();
    let states: Vec<_> = (0..5).map(|k| (k as f64 * 0.5, paper_state(k as f64 * 0.5))).collect();
    let header = "t,z,beta,gamma,zd,betad,gammad,zdd,betadd,gammadd";
    let plain: String = states
        .iter()
        .map(|(t, s)| format!("{t:?},{}\n", s.to_array().map(|v| format!("{v:?}")).join(",")))
        .collect();
    let expect = |out: &str| {
        let r = rows(out);
        assert_eq!(r.len(), states.len());
        for (row, (t, s)) in r.iter().zip(&states) {
            let want = rps3_reference::inverse_dynamics(&p, s).unwrap();
            assert_eq!(row[0], *t);
            for i in 0..3 {
                assert!((row[1 + i] - want.force[i]).abs() <= 1e-10 * want.force[i].abs());
            }
        }
    };
    // A byte-order mark and CRLF line ends, as "CSV UTF-8" from a spreadsheet.
    let bom = format!("\u{feff}{header}\r\n{}", plain.replace('\n', "\r\n"));
    let traj = write(dir.path(), "bom.csv", &bom);
    let (ok, out, err) = rpsgen(&["solve", "--trajectory", &traj]);
    assert!(ok, "{err}");
    expect(&out);
    // ';' between cells and decimal commas, as a spreadsheet in a German or French locale.
    let semi = format!("{}\r\n{}", header.replace(',', ";"), plain.replace(',', ";").replace('.', ",").replace('\n', "\r\n"));
    let traj = write(dir.path(), "semi.csv", &semi);
    let (ok, out, err) = rpsgen(&["solve", "--trajectory", &traj, "--delimiter", ";", "--decimal-comma"]);
    assert!(ok, "{err}");
    expect(&out);
    // Without the options: one error line that names them.
    let (ok, _, err) = rpsgen(&["solve", "--trajectory", &traj]);
    assert!(!ok && err.lines().count() == 1, "{err}");
    assert!(err.contains("semi.csv:1:") && err.contains("--delimiter ';'") && err.contains("--decimal-comma"), "{err}");
    // The same with positions only, derived.
    let (ok, _, err) = rpsgen(&["solve", "--trajectory", &traj, "--delimiter", ";"]);
    assert!(!ok && err.contains("semi.csv:2: column 1 (t): \"0,0\" is not a number"), "{err}");
    let (ok, _, err) = rpsgen(&["solve", "--trajectory", &traj, "--decimal-comma"]);
    assert!(!ok && err.contains("--decimal-comma needs a --delimiter other than ','"), "{err}");
}

const LIFT: &str = "# Lift the cassette from z = 0.45 to 0.56 m and tilt beta to 0.02 rad in 8 s.
profile = \"quintic\"

[[waypoint]]
t = 0.0
z = 0.45
beta = 0.0
gamma = 0.0

[[waypoint]]
t = 8.0
z = 0.56
beta = 0.02
gamma = 0.0
";

#[test]
fn motion_file_is_sampled_at_rest_to_rest_and_solved() {
    let dir = tempfile::tempdir().unwrap();
    let lift = write(dir.path(), "lift.toml", LIFT);
    let (ok, out, err) = rpsgen(&["solve", "--motion", &lift, "--dt", "0.05"]);
    assert!(ok, "{err}");
    let r = rows(&out);
    assert_eq!(r.len(), 161, "0 to 8 s every 0.05 s");
    assert_eq!((r[0][0], r[160][0]), (0.0, 8.0));
    // At rest at both ends: the forces are the static holding forces of the end poses.
    let p = Params::paper();
    for (row, q) in [(&r[0], [0.45, 0.0, 0.0]), (&r[160], [0.56, 0.02, 0.0])] {
        let want = rps3_reference::inverse_dynamics(&p, &rps3_model::State { q, ..Default::default() }).unwrap();
        for i in 0..3 {
            assert!((row[1 + i] - want.force[i]).abs() <= 1e-9 * want.force[i].abs(), "{row:?}");
        }
        assert!(row[7..10].iter().all(|ld| ld.abs() < 1e-15), "leg rates at rest: {row:?}");
    }
    // The engines see the motion's exact rates: the middle row against the closed form.
    let s = rpsgen::motion::Motion::parse(LIFT, "lift.toml").unwrap().state(4.0);
    assert!((s.qd[0] - 0.11 / 8.0 * 30.0 / 16.0).abs() < 1e-15, "{s:?}");
    let want = rps3_reference::inverse_dynamics(&p, &s).unwrap();
    assert!((r[80][1] - want.force[0]).abs() <= 1e-9 * want.force[0].abs());
    // The motion's own dt applies without --dt; the default is 0.01 s.
    let (ok, out, _) = rpsgen(&["solve", "--motion", &lift]);
    assert!(ok && rows(&out).len() == 801);
}

#[test]
fn a_move_outside_the_workspace_is_refused_naming_time_and_limit() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out.csv");
    // A waypoint outside: z = 0.30 puts the legs below 0.30 m.
    let low = write(dir.path(), "low.toml", &LIFT.replacen("\nz = 0.45", "\nz = 0.30", 1));
    let (ok, _, err) = rpsgen(&["solve", "--motion", &low, "--output", out.to_str().unwrap()]);
    assert!(!ok && err.lines().count() == 1, "{err}");
    assert!(err.contains("low.toml: waypoint[1] (t = 0 s) is outside the workspace: leg"), "{err}");
    assert!(err.contains("is below limits.leg_length min 0.3 m"), "{err}");
    assert!(!out.exists());
    // With a beta range: a tilt to its edge is accepted, a waypoint past it is named.
    let text = rps3_model::PAPER_TOML.replacen("leg_length = [0.30, 0.60]", "leg_length = [0.30, 0.60]\nbeta = [-0.1, 0.1]", 1);
    let params = write(dir.path(), "r.toml", &text);
    let swing = LIFT.replacen("beta = 0.02", "beta = 0.1", 1);
    let swing = format!("{swing}\n[[waypoint]]\nt = 9.0\nz = 0.56\nbeta = 0.1\ngamma = 0.0\n");
    let swing = write(dir.path(), "swing.toml", &swing.replacen("profile = \"quintic\"", "profile = \"cubic\"", 1));
    let (ok, _, err) = rpsgen(&["solve", "--motion", &swing, "--params", &params]);
    assert!(ok, "a move that stays inside: {err}");
    let bad = std::fs::read_to_string(&swing).unwrap().replacen("t = 9.0\nz = 0.56\nbeta = 0.1", "t = 9.0\nz = 0.56\nbeta = 0.2", 1);
    let bad = write(dir.path(), "bad.toml", &bad);
    let (ok, _, err) = rpsgen(&["solve", "--motion", &bad, "--params", &params]);
    assert!(!ok && err.contains("bad.toml: waypoint[3] (t = 9 s) is outside the workspace: beta = 0.2 rad is above limits.beta max 0.1 rad"), "{err}");
}
