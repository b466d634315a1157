//! The Rust row of bench/callgrind.sh: calls the generated Rust kernel N times on the
//! benchmark states through non-inlined wrappers, which callgrind counts with
//! `--toggle-collect=*eval_inverse*` / `*eval_forward*`.
//!
//! `callgrind_rust inverse|forward N`

use std::hint::black_box;
use std::process::exit;

use rps3_bench::inputs::{states, FORCE, N_STATES};
use rps3_model::Params;

#[inline(never)]
fn eval_inverse(p: &[f64; 45], s: &[f64; 9], out: &mut [f64; 17]) {
    rps3_generated::inverse_kernel(p, s, out);
}

#[inline(never)]
fn eval_forward(p: &[f64; 45], q: &[f64; 3], qd: &[f64; 3], f: &[f64; 3], out: &mut [f64; 20]) {
    rps3_generated::forward_kernel(p, q, qd, f, out);
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let usage = || -> ! {
        eprintln!("usage: callgrind_rust inverse|forward N");
        exit(2)
    };
    let n: usize = match args.get(2).map(|s| s.parse()) {
        Some(Ok(n)) => n,
        _ => usage(),
    };
    let p = Params::paper().to_array();
    let st: Vec<[f64; 9]> = states().iter().map(|s| s.to_array()).collect();
    let mut sum = 0.0;
    match args[1].as_str() {
        "inverse" => {
            let mut out = [0.0; 17];
            for k in 0..n {
                eval_inverse(black_box(&p), black_box(&st[k % N_STATES]), &mut out);
                sum += out[0];
            }
        }
        "forward" => {
            let mut out = [0.0; 20];
            for k in 0..n {
                let s = &st[k % N_STATES];
                let (q, qd) = ([s[0], s[1], s[2]], [s[3], s[4], s[5]]);
                eval_forward(black_box(&p), &q, &qd, black_box(&FORCE), &mut out);
                sum += out[0];
            }
        }
        _ => usage(),
    }
    // Printing the sum keeps the calls observable.
    println!("{sum:e}");
}
