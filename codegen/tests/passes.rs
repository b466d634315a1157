//! The passes on the real kernels, with the verifier run after every one, and the known
//! time derivatives of the model checked against the plain differentiation rules.

use rps3_codegen::diff::differentiate;
use rps3_codegen::model::{self, build_chain, param_symbols, state_symbols, time_seed};
use rps3_codegen::verify::{verify_graph, verify_kernel, verify_schedule};
use rps3_codegen::Graph;

fn random_inputs(seed: u64, n: usize) -> Vec<f64> {
    let mut x = seed;
    (0..n)
        .map(|_| {
            x = x
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((x >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
        })
        .collect()
}

/// Paper parameters and a workspace state, perturbed.
fn values(g: &Graph, seed: u64) -> Vec<f64> {
    let r = random_inputs(seed, g.symbols().len());
    let p = rps3_model::Params::paper().to_array();
    let s = rps3_model::paper_state(seed as f64).to_array();
    g.symbols()
        .iter()
        .enumerate()
        .map(|(i, name)| {
            if let Some(k) = name.strip_prefix('p').and_then(|k| k.parse::<usize>().ok()) {
                p[k] * (1.0 + 0.01 * r[i]) + 0.001 * r[i]
            } else if let Some(k) = model::STATE_NAMES.iter().position(|n| n == name) {
                s[k] + 0.02 * r[i]
            } else {
                1e3 * r[i]
            }
        })
        .collect()
}

#[test]
fn passes_keep_the_invariants_and_the_values() {
    for (built, name) in [
        (model::inverse_kernel_built(), "inverse"),
        (model::forward_kernel_built(), "forward"),
    ] {
        verify_kernel(&built, false).unwrap_or_else(|e| panic!("{name} as built: {e}"));
        let mut k = built.clone();
        k.remove_dead_nodes();
        verify_kernel(&k, true).unwrap_or_else(|e| panic!("{name} after dead-node removal: {e}"));
        assert!(
            k.graph.len() < built.graph.len(),
            "{name}: dead nodes were removed"
        );
        assert_eq!(
            k.op_counts(),
            built.op_counts(),
            "{name}: counts are of live nodes"
        );
        let sched = k.schedule();
        verify_schedule(&k, &sched).unwrap_or_else(|e| panic!("{name} schedule: {e}"));
        for seed in 0..5 {
            let ins: Vec<Vec<f64>> = k
                .inputs
                .iter()
                .map(|i| {
                    let v = values(&k.graph, seed);
                    i.symbols.iter().map(|s| v[s.index()]).collect()
                })
                .collect();
            let ins: Vec<&[f64]> = ins.iter().map(|v| v.as_slice()).collect();
            let a = built.eval(&ins);
            let b = k.eval(&ins);
            assert_eq!(
                format!("{a:?}"),
                format!("{b:?}"),
                "{name}: dead-node removal changed a value"
            );
        }
    }
}

#[test]
fn inverse_kernel_meets_the_operation_budget() {
    let k = model::inverse_kernel();
    let c = k.op_counts();
    // Issue 3: at most 1,200 operations after CSE (the peer needs 2,474).
    assert!(c.total() <= 1200, "inverse kernel: {c}");
    assert_eq!(
        (c.divs, c.sqrts, c.trig),
        (4, 3, 4),
        "one division per leg and one for det JA: {c}"
    );
}

#[test]
fn known_time_derivatives_equal_the_plain_rules() {
    let mut g = Graph::new();
    let ps = param_symbols(&mut g);
    let st = state_symbols(&mut g);
    let chain = build_chain(&mut g, &ps, &st);
    let plain = time_seed(&st);
    assert!(
        chain.known.len() >= 3 * 7 + 3,
        "{} known derivatives",
        chain.known.len()
    );
    let nodes: Vec<_> = chain.known.iter().map(|(n, _)| *n).collect();
    let by_rules = differentiate(&mut g, &nodes, &plain);
    let known: Vec<_> = chain.known.iter().map(|(_, d)| *d).collect();
    verify_graph(&g).unwrap();
    for seed in 0..20 {
        let v = values(&g, seed);
        let a = g.eval(&by_rules, &v);
        let b = g.eval(&known, &v);
        for (k, (x, y)) in a.iter().zip(&b).enumerate() {
            let scale = x.abs().max(1e-3);
            assert!(
                (x - y).abs() <= 1e-12 * scale,
                "known derivative {k} (seed {seed}): rules {x:e}, known {y:e}"
            );
        }
    }
}
