//! The linearization kernel (A, B of MODEL.md section 13) against one forward-dynamics
//! evaluation (target: within 3x), both generated Rust kernels on the paper trajectory's states.
//! After criterion's rows, the same two kernels interleaved (`rps3_bench::interleave`), the
//! ratio taken within each round; it prints the median of each and of the ratio.
//!
//!     cargo bench -p rps3-bench --bench linearize

use std::hint::black_box;

use criterion::{criterion_group, Criterion};
use rps3_bench::inputs::{states, FORCE};
use rps3_bench::interleave::{self, median, row};
use rps3_model::Params;

fn kernels(c: &mut Criterion) {
    let p = Params::paper().to_array();
    let st = states();
    let mut g = c.benchmark_group("linearization");
    let mut i = 0usize;
    g.bench_function("forward_kernel", |b| {
        let mut out = [0.0; rps3_model::N_FORWARD_OUT];
        b.iter(|| {
            i = (i + 1) % st.len();
            rps3_generated::forward_kernel(black_box(&p), &st[i].q, &st[i].qd, &FORCE, &mut out);
            black_box(&out);
        })
    });
    g.bench_function("linearize_kernel", |b| {
        let mut out = [0.0; rps3_model::N_LINEARIZATION + 8];
        b.iter(|| {
            i = (i + 1) % st.len();
            rps3_generated::linearize_kernel(black_box(&p), &st[i].q, &st[i].qd, &FORCE, &mut out);
            black_box(&out);
        })
    });
    g.bench_function("jacobians_kernel", |b| {
        let mut out = [0.0; rps3_model::N_JACOBIANS + 4];
        b.iter(|| {
            i = (i + 1) % st.len();
            rps3_generated::jacobians_kernel(black_box(&p), &st[i].to_array(), &mut out);
            black_box(&out);
        })
    });
    g.finish();
}

/// Rounds of the interleaved comparison (odd, so the median is one round's value).
const ROUNDS: usize = 201;

fn interleaved() {
    let p = Params::paper().to_array();
    let st = states();
    let mut fwd_out = [0.0; rps3_model::N_FORWARD_OUT];
    let mut lin_out = [0.0; rps3_model::N_LINEARIZATION + 8];
    let mut batches = [
        row(|i| {
            rps3_generated::forward_kernel(black_box(&p), &st[i].q, &st[i].qd, &FORCE, &mut fwd_out);
            black_box(&fwd_out);
        }),
        row(|i| {
            rps3_generated::linearize_kernel(black_box(&p), &st[i].q, &st[i].qd, &FORCE, &mut lin_out);
            black_box(&lin_out);
        }),
    ];
    let [mut f_ns, mut l_ns]: [Vec<f64>; 2] = interleave::run(&mut batches, ROUNDS).try_into().expect("two rows");
    let mut ratio: Vec<f64> = l_ns.iter().zip(&f_ns).map(|(l, f)| l / f).collect();
    println!(
        "interleaved ({ROUNDS} rounds): forward_kernel {:.1} ns, linearize_kernel {:.1} ns, ratio {:.2}x (median of the rounds' ratios; target <= 3x)",
        median(&mut f_ns),
        median(&mut l_ns),
        median(&mut ratio)
    );
}

criterion_group!(benches, kernels);

fn main() {
    benches();
    Criterion::default().configure_from_args().final_summary();
    interleaved();
}
