//! Batch throughput of `rps3_generated::batch` (target: at least 4x the scalar
//! kernel's single-thread rate), side by side on one batch of paper-trajectory states:
//!
//! - `scalar_kernel`: a loop over the raw scalar kernel, one state at a time (the base rate);
//! - `batch_1thread`: the lane kernel (4 states per call, SIMD), checks included, one thread,
//!   through the version selected for this CPU (`batch::simd_level()`, printed first);
//! - `batch_1thread_<level>`: the same through each version this CPU supports;
//! - `batch_rayon`: the same on the rayon pool (`Parallel::Auto`);
//! - `flat_rayon`: the flat-slice variant behind the C ABI, on the pool;
//! - the group `forward_batch_simd`: the same rows for forward dynamics.
//!
//! The group `threshold` times 1-thread against rayon for sizes around
//! `PARALLEL_MIN_ROWS`, which is how that constant was chosen.
//!
//! Every batch result is compared with the scalar safe API (bit for bit) before timing.
//! `cargo bench -p rps3-bench --bench simd_batch`; criterion prints elements/s (states/s).

use std::hint::black_box;
use std::process::exit;
use std::time::Duration;

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use rps3_generated::batch::{
    forward_dynamics_batch, forward_dynamics_batch_at, forward_dynamics_batch_with, inverse_dynamics_batch_at,
    inverse_dynamics_batch_with, inverse_forces_flat, simd_level, Parallel, SimdLevel, PARALLEL_MIN_ROWS,
};
use rps3_model::{paper_state, ForwardOutput, InverseOutput, Params, State};

/// The batch sizes: one that stays in the L2 cache (16,384 states, 1.2 MB in and 2.2 MB out
/// with every output) and the 100,000 of the target (memory traffic included).
const SIZES: [usize; 2] = [16_384, 100_000];

fn batch_states(n: usize) -> Vec<State> {
    (0..n).map(|k| paper_state(k as f64 * 1e-4)).collect()
}

fn check(p: &Params, states: &[State], out: &[InverseOutput]) {
    for (k, (s, o)) in states.iter().zip(out).enumerate() {
        let want = rps3_generated::inverse_dynamics(p, s).unwrap_or_else(|e| {
            eprintln!("error: the scalar API rejected state {k}: {e}");
            exit(2)
        });
        if want.to_array().map(f64::to_bits) != o.to_array().map(f64::to_bits) {
            eprintln!("error: batch state {k} differs from the scalar API; not timing it");
            exit(2)
        }
    }
}

fn throughput(c: &mut Criterion) {
    eprintln!("batch lane loop: {} version (best this CPU supports: {})", simd_level(), SimdLevel::best_supported());
    for n in SIZES {
        throughput_n(c, n);
    }
}

#[allow(non_snake_case)] // N reads as the batch size in the rows below
fn throughput_n(c: &mut Criterion, N: usize) {
    let p = Params::paper();
    let pa = rps3_generated::Flat::new(&p);
    let states = batch_states(N);
    let flat: Vec<f64> = states.iter().flat_map(|s| s.to_array()).collect();
    let rows: Vec<[f64; 9]> = states.iter().map(|s| s.to_array()).collect();
    let mut out = vec![InverseOutput::default(); N];
    let mut forces = vec![0.0; 3 * N];
    for par in [Parallel::Never, Parallel::Auto] {
        out.fill(InverseOutput::default());
        inverse_dynamics_batch_with(&p, &states, &mut out, par).unwrap_or_else(|e| {
            eprintln!("error: batch failed: {e}");
            exit(2)
        });
        check(&p, &states, &out);
    }
    let mut g = c.benchmark_group("inverse_batch_simd");
    g.throughput(Throughput::Elements(N as u64));
    g.bench_function(BenchmarkId::new("scalar_kernel", N), |b| {
        let mut o = [0.0; 17];
        b.iter(|| {
            for s in &rows {
                rps3_generated::inverse_kernel(black_box(pa.params()), s, &mut o);
                black_box(&o);
            }
        })
    });
    g.bench_function(BenchmarkId::new("batch_1thread", N), |b| {
        b.iter(|| inverse_dynamics_batch_with(black_box(&p), &states, &mut out, Parallel::Never))
    });
    for level in SimdLevel::ALL.into_iter().filter(|l| l.is_supported()) {
        out.fill(InverseOutput::default());
        inverse_dynamics_batch_at(&p, &states, &mut out, Parallel::Never, level).unwrap_or_else(|e| {
            eprintln!("error: batch ({level}) failed: {e}");
            exit(2)
        });
        check(&p, &states, &out);
        g.bench_function(BenchmarkId::new(format!("batch_1thread_{level}"), N), |b| {
            b.iter(|| inverse_dynamics_batch_at(black_box(&p), &states, &mut out, Parallel::Never, level))
        });
    }
    g.bench_function(BenchmarkId::new("batch_rayon", N), |b| {
        b.iter(|| inverse_dynamics_batch_with(black_box(&p), &states, &mut out, Parallel::Auto))
    });
    g.bench_function(BenchmarkId::new("flat_rayon", N), |b| {
        b.iter(|| inverse_forces_flat(black_box(&pa), &flat, &mut forces, Parallel::Auto))
    });
    g.finish();

    // Forward dynamics: the forces that hold each state, through the scalar API and the batch.
    let fs: Vec<[f64; 3]> = out.iter().map(|o| o.force).collect();
    let mut fout = vec![ForwardOutput::default(); N];
    forward_dynamics_batch(&p, &states, &fs, &mut fout).unwrap_or_else(|e| {
        eprintln!("error: forward batch failed: {e}");
        exit(2)
    });
    for (k, ((s, f), o)) in states.iter().zip(&fs).zip(&fout).enumerate() {
        let want = rps3_generated::forward_dynamics(&p, &s.q, &s.qd, f).ok();
        if want.as_ref() != Some(o) {
            eprintln!("error: forward batch state {k} differs from the scalar API; not timing it");
            exit(2)
        }
    }
    let mut g = c.benchmark_group("forward_batch_simd");
    g.throughput(Throughput::Elements(N as u64));
    g.bench_function(BenchmarkId::new("scalar_kernel", N), |b| {
        let mut o = [0.0; 20];
        b.iter(|| {
            for (s, f) in states.iter().zip(&fs) {
                rps3_generated::forward_kernel(black_box(pa.params()), &s.q, &s.qd, f, &mut o);
                black_box(&o);
            }
        })
    });
    for (name, par) in [
        ("batch_1thread", Parallel::Never),
        ("batch_rayon", Parallel::Auto),
    ] {
        g.bench_function(BenchmarkId::new(name, N), |b| {
            b.iter(|| forward_dynamics_batch_with(black_box(&p), &states, &fs, &mut fout, par))
        });
    }
    for level in SimdLevel::ALL.into_iter().filter(|l| l.is_supported()) {
        g.bench_function(BenchmarkId::new(format!("batch_1thread_{level}"), N), |b| {
            b.iter(|| forward_dynamics_batch_at(black_box(&p), &states, &fs, &mut fout, Parallel::Never, level))
        });
    }
    g.finish();
}

fn threshold(c: &mut Criterion) {
    let p = Params::paper();
    let mut g = c.benchmark_group("threshold");
    for n in [256, 512, 1024, PARALLEL_MIN_ROWS, 4096, 16384] {
        let states = batch_states(n);
        let mut out = vec![InverseOutput::default(); n];
        g.throughput(Throughput::Elements(n as u64));
        for (name, par) in [("1thread", Parallel::Never), ("rayon", Parallel::Auto)] {
            // Below the threshold Auto runs on one thread; time the pool there by forcing it
            // with a batch split in two halves run by rayon::join.
            g.bench_function(BenchmarkId::new(name, n), |b| {
                b.iter(|| {
                    if par == Parallel::Auto && n < PARALLEL_MIN_ROWS {
                        let (s1, s2) = states.split_at(n / 2);
                        let (o1, o2) = out.split_at_mut(n / 2);
                        let (a, b) = rayon::join(
                            || inverse_dynamics_batch_with(&p, s1, o1, Parallel::Never),
                            || inverse_dynamics_batch_with(&p, s2, o2, Parallel::Never),
                        );
                        a.and(b)
                    } else {
                        inverse_dynamics_batch_with(black_box(&p), &states, &mut out, par)
                    }
                })
            });
        }
    }
    g.finish();
}

fn config() -> Criterion {
    Criterion::default()
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(3))
        .sample_size(20)
}

criterion_group! {
    name = benches;
    config = config();
    targets = throughput, threshold
}
criterion_main!(benches);
