//! The committed C kernels (generated/c), compiled with the `cc` crate and the strict
//! flags, as C99 and as C++, and run against the reference solver and the Rust kernels.
//! The C is driven through a small executable (tests/c/driver.c) over stdin/stdout, so
//! that no `unsafe` FFI call is needed outside ffi/ and fmu/.

mod common;

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::sync::OnceLock;

use common::*;
use rps3_model::{paper_state, ForwardKernelOutput, InverseOutput, Params, State, N_FORWARD_OUT};

/// Strict C99, and no FMA contraction (the kernels' documented build for the Rust bits; gcc
/// contracts by default where the target has FMA).
const STRICT: [&str; 6] = ["-std=c99", "-pedantic", "-Wall", "-Wextra", "-Werror", "-ffp-contract=off"];

fn c_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("c")
}

fn build(cpp: bool) -> cc::Build {
    let target = env!("RPS3_BUILD_TARGET");
    let mut b = cc::Build::new();
    b.cargo_metadata(false)
        .target(target)
        .host(target)
        .opt_level(2)
        .debug(false)
        .cpp(cpp)
        .out_dir(env!("CARGO_TARGET_TMPDIR"));
    b
}

/// Runs a compiler command; the panic message carries the compiler's diagnostics.
fn run(mut cmd: Command, what: &str) {
    let out = cmd
        .output()
        .unwrap_or_else(|e| panic!("{what}: cannot run the compiler: {e}"));
    assert!(
        out.status.success(),
        "{what} failed:\n{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
}

/// Compiles the driver and the kernels into one executable (once per test binary).
fn driver() -> &'static Path {
    static EXE: OnceLock<PathBuf> = OnceLock::new();
    EXE.get_or_init(|| {
        let exe = Path::new(env!("CARGO_TARGET_TMPDIR"))
            .join(format!("rps3_c_driver_{}", std::process::id()));
        let mut cmd = build(false).get_compiler().to_command();
        cmd.args(STRICT)
            .arg("-I")
            .arg(c_dir())
            .arg(Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/c/driver.c"))
            .arg(c_dir().join("rps3_kernels.c"))
            .arg("-o")
            .arg(&exe)
            .arg("-lm");
        run(
            cmd,
            "compiling the C kernels and driver with -std=c99 -pedantic -Wall -Wextra -Werror",
        );
        exe
    })
}

fn fmt_line(kind: char, arrays: &[&[f64]]) -> String {
    let mut s = String::from(kind);
    for a in arrays {
        for v in *a {
            s.push_str(&format!(" {v:?}"));
        }
    }
    s.push('\n');
    s
}

/// Evaluates many lines in one process.
fn run_driver(input: &str) -> Vec<Vec<f64>> {
    let mut child = Command::new(driver())
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .spawn()
        .expect("the compiled driver runs");
    let mut stdin = child.stdin.take().unwrap();
    let data = input.to_string();
    let writer = std::thread::spawn(move || stdin.write_all(data.as_bytes()));
    let out = child.wait_with_output().unwrap();
    writer.join().unwrap().unwrap();
    assert!(out.status.success(), "driver exited with {:?}", out.status);
    String::from_utf8(out.stdout)
        .unwrap()
        .lines()
        .map(|l| l.split(' ').map(|v| v.parse::<f64>().unwrap()).collect())
        .collect()
}

#[test]
fn c_compiles_strictly_as_c99_and_as_cpp() {
    let _ = driver();
    let obj = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join(format!("rps3_kernels_cpp_{}.o", std::process::id()));
    let mut cmd = build(true).get_compiler().to_command();
    cmd.args([
        "-x",
        "c++",
        "-std=c++11",
        "-pedantic",
        "-Wall",
        "-Wextra",
        "-Werror",
        "-c",
    ])
    .arg("-I")
    .arg(c_dir())
    .arg(c_dir().join("rps3_kernels.c"))
    .arg("-o")
    .arg(&obj);
    run(
        cmd,
        "compiling the C kernels as C++ (-std=c++11 -pedantic -Wall -Wextra -Werror)",
    );
    // The header alone, as C++ (extern "C" block).
    let hdr =
        Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("rps3_hdr_{}.cpp", std::process::id()));
    std::fs::write(
        &hdr,
        "#include \"rps3_kernels.h\"\nint main() { double o[17] = {0}; (void)o; return 0; }\n",
    )
    .unwrap();
    let mut cmd = build(true).get_compiler().to_command();
    cmd.args([
        "-std=c++11",
        "-pedantic",
        "-Wall",
        "-Wextra",
        "-Werror",
        "-c",
    ])
    .arg("-I")
    .arg(c_dir())
    .arg(&hdr)
    .arg("-o")
    .arg(obj.with_extension("hdr.o"));
    run(cmd, "compiling the header as C++");
}

#[test]
fn c_inverse_agrees_with_reference_and_rust_on_10000_states() {
    let mut r = Rng::new(11);
    let mut params: Vec<Params> = vec![Params::paper()];
    for _ in 0..19 {
        params.push(random_params(&mut r));
    }
    let cases: Vec<(usize, State)> = (0..10_000)
        .map(|i| (i % params.len(), random_state(&mut r, &params[i % params.len()])))
        .collect();
    let flat: Vec<[f64; 45]> = params.iter().map(|p| p.to_array()).collect();
    let input: String = cases
        .iter()
        .map(|(k, s)| fmt_line('I', &[&flat[*k], &s.to_array()]))
        .collect();
    let outs = run_driver(&input);
    assert_eq!(outs.len(), cases.len());
    for (n, ((k, s), c_out)) in cases.iter().zip(&outs).enumerate() {
        let c_out: [f64; 17] = c_out.as_slice().try_into().unwrap();
        let want = rps3_reference::inverse_dynamics(&params[*k], s)
            .unwrap()
            .to_array();
        assert_inverse_close(&c_out, &want, 1e-10, &format!("C case {n}"));
        let mut rust = [0.0; 17];
        rps3_generated::inverse_kernel(&flat[*k], &s.to_array(), &mut rust);
        // Same statements in the same order, the same sincos, IEEE arithmetic without
        // contraction: C and Rust give the same bits.
        assert_eq!(c_out.map(f64::to_bits), rust.map(f64::to_bits), "C vs Rust case {n}");
    }
}

/// The sincos of the C file is the Rust one: the same bits through the inverse kernel at
/// angles far outside any workspace (several turns, up to rps3_trig::MAX_ABS), and NaN from
/// both beyond it and for infinite angles.
#[test]
fn c_and_rust_sincos_agree_bit_for_bit_far_beyond_the_workspace() {
    let p = Params::paper().to_array();
    let mut r = Rng::new(13);
    let mut states = Vec::new();
    for scale in [1.0, 10.0, 1e3, 1e5, rps3_trig::MAX_ABS] {
        for _ in 0..200 {
            let mut s = paper_state(0.0).to_array();
            s[1] = r.uniform(-scale, scale);
            s[2] = r.uniform(-scale, scale);
            states.push(s);
        }
    }
    for far in [2e6, -1e300, f64::INFINITY] {
        let mut s = paper_state(0.0).to_array();
        s[1] = far;
        states.push(s);
    }
    let input: String = states.iter().map(|s| fmt_line('I', &[&p, s])).collect();
    let outs = run_driver(&input);
    assert_eq!(outs.len(), states.len());
    for (s, c_out) in states.iter().zip(&outs) {
        let mut rust = [0.0; 17];
        rps3_generated::inverse_kernel(&p, s, &mut rust);
        if s[1].abs() > rps3_trig::MAX_ABS {
            assert!(c_out.iter().chain(&rust).any(|v| v.is_nan()), "beta = {}: no NaN", s[1]);
            continue;
        }
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(c_out), bits(&rust), "beta = {}, gamma = {}", s[1], s[2]);
    }
}

#[test]
fn c_forward_agrees_with_reference_and_round_trips() {
    let mut r = Rng::new(12);
    let mut lines = String::new();
    let mut cases = Vec::new();
    for i in 0..1_000 {
        let p = if i % 2 == 0 {
            Params::paper()
        } else {
            random_params(&mut r)
        };
        let s = random_state(&mut r, &p);
        let f = rps3_reference::inverse_dynamics(&p, &s).unwrap().force;
        lines.push_str(&fmt_line('F', &[&p.to_array(), &s.q, &s.qd, &f]));
        cases.push((p, s, f));
    }
    let outs = run_driver(&lines);
    for (n, ((p, s, f), o)) in cases.iter().zip(&outs).enumerate() {
        let want = rps3_reference::forward_dynamics(p, &s.q, &s.qd, f).unwrap();
        let m_scale = want
            .mass_matrix
            .iter()
            .flatten()
            .map(|v| v.abs())
            .fold(0.0, f64::max);
        for i in 0..3 {
            for j in 0..3 {
                assert_close(
                    o[3 + 3 * i + j],
                    want.mass_matrix[i][j],
                    1e-10,
                    m_scale,
                    &format!("C case {n}: M{}{}", i + 1, j + 1),
                );
            }
            let h_scale = want.bias.iter().map(|v| v.abs()).fold(0.0, f64::max);
            assert_close(
                o[12 + i],
                want.bias[i],
                1e-10,
                h_scale,
                &format!("C case {n}: h{}", i + 1),
            );
            let scale = s.qdd.iter().map(|v| v.abs()).fold(0.0, f64::max);
            assert_close(
                o[i],
                s.qdd[i],
                1e-9,
                scale,
                &format!("C case {n}: round trip qdd{}", i + 1),
            );
        }
    }
}

#[test]
fn c_model_checkpoints() {
    let p = Params::paper().to_array();
    rps3_model::testing::assert_checkpoints(
        "generated C",
        |s| InverseOutput::from_array(&run_driver(&fmt_line('I', &[&p, &s.to_array()]))[0].clone().try_into().unwrap()),
        |s| {
            let out: [f64; N_FORWARD_OUT] =
                run_driver(&fmt_line('F', &[&p, &s.q, &s.qd, &[0.0; 3]]))[0].clone().try_into().unwrap();
            ForwardKernelOutput::from_array(&out).out.mass_matrix
        },
    );
}

#[test]
fn c_h2_fixtures() {
    let root = workspace_root().join("tests/fixtures");
    let p = Params::load(root.join("h2.toml")).unwrap().to_array();
    let read = |name: &str| -> Vec<Vec<f64>> {
        let text = std::fs::read_to_string(root.join(name)).unwrap();
        text.lines()
            .skip(1)
            .filter(|l| !l.trim().is_empty())
            .map(|l| l.split(',').map(|v| v.trim().parse().unwrap()).collect())
            .collect()
    };
    let states = read("h2_states.csv");
    let expected = read("h2_expected.csv");
    assert!(states.len() >= 40 && states.len() == expected.len());
    let input: String = states
        .iter()
        .map(|row| fmt_line('I', &[&p, &row[1..10]]))
        .collect();
    let outs = run_driver(&input);
    for ((row, e), o) in states.iter().zip(&expected).zip(&outs) {
        // Columns t, F1..F3, L1..L3, x, y; kernel outputs F 0..3, L 3..6, x 12, y 13.
        let got = [o[0], o[1], o[2], o[3], o[4], o[5], o[12], o[13]];
        let fscale = e[1..4].iter().map(|v| v.abs()).fold(0.0, f64::max);
        for k in 0..8 {
            let scale = if k < 3 { fscale } else { 1.0 };
            assert_close(
                got[k],
                e[k + 1],
                1e-9,
                scale,
                &format!("C h2 t = {}: column {}", row[0], k + 1),
            );
        }
    }
}

/// The code `rps3_kernel_workspace` must return for an engine's verdict (its header lists
/// the codes in the order of `rps3_model::Workspace::check`).
fn workspace_code(r: &Result<rps3_model::InverseOutput, rps3_model::EvalError>) -> f64 {
    use rps3_model::{Bound, EvalError, Limit};
    match r {
        Ok(_) => 0.0,
        Err(EvalError::Workspace(w)) => {
            let max = (w.bound == Bound::Max) as usize;
            (match w.limit {
                Limit::Z => 1 + max,
                Limit::Beta => 3 + max,
                Limit::Gamma => 5 + max,
                Limit::LegLength { leg } => 6 + leg,
                Limit::DetJaRatio => 10,
            }) as f64
        }
        Err(EvalError::Singular { .. } | EvalError::LegLength { .. }) => 11.0,
        Err(e) => panic!("not a pose verdict: {e}"),
    }
}

/// The C workspace check gives the verdict of rps3_model's on a scan through the paper
/// robot's singular pose down to z = 0, tilts past the limits, and random states of robots
/// with coordinate ranges.
#[test]
fn c_workspace_check_agrees_with_rps3_model() {
    let ranged_text = rps3_model::PAPER_TOML.replacen(
        "leg_length = [0.30, 0.60]",
        "leg_length = [0.30, 0.60]\nz = [0.45, 0.58]\nbeta = [-0.05, 0.04]\ngamma = [-0.045, 0.05]\ndet_ja_ratio = 0.9",
        1,
    );
    let ranged = Params::parse(&ranged_text, rps3_model::Format::Toml, "ranged.toml").unwrap();
    let mut cases: Vec<(Params, State)> = Vec::new();
    for k in 0..=6_200 {
        let z = 0.62 - 1e-4 * k as f64;
        cases.push((Params::paper(), State { q: [z, 0.0, 0.0], ..State::default() }));
    }
    for k in 0..=400 {
        let a = -0.4 + 2e-3 * k as f64;
        cases.push((Params::paper(), State { q: [0.516, a, 0.0], ..State::default() }));
        cases.push((Params::paper(), State { q: [0.516, 0.0, a], ..State::default() }));
    }
    let mut r = Rng::new(21);
    for _ in 0..4_000 {
        let q = [r.uniform(0.4, 0.62), r.uniform(-0.08, 0.08), r.uniform(-0.08, 0.08)];
        cases.push((ranged.clone(), State { q, qd: [0.1, -0.2, 0.1], qdd: [0.3, 0.1, -0.2] }));
    }
    cases.push((Params::paper(), State { q: [f64::NAN, 0.0, 0.0], ..State::default() }));
    let input: String = cases
        .iter()
        .map(|(p, s)| fmt_line('W', &[&p.to_array(), &p.limits_array(), &s.to_array()]))
        .collect();
    let outs = run_driver(&input);
    let mut seen = [0usize; 12];
    for ((p, s), c) in cases.iter().zip(&outs) {
        let want = if s.q[0].is_nan() {
            1.0
        } else {
            workspace_code(&rps3_generated::inverse_dynamics(p, s))
        };
        assert_eq!(c[0], want, "state {:?}", s.q);
        seen[want as usize] += 1;
    }
    // Every verdict but the safety net (unreachable with valid limits) occurs.
    for (code, n) in seen.iter().enumerate().take(11) {
        assert!(*n > 0, "verdict {code} never tested: {seen:?}");
    }
}

/// The C design kernel: its reactions against the reference's 12x12 solve (1e-9 of the
/// largest reaction) and against the Rust design kernel (1e-13), on 2,000 random states.
#[test]
fn c_design_agrees_with_reference_and_rust() {
    let mut r = Rng::new(32);
    let params: Vec<Params> = std::iter::once(Params::paper()).chain((0..9).map(|_| random_params(&mut r))).collect();
    let cases: Vec<(usize, State)> =
        (0..2_000).map(|i| (i % params.len(), random_state(&mut r, &params[i % params.len()]))).collect();
    let input: String = cases.iter().map(|(k, s)| fmt_line('D', &[&params[*k].to_array(), &s.to_array()])).collect();
    let outs = run_driver(&input);
    for (n, ((k, s), c_out)) in cases.iter().zip(&outs).enumerate() {
        let want = rps3_reference::joint_reactions(&params[*k], s).unwrap().to_array();
        let scale = want.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let mut rust = [0.0; rps3_generated::N_DESIGN_KERNEL_OUT];
        rps3_generated::design_kernel(&params[*k].to_array(), &s.to_array(), &mut rust);
        for j in 0..want.len() {
            let c = c_out[17 + j];
            assert!((c - want[j]).abs() <= 1e-9 * scale, "C case {n}: {} = {c} vs {}", rps3_model::REACTION_NAMES[j], want[j]);
            assert!((c - rust[17 + j]).abs() <= 1e-13 * scale, "C vs Rust case {n}: {}", rps3_model::REACTION_NAMES[j]);
        }
    }
}

/// The parameter-hoisted C kernels (`rps3_kernel_<name>_prepare`, then `_prepared`) give the
/// full kernels' outputs bit for bit: the same statements, split in two functions.
#[test]
fn c_prepared_kernels_equal_the_full_kernels_bit_for_bit() {
    let mut r = Rng::new(41);
    let params: Vec<Params> = std::iter::once(Params::paper()).chain((0..9).map(|_| random_params(&mut r))).collect();
    for (full, hoisted) in [('I', 'i'), ('F', 'f'), ('D', 'd')] {
        let lines: Vec<(usize, [f64; 9])> = (0..1_000)
            .map(|n| {
                let s = random_state(&mut r, &params[n % params.len()]);
                let mut a = s.to_array();
                if full == 'F' {
                    // q, qd, then the forces of a state it can hold.
                    a[6..].copy_from_slice(&rps3_reference::inverse_dynamics(&params[n % params.len()], &s).unwrap().force);
                }
                (n % params.len(), a)
            })
            .collect();
        let input = |kind: char| -> String {
            lines.iter().map(|(k, a)| fmt_line(kind, &[&params[*k].to_array(), a])).collect()
        };
        let (want, got) = (run_driver(&input(full)), run_driver(&input(hoisted)));
        assert_eq!(want.len(), lines.len());
        assert_eq!(got.len(), lines.len());
        for (n, (w, g)) in want.iter().zip(&got).enumerate() {
            let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(g), bits(w), "{hoisted} line {n}: the hoisted kernel differs from {full}");
        }
    }
}
