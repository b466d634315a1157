//! examples/c/closed_loop.c, the computed-torque controller on the C ABI with the forward
//! dynamics as the plant: it tracks the paper trajectory for 20 s at a 1 ms period within
//! 1e-4 m and 1e-4 rad; the same robot driven by the exact feedforward alone diverges (it is
//! open-loop unstable, MODEL.md section 13) and leaves the workspace.

use std::path::Path;

use rps3_tests::cbuild::{ffi_artifacts, run, work_dir, CProgram, Link};

fn run_with_args(exe: &Path, args: &[&str]) -> Result<String, String> {
    let args: Vec<&Path> = args.iter().map(Path::new).collect();
    run(exe, &args)
}

/// The three "max error" numbers the example prints last.
fn max_errors(stdout: &str) -> [f64; 3] {
    let line = stdout.lines().find(|l| l.starts_with("max error:")).unwrap_or_else(|| panic!("{stdout}"));
    let v: Vec<f64> = line.split_whitespace().filter_map(|w| w.parse().ok()).collect();
    [v[0], v[1], v[2]]
}

#[test]
fn closed_loop_tracks_and_open_loop_diverges() {
    let a = ffi_artifacts().unwrap_or_else(|e| panic!("{e}"));
    let dir = work_dir("closed-loop").unwrap_or_else(|e| panic!("{e}"));
    let exe = CProgram {
        sources: vec![rps3_tests::repo_root().join("examples/c/closed_loop.c")],
        include_dirs: vec![a.include_dir.clone()],
        link: Link::Static(a),
        cplusplus: false,
        output: dir.join("closed_loop"),
    }
    .build()
    .unwrap_or_else(|e| panic!("{e}"));

    let closed = run_with_args(&exe, &[]).unwrap_or_else(|e| panic!("{e}"));
    assert!(closed.contains("tracked 20 s"), "{closed}");
    let e = max_errors(&closed);
    println!("closed loop: max error z {:.3e} m, beta {:.3e} rad, gamma {:.3e} rad", e[0], e[1], e[2]);
    assert!(e[0] < 1e-4 && e[1] < 1e-4 && e[2] < 1e-4, "{closed}");

    let open = run_with_args(&exe, &["--open-loop"]).unwrap_or_else(|e| panic!("{e}"));
    assert!(open.contains("left the workspace at t = ") && open.contains("limits."), "{open}");
    let e = max_errors(&open);
    assert!(e.iter().any(|x| *x > 1e-2), "the open loop did not diverge: {open}");

    // A plant 10 % heavier than the controller's model: still tracked, with the offset a PD
    // loop leaves against an unmodelled weight.
    let heavy = run_with_args(&exe, &["--mass-factor", "1.1"]).unwrap_or_else(|e| panic!("{e}"));
    assert!(heavy.contains("tracked 20 s"), "{heavy}");
    let e = max_errors(&heavy);
    assert!(e[0] < 1e-2 && e[1] < 1e-4 && e[2] < 1e-4, "{heavy}");
}
