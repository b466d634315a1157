//! The passes on the real kernels, with the verifier run after every one, and the known
//! time derivatives of the model checked against the plain differentiation rules.

use rps3_codegen::diff::differentiate;
use rps3_codegen::model::{self, build_chain, param_symbols, state_symbols, time_seed, Axial};
use rps3_codegen::verify::{verify_graph, verify_kernel, verify_schedule};
use rps3_codegen::{Graph, NodeId};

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
fn negated_is_exactly_minus_and_ends_in_a_difference_where_one_carries_the_sign() {
    let mut g = Graph::new();
    let [a, b, c, d] = ["a", "b", "c", "d"].map(|n| g.sym(n));
    let (ab, cd) = (g.mul(a, b), g.sub(c, d));
    let cd_b = g.mul(cd, b);
    let sum = g.add(ab, cd_b); // a b + (c - d) b: the sign goes into (c - d)
    let plain = g.add(a, b); // no term to carry it
    let cases = [sum, g.add(sum, ab), plain];
    let negs: Vec<NodeId> = cases.iter().map(|&x| g.negated(x)).collect();
    for (&x, &n) in cases.iter().zip(&negs) {
        for seed in 0..200 {
            let v: Vec<f64> = random_inputs(seed, 4).iter().map(|r| 1e3 * r).collect();
            let e = g.eval(&[x, n], &v);
            assert_eq!((-e[0]).to_bits(), e[1].to_bits(), "-({}) at {v:?}", g.display(x));
        }
    }
    assert!(!matches!(g.node(negs[0]), rps3_codegen::Node::Neg(_)), "{}", g.display(negs[0]));
    assert!(!matches!(g.node(negs[1]), rps3_codegen::Node::Neg(_)), "{}", g.display(negs[1]));
    assert_eq!(g.node(negs[2]), rps3_codegen::Node::Neg(plain));
}

/// `-m^-1 b` through [`neg_lu`] against `m x = -b` on random diagonally dominant matrices
/// (definite, as K is), and the determinant from its pivots.
#[test]
fn neg_lu_solve_is_minus_the_inverse() {
    use rps3_codegen::matrix::{neg_lu, neg_lu_solve};
    let mut g = Graph::new();
    let m: [[NodeId; 3]; 3] = std::array::from_fn(|i| std::array::from_fn(|j| g.sym(&format!("m{i}{j}"))));
    let b: [NodeId; 3] = std::array::from_fn(|i| g.sym(&format!("b{i}")));
    let lu = neg_lu(&mut g, &m);
    let x = neg_lu_solve(&mut g, &lu, b);
    let [nu11, u22, u33] = lu.neg_u11_u22_u33;
    let mut roots = x.to_vec();
    roots.extend([nu11, u22, u33]);
    for seed in 0..200 {
        let r = random_inputs(seed, 12);
        // Symbols in creation order: m00..m22, then b0..b2.
        let mut v: Vec<f64> = r[..9].to_vec();
        for i in 0..3 {
            v[4 * i] = -(3.0 + r[4 * i].abs()); // negative definite, like K
        }
        v.extend(&r[9..12]);
        let e = g.eval(&roots, &v);
        for i in 0..3 {
            let mx: f64 = (0..3).map(|j| v[3 * i + j] * e[j]).sum();
            assert!((mx + v[9 + i]).abs() < 1e-12, "row {i}: m x = {mx}, -b = {}", -v[9 + i]);
        }
        let mm = |i: usize, j: usize| v[3 * i + j];
        let det = mm(0, 0) * (mm(1, 1) * mm(2, 2) - mm(1, 2) * mm(2, 1)) - mm(0, 1) * (mm(1, 0) * mm(2, 2) - mm(1, 2) * mm(2, 0))
            + mm(0, 2) * (mm(1, 0) * mm(2, 1) - mm(1, 1) * mm(2, 0));
        let got = -e[3] * e[4] * e[5];
        assert!((got - det).abs() < 1e-12 * det.abs().max(1.0), "det {got} against {det}");
    }
}

/// The linearization's -K^-1 (through [`neg_lu`]) leaves no negation on A and B.
#[test]
fn the_linearization_has_no_negation() {
    let k = model::linearize_kernel();
    assert_eq!(k.op_counts().negs, 0, "{}", k.op_counts());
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
    assert_equal_values(&g, &[(by_rules, known)], "known derivative (rules vs known)");
}

/// Each pair of node lists evaluates to the same values (to 1e-12 relative) at 20 perturbed
/// workspace points; the graph is verified first.
fn assert_equal_values(g: &Graph, pairs: &[(Vec<NodeId>, Vec<NodeId>)], what: &str) {
    verify_graph(g).unwrap();
    for seed in 0..20 {
        let v = values(g, seed);
        for (p, (a, b)) in pairs.iter().enumerate() {
            let (a, b) = (g.eval(a, &v), g.eval(b, &v));
            for (k, (x, y)) in a.iter().zip(&b).enumerate() {
                let scale = x.abs().max(y.abs()).max(1e-3);
                assert!((x - y).abs() <= 1e-12 * scale, "{what} {p}, entry {k} (seed {seed}): {x:e} vs {y:e}");
            }
        }
    }
}

/// The chain's rates `(x, dx/dt, d2x/dt2)` (`Chain::rates`, which the linearization kernel
/// uses as known partial derivatives): by the plain rules, `dx/dt` and `d2x/dt2` are the time
/// derivatives of `x` and `dx/dt`, `x` does not depend on qd, and
/// `d(dx/dt)/dqd_j = dx/dq_j`, `d(d2x/dt2)/dqd_j = 2 d(dx/dt)/dq_j`, `d(d2x/dt2)/dqdd_j = dx/dq_j`;
/// and the leg lengths' partials along q_j it uses, and the symmetry of their second partials.
#[test]
fn rates_are_time_derivatives_with_the_partials_the_linearization_uses() {
    use rps3_codegen::diff::Partial;
    let mut g = Graph::new();
    let ps = param_symbols(&mut g);
    let st = state_symbols(&mut g);
    let chain = build_chain(&mut g, &ps, &st);
    // x, y, and per leg l, the three components of s and those of the platform joint p_ai.
    assert_eq!(chain.rates.len(), 2 + 3 * 7, "rates");
    let plain = time_seed(&st);
    let x: Vec<_> = chain.rates.iter().map(|r| r[0]).collect();
    let xd: Vec<_> = chain.rates.iter().map(|r| r[1]).collect();
    let xdd: Vec<_> = chain.rates.iter().map(|r| r[2]).collect();
    // Pairs (a, b) of node lists that must agree.
    let mut pairs = vec![(differentiate(&mut g, &x, &plain), xd.clone()), (differentiate(&mut g, &xd, &plain), xdd.clone())];
    for j in 0..3 {
        let dx = differentiate(&mut g, &x, &Partial(st.ids[j]));
        let dxd = differentiate(&mut g, &xd, &Partial(st.ids[j]));
        let two_dxd: Vec<_> = dxd.iter().map(|&d| g.add(d, d)).collect();
        let x_qd = differentiate(&mut g, &x, &Partial(st.ids[3 + j]));
        let zero = vec![g.c(0.0); x.len()];
        pairs.push((x_qd, zero));
        pairs.push((differentiate(&mut g, &xd, &Partial(st.ids[3 + j])), dx.clone()));
        pairs.push((differentiate(&mut g, &xdd, &Partial(st.ids[3 + j])), two_dxd));
        pairs.push((differentiate(&mut g, &xdd, &Partial(st.ids[6 + j])), dx));
        // The leg lengths along q_j: dl_i/dq_j = JA_ij and dld_i/dq_j = (dJA_i/dq_j) . qd.
        let ja_col: Vec<_> = (0..3).map(|i| chain.ja[i][j]).collect();
        pairs.push((differentiate(&mut g, &chain.out.leg_len, &Partial(st.ids[j])), ja_col));
        let dja = differentiate(&mut g, chain.ja.as_flattened(), &Partial(st.ids[j]));
        let qd = [st.nodes[3], st.nodes[4], st.nodes[5]];
        let dld: Vec<_> = (0..3).map(|i| rps3_codegen::matrix::dot(&mut g, [dja[3 * i], dja[3 * i + 1], dja[3 * i + 2]], qd)).collect();
        pairs.push((differentiate(&mut g, &chain.out.leg_rate, &Partial(st.ids[j])), dld));
    }
    // JA_ij = dl_i/dq_j, so dJA_ik/dq_j = dJA_ij/dq_k (the Hessian of l_i is symmetric).
    let dja: Vec<Vec<_>> = (0..3).map(|j| differentiate(&mut g, chain.ja.as_flattened(), &Partial(st.ids[j]))).collect();
    for j in 0..3 {
        for k in 0..j {
            let a: Vec<_> = (0..3).map(|i| dja[j][3 * i + k]).collect();
            let b: Vec<_> = (0..3).map(|i| dja[k][3 * i + j]).collect();
            pairs.push((a, b));
        }
    }
    assert_equal_values(&g, &pairs, "identity");
}

/// The chain's closed-form `K = dH/dqdd` (`Chain::inertia`, which the forward, Jacobian and
/// linearization kernels use) equals the plain derivative of the generalized wrench along
/// each qdd_j, and H is affine in qdd (K does not depend on it).
#[test]
fn closed_form_inertia_is_the_derivative_of_the_generalized_wrench() {
    use rps3_codegen::diff::Partial;
    let mut g = Graph::new();
    let ps = param_symbols(&mut g);
    let st = state_symbols(&mut g);
    let chain = build_chain(&mut g, &ps, &st);
    let whole = chain.whole_generalized(&mut g);
    let mut pairs = Vec::new();
    for j in 0..3 {
        let by_rules = differentiate(&mut g, &whole, &Partial(st.ids[6 + j]));
        let closed: Vec<_> = (0..3).map(|i| chain.inertia[i][j]).collect();
        for k in 0..3 {
            let second = differentiate(&mut g, &by_rules, &Partial(st.ids[6 + k]));
            pairs.push((second, vec![g.c(0.0); 3]));
        }
        pairs.push((by_rules, closed));
    }
    assert_equal_values(&g, &pairs, "K column");
}

/// With a load u on the legs (`Axial::Loaded`), the generalized wrench is `H + JA^T u`.
#[test]
fn a_load_on_the_legs_adds_ja_t_u() {
    use rps3_codegen::matrix as mx;
    let mut g = Graph::new();
    let ps = param_symbols(&mut g);
    let st = state_symbols(&mut g);
    let u = ["F1", "F2", "F3"].map(|n| g.sym(n));
    let free = build_chain(&mut g, &ps, &st);
    let ja_t_u = mx::mat_vec(&mut g, &mx::transpose(&free.ja), u);
    let expected = mx::add(&mut g, free.generalized, ja_t_u);
    let loaded = model::build_chain_with(&mut g, &ps, &st, Axial::Loaded(u));
    assert_equal_values(&g, &[(loaded.generalized.to_vec(), expected.to_vec())], "loaded H");
}

/// With the legs' axial shares out of the wrenches (`Axial::InForce`), the forces are the
/// same, and so is the whole generalized wrench `H - JA^T sigma`; in the wrenches, nothing is
/// left out (sigma = 0).
#[test]
fn axial_shares_in_the_forces_give_the_same_forces() {
    let mut g = Graph::new();
    let ps = param_symbols(&mut g);
    let st = state_symbols(&mut g);
    let whole = build_chain(&mut g, &ps, &st);
    let split = model::build_chain_with(&mut g, &ps, &st, Axial::InForce);
    let split_h = split.whole_generalized(&mut g);
    let zero = vec![g.c(0.0); 3];
    assert_equal_values(
        &g,
        &[
            (split.out.force.to_vec(), whole.out.force.to_vec()),
            (split_h.to_vec(), whole.generalized.to_vec()),
            (whole.along_s.to_vec(), zero),
        ],
        "axial shares",
    );
}

/// The partials along q the chain lists for the platform joints and for the vectors fixed in
/// the platform (`Chain::joints`, `Chain::rotated`) are those of the plain rules.
#[test]
fn joint_and_rotated_partials_equal_the_plain_rules() {
    use rps3_codegen::diff::Partial;
    let mut g = Graph::new();
    let ps = param_symbols(&mut g);
    let st = state_symbols(&mut g);
    let chain = build_chain(&mut g, &ps, &st);
    assert_eq!((chain.joints.len(), chain.rotated.len()), (3, 4), "three joints; three arms and the external force");
    let mut pairs = Vec::new();
    for (x, dx) in chain.joints.iter().chain(&chain.rotated) {
        for j in 0..3 {
            let by_rules = differentiate(&mut g, x, &Partial(st.ids[j]));
            pairs.push((by_rules, (0..3).map(|k| dx[k][j]).collect()));
        }
    }
    assert_equal_values(&g, &pairs, "partial");
}

/// Every order the scheduler builds is a valid schedule of the kernel (each live operation
/// once, after its operands), the chosen one has no more simulated spills than the
/// depth-first one, and the spill simulation counts: with one register a chain spills, with
/// unbounded registers nothing does.
#[test]
fn scheduler_orders_are_valid_and_the_chosen_one_spills_least() {
    use rps3_codegen::schedule::{depth_first, pressure_list, simulated_spills, Tie, REGISTERS};
    for k in model::all_kernels() {
        let dfs = depth_first(&k);
        verify_schedule(&k, &dfs).unwrap_or_else(|e| panic!("{} depth-first: {e}", k.name));
        for tie in Tie::ALL {
            let list = pressure_list(&k, &dfs, tie);
            verify_schedule(&k, &list).unwrap_or_else(|e| panic!("{} list ({tie:?}): {e}", k.name));
        }
        let chosen = k.schedule();
        verify_schedule(&k, &chosen).unwrap_or_else(|e| panic!("{} chosen: {e}", k.name));
        let (c, d) = (simulated_spills(&k, &chosen, REGISTERS), simulated_spills(&k, &dfs, REGISTERS));
        assert!(c <= d, "{}: chosen order spills {c}, depth-first {d}", k.name);
        assert_eq!(simulated_spills(&k, &dfs, usize::MAX / 2), 0, "{}: no spills without a register limit", k.name);
        assert!(simulated_spills(&k, &dfs, 1) > 0, "{}: one register spills", k.name);
    }
    // The list order is kept where it pays: for the inverse kernel it does.
    let inverse = model::inverse_kernel();
    assert_ne!(inverse.schedule().statements, depth_first(&inverse).statements, "inverse: the list order");
}
