//! The golden files of `tests/golden/`: the reference solver's answers that every other
//! engine (generated Rust and C, the C ABI, the FMUs) is compared with.
//!
//! Regenerate with `cargo xtask codegen` (or only these with `cargo xtask golden`; both call
//! [`crate::codegen`]); `tests/tests/generated_fresh.rs` fails when the committed files differ
//! from a fresh run.

use std::io;
use std::path::PathBuf;

use rps3_model::{paper_state, Group, InverseOutput, Params, State, STATE_NAMES};

use rps3_model::testing::{random_state, SplitMix64};

/// The output groups of the golden files (the registry's, in its column order: the
/// columns of `rpsgen solve`).
pub const GROUPS: [Group; 1] = [Group::Motion];

/// The paper trajectory: 0 to 20 s in steps of 0.01 s (2001 rows), `t = k * 0.01`.
pub const TRAJECTORY_STEPS: usize = 2000;
pub const TRAJECTORY_DT: f64 = 0.01;
/// The design-output golden file: the paper trajectory every 0.1 s over 20 s.
pub const DESIGN_STEPS: usize = 200;
pub const DESIGN_DT: f64 = 0.1;
/// Its robot: the paper's, with a `[hydraulics]` table.
pub const DESIGN_PARAMS: &str = "tests/fixtures/paper_hydraulics.toml";

/// Random states per robot.
pub const RANDOM_STATES: usize = 250;

/// The two robots of the random-state files: file name, parameter file, generator seed.
pub const RANDOM_SETS: [(&str, &str, u64); 2] = [
    ("random_paper.csv", "params/paper.toml", 0x5EED_0001),
    ("random_h2.csv", "params/h2.toml", 0x5EED_0002),
];

/// Where the golden files live in the repository.
pub fn golden_dir() -> PathBuf {
    crate::repo_root().join("tests").join("golden")
}

/// Output values in the registry's column order.
fn output_values(o: &InverseOutput) -> Vec<f64> {
    let values = o.to_array();
    rps3_model::outputs_of(&GROUPS).map(|def| def.of(&values)).collect()
}

/// Appends one CSV row: `first` (the time, or the state index) and then `values`.
fn push_row(text: &mut String, first: &str, values: impl IntoIterator<Item = f64>) {
    let mut buf = ryu::Buffer::new();
    text.push_str(first);
    for v in values {
        text.push(',');
        text.push_str(buf.format(v));
    }
    text.push('\n');
}

fn solve(p: &Params, s: &State, what: impl Fn() -> String) -> io::Result<InverseOutput> {
    rps3_reference::inverse_dynamics(p, s)
        .map_err(|e| io::Error::new(io::ErrorKind::InvalidData, format!("{}: {e}", what())))
}

fn load_params(rel: &str) -> io::Result<Params> {
    let path = crate::repo_root().join(rel);
    Params::load(&path).map_err(|e| io::Error::new(io::ErrorKind::InvalidData, e.to_string()))
}

/// The contents of every golden file, by file name, computed by the reference solver.
pub fn golden_files() -> io::Result<Vec<(&'static str, String)>> {
    let mut files = Vec::new();

    let paper = Params::paper();
    let mut text = format!("{}\n", rps3_model::csv_header(&GROUPS));
    for k in 0..=TRAJECTORY_STEPS {
        let t = k as f64 * TRAJECTORY_DT;
        let out = solve(&paper, &paper_state(t), || {
            format!("paper trajectory at t = {t}")
        })?;
        push_row(&mut text, ryu::Buffer::new().format(t), output_values(&out));
    }
    files.push(("paper_trajectory.csv", text));

    for (name, params_file, seed) in RANDOM_SETS {
        let p = load_params(params_file)?;
        let mut rng = SplitMix64::new(seed);
        let names: Vec<&str> = rps3_model::outputs_of(&GROUPS).map(|d| d.name).collect();
        let mut text = format!("i,{},{}\n", STATE_NAMES.join(","), names.join(","));
        for i in 0..RANDOM_STATES {
            let s = random_state(&mut rng, &p);
            let out = solve(&p, &s, || format!("{name} state {i}"))?;
            push_row(
                &mut text,
                &i.to_string(),
                s.to_array().into_iter().chain(output_values(&out)),
            );
        }
        files.push((name, text));
    }
    // Every design output group (MODEL.md sections 6, 11, 12) along the paper trajectory, for
    // the paper robot with the cylinder sizes of tests/fixtures/paper_hydraulics.toml, every
    // 0.1 s.
    let hyd = load_params(DESIGN_PARAMS)?;
    let mut text = format!("{}\n", rps3_model::csv_header(&rps3_model::Group::ALL));
    for k in 0..=DESIGN_STEPS {
        let t = k as f64 * DESIGN_DT;
        let out = rps3_reference::design_outputs(&hyd, &paper_state(t))
            .map_err(|e| io::Error::new(io::ErrorKind::InvalidData, format!("paper trajectory at t = {t}: {e}")))?;
        let values = out.to_array();
        push_row(&mut text, ryu::Buffer::new().format(t), rps3_model::OUTPUTS.iter().map(|d| d.of(&values)));
    }
    files.push(("paper_design.csv", text));
    // The flat parameter layout of both robots, for programs without a parameter-file
    // reader (the standalone C kernel's harness, tests/c/kernel_harness.c).
    let h2 = load_params(RANDOM_SETS[1].1)?.to_array();
    let mut text = String::from("i,paper,h2\n");
    for (i, (a, b)) in paper.to_array().iter().zip(h2).enumerate() {
        push_row(&mut text, &i.to_string(), [*a, b]);
    }
    files.push(("params_flat.csv", text));
    Ok(files)
}
