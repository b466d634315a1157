//! The linearization kernel (A, B of MODEL.md section 13) against one forward-dynamics
//! evaluation (target: within 3x), both generated Rust kernels on the paper trajectory's states.
//!
//!     cargo bench -p rps3-bench --bench linearize

use std::hint::black_box;

use criterion::{criterion_group, criterion_main, Criterion};
use rps3_bench::inputs::{states, FORCE};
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

criterion_group!(benches, kernels);
criterion_main!(benches);
