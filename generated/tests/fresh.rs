//! The committed Rust (generated/rust/kernels.rs) computes exactly what the macro expands to.
//! That the committed files equal a fresh emission is checked with every other generated
//! file by rps3-tests (`tests/tests/generated_fresh.rs`, `cargo xtask codegen --check`).

#[allow(clippy::all)]
mod committed {
    include!("../rust/kernels.rs");
}

/// The committed kernel and the macro's write the same bits for the same inputs.
fn same_bits<const N: usize>(what: &str, committed: impl Fn(&mut [f64; N]), expanded: impl Fn(&mut [f64; N])) {
    let (mut a, mut b) = ([0.0; N], [0.0; N]);
    committed(&mut a);
    expanded(&mut b);
    assert_eq!(a.map(f64::to_bits), b.map(f64::to_bits), "{what}");
}

/// `same_bits` for `kernel(args..., out)` of both.
macro_rules! same {
    ($kernel:ident($($arg:expr),*), $t:expr) => {
        same_bits(
            &format!("{} at t = {}", stringify!($kernel), $t),
            |out| committed::$kernel($($arg,)* out),
            |out| rps3_generated::$kernel($($arg,)* out),
        )
    };
}

#[test]
fn committed_rust_is_what_the_macro_expands_to() {
    let p = rps3_model::Params::paper().to_array();
    let force = [8e3, 4e3, 4e3];
    for t in [0.0, 0.7, 2.0] {
        let s = rps3_model::paper_state(t);
        let sa = s.to_array();
        same!(inverse_kernel(&p, &sa), t);
        same!(forward_kernel(&p, &s.q, &s.qd, &force), t);
        same!(design_kernel(&p, &sa), t);
        same!(jacobians_kernel(&p, &sa), t);
        same!(linearize_kernel(&p, &s.q, &s.qd, &force), t);
    }
}
