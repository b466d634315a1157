//! Nothing under generated/ is edited by hand: the committed files must equal a fresh
//! emission, and the committed Rust must compute exactly what the macro expands to.

use std::path::Path;

use rps3_codegen::model::all_kernels;
use rps3_codegen::write::{render, Target};

fn check(target: Target, dir: &str) {
    let kernels = all_kernels();
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).parent().unwrap();
    for (name, fresh) in render(target, &kernels, dir) {
        let path = root.join(dir).join(name);
        let committed = std::fs::read_to_string(&path).unwrap_or_default();
        assert!(
            committed == fresh,
            "{} is stale or missing: run `cargo run -p rpsgen -- emit {} --out {dir}` and commit",
            path.display(),
            target.as_str()
        );
    }
}

#[test]
fn committed_c_is_fresh() {
    check(Target::C, "generated/c");
}

#[test]
fn committed_rust_is_fresh() {
    check(Target::Rust, "generated/rust");
}

#[allow(clippy::all)]
mod committed {
    include!("../rust/kernels.rs");
}

#[test]
fn committed_rust_is_what_the_macro_expands_to() {
    let p = rps3_model::Params::paper().to_array();
    for t in [0.0, 0.7, 2.0] {
        let s = rps3_model::paper_state(t);
        let (mut a, mut b) = ([0.0; 17], [0.0; 17]);
        committed::inverse_kernel(&p, &s.to_array(), &mut a);
        rps3_generated::inverse_kernel(&p, &s.to_array(), &mut b);
        assert_eq!(a.map(f64::to_bits), b.map(f64::to_bits), "t = {t}");
        let (mut a, mut b) = ([0.0; 20], [0.0; 20]);
        committed::forward_kernel(&p, &s.q, &s.qd, &[8e3, 4e3, 4e3], &mut a);
        rps3_generated::forward_kernel(&p, &s.q, &s.qd, &[8e3, 4e3, 4e3], &mut b);
        assert_eq!(a.map(f64::to_bits), b.map(f64::to_bits), "t = {t}");
    }
}
