//! `fmi2GetDirectionalDerivative` of both FMUs through the C FMU runtime's shared library,
//! loaded as an importer loads it (target of issue 12: one call under 2 µs). One call = one
//! tangent kernel evaluation, the point's evaluation and its checks:
//!
//!     cargo bench -p rps3-bench --bench fmu_derivative
//!
//! - inverse, input mode at a paper-trajectory state: dF1..3 along one motion input, and
//!   every output (59) along a mixed direction of all 15 knowns;
//! - forward: dzdd..dgammadd along F1..F3 at the home pose;
//! - the tangent kernels alone (generated Rust), for the share of the call they take.

use std::ffi::{c_char, c_int, c_uint, c_void, CString};
use std::hint::black_box;

use criterion::{criterion_group, criterion_main, Criterion};
use libloading::{Library, Symbol};
use rps3_fmu::fmi2::{Fmi2CallbackFunctions, Fmi2Status};
use rps3_fmu::variables::{table, Causality};
use rps3_fmu::FmuKind;
use rps3_model::{paper_state, Params};

type C = *mut c_void;
type Instantiate = unsafe extern "C" fn(*const c_char, c_int, *const c_char, *const c_char, *const Fmi2CallbackFunctions, c_int, c_int) -> C;
type Setup = unsafe extern "C" fn(C, c_int, f64, f64, c_int, f64) -> Fmi2Status;
type Init = unsafe extern "C" fn(C) -> Fmi2Status;
type SetInt = unsafe extern "C" fn(C, *const c_uint, usize, *const c_int) -> Fmi2Status;
type SetReal = unsafe extern "C" fn(C, *const c_uint, usize, *const f64) -> Fmi2Status;
type Dd = unsafe extern "C" fn(C, *const c_uint, usize, *const c_uint, usize, *const f64, *mut f64) -> Fmi2Status;

struct Fmu {
    _lib: Library,
    dd: Dd,
}

fn vr(kind: FmuKind, name: &str) -> c_uint {
    table(kind, &Params::paper()).iter().find(|v| v.name == name).unwrap_or_else(|| panic!("no {name}")).vr
}

/// An instance of `kind` of the paper robot in StepComplete (the inverse FMU in input mode
/// at `state`).
fn instance(lib: &Library, kind: FmuKind, state: Option<[f64; 9]>) -> C {
    unsafe {
        let inst: Symbol<Instantiate> = lib.get(b"fmi2Instantiate").unwrap();
        let setup: Symbol<Setup> = lib.get(b"fmi2SetupExperiment").unwrap();
        let enter: Symbol<Init> = lib.get(b"fmi2EnterInitializationMode").unwrap();
        let exit: Symbol<Init> = lib.get(b"fmi2ExitInitializationMode").unwrap();
        let set_int: Symbol<SetInt> = lib.get(b"fmi2SetInteger").unwrap();
        let set_real: Symbol<SetReal> = lib.get(b"fmi2SetReal").unwrap();
        // A logger that ignores its messages (called with a fixed "%s" argument list; on
        // x86-64 and AArch64 Linux a non-variadic function of the same leading arguments
        // reads them correctly, as the ABI tests' logger does).
        type Fixed = unsafe extern "C" fn(*mut c_void, *const c_char, c_int, *const c_char, *const c_char, *const c_char);
        unsafe extern "C" fn quiet(_: *mut c_void, _: *const c_char, _: c_int, _: *const c_char, _: *const c_char, _: *const c_char) {}
        let fixed: Fixed = quiet;
        let logger = std::mem::transmute::<Option<Fixed>, rps3_fmu::fmi2::Fmi2CallbackLogger>(Some(fixed));
        let cb = Fmi2CallbackFunctions { logger, allocate_memory: None, free_memory: None, step_finished: None, component_environment: std::ptr::null_mut() };
        let name = CString::new("bench").unwrap();
        let guid = CString::new(rps3_fmu::guid(kind, &Params::paper())).unwrap();
        let c = inst(name.as_ptr(), 1, guid.as_ptr(), std::ptr::null(), &cb, 0, 0);
        assert!(!c.is_null(), "fmi2Instantiate failed");
        assert_eq!(setup(c, 0, 0.0, 0.0, 0, 0.0), Fmi2Status::Ok);
        assert_eq!(enter(c), Fmi2Status::Ok);
        if let Some(s) = state {
            assert_eq!(set_int(c, [vr(kind, "trajectory")].as_ptr(), 1, [0].as_ptr()), Fmi2Status::Ok);
            let names = rps3_model::STATE_NAMES;
            let vrs: Vec<c_uint> = names.iter().map(|n| vr(kind, n)).collect();
            assert_eq!(set_real(c, vrs.as_ptr(), 9, s.as_ptr()), Fmi2Status::Ok);
        }
        assert_eq!(exit(c), Fmi2Status::Ok);
        c
    }
}

fn load() -> Fmu {
    let lib = unsafe { Library::new(rps3_fmu::C_LIBRARY) }.unwrap_or_else(|e| panic!("{}: {e}", rps3_fmu::C_LIBRARY));
    let dd = unsafe { *lib.get::<Dd>(b"fmi2GetDirectionalDerivative").unwrap() };
    Fmu { _lib: lib, dd }
}

fn bench(c: &mut Criterion) {
    let fmu = load();
    let lib = &fmu._lib;
    let s = paper_state(0.7).to_array();
    let inv = instance(lib, FmuKind::Inverse, Some(s));
    let fwd = instance(lib, FmuKind::Forward, None);
    let forces: Vec<c_uint> = ["F1", "F2", "F3"].iter().map(|n| vr(FmuKind::Inverse, n)).collect();
    let outputs: Vec<c_uint> = table(FmuKind::Inverse, &Params::paper()).iter().filter(|v| v.causality == Causality::Output).map(|v| v.vr).collect();
    let knowns: Vec<c_uint> = table(FmuKind::Inverse, &Params::paper()).iter().filter(|v| v.causality == Causality::Input).map(|v| v.vr).collect();
    let seeds: Vec<f64> = (0..knowns.len()).map(|k| 0.1 + 0.05 * k as f64).collect();
    let mut g = c.benchmark_group("fmi2GetDirectionalDerivative");
    let mut out = vec![0.0; outputs.len()];
    let z = [vr(FmuKind::Inverse, "z")];
    g.bench_function("inverse: dF1..3/dz", |b| {
        b.iter(|| unsafe {
            let st = (fmu.dd)(inv, forces.as_ptr(), 3, z.as_ptr(), 1, [1.0].as_ptr(), out.as_mut_ptr());
            debug_assert_eq!(st, Fmi2Status::Ok);
            black_box(&out);
        })
    });
    g.bench_function(&format!("inverse: all {} outputs along all {} inputs", outputs.len(), knowns.len()), |b| {
        b.iter(|| unsafe {
            let st = (fmu.dd)(inv, outputs.as_ptr(), outputs.len(), knowns.as_ptr(), knowns.len(), seeds.as_ptr(), out.as_mut_ptr());
            debug_assert_eq!(st, Fmi2Status::Ok);
            black_box(&out);
        })
    });
    let qdd: Vec<c_uint> = ["zdd", "betadd", "gammadd"].iter().map(|n| vr(FmuKind::Forward, n)).collect();
    let f1 = [vr(FmuKind::Forward, "F1")];
    g.bench_function("forward: dqdd/dF1", |b| {
        b.iter(|| unsafe {
            let st = (fmu.dd)(fwd, qdd.as_ptr(), 3, f1.as_ptr(), 1, [1.0].as_ptr(), out.as_mut_ptr());
            debug_assert_eq!(st, Fmi2Status::Ok);
            black_box(&out);
        })
    });
    let p = Params::paper().to_array();
    g.bench_function("design_tangent kernel (Rust)", |b| {
        let mut t = [0.0; 48];
        let ds = [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0];
        b.iter(|| {
            rps3_generated::design_tangent_kernel(black_box(&p), &s, &ds, &[0.0; 6], &mut t);
            black_box(&t);
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
