//! Every committed generated file is what its generator writes today: the emitted kernels
//! (generated/c, generated/rust), ffi/include/rps3.h (cbindgen), the golden files (the
//! reference solver, numerically to 1e-12) and tests/c/outputs.h. The same check as
//! `cargo xtask codegen --check` (`rps3_tests::codegen::check`).

use rps3_tests::codegen::{check, Part};

#[test]
fn every_generated_file_is_fresh() {
    let stale = check(&rps3_tests::repo_root(), &Part::ALL).unwrap_or_else(|e| panic!("{e}"));
    let lines: Vec<String> = stale.iter().map(|s| format!("  {s}")).collect();
    assert!(stale.is_empty(), "{} stale generated file(s):\n{}", stale.len(), lines.join("\n"));
}

/// The check can fail: a copy of the repository's generated files with one kernel line
/// changed, one golden value moved beyond the tolerance and a stray golden file is stale in
/// exactly those three places; a golden value moved within the tolerance is not.
#[test]
fn the_check_names_each_stale_file() {
    let root = rps3_tests::repo_root();
    let copy = std::env::temp_dir().join(format!("rps3-generated-fresh-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&copy);
    let files = rps3_tests::codegen::generated(&Part::ALL).unwrap();
    for g in &files {
        let to = copy.join(&g.path);
        std::fs::create_dir_all(to.parent().unwrap()).unwrap();
        std::fs::copy(root.join(&g.path), &to).unwrap();
    }
    assert_eq!(check(&copy, &Part::ALL).unwrap(), [], "a copy of fresh files is fresh");

    let edit = |rel: &str, f: &dyn Fn(String) -> String| {
        let path = copy.join(rel);
        std::fs::write(&path, f(std::fs::read_to_string(&path).unwrap())).unwrap();
    };
    // The golden files: F1 of the first trajectory row within 1e-12 (fresh), in
    // random_paper.csv's first row beyond it (stale).
    let nudge = |factor: f64| {
        move |text: String| {
            let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
            let mut cells: Vec<String> = lines[1].split(',').map(str::to_string).collect();
            let col = lines[0].split(',').position(|h| h == "F1").unwrap();
            cells[col] = (cells[col].parse::<f64>().unwrap() * factor).to_string();
            lines[1] = cells.join(",");
            lines.join("\n") + "\n"
        }
    };
    edit("tests/golden/paper_trajectory.csv", &nudge(1.0 + 1e-14));
    assert_eq!(check(&copy, &[Part::Golden]).unwrap(), [], "within the golden tolerance");
    edit("tests/golden/random_paper.csv", &nudge(1.0 + 1e-9));
    edit("generated/c/rps3_kernels.c", &|t| t.replacen("#include", "#include /* edited */", 1));
    std::fs::write(copy.join("tests/golden/old.csv"), "t\n0\n").unwrap();

    let stale = check(&copy, &Part::ALL).unwrap();
    let paths: Vec<String> = stale.iter().map(|s| s.path.display().to_string()).collect();
    assert_eq!(
        paths,
        ["generated/c/rps3_kernels.c", "tests/golden/random_paper.csv", "tests/golden/old.csv"],
        "{stale:#?}"
    );
    assert!(stale.iter().all(|s| s.why.contains("run `cargo xtask codegen` and commit")), "{stale:#?}");
    assert!(stale[1].why.contains("line 2: F1 = "), "{}", stale[1]);

    // Writing repairs the stale files (and refuses to leave the stray one unmentioned).
    let err = rps3_tests::codegen::write(&copy, &Part::ALL).unwrap_err();
    assert!(err.contains("tests/golden/old.csv"), "{err}");
    std::fs::remove_file(copy.join("tests/golden/old.csv")).unwrap();
    assert_eq!(check(&copy, &Part::ALL).unwrap(), []);
    std::fs::remove_dir_all(&copy).unwrap();
}
