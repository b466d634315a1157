//! Time per evaluation of each engine on the paper's trajectory, side by side in one run.
//! `cargo bench -p rps3-bench`.

use std::hint::black_box;

use criterion::{criterion_group, criterion_main, Criterion};
use rps3_model::{paper_state, Params, State};

fn states() -> Vec<State> {
    (0..64).map(|k| paper_state(k as f64 * 0.3)).collect()
}

fn inverse(c: &mut Criterion) {
    let p = Params::paper();
    let states = states();
    let mut g = c.benchmark_group("inverse_dynamics");
    g.bench_function("reference", |b| {
        let mut i = 0;
        b.iter(|| {
            i = (i + 1) % states.len();
            black_box(rps3_reference::inverse_dynamics(black_box(&p), black_box(&states[i])).unwrap())
        })
    });
    g.finish();
}

fn forward(c: &mut Criterion) {
    let p = Params::paper();
    let states = states();
    let force = [8600.0, 4700.0, 4700.0];
    let mut g = c.benchmark_group("forward_dynamics");
    g.bench_function("reference", |b| {
        let mut i = 0;
        b.iter(|| {
            i = (i + 1) % states.len();
            let s = &states[i];
            black_box(rps3_reference::forward_dynamics(black_box(&p), &s.q, &s.qd, &force).unwrap())
        })
    });
    g.finish();
}

criterion_group!(benches, inverse, forward);
criterion_main!(benches);
