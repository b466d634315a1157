//! Rate of one evaluation path over a batch, for `perf stat` (CPU cycles per state do not
//! depend on how busy a shared machine is, wall time does):
//!
//! `perf stat -e cycles:u,instructions:u target/release/examples/batch_rate MODE [REPS [STATES]]`
//!
//! MODE: `scalar` (loop over the raw scalar kernel), `batch` (the lane kernel with checks,
//! one thread), `rayon` (the same on the pool); `batch` and `rayon` take a version of the lane
//! loop after a colon (`batch:baseline`, `batch:avx2`, `batch:avx512`; without one, the version
//! selected for this CPU). STATES paper-trajectory states per rep (100,000 unless given). Prints the version, the
//! wall-clock states/s and the process CPU time per state (user + system, all threads).

use std::hint::black_box;
use std::time::Instant;

use rps3_generated::batch::{inverse_dynamics_batch_at, Parallel, SimdLevel};
use rps3_model::{paper_state, InverseOutput, Params, State};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let arg = args.get(1).map(String::as_str).unwrap_or("batch");
    let (mode, level) = match arg.split_once(':') {
        None => (arg, SimdLevel::selected()),
        Some((mode, name)) => match SimdLevel::ALL.into_iter().find(|l| l.name() == name) {
            Some(l) => (mode, l),
            None => {
                eprintln!("error: unknown version `{name}`: expected baseline, avx2 or avx512");
                std::process::exit(2);
            }
        },
    };
    if !level.is_supported() {
        eprintln!("error: this CPU does not support the {level} version (it has {})", SimdLevel::selected());
        std::process::exit(2);
    }
    let reps: usize = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(50);
    let n: usize = args.get(3).and_then(|s| s.parse().ok()).unwrap_or(100_000);
    let p = Params::paper();
    let pa = p.to_array();
    let states: Vec<State> = (0..n).map(|k| paper_state(k as f64 * 1e-4)).collect();
    let rows: Vec<[f64; 9]> = states.iter().map(|s| s.to_array()).collect();
    let mut out = vec![InverseOutput::default(); n];
    let cpu0 = cpu_seconds();
    let t = Instant::now();
    for _ in 0..reps {
        match mode {
            "scalar" => {
                let mut o = [0.0; 17];
                for s in &rows {
                    rps3_generated::inverse_kernel(black_box(&pa), s, &mut o);
                    black_box(&o);
                }
            }
            "batch" | "rayon" => {
                let par = if mode == "batch" {
                    Parallel::Never
                } else {
                    Parallel::Auto
                };
                if let Err(e) = inverse_dynamics_batch_at(black_box(&p), &states, &mut out, par, level) {
                    eprintln!("error: {e}");
                    std::process::exit(2);
                }
            }
            other => {
                eprintln!("error: unknown mode `{other}`: expected scalar, batch or rayon");
                std::process::exit(2);
            }
        }
    }
    let dt = t.elapsed().as_secs_f64();
    let cpu = cpu_seconds().map(|c| c - cpu0.unwrap_or(0.0));
    let version = if mode == "scalar" { "scalar kernel" } else { level.name() };
    let per_state = |s: f64| s * 1e9 / (reps * n).max(1) as f64;
    print!("{mode} ({version}): {:.3e} states/s (wall), {:.1} ns/state wall", (reps * n) as f64 / dt, per_state(dt));
    match cpu {
        Some(c) => println!(", {:.1} ns/state CPU (all threads)", per_state(c)),
        None => println!(),
    }
}

/// User + system CPU time of this process so far, from /proc/self/stat (Linux; None elsewhere).
fn cpu_seconds() -> Option<f64> {
    let stat = std::fs::read_to_string("/proc/self/stat").ok()?;
    // The fields after the command name (which may hold spaces) in parentheses.
    let rest = &stat[stat.rfind(')')? + 2..];
    let f: Vec<&str> = rest.split_whitespace().collect();
    let ticks: f64 = f.get(11)?.parse::<f64>().ok()? + f.get(12)?.parse::<f64>().ok()?;
    // USER_HZ is 100 on every Linux configuration in use.
    Some(ticks / 100.0)
}
