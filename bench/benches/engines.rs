//! Time per evaluation of each engine, side by side in one run, on the same 64 states of the
//! paper trajectory (bench/src/inputs.rs) and the same harness:
//!
//! - `reference`: rps3_reference (nalgebra, dual numbers), the oracle;
//! - `generated_rust`: rps3_generated's safe API (flattens the parameters, checks the outputs);
//! - `generated_rust_kernel`: the raw generated Rust kernel on flat parameters;
//! - `generated_c_kernel`: generated/c/rps3_kernels.c, cc -O3;
//! - `casadi_c`: the CasADi 3.8 SX peer with CSE, the chain as the paper writes it
//!   (bench/peer/casadi_chain.py), cc -O3, same flags;
//! - `casadi_structured_c`: the same chain structured the way a careful CasADi user would,
//!   F = -JA^-T J2A^T sum_b J_b^T W_b (bench/peer/casadi_structured.py), same flags.
//!
//! Before anything is timed, every row is checked against the reference (1e-10 relative,
//! bench/src/check.rs); a row that disagrees aborts the run. A C row that was not built is
//! listed with the reason. `cargo bench -p rps3-bench` (bench/run.sh also makes the peer,
//! counts instructions and prints the table of docs/benchmarks.md).

use std::hint::black_box;
use std::process::exit;

use criterion::{criterion_group, criterion_main, Criterion};
use rps3_bench::c_rows::{CASADI_ROWS, GENERATED_C_MISSING};
use rps3_bench::check::{self, check_forward, check_inverse, CheckError};
use rps3_bench::inputs::{states, FORCE, N_STATES};
use rps3_model::Params;

/// Next state index; N_STATES is a power of two, so this is an add and a mask in every row.
#[inline(always)]
fn next(i: &mut usize) -> usize {
    *i = (*i + 1) & (N_STATES - 1);
    *i
}

fn abort(e: CheckError) -> ! {
    eprintln!("error: {e}; not timing a row that computes different numbers");
    exit(2)
}

/// Checks every compiled row against the reference and lists the missing ones.
fn check_rows() {
    let cases = check::cases().unwrap_or_else(|e| abort(e));
    let report = |row: &str, r: Result<f64, CheckError>| match r {
        Ok(worst) => eprintln!("checked {row}: largest relative error vs reference {worst:.1e}"),
        Err(e) => abort(e),
    };
    report(
        "generated_rust inverse",
        check_inverse("generated_rust", &cases, |p, s| {
            let params = Params::from_array(p).expect("check parameters are valid");
            rps3_generated::inverse_dynamics(&params, &rps3_model::State::from_array(s))
                .map(|o| o.to_array())
                .unwrap_or([f64::NAN; 17])
        }),
    );
    report(
        "generated_rust_kernel inverse",
        check_inverse("generated_rust_kernel", &cases, |p, s| {
            let mut out = [0.0; 17];
            rps3_generated::inverse_kernel(p, s, &mut out);
            out
        }),
    );
    report(
        "generated_rust_kernel forward",
        check_forward("generated_rust_kernel", &cases, |p, q, qd, f| {
            let mut out = [0.0; 20];
            rps3_generated::forward_kernel(p, q, qd, f, &mut out);
            out
        }),
    );
    #[cfg(rps3_c_kernel)]
    {
        use rps3_bench::c_rows::generated_c;
        report(
            "generated_c_kernel inverse",
            check_inverse("generated_c_kernel", &cases, |p, s| {
                let mut out = [0.0; 17];
                generated_c::inverse(p, s, &mut out);
                out
            }),
        );
        report(
            "generated_c_kernel forward",
            check_forward("generated_c_kernel", &cases, |p, q, qd, f| {
                let mut out = [0.0; 20];
                generated_c::forward(p, q, qd, f, &mut out);
                out
            }),
        );
    }
    #[cfg(any(rps3_casadi_peer, rps3_casadi_structured))]
    for (row, new_peer) in rps3_bench::c_rows::casadi::compiled() {
        let mut peer = peer(new_peer);
        report(
            &format!("{row} inverse"),
            check_inverse(row, &cases, |p, s| {
                let mut out = [0.0; 17];
                peer.inverse(p, s, &mut out);
                out
            }),
        );
        report(
            &format!("{row} forward"),
            check_forward(row, &cases, |p, q, qd, f| {
                let mut out = [0.0; 20];
                peer.forward(p, q, qd, f, &mut out);
                out
            }),
        );
    }
    for (row, why) in [("generated_c_kernel", GENERATED_C_MISSING)]
        .into_iter()
        .chain(CASADI_ROWS)
    {
        if let Some(why) = why {
            eprintln!("missing row {row}: {why}");
        }
    }
}

#[cfg(any(rps3_casadi_peer, rps3_casadi_structured))]
fn peer(new_peer: rps3_bench::c_rows::casadi::NewPeer) -> rps3_bench::c_rows::casadi::Peer {
    new_peer().unwrap_or_else(|e| {
        eprintln!("error: {e}");
        exit(2)
    })
}

fn inverse(c: &mut Criterion) {
    check_rows();
    let p = Params::paper();
    let pa = p.to_array();
    let states = states();
    let flat: Vec<[f64; 9]> = states.iter().map(|s| s.to_array()).collect();
    let mut g = c.benchmark_group("inverse_dynamics");
    g.bench_function("reference", |b| {
        let mut i = 0;
        b.iter(|| {
            black_box(rps3_reference::inverse_dynamics(
                black_box(&p),
                black_box(&states[next(&mut i)]),
            ))
        })
    });
    g.bench_function("generated_rust", |b| {
        let mut i = 0;
        b.iter(|| {
            black_box(rps3_generated::inverse_dynamics(
                black_box(&p),
                black_box(&states[next(&mut i)]),
            ))
        })
    });
    g.bench_function("generated_rust_kernel", |b| {
        let (mut i, mut out) = (0, [0.0; 17]);
        b.iter(|| {
            rps3_generated::inverse_kernel(
                black_box(&pa),
                black_box(&flat[next(&mut i)]),
                &mut out,
            );
            black_box(&out);
        })
    });
    #[cfg(rps3_c_kernel)]
    g.bench_function("generated_c_kernel", |b| {
        let (mut i, mut out) = (0, [0.0; 17]);
        b.iter(|| {
            rps3_bench::c_rows::generated_c::inverse(
                black_box(&pa),
                black_box(&flat[next(&mut i)]),
                &mut out,
            );
            black_box(&out);
        })
    });
    #[cfg(any(rps3_casadi_peer, rps3_casadi_structured))]
    for (row, new_peer) in rps3_bench::c_rows::casadi::compiled() {
        g.bench_function(row, |b| {
            let (mut i, mut out, mut peer) = (0, [0.0; 17], peer(new_peer));
            b.iter(|| {
                peer.inverse(black_box(&pa), black_box(&flat[next(&mut i)]), &mut out);
                black_box(&out);
            })
        });
    }
    g.finish();
}

fn forward(c: &mut Criterion) {
    let p = Params::paper();
    let pa = p.to_array();
    let states = states();
    let mut g = c.benchmark_group("forward_dynamics");
    g.bench_function("reference", |b| {
        let mut i = 0;
        b.iter(|| {
            let s = &states[next(&mut i)];
            black_box(rps3_reference::forward_dynamics(
                black_box(&p),
                &s.q,
                &s.qd,
                black_box(&FORCE),
            ))
        })
    });
    g.bench_function("generated_rust", |b| {
        let mut i = 0;
        b.iter(|| {
            let s = &states[next(&mut i)];
            black_box(rps3_generated::forward_dynamics(
                black_box(&p),
                &s.q,
                &s.qd,
                black_box(&FORCE),
            ))
        })
    });
    g.bench_function("generated_rust_kernel", |b| {
        let (mut i, mut out) = (0, [0.0; 20]);
        b.iter(|| {
            let s = &states[next(&mut i)];
            rps3_generated::forward_kernel(
                black_box(&pa),
                &s.q,
                &s.qd,
                black_box(&FORCE),
                &mut out,
            );
            black_box(&out);
        })
    });
    #[cfg(rps3_c_kernel)]
    g.bench_function("generated_c_kernel", |b| {
        let (mut i, mut out) = (0, [0.0; 20]);
        b.iter(|| {
            let s = &states[next(&mut i)];
            rps3_bench::c_rows::generated_c::forward(
                black_box(&pa),
                &s.q,
                &s.qd,
                black_box(&FORCE),
                &mut out,
            );
            black_box(&out);
        })
    });
    #[cfg(any(rps3_casadi_peer, rps3_casadi_structured))]
    for (row, new_peer) in rps3_bench::c_rows::casadi::compiled() {
        g.bench_function(row, |b| {
            let (mut i, mut out, mut peer) = (0, [0.0; 20], peer(new_peer));
            b.iter(|| {
                let s = &states[next(&mut i)];
                peer.forward(black_box(&pa), &s.q, &s.qd, black_box(&FORCE), &mut out);
                black_box(&out);
            })
        });
    }
    g.finish();
}

criterion_group!(benches, inverse, forward);
criterion_main!(benches);
