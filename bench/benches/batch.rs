//! Batch throughput (target: at least 4x the scalar kernel's single-thread rate):
//! time per state of a whole batch of paper-trajectory states, through
//!
//! - `scalar_kernel`: a loop over the raw generated Rust kernel, one state at a time;
//! - `scalar_api`: a loop over rps3_generated::inverse_dynamics (checks each output);
//! - `c_abi_batch`: rps3_inverse_dynamics_batch, the C ABI's batch function;
//! - `rust_batch_1thread`: rps3_generated::batch on one thread (the lane kernel, the version
//!   selected for this CPU: `batch::simd_level()`, printed first);
//! - `rust_batch`: the same with rayon above its threshold (Parallel::Auto).
//!
//! The batch is checked against the reference (1e-10 relative) before it is timed.
//! `cargo bench -p rps3-bench --bench batch`.

use std::hint::black_box;
use std::process::exit;

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use rps3_bench::abi_rows::{abi_params, inverse_batch};
use rps3_bench::check::REL_TOL;
use rps3_generated::batch::{inverse_dynamics_batch_with, simd_level, Parallel};
use rps3_model::{paper_state, InverseOutput, Params, State};

/// Batch sizes: one that fits in L1/L2, one above any threading threshold.
const SIZES: [usize; 2] = [1024, 65536];

fn batch_states(n: usize) -> Vec<State> {
    (0..n).map(|k| paper_state(k as f64 * 1e-3)).collect()
}

fn check(p: &Params, states: &[State], forces: &[[f64; 3]]) {
    for (k, (s, f)) in states.iter().zip(forces).enumerate() {
        let r = rps3_reference::inverse_dynamics(p, s).unwrap_or_else(|e| {
            eprintln!("error: the reference rejected batch state {k}: {e}");
            exit(2)
        });
        let scale = r
            .force
            .iter()
            .fold(f64::MIN_POSITIVE, |m, x| m.max(x.abs()));
        for (i, (&got, &want)) in f.iter().zip(&r.force).enumerate() {
            let rel = (got - want).abs() / scale;
            if rel.is_nan() || rel > REL_TOL {
                eprintln!(
                    "error: batch state {k}: F{} = {got:e}, reference {want:e}; not timing it",
                    i + 1
                );
                exit(2)
            }
        }
    }
}

fn batch(c: &mut Criterion) {
    eprintln!("batch lane loop: {} version", simd_level());
    let p = Params::paper();
    let pa = p.to_array();
    let abi = abi_params(&p);
    let mut g = c.benchmark_group("inverse_batch");
    for n in SIZES {
        let states = batch_states(n);
        let flat: Vec<[f64; 9]> = states.iter().map(|s| s.to_array()).collect();
        let mut forces = vec![[0.0; 3]; n];
        inverse_batch(&abi, &flat, &mut forces).unwrap_or_else(|(status, row)| {
            eprintln!(
                "error: rps3_inverse_dynamics_batch failed with status {status} at row {row}"
            );
            exit(2)
        });
        check(&p, &states, &forces);
        g.throughput(Throughput::Elements(n as u64));
        g.bench_with_input(BenchmarkId::new("scalar_kernel", n), &flat, |b, flat| {
            let mut out = [0.0; 17];
            b.iter(|| {
                for s in flat {
                    rps3_generated::inverse_kernel(black_box(&pa), s, &mut out);
                    black_box(&out);
                }
            })
        });
        g.bench_with_input(BenchmarkId::new("scalar_api", n), &states, |b, states| {
            b.iter(|| {
                for s in states {
                    black_box(rps3_generated::inverse_dynamics(black_box(&p), s).ok());
                }
            })
        });
        g.bench_with_input(BenchmarkId::new("c_abi_batch", n), &flat, |b, flat| {
            b.iter(|| black_box(inverse_batch(black_box(&abi), flat, &mut forces)))
        });
        let mut outs = vec![InverseOutput::default(); n];
        for parallel in [Parallel::Never, Parallel::Auto] {
            outs.fill(InverseOutput::default());
            inverse_dynamics_batch_with(&p, &states, &mut outs, parallel).unwrap_or_else(|e| {
                eprintln!("error: inverse_dynamics_batch_with({parallel:?}): {e}");
                exit(2)
            });
            let f: Vec<[f64; 3]> = outs.iter().map(|o| o.force).collect();
            check(&p, &states, &f);
        }
        g.bench_with_input(
            BenchmarkId::new("rust_batch_1thread", n),
            &states,
            |b, states| {
                b.iter(|| {
                    black_box(inverse_dynamics_batch_with(
                        black_box(&p),
                        states,
                        &mut outs,
                        Parallel::Never,
                    ))
                })
            },
        );
        g.bench_with_input(BenchmarkId::new("rust_batch", n), &states, |b, states| {
            b.iter(|| {
                black_box(inverse_dynamics_batch_with(
                    black_box(&p),
                    states,
                    &mut outs,
                    Parallel::Auto,
                ))
            })
        });
    }
    g.finish();
}

criterion_group!(benches, batch);
criterion_main!(benches);
