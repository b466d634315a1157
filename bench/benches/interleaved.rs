//! Speed ratios that survive a noisy machine: every row is timed in short batches, the rows
//! taking turns (in a rotating order) for many rounds, so a burst of load from elsewhere
//! hits all rows alike. Reports, per row, the median ns/eval over the rounds and the median
//! over the rounds of its speed-up against the reference and against each CasADi formulation
//! (each ratio taken within one round), and names the best (fastest) CasADi row of each
//! group, the one the ratios of docs/benchmarks.md are taken against. Complements engines.rs
//! (criterion times each row in one block of seconds, so its ratios drift with the load);
//! same rows, states and checks.
//!
//! `cargo bench -p rps3-bench --bench interleaved`; writes $TARGET/interleaved.tsv (a header
//! line, then group, row, median ns, speed-up vs the reference, vs each CasADi row).

use std::hint::black_box;
use std::path::PathBuf;

use rps3_bench::check::{self, check_forward, check_inverse};
use rps3_bench::inputs::{states, FORCE};
use rps3_bench::interleave::{self, median, row, Batch, BATCH};
use rps3_model::{Params, State};

/// Rounds of the rotation (odd, so the median is one round's value).
const ROUNDS: usize = 101;
struct Row {
    group: &'static str,
    name: &'static str,
    /// ns per evaluation, one value per round.
    ns: Vec<f64>,
}

fn main() {
    // Like engines.rs: no row is timed before it computes the reference's numbers.
    let cases = check::cases().unwrap_or_else(|e| fail(&e.to_string()));
    let p = Params::paper();
    let pa = &p.to_array();
    let st: &[State] = &states();
    let flat: &[[f64; 9]] = &st.iter().map(|s| s.to_array()).collect::<Vec<_>>();
    let mut rows: Vec<Row> = Vec::new();
    let mut batches: Vec<Batch> = Vec::new();
    let mut add = |group, name, batch| {
        rows.push(Row {
            group,
            name,
            ns: Vec::new(),
        });
        batches.push(batch);
    };

    add(
        "inverse_dynamics",
        "reference",
        row(|i| {
            black_box(rps3_reference::inverse_dynamics(black_box(&p), &st[i]).ok());
        }),
    );
    add(
        "inverse_dynamics",
        "generated_rust",
        row(|i| {
            black_box(rps3_generated::inverse_dynamics(black_box(&p), &st[i]).ok());
        }),
    );
    add(
        "inverse_dynamics",
        "generated_rust_kernel",
        row(|i| {
            let mut out = [0.0; 17];
            rps3_generated::inverse_kernel(black_box(pa), &flat[i], &mut out);
            black_box(&out);
        }),
    );
    add(
        "forward_dynamics",
        "reference",
        row(|i| {
            black_box(
                rps3_reference::forward_dynamics(black_box(&p), &st[i].q, &st[i].qd, &FORCE).ok(),
            );
        }),
    );
    add(
        "forward_dynamics",
        "generated_rust",
        row(|i| {
            black_box(
                rps3_generated::forward_dynamics(black_box(&p), &st[i].q, &st[i].qd, &FORCE).ok(),
            );
        }),
    );
    add(
        "forward_dynamics",
        "generated_rust_kernel",
        row(|i| {
            let mut out = [0.0; 20];
            rps3_generated::forward_kernel(black_box(pa), &st[i].q, &st[i].qd, &FORCE, &mut out);
            black_box(&out);
        }),
    );
    #[cfg(rps3_c_kernel)]
    {
        use rps3_bench::c_rows::generated_c;
        for (what, r) in [
            (
                "inverse",
                check_inverse("generated_c_kernel", &cases, |p, s| {
                    let mut out = [0.0; 17];
                    generated_c::inverse(p, s, &mut out);
                    out
                }),
            ),
            (
                "forward",
                check_forward("generated_c_kernel", &cases, |p, q, qd, f| {
                    let mut out = [0.0; 20];
                    generated_c::forward(p, q, qd, f, &mut out);
                    out
                }),
            ),
        ] {
            r.unwrap_or_else(|e| fail(&format!("{what}: {e}")));
        }
        add(
            "inverse_dynamics",
            "generated_c_kernel",
            row(|i| {
                let mut out = [0.0; 17];
                generated_c::inverse(black_box(pa), &flat[i], &mut out);
                black_box(&out);
            }),
        );
        add(
            "forward_dynamics",
            "generated_c_kernel",
            row(|i| {
                let mut out = [0.0; 20];
                generated_c::forward(black_box(pa), &st[i].q, &st[i].qd, &FORCE, &mut out);
                black_box(&out);
            }),
        );
    }
    #[cfg(any(rps3_casadi_peer, rps3_casadi_structured))]
    for (name, new_peer) in rps3_bench::c_rows::casadi::compiled() {
        let new_peer = || new_peer().unwrap_or_else(|e| fail(&e.to_string()));
        let mut peer = new_peer();
        check_inverse(name, &cases, |p, s| {
            let mut out = [0.0; 17];
            peer.inverse(p, s, &mut out);
            out
        })
        .unwrap_or_else(|e| fail(&e.to_string()));
        check_forward(name, &cases, |p, q, qd, f| {
            let mut out = [0.0; 20];
            peer.forward(p, q, qd, f, &mut out);
            out
        })
        .unwrap_or_else(|e| fail(&e.to_string()));
        let mut pi = new_peer();
        add(
            "inverse_dynamics",
            name,
            row(move |i| {
                let mut out = [0.0; 17];
                pi.inverse(black_box(pa), &flat[i], &mut out);
                black_box(&out);
            }),
        );
        let mut pf = new_peer();
        add(
            "forward_dynamics",
            name,
            row(move |i| {
                let mut out = [0.0; 20];
                pf.forward(black_box(pa), &st[i].q, &st[i].qd, &FORCE, &mut out);
                black_box(&out);
            }),
        );
    }
    for (row, why) in [(
        "generated_c_kernel",
        rps3_bench::c_rows::GENERATED_C_MISSING,
    )]
    .into_iter()
    .chain(rps3_bench::c_rows::CASADI_ROWS)
    {
        if let Some(why) = why {
            eprintln!("missing row {row}: {why}");
        }
    }

    for (r, ns) in rows.iter_mut().zip(interleave::run(&mut batches, ROUNDS)) {
        r.ns = ns;
    }

    let target = std::env::var_os("CARGO_TARGET_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../target"));
    let peers: Vec<&str> = rps3_bench::c_rows::CASADI_ROWS
        .iter()
        .map(|(name, _)| *name)
        .collect();
    let median_of = |group: &str, name: &str| {
        rows.iter()
            .find(|x| x.group == group && x.name == name)
            .map(|x| median(&mut x.ns.clone()))
    };
    // The best CasADi row of a group: the lowest median ns/eval among the compiled ones.
    let best_peer = |group: &str| -> Option<&str> {
        peers
            .iter()
            .filter_map(|&name| median_of(group, name).map(|ns| (name, ns)))
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .map(|(name, _)| name)
    };
    let mut tsv = format!("group\trow\tns\tvs_reference\tvs_{}\n", peers.join("\tvs_"));
    println!(
        "{ROUNDS} interleaved rounds of ~{} us batches per row",
        BATCH.as_micros()
    );
    for r in &rows {
        let ratio_to = |other: &str| -> Option<f64> {
            let o = rows
                .iter()
                .find(|x| x.group == r.group && x.name == other)?;
            let mut v: Vec<f64> = o.ns.iter().zip(&r.ns).map(|(a, b)| a / b).collect();
            Some(median(&mut v))
        };
        let fmt = |x: Option<f64>| x.map_or("-".to_string(), |x| format!("{x:.2}"));
        let vs_ref = ratio_to("reference");
        let best = best_peer(r.group);
        let vs_best = best.and_then(&ratio_to);
        let med = median(&mut r.ns.clone());
        println!(
            "{}/{:<22} median {:>8.1} ns/eval  speed-up vs reference {:>6}x  vs best CasADi ({}) {:>5}x",
            r.group,
            r.name,
            med,
            fmt(vs_ref),
            best.unwrap_or("none"),
            fmt(vs_best)
        );
        tsv.push_str(&format!("{}\t{}\t{med}\t{}", r.group, r.name, fmt(vs_ref)));
        for peer in &peers {
            tsv.push_str(&format!("\t{}", fmt(ratio_to(peer))));
        }
        tsv.push('\n');
    }
    let path = target.join("interleaved.tsv");
    if let Err(e) = rps3_atomic::write(&path, &tsv) {
        fail(&format!("{}: {e}", path.display()));
    }
}

fn fail(msg: &str) -> ! {
    eprintln!("error: {msg}; not timing a row that computes different numbers");
    std::process::exit(2)
}
