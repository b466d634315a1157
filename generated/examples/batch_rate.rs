//! Rate of one evaluation path over a batch, for `perf stat` (CPU cycles per state do not
//! depend on how busy a shared machine is, wall time does):
//!
//! `perf stat -e cycles:u,instructions:u target/release/examples/batch_rate MODE [REPS]`
//!
//! MODE: `scalar` (loop over the raw scalar kernel), `batch` (the lane kernel with checks,
//! one thread), `rayon` (the same on the pool). 100,000 paper-trajectory states per rep.
//! Prints the wall-clock states/s as well.

use std::hint::black_box;
use std::time::Instant;

use rps3_generated::batch::{inverse_dynamics_batch_with, Parallel};
use rps3_model::{paper_state, InverseOutput, Params, State};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let mode = args.get(1).map(String::as_str).unwrap_or("batch");
    let reps: usize = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(50);
    let n = 100_000;
    let p = Params::paper();
    let pa = p.to_array();
    let states: Vec<State> = (0..n).map(|k| paper_state(k as f64 * 1e-4)).collect();
    let rows: Vec<[f64; 9]> = states.iter().map(|s| s.to_array()).collect();
    let mut out = vec![InverseOutput::default(); n];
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
                if let Err(e) = inverse_dynamics_batch_with(black_box(&p), &states, &mut out, par) {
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
    println!("{mode}: {:.3e} states/s (wall)", (reps * n) as f64 / dt);
}
