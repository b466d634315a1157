//! The Rust rows of bench/callgrind.sh: calls one engine N times on the benchmark states
//! through a non-inlined wrapper, `eval_<row>_<kernel>`, which callgrind counts with
//! `--toggle-collect=*eval_<row>_<kernel>*`.
//!
//! `callgrind_rust kernel|api|flat|reference inverse|forward N`, `callgrind_rust kernel linearize N`
//! (kernel: the raw generated kernel; api: rps3_generated's checked API; flat: its `*_flat` functions on a
//! prepared `Flat`, whose kernel is the CPU-dispatched copy; reference: rps3_reference)
//!
//! The raw kernel and the `*_flat` rows read the state in the kernels' layout (`[f64; 9]`),
//! converted before the loop, as the C driver's inputs are; the api and reference rows take a
//! `State`, as their signatures do.

use std::hint::black_box;
use std::process::exit;

use rps3_bench::inputs::{states, FORCE, N_STATES};
use rps3_model::{Params, State};

#[inline(never)]
fn eval_kernel_inverse(p: &[f64; 45], s: &[f64; 9]) -> f64 {
    let mut out = [0.0; 17];
    rps3_generated::inverse_kernel(p, s, &mut out);
    // Every output is observed, or the inlined kernel would lose the unused ones.
    black_box(&out)[0]
}

#[inline(never)]
fn eval_kernel_forward(p: &[f64; 45], s: &State) -> f64 {
    let mut out = [0.0; 20];
    rps3_generated::forward_kernel(p, &s.q, &s.qd, &FORCE, &mut out);
    black_box(&out)[0]
}

#[inline(never)]
fn eval_kernel_linearize(p: &[f64; 45], s: &State) -> f64 {
    let mut out = [0.0; rps3_model::N_LINEARIZATION + 8];
    rps3_generated::linearize_kernel(p, &s.q, &s.qd, &FORCE, &mut out);
    black_box(&out)[0]
}

#[inline(never)]
fn eval_api_inverse(p: &Params, s: &State) -> f64 {
    black_box(rps3_generated::inverse_dynamics(p, s)).map_or(f64::NAN, |o| o.force[0])
}

#[inline(never)]
fn eval_api_forward(p: &Params, s: &State) -> f64 {
    black_box(rps3_generated::forward_dynamics(p, &s.q, &s.qd, &FORCE))
        .map_or(f64::NAN, |o| o.qdd[0])
}

#[inline(never)]
fn eval_flat_inverse(p: &rps3_generated::Flat, s: &[f64; 9]) -> f64 {
    black_box(rps3_generated::inverse_flat(p, s)).map_or(f64::NAN, |o| o.force[0])
}

#[inline(never)]
fn eval_flat_forward(p: &rps3_generated::Flat, s: &State) -> f64 {
    black_box(rps3_generated::forward_flat(p, &s.q, &s.qd, &FORCE)).map_or(f64::NAN, |o| o.qdd[0])
}

#[inline(never)]
fn eval_reference_inverse(p: &Params, s: &State) -> f64 {
    black_box(rps3_reference::inverse_dynamics(p, s)).map_or(f64::NAN, |o| o.force[0])
}

#[inline(never)]
fn eval_reference_forward(p: &Params, s: &State) -> f64 {
    black_box(rps3_reference::forward_dynamics(p, &s.q, &s.qd, &FORCE))
        .map_or(f64::NAN, |o| o.qdd[0])
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let usage = || -> ! {
        eprintln!("usage: callgrind_rust kernel|api|flat|reference inverse|forward N, or kernel linearize N");
        exit(2)
    };
    if args.len() != 4 {
        usage();
    }
    let n: usize = args[3].parse().unwrap_or_else(|_| usage());
    let params = Params::paper();
    let flat = params.to_array();
    let prepared = rps3_generated::Flat::new(&params);
    let st = states();
    // The kernels' own state layout, built before the loop as the C driver's inputs are, so
    // that the rows count the kernel and not the conversion.
    let arrays: Vec<[f64; 9]> = st.iter().map(State::to_array).collect();
    let eval: Box<dyn Fn(usize) -> f64> = match (args[1].as_str(), args[2].as_str()) {
        ("kernel", "inverse") => Box::new(|k| eval_kernel_inverse(black_box(&flat), &arrays[k])),
        ("kernel", "forward") => Box::new(|k| eval_kernel_forward(black_box(&flat), &st[k])),
        ("kernel", "linearize") => Box::new(|k| eval_kernel_linearize(black_box(&flat), &st[k])),
        ("api", "inverse") => Box::new(|k| eval_api_inverse(black_box(&params), &st[k])),
        ("api", "forward") => Box::new(|k| eval_api_forward(black_box(&params), &st[k])),
        ("flat", "inverse") => Box::new(|k| eval_flat_inverse(black_box(&prepared), &arrays[k])),
        ("flat", "forward") => Box::new(|k| eval_flat_forward(black_box(&prepared), &st[k])),
        ("reference", "inverse") => Box::new(|k| eval_reference_inverse(black_box(&params), &st[k])),
        ("reference", "forward") => Box::new(|k| eval_reference_forward(black_box(&params), &st[k])),
        _ => usage(),
    };
    let sum: f64 = (0..n).map(|k| eval(black_box(k % N_STATES))).sum();
    // Printing the sum keeps the calls observable.
    println!("{sum:e}");
}
