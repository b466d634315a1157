//! The C ABI of librps3 (crate rps3-ffi), called the way C calls it: raw pointers (NULL where
//! the API promises to check), parameter structs with arbitrary (also NaN and infinite)
//! fields, states near and far from the workspace, batches of random sizes over valid
//! buffers, error buffers of random lengths, parameter files with random contents.
//!
//! What must hold, beyond "no panic" (libFuzzer's panic hook aborts even inside the library's
//! catch_unwind, so a caught panic, RPS3_ERR_INTERNAL, is found too):
//! - every status is one of the documented codes, never RPS3_ERR_INTERNAL;
//! - the documented order of checks: a NULL pointer gives RPS3_ERR_NULL_POINTER; then the
//!   evaluation functions' cheap parameter check, which must refuse a non-finite field and
//!   limits that would make the workspace check meaningless (non-finite leg lengths, home or
//!   ratio, NaN range ends, min >= max, a ratio outside (0, 1], a zero or non-finite
//!   det JA(home)), and must never refuse a set that rps3_params_validate accepts (sets that
//!   only the full validation refuses may go either way, as the header says); then a
//!   non-finite input gives RPS3_ERR_NON_FINITE_INPUT;
//! - outputs are written only on success (sentinels elsewhere stay as they were), and then
//!   they are finite and the state lies inside the workspace limits of MODEL.md section 14
//!   (the full output exactly by the check's own numbers; the plain and forward calls by
//!   leg lengths and det JA computed apart, to 1e-9);
//! - the explain functions return the status of the call they explain, with "" on success
//!   and a message otherwise (naming the limit's key for RPS3_ERR_WORKSPACE);
//! - the batch writes exactly the rows before `*first_failed`, and its rows, the full output
//!   and outputs written over their own inputs (aliasing) equal the single call bit for bit;
//! - error messages are NUL-terminated inside the caller's buffer, "" on success;
//! - rps3_params_load agrees with `Params::parse` on the same text, and rps3_hydraulics_load
//!   with its `[hydraulics]` table (RPS3_ERR_NO_HYDRAULICS without one);
//! - the joint reactions have the inverse dynamics' verdict (or a reaction's overflow), are
//!   finite and workspace-checked when accepted, their batch and aliased outputs equal the
//!   single call bit for bit, outputs overlapping the states are refused;
//! - the hydraulic quantities of arbitrary cylinder sizes, forces and rates are exactly what
//!   rps3-model's validation and `Hydraulics::evaluate` give (finite, margins NaN only
//!   without a supply pressure), single and batch.
#![no_main]

use std::ffi::{c_char, c_int, CStr};
use std::ptr::{null, null_mut};
use std::sync::OnceLock;

use arbitrary::Arbitrary;
use libfuzzer_sys::fuzz_target;
use rps3::*;
use rps3_fuzz::{paper_state, same_bits, values, Num};
use rps3_model::{home_pose, Format, Limits, Params, Workspace, N_LIMITS, N_PARAMS};

/// Bit pattern of the sentinel written into output buffers before a call.
const SENTINEL: f64 = -7.777e77;
const ERR_SENTINEL: c_char = 0x55;

#[derive(Arbitrary, Debug)]
enum ParamsSource {
    Paper,
    /// The paper's robot with some fields changed (by index into the flat layout of the 45
    /// parameters followed by the 12 limits).
    Edited(Vec<(u8, Num)>),
    /// Every parameter from the input, the limits relative to the paper's (`Num::Raw` gives
    /// any bit pattern there too).
    Raw(Box<[f64; N_PARAMS]>, [Num; N_LIMITS]),
}

#[derive(Arbitrary, Debug)]
struct StateIn {
    base: u8,
    nums: [Num; 9],
}

impl StateIn {
    fn array(&self) -> [f64; 9] {
        values(&self.nums, &paper_state(self.base))
    }
}

/// Which of a call's pointers are NULL (bit i: pointer argument i).
#[derive(Arbitrary, Debug, Clone, Copy)]
struct Nulls(u8);

impl Nulls {
    fn is(self, i: u32) -> bool {
        // NULLs are rare, so that most calls reach the engine.
        self.0 & 0x80 != 0 && self.0 & (1 << i) != 0
    }
}

#[derive(Arbitrary, Debug)]
enum Call {
    Validate { null_p: bool, err_len: u16, null_err: bool },
    Inverse { nulls: Nulls, state: StateIn, alias: bool },
    Full { nulls: Nulls, state: StateIn },
    Forward { nulls: Nulls, state: StateIn, force: [Num; 3], alias: bool },
    Batch { rows: Vec<StateIn>, nulls: Nulls, oversize: Option<bool> },
    /// `table`: a `[hydraulics]` table appended to the text (bore, rod, return and supply
    /// pressure relative to sound sizes; `None` leaves a key out), `paper`: the text after
    /// the paper robot's file, so that the table's rules are reached.
    Load { text: Vec<u8>, ext: u8, err_len: u16, null_out: bool, paper: bool, table: Option<[Option<Num>; 4]> },
    Reactions { nulls: Nulls, state: StateIn, alias: bool },
    ReactionsBatch { rows: Vec<StateIn>, nulls: Nulls, overlap: bool },
    Hydraulics { sizes: [Num; 4], force: [Num; 3], rate: [Num; 3], nulls: Nulls, alias: bool },
    HydraulicsBatch { sizes: [Num; 4], rows: Vec<([Num; 3], [Num; 3])>, nulls: Nulls, overlap: bool },
    HydraulicsValidate { sizes: [Num; 4], null_h: bool, err_len: u16, null_err: bool },
    Explain { forward: bool, nulls: Nulls, state: StateIn, force: [Num; 3], err_len: u16, null_err: bool },
    StatusString(c_int),
    Version,
    /// rps3_prepare, then the prepared functions against the rps3_params ones; `edit` flips
    /// bits of one word of the prepared struct (which must then be refused).
    Prepared { state: StateIn, force: [Num; 3], edit: Option<(u8, u64)>, err_len: u16 },
    /// The batches with a status per row (inverse or forward, params or prepared) against
    /// single calls.
    StatusBatch { rows: Vec<(StateIn, [Num; 3])>, forward: bool, prepared: bool },
    /// rps3_params_to_flat / _from_flat round trip, rps3_version_check.
    Flat { major: c_int, minor: c_int },
}

#[derive(Arbitrary, Debug)]
struct Input {
    params: ParamsSource,
    calls: Vec<Call>,
}

const CODES: [c_int; 15] = [
    RPS3_OK,
    RPS3_ERR_NULL_POINTER,
    RPS3_ERR_NON_FINITE_INPUT,
    RPS3_ERR_SINGULAR_POSE,
    RPS3_ERR_INVALID_PARAMS,
    RPS3_ERR_IO,
    RPS3_ERR_INTERNAL,
    RPS3_ERR_LEG_LENGTH,
    RPS3_ERR_SINGULAR_MASS,
    RPS3_ERR_NON_FINITE_OUTPUT,
    RPS3_ERR_BAD_ARGUMENT,
    RPS3_ERR_WORKSPACE,
    RPS3_ERR_NO_HYDRAULICS,
    RPS3_ERR_VERSION,
    RPS3_ERR_NOT_PREPARED,
];

/// `RPS3_FUZZ_TRACE=1` prints every checked call and its status (to read an input, or to see
/// which statuses a corpus reaches).
fn trace() -> bool {
    static TRACE: OnceLock<bool> = OnceLock::new();
    *TRACE.get_or_init(|| std::env::var_os("RPS3_FUZZ_TRACE").is_some())
}

fn check_status(status: c_int, what: &str) {
    if trace() {
        eprintln!("trace: {what}: {status}");
    }
    assert!(CODES.contains(&status), "{what}: undocumented status {status}");
    assert_ne!(status, RPS3_ERR_INTERNAL, "{what}: internal error (a caught panic)");
}

fn paper_struct() -> &'static rps3_params {
    static P: OnceLock<rps3_params> = OnceLock::new();
    P.get_or_init(|| {
        let mut p = rps3_params::default();
        assert_eq!(unsafe { rps3_params_paper(&mut p) }, RPS3_OK);
        assert_eq!(unsafe { rps3_params_paper(null_mut()) }, RPS3_ERR_NULL_POINTER);
        p
    })
}

fn build_params(src: &ParamsSource) -> rps3_params {
    match src {
        ParamsSource::Paper => *paper_struct(),
        ParamsSource::Edited(edits) => {
            let (mut flat, mut lim) = (paper_struct().to_array(), paper_struct().limits_array());
            for (i, num) in edits {
                let i = usize::from(*i) % (N_PARAMS + N_LIMITS);
                if i < N_PARAMS {
                    flat[i] = num.value(flat[i]);
                } else {
                    lim[i - N_PARAMS] = num.value(lim[i - N_PARAMS]);
                }
            }
            rps3_params::from_arrays(&flat, &lim)
        }
        ParamsSource::Raw(flat, lim) => rps3_params::from_arrays(flat, &values(lim, &paper_struct().limits_array())),
    }
}

/// The message in an error buffer of `len` bytes: NUL-terminated inside it.
fn message(buf: &[c_char], len: usize) -> String {
    let bytes: Vec<u8> = buf[..len].iter().map(|&c| c as u8).collect();
    let end = bytes.iter().position(|&b| b == 0).unwrap_or_else(|| panic!("message not NUL-terminated in {len} bytes"));
    assert!(buf[len..].iter().all(|&c| c == ERR_SENTINEL), "wrote past err_len = {len}");
    String::from_utf8(bytes[..end].to_vec()).expect("messages are UTF-8 (cut at a character boundary)")
}

/// Calls with an error buffer: returns (status, message if a buffer was given).
fn with_err_buf(err_len: u16, null_err: bool, call: impl FnOnce(*mut c_char, usize) -> c_int) -> (c_int, Option<String>) {
    let len = usize::from(err_len % 600);
    let mut buf = vec![ERR_SENTINEL; len + 8];
    if null_err {
        return (call(null_mut(), 0), None);
    }
    let status = call(buf.as_mut_ptr(), len);
    (status, (len > 0).then(|| message(&buf, len)))
}

fn check_message(status: c_int, msg: Option<String>, err_len: u16, what: &str) {
    let Some(msg) = msg else { return };
    if status == RPS3_OK {
        assert!(msg.is_empty(), "{what}: success with the message {msg:?}");
    } else if err_len % 600 > 1 {
        assert!(!msg.is_empty(), "{what}: status {status} without a message");
    }
}

/// What the evaluation functions must do with a parameter set.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Validity {
    /// rps3_params_validate accepts it: never RPS3_ERR_INVALID_PARAMS.
    Valid,
    /// A non-finite field: always RPS3_ERR_INVALID_PARAMS.
    Refused,
    /// Refused by the full validation only: the cheap check may or may not refuse it.
    Either,
}

fn validity(p: &rps3_params) -> Validity {
    let (flat, lim) = (p.to_array(), p.limits_array());
    if Params::from_arrays(&flat, &lim).is_ok() {
        Validity::Valid
    } else if flat.iter().any(|v| !v.is_finite()) || limits_meaningless(&flat, &Limits::from_array(&lim)) {
        Validity::Refused
    } else {
        Validity::Either
    }
}

/// Limits under which the workspace check would mean nothing (written here from MODEL.md
/// section 14, not from the library's check); the physical parameters are finite.
fn limits_meaningless(flat: &[f64; N_PARAMS], l: &Limits) -> bool {
    let [lo, hi] = l.leg_length;
    let legs = !(lo.is_finite() && hi.is_finite() && lo > 0.0 && lo < hi);
    let ranges = [l.z, l.beta, l.gamma].iter().any(|r| r[0].is_nan() || r[1].is_nan() || !(r[0] < r[1]));
    let ratio = !(l.det_ja_ratio > 0.0 && l.det_ja_ratio <= 1.0);
    let home = l.home.iter().any(|v| !v.is_finite());
    if legs || ranges || ratio || home {
        return true;
    }
    let det_home = home_pose(flat, &l.home).det_ja;
    !det_home.is_finite() || det_home == 0.0
}

/// A state accepted by a call: inside the limits by the leg lengths and det JA computed here
/// at `q` (position level only, `rps3_model::home_pose`), within 1e-9 of each bound, since the
/// kernels compute the same numbers by other operations. Skipped when that computation is
/// not finite (huge parameters can overflow one way and not the other).
fn assert_inside(p: &rps3_params, q: &[f64; 3], what: &str) {
    let (flat, lim) = (p.to_array(), p.limits_array());
    let l = Limits::from_array(&lim);
    let kin = home_pose(&flat, q);
    let home = home_pose(&flat, &l.home).det_ja;
    let ratio = kin.det_ja / home;
    if !(kin.leg_len.iter().all(|v| v.is_finite()) && ratio.is_finite()) {
        return;
    }
    let slack = |b: f64| 1e-9 * b.abs().max(1e-3);
    for (k, r) in [l.z, l.beta, l.gamma].iter().enumerate() {
        assert!(q[k] >= r[0] && q[k] <= r[1], "{what}: accepted q[{k}] = {} outside {r:?}", q[k]);
    }
    for (i, len) in kin.leg_len.iter().enumerate() {
        let [lo, hi] = l.leg_length;
        assert!(
            *len >= lo - slack(lo) && *len <= hi + slack(hi),
            "{what}: accepted leg {} length {len} outside {:?} at {q:?}",
            i + 1,
            l.leg_length
        );
    }
    assert!(
        ratio >= l.det_ja_ratio - slack(l.det_ja_ratio),
        "{what}: accepted det JA / det JA(home) = {ratio} below {} at {q:?}",
        l.det_ja_ratio
    );
}

/// The documented order of the checks before the engine looks at the motion.
fn check_early(status: c_int, nulls: bool, v: Validity, inputs: &[f64], what: &str) {
    let non_finite = inputs.iter().any(|x| !x.is_finite());
    if nulls {
        assert_eq!(status, RPS3_ERR_NULL_POINTER, "{what}");
        return;
    }
    match v {
        Validity::Refused => assert_eq!(status, RPS3_ERR_INVALID_PARAMS, "{what}: a non-finite parameter"),
        Validity::Valid => assert_ne!(status, RPS3_ERR_INVALID_PARAMS, "{what}: refused a valid parameter set"),
        Validity::Either => {}
    }
    if non_finite && status != RPS3_ERR_INVALID_PARAMS {
        assert_eq!(status, RPS3_ERR_NON_FINITE_INPUT, "{what}: a non-finite input");
    }
}

fn ptr_or_null<T>(null: bool, p: *const T) -> *const T {
    if null { std::ptr::null() } else { p }
}

fn mut_or_null<T>(null: bool, p: *mut T) -> *mut T {
    if null { std::ptr::null_mut() } else { p }
}

fn single_inverse(p: &rps3_params, s: &[f64; 9]) -> (c_int, [f64; 3]) {
    let mut f = [SENTINEL; 3];
    let status = unsafe { rps3_inverse_dynamics(p, s.as_ptr(), s[3..].as_ptr(), s[6..].as_ptr(), f.as_mut_ptr()) };
    (status, f)
}

fn single_reactions(p: &rps3_params, s: &[f64; 9]) -> (c_int, rps3_reactions) {
    let mut r = sentinel_reactions();
    let status = unsafe { rps3_joint_reactions(p, s.as_ptr(), s[3..].as_ptr(), s[6..].as_ptr(), &mut r) };
    (status, r)
}

fn sentinel_reactions() -> rps3_reactions {
    rps3_reactions { f_s: [[SENTINEL; 3]; 3], f_r: [[SENTINEL; 3]; 3], n_r: [[SENTINEL; 3]; 3] }
}

fn sentinel_hydraulic_output() -> rps3_hydraulic_output {
    rps3_hydraulic_output::from(&rps3_model::HydraulicOutput::from_array(&[SENTINEL; rps3_model::N_HYDRAULIC_OUT]))
}

/// Cylinder sizes relative to sound ones (a 100 mm bore, a 56 mm rod, 3 bar return, 210 bar
/// supply); `Num::Special` reaches NaN (no supply pressure) and the other edges.
fn hydraulics_of(sizes: &[Num; 4]) -> rps3_hydraulics {
    let v = values(sizes, &[0.1, 0.056, 3e5, 2.1e7]);
    rps3_hydraulics { bore_diameter: v[0], rod_diameter: v[1], return_pressure: v[2], supply_pressure: v[3] }
}

/// What rps3_hydraulic_quantities must answer, from rps3-model alone: the full validation of
/// the sizes (on the paper robot), the inputs' finiteness, then `Hydraulics::evaluate`.
fn expected_hydraulics(h: &rps3_hydraulics, f: &[f64; 3], ld: &[f64; 3]) -> Result<rps3_hydraulic_output, c_int> {
    let mut file = Params::paper().into_inner();
    file.hydraulics = Some(h.to_model());
    let params = Params::new(file).map_err(|_| RPS3_ERR_INVALID_PARAMS)?;
    if !f.iter().chain(ld).all(|v| v.is_finite()) {
        return Err(RPS3_ERR_NON_FINITE_INPUT);
    }
    let out = params.hydraulics().expect("the table just set").evaluate(f, ld);
    let supply = !h.supply_pressure.is_nan();
    let finite = [out.pressure, out.side, out.flow, out.power].iter().flatten().all(|v| v.is_finite())
        && (!supply || out.margin.iter().all(|v| v.is_finite()));
    if finite { Ok(rps3_hydraulic_output::from(&out)) } else { Err(RPS3_ERR_NON_FINITE_OUTPUT) }
}

/// An accepted hydraulic output: finite (margins NaN exactly without a supply pressure),
/// sides +-1 with the force's sign, flows not negative.
fn assert_hydraulic_output(h: &rps3_hydraulics, f: &[f64; 3], o: &rps3_hydraulic_output, what: &str) {
    for i in 0..3 {
        assert!(o.pressure[i].is_finite() && o.flow[i].is_finite() && o.power[i].is_finite(), "{what}: {o:?}");
        assert_eq!(o.side[i], if f[i] >= 0.0 { 1.0 } else { -1.0 }, "{what}: side {i} of F = {}", f[i]);
        assert!(o.flow[i] >= 0.0, "{what}: negative flow {o:?}");
        assert_eq!(o.margin[i].is_nan(), h.supply_pressure.is_nan(), "{what}: margin {i} of {h:?}: {o:?}");
    }
}

/// A float as TOML (and JSON, where NaN and infinities are not numbers: refused there).
fn toml_number(v: f64) -> String {
    if v.is_nan() {
        "nan".into()
    } else if v.is_infinite() {
        if v > 0.0 { "inf".into() } else { "-inf".into() }
    } else {
        format!("{v:?}")
    }
}

fn call_reactions(p: &rps3_params, validity: Validity, nulls: &Nulls, state: &StateIn, alias: &bool) {
    let s = state.array();
    let any_null = (0..5).any(|i| nulls.is(i));
    // Aliasing: the reactions (27 doubles) written over the state's own memory.
    let mut buf = [0.0f64; 27];
    buf[..9].copy_from_slice(&s);
    let mut r = sentinel_reactions();
    let out: *mut rps3_reactions = if *alias { buf.as_mut_ptr().cast() } else { &mut r };
    let status = unsafe {
        rps3_joint_reactions(
            ptr_or_null(nulls.is(0), p),
            ptr_or_null(nulls.is(1), buf.as_ptr()),
            ptr_or_null(nulls.is(2), buf[3..].as_ptr()),
            ptr_or_null(nulls.is(3), buf[6..].as_ptr()),
            mut_or_null(nulls.is(4), out),
        )
    };
    check_status(status, "rps3_joint_reactions");
    check_early(status, any_null, validity, &s, "rps3_joint_reactions");
    if !any_null {
        // The inverse dynamics' verdict, or a reaction that alone overflows.
        let (inv, _) = single_inverse(p, &s);
        assert!(
            status == inv || (inv == RPS3_OK && status == RPS3_ERR_NON_FINITE_OUTPUT),
            "rps3_joint_reactions {status} vs rps3_inverse_dynamics {inv}"
        );
        let mut msg = [ERR_SENTINEL; 300];
        let explained = unsafe {
            rps3_joint_reactions_explain(p, s.as_ptr(), s[3..].as_ptr(), s[6..].as_ptr(), msg.as_mut_ptr(), 256)
        };
        assert_eq!(explained, status, "rps3_joint_reactions_explain");
        let m = message(&msg, 256);
        assert_eq!(m.is_empty(), status == RPS3_OK, "explained: {m:?}");
    }
    let written: [f64; 27] = if *alias { buf } else { r.to_array() };
    if status == RPS3_OK {
        assert!(written.iter().all(|v| v.is_finite()), "rps3_joint_reactions: OK with {written:?}");
        assert_inside(p, &[s[0], s[1], s[2]], "rps3_joint_reactions");
        if *alias {
            let (st, plain) = single_reactions(p, &s);
            assert_eq!(st, RPS3_OK);
            assert!(same_bits(&plain.to_array(), &written), "aliased reactions differ");
        }
    } else {
        assert!(same_bits(&buf[..9], &s) && same_bits(&buf[9..], &[0.0; 18]), "rps3_joint_reactions: memory changed on failure");
        assert!(same_bits(&r.to_array(), &[SENTINEL; 27]), "rps3_joint_reactions: output written on failure {status}");
    }
}

fn call_reactions_batch(p: &rps3_params, validity: Validity, rows: &[StateIn], nulls: &Nulls, overlap: &bool) {
    let valid = validity == Validity::Valid;
    let rows: Vec<[f64; 9]> = rows.iter().take(32).map(StateIn::array).collect();
    let n = rows.len();
    let (null_p, null_s, null_r, null_ff) = (nulls.is(0), nulls.is(1), nulls.is(2), nulls.is(3));
    // One buffer: the states, and either the outputs after them or (overlap) over them.
    let mut buf = vec![SENTINEL; 9 * n + 27 * n + 1];
    buf[..9 * n].copy_from_slice(rows.as_flattened());
    let out_at = if *overlap { 9 * n / 2 } else { 9 * n };
    let states_ptr = buf.as_ptr();
    let out_ptr: *mut rps3_reactions = buf[out_at..].as_mut_ptr().cast();
    let mut first_failed = usize::MAX;
    let status = unsafe {
        rps3_joint_reactions_batch(
            ptr_or_null(null_p, p),
            n,
            ptr_or_null(null_s, states_ptr),
            mut_or_null(null_r, out_ptr),
            mut_or_null(null_ff, &mut first_failed),
        )
    };
    check_status(status, "rps3_joint_reactions_batch");
    let arg_error = if null_p {
        Some(RPS3_ERR_NULL_POINTER)
    } else if n == 0 {
        assert_eq!(status, RPS3_OK, "an empty batch succeeds");
        return;
    } else if null_s || null_r {
        Some(RPS3_ERR_NULL_POINTER)
    } else if *overlap {
        Some(RPS3_ERR_BAD_ARGUMENT)
    } else {
        None
    };
    if let Some(code) = arg_error {
        assert_eq!(status, code, "rps3_joint_reactions_batch argument error");
        assert!(same_bits(&buf[..9 * n], rows.as_flattened()) && same_bits(&buf[9 * n..], &vec![SENTINEL; 27 * n + 1]));
        if !null_ff {
            assert_eq!(first_failed, 0);
        }
        return;
    }
    if validity == Validity::Refused {
        assert_eq!(status, RPS3_ERR_INVALID_PARAMS);
    } else if valid {
        assert_ne!(status, RPS3_ERR_INVALID_PARAMS);
    }
    let singles: Vec<(c_int, rps3_reactions)> = rows.iter().map(|s| single_reactions(p, s)).collect();
    let done = if status == RPS3_ERR_INVALID_PARAMS {
        0
    } else {
        singles.iter().position(|(st, _)| *st != RPS3_OK).unwrap_or(n)
    };
    if status != RPS3_ERR_INVALID_PARAMS {
        assert_eq!(status, if done < n { singles[done].0 } else { RPS3_OK }, "batch status vs the single calls");
    }
    if !null_ff {
        assert_eq!(first_failed, done, "first_failed");
    }
    for (i, (_, single)) in singles.iter().enumerate() {
        let got = &buf[out_at + 27 * i..out_at + 27 * i + 27];
        if i < done {
            assert!(same_bits(got, &single.to_array()), "reactions batch row {i} vs the single call");
        } else {
            assert!(same_bits(got, &[SENTINEL; 27]), "reactions batch row {i} written after the failure");
        }
    }
}

fn call_hydraulics(sizes: &[Num; 4], force: &[Num; 3], rate: &[Num; 3], nulls: &Nulls, alias: &bool) {
    let h = hydraulics_of(sizes);
    let f = values(force, &[8600.0, -4700.0, 4700.0]);
    let ld = values(rate, &[0.01, -0.02, 0.0]);
    let any_null = (0..4).any(|i| nulls.is(i));
    let mut buf = [0.0f64; 15];
    buf[..3].copy_from_slice(&f);
    buf[3..6].copy_from_slice(&ld);
    let mut o = sentinel_hydraulic_output();
    let out: *mut rps3_hydraulic_output = if *alias { buf.as_mut_ptr().cast() } else { &mut o };
    let status = unsafe {
        rps3_hydraulic_quantities(
            ptr_or_null(nulls.is(0), &h),
            ptr_or_null(nulls.is(1), buf.as_ptr()),
            ptr_or_null(nulls.is(2), buf[3..].as_ptr()),
            mut_or_null(nulls.is(3), out),
        )
    };
    check_status(status, "rps3_hydraulic_quantities");
    let written: [f64; 15] = if *alias { buf } else { o.to_array() };
    if any_null {
        assert_eq!(status, RPS3_ERR_NULL_POINTER);
    } else {
        match expected_hydraulics(&h, &f, &ld) {
            Ok(want) => {
                assert_eq!(status, RPS3_OK, "rps3_hydraulic_quantities of {h:?} {f:?} {ld:?}");
                assert!(same_bits(&written, &want.to_array()), "rps3_hydraulic_quantities vs Hydraulics::evaluate");
                assert_hydraulic_output(&h, &f, &want, "rps3_hydraulic_quantities");
            }
            Err(code) => assert_eq!(status, code, "rps3_hydraulic_quantities of {h:?} {f:?} {ld:?}"),
        }
    }
    if status != RPS3_OK {
        assert!(same_bits(&o.to_array(), &[SENTINEL; 15]), "rps3_hydraulic_quantities: written on failure");
        assert!(same_bits(&buf[..3], &f) && same_bits(&buf[3..6], &ld), "inputs changed on failure");
    }
}

fn call_hydraulics_batch(sizes: &[Num; 4], rows: &[([Num; 3], [Num; 3])], nulls: &Nulls, overlap: &bool) {
    let h = hydraulics_of(sizes);
    let rows: Vec<([f64; 3], [f64; 3])> = rows
        .iter()
        .take(32)
        .map(|(f, ld)| (values(f, &[8600.0, -4700.0, 4700.0]), values(ld, &[0.01, -0.02, 0.0])))
        .collect();
    let n = rows.len();
    let forces: Vec<f64> = rows.iter().flat_map(|r| r.0).collect();
    let mut buf = vec![SENTINEL; 15 * n + 3 * n + 1];
    buf[15 * n..18 * n].copy_from_slice(&rows.iter().flat_map(|r| r.1).collect::<Vec<f64>>());
    // The rates after the outputs, or (overlap) inside them.
    let rates_at = if *overlap { 15 * n / 2 } else { 15 * n };
    if *overlap {
        let rates: Vec<f64> = rows.iter().flat_map(|r| r.1).collect();
        buf[rates_at..rates_at + 3 * n].copy_from_slice(&rates);
    }
    let before = buf.clone();
    let (null_h, null_f, null_l, null_o, null_ff) = (nulls.is(0), nulls.is(1), nulls.is(2), nulls.is(3), nulls.is(4));
    let mut first_failed = usize::MAX;
    let rates_ptr = buf[rates_at..].as_ptr();
    let out_ptr: *mut rps3_hydraulic_output = buf.as_mut_ptr().cast();
    let forces_ptr = if forces.is_empty() { null() } else { forces.as_ptr() };
    let status = unsafe {
        rps3_hydraulic_quantities_batch(
            ptr_or_null(null_h, &h),
            n,
            ptr_or_null(null_f, forces_ptr),
            ptr_or_null(null_l, rates_ptr),
            mut_or_null(null_o, out_ptr),
            mut_or_null(null_ff, &mut first_failed),
        )
    };
    check_status(status, "rps3_hydraulic_quantities_batch");
    let arg_error = if null_h {
        Some(RPS3_ERR_NULL_POINTER)
    } else if n == 0 {
        assert_eq!(status, RPS3_OK, "an empty batch succeeds");
        return;
    } else if null_f || null_l || null_o {
        Some(RPS3_ERR_NULL_POINTER)
    } else if *overlap {
        Some(RPS3_ERR_BAD_ARGUMENT)
    } else {
        None
    };
    if let Some(code) = arg_error {
        assert_eq!(status, code, "rps3_hydraulic_quantities_batch argument error");
        assert!(same_bits(&buf, &before), "memory changed after an argument error");
        if !null_ff {
            assert_eq!(first_failed, 0);
        }
        return;
    }
    let singles: Vec<Result<rps3_hydraulic_output, c_int>> =
        rows.iter().map(|(f, ld)| expected_hydraulics(&h, f, ld)).collect();
    let table_refused = matches!(singles[0], Err(RPS3_ERR_INVALID_PARAMS));
    let done = if table_refused { 0 } else { singles.iter().position(Result::is_err).unwrap_or(n) };
    let want_status = if done < n { singles[done].unwrap_err() } else { RPS3_OK };
    assert_eq!(status, want_status, "hydraulics batch status vs the single rows");
    if !null_ff {
        assert_eq!(first_failed, done, "first_failed");
    }
    for (i, single) in singles.iter().enumerate() {
        let got = &buf[15 * i..15 * i + 15];
        if i < done {
            assert!(same_bits(got, &single.expect("before the failure").to_array()), "hydraulics batch row {i}");
        } else {
            assert!(same_bits(got, &[SENTINEL; 15]), "hydraulics batch row {i} written after the failure");
        }
    }
}

fn call_hydraulics_validate(sizes: &[Num; 4], null_h: &bool, err_len: &u16, null_err: &bool) {
    let h = hydraulics_of(sizes);
    let hp = ptr_or_null(*null_h, &h as *const rps3_hydraulics);
    let (status, msg) = with_err_buf(*err_len, *null_err, |e, n| unsafe { rps3_hydraulics_validate(hp, e, n) });
    check_status(status, "rps3_hydraulics_validate");
    check_message(status, msg.clone(), *err_len, "rps3_hydraulics_validate");
    let mut file = Params::paper().into_inner();
    file.hydraulics = Some(h.to_model());
    let expected = if *null_h {
        RPS3_ERR_NULL_POINTER
    } else if Params::new(file).is_ok() {
        RPS3_OK
    } else {
        RPS3_ERR_INVALID_PARAMS
    };
    assert_eq!(status, expected, "rps3_hydraulics_validate of {h:?}");
    if let (RPS3_ERR_INVALID_PARAMS, Some(m)) = (status, msg) {
        if m.len() + 1 < usize::from(*err_len % 600) {
            assert!(m.contains("hydraulics."), "{m:?}");
        }
    }
}

fn run_call(p: &rps3_params, validity: Validity, call: &Call, scratch: &std::path::Path) {
    let valid = validity == Validity::Valid;
    match call {
        Call::Validate { null_p, err_len, null_err } => {
            let pp = ptr_or_null(*null_p, p);
            let (status, msg) = with_err_buf(*err_len, *null_err, |e, n| unsafe { rps3_params_validate(pp, e, n) });
            check_status(status, "rps3_params_validate");
            let expected = if *null_p { RPS3_ERR_NULL_POINTER } else if valid { RPS3_OK } else { RPS3_ERR_INVALID_PARAMS };
            assert_eq!(status, expected, "rps3_params_validate");
            check_message(status, msg, *err_len, "rps3_params_validate");
        }
        Call::Inverse { nulls, state, alias } => {
            let s = state.array();
            let any_null = (0..5).any(|i| nulls.is(i));
            let mut buf = s;
            let mut f = [SENTINEL; 3];
            // Aliasing: the forces are written over q (the API allows it).
            let out = if *alias { buf.as_mut_ptr() } else { f.as_mut_ptr() };
            let status = unsafe {
                rps3_inverse_dynamics(
                    ptr_or_null(nulls.is(0), p),
                    ptr_or_null(nulls.is(1), buf.as_ptr()),
                    ptr_or_null(nulls.is(2), buf[3..].as_ptr()),
                    ptr_or_null(nulls.is(3), buf[6..].as_ptr()),
                    mut_or_null(nulls.is(4), out),
                )
            };
            check_status(status, "rps3_inverse_dynamics");
            check_early(status, any_null, validity, &s, "rps3_inverse_dynamics");
            let written: [f64; 3] = if *alias { [buf[0], buf[1], buf[2]] } else { f };
            if status == RPS3_OK {
                assert!(written.iter().all(|v| v.is_finite()), "rps3_inverse_dynamics: OK with {written:?}");
                assert_inside(p, &[s[0], s[1], s[2]], "rps3_inverse_dynamics");
                if *alias {
                    let (st, plain) = single_inverse(p, &s);
                    assert_eq!(st, RPS3_OK);
                    assert!(same_bits(&plain, &written), "aliased output differs: {plain:?} vs {written:?}");
                }
                assert!(same_bits(&buf[3..], &s[3..]), "inputs changed");
            } else {
                assert!(same_bits(&buf, &s), "rps3_inverse_dynamics: inputs changed on failure");
                assert!(same_bits(&f, &[SENTINEL; 3]), "rps3_inverse_dynamics: output written on failure {status}");
            }
        }
        Call::Full { nulls, state } => {
            let s = state.array();
            let any_null = (0..5).any(|i| nulls.is(i));
            let sentinel = rps3_output {
                force: [SENTINEL; 3],
                leg_len: [SENTINEL; 3],
                leg_rate: [SENTINEL; 3],
                leg_acc: [SENTINEL; 3],
                x: SENTINEL,
                y: SENTINEL,
                xd: SENTINEL,
                yd: SENTINEL,
                det_ja: SENTINEL,
            };
            let mut out = sentinel;
            let status = unsafe {
                rps3_inverse_dynamics_full(
                    ptr_or_null(nulls.is(0), p),
                    ptr_or_null(nulls.is(1), s.as_ptr()),
                    ptr_or_null(nulls.is(2), s[3..].as_ptr()),
                    ptr_or_null(nulls.is(3), s[6..].as_ptr()),
                    mut_or_null(nulls.is(4), &mut out),
                )
            };
            check_status(status, "rps3_inverse_dynamics_full");
            check_early(status, any_null, validity, &s, "rps3_inverse_dynamics_full");
            let (single_status, single_f) = single_inverse(p, &s);
            if !any_null {
                assert_eq!(status, single_status, "full and plain inverse dynamics disagree on the status");
            }
            if status == RPS3_OK {
                let v = [out.force, out.leg_len, out.leg_rate, out.leg_acc, [out.x, out.y, out.xd], [out.yd, out.det_ja, 0.0]];
                assert!(v.as_flattened().iter().all(|x| x.is_finite()), "rps3_inverse_dynamics_full: OK with {out:?}");
                assert!(out.det_ja.abs() >= rps3_model::DET_JA_MIN, "accepted a singular pose: {out:?}");
                // Exactly inside, by the numbers the check itself saw.
                let ws = Workspace::from_flat(&p.to_array(), &p.limits_array());
                if let Err(e) = ws.check(&[s[0], s[1], s[2]], &out.leg_len, out.det_ja) {
                    panic!("rps3_inverse_dynamics_full accepted a state outside the workspace: {e}");
                }
                assert!(same_bits(&out.force, &single_f), "full force {:?} vs plain {single_f:?}", out.force);
            } else {
                assert_eq!(out, sentinel, "rps3_inverse_dynamics_full: output written on failure");
            }
        }
        Call::Forward { nulls, state, force, alias } => {
            let s = state.array();
            let q = [s[0], s[1], s[2]];
            let qd = [s[3], s[4], s[5]];
            // Base forces: what holds the paper's robot up at the nominal pose, roughly.
            let f = values(force, &[8600.0, 8600.0, 8600.0]);
            let any_null = (0..5).any(|i| nulls.is(i));
            let mut fbuf = f;
            let mut qdd = [SENTINEL; 3];
            let out = if *alias { fbuf.as_mut_ptr() } else { qdd.as_mut_ptr() };
            let status = unsafe {
                rps3_forward_dynamics(
                    ptr_or_null(nulls.is(0), p),
                    ptr_or_null(nulls.is(1), q.as_ptr()),
                    ptr_or_null(nulls.is(2), qd.as_ptr()),
                    ptr_or_null(nulls.is(3), fbuf.as_ptr()),
                    mut_or_null(nulls.is(4), out),
                )
            };
            check_status(status, "rps3_forward_dynamics");
            let inputs: Vec<f64> = q.iter().chain(&qd).chain(&f).copied().collect();
            check_early(status, any_null, validity, &inputs, "rps3_forward_dynamics");
            let written = if *alias { fbuf } else { qdd };
            if status == RPS3_OK {
                assert!(written.iter().all(|v| v.is_finite()), "rps3_forward_dynamics: OK with {written:?}");
                assert_inside(p, &q, "rps3_forward_dynamics");
                if *alias {
                    let mut plain = [SENTINEL; 3];
                    let st = unsafe { rps3_forward_dynamics(p, q.as_ptr(), qd.as_ptr(), f.as_ptr(), plain.as_mut_ptr()) };
                    assert_eq!(st, RPS3_OK);
                    assert!(same_bits(&plain, &written), "aliased forward output differs");
                }
            } else {
                assert!(same_bits(&fbuf, &f), "rps3_forward_dynamics: input changed on failure");
                assert!(same_bits(&qdd, &[SENTINEL; 3]), "rps3_forward_dynamics: output written on failure");
            }
        }
        Call::Batch { rows, nulls, oversize } => {
            let rows: Vec<[f64; 9]> = rows.iter().take(64).map(StateIn::array).collect();
            let n = rows.len();
            let states: Vec<f64> = rows.as_flattened().to_vec();
            let mut forces = vec![SENTINEL; 3 * n.max(1)];
            let mut first_failed = usize::MAX;
            let (null_p, null_s, null_f, null_ff) = (nulls.is(0), nulls.is(1), nulls.is(2), nulls.is(3));
            // A count whose 9n doubles cannot exist: refused before any pointer is read.
            let count = match oversize {
                Some(true) => usize::MAX,
                Some(false) => isize::MAX as usize / 72 + 1,
                None => n,
            };
            let states_ptr = if states.is_empty() { null() } else { states.as_ptr() };
            let status = unsafe {
                rps3_inverse_dynamics_batch(
                    ptr_or_null(null_p, p),
                    count,
                    ptr_or_null(null_s, states_ptr),
                    mut_or_null(null_f, forces.as_mut_ptr()),
                    mut_or_null(null_ff, &mut first_failed),
                )
            };
            check_status(status, "rps3_inverse_dynamics_batch");
            if null_ff {
                assert_eq!(first_failed, usize::MAX, "first_failed written through NULL?");
            }
            if null_p {
                assert_eq!(status, RPS3_ERR_NULL_POINTER);
            } else if count == 0 {
                assert_eq!(status, RPS3_OK, "an empty batch succeeds");
            } else if null_s || states_ptr.is_null() || null_f {
                assert_eq!(status, RPS3_ERR_NULL_POINTER);
            } else if oversize.is_some() {
                assert_eq!(status, RPS3_ERR_BAD_ARGUMENT, "n = {count}");
            } else if validity == Validity::Refused {
                assert_eq!(status, RPS3_ERR_INVALID_PARAMS, "batch with a non-finite parameter");
            } else if valid {
                assert_ne!(status, RPS3_ERR_INVALID_PARAMS, "batch refused a valid parameter set");
            }
            // The parameter set is checked once, before any row.
            let params_refused = count > 0 && status == RPS3_ERR_INVALID_PARAMS;
            if oversize.is_some() || null_p || null_s || null_f || params_refused || states_ptr.is_null() {
                assert!(same_bits(&forces, &vec![SENTINEL; forces.len()]), "batch wrote rows after an argument error");
                if !null_ff {
                    assert_eq!(first_failed, 0, "first_failed after an argument error");
                }
                return;
            }
            // Valid arguments: compare each row with the single call.
            let done = if status == RPS3_OK { n } else { first_failed };
            if !null_ff {
                assert_eq!(first_failed, done.min(n), "first_failed");
                assert!(status == RPS3_OK || first_failed < n);
            }
            for (i, row) in rows.iter().enumerate() {
                let (st, f) = single_inverse(p, row);
                let got = &forces[3 * i..3 * i + 3];
                if null_ff && status != RPS3_OK {
                    // Without first_failed, find the failing row by the single calls.
                    if st != RPS3_OK {
                        assert_eq!(st, status, "row {i}: batch status vs single call");
                        assert!(same_bits(&forces[3 * i..], &vec![SENTINEL; forces.len() - 3 * i]));
                        return;
                    }
                }
                if i < done {
                    assert_eq!(st, RPS3_OK, "row {i} before the failure fails alone");
                    assert!(same_bits(got, &f), "row {i}: batch {got:?} vs single {f:?}");
                } else if i == done && status != RPS3_OK {
                    assert_eq!(st, status, "row {i}: batch status vs single call");
                    assert!(same_bits(got, &[SENTINEL; 3]), "row {i} (failed) was written");
                } else {
                    assert!(same_bits(got, &[SENTINEL; 3]), "row {i} after the failure was written");
                }
            }
            assert!(status == RPS3_OK || !null_ff, "the batch failed ({status}) but every row succeeds alone");
        }
        Call::Load { text, ext, err_len, null_out, paper, table } => {
            const EXT: [&str; 6] = ["toml", "json", "TOML", "Json", "txt", ""];
            let ext = EXT[usize::from(*ext) % EXT.len()];
            let path = scratch.join(format!("params.{ext}"));
            let mut text = text.clone();
            if *paper {
                let mut t = rps3_model::PAPER_TOML.as_bytes().to_vec();
                t.push(b'\n');
                t.extend_from_slice(&text);
                text = t;
            }
            if let Some(keys) = table {
                let names = ["bore_diameter", "rod_diameter", "return_pressure", "supply_pressure"];
                let base = [0.1, 0.056, 3e5, 2.1e7];
                let mut t = String::from("\n[hydraulics]\n");
                for k in 0..4 {
                    if let Some(num) = keys[k] {
                        t.push_str(&format!("{} = {}\n", names[k], toml_number(num.value(base[k]))));
                    }
                }
                text.extend_from_slice(t.as_bytes());
            }
            let text = &text;
            std::fs::write(&path, text).expect("write the scratch parameter file");
            let c_path = std::ffi::CString::new(path.as_os_str().as_encoded_bytes()).expect("no NUL in the path");
            let mut out = rps3_params::from_arrays(&[SENTINEL; N_PARAMS], &[SENTINEL; N_LIMITS]);
            let untouched = out;
            let out_ptr = mut_or_null(*null_out, &mut out);
            let (status, msg) =
                with_err_buf(*err_len, false, |e, n| unsafe { rps3_params_load(c_path.as_ptr(), out_ptr, e, n) });
            check_status(status, "rps3_params_load");
            check_message(status, msg, *err_len, "rps3_params_load");
            let format = match ext.to_ascii_lowercase().as_str() {
                "toml" => Some(Format::Toml),
                "json" => Some(Format::Json),
                _ => None,
            };
            let expected = if *null_out {
                Err(RPS3_ERR_NULL_POINTER)
            } else {
                match (format, std::str::from_utf8(text)) {
                    (None, _) => Err(RPS3_ERR_BAD_ARGUMENT),
                    // read_to_string refuses invalid UTF-8 as an I/O error.
                    (Some(_), Err(_)) => Err(RPS3_ERR_IO),
                    (Some(f), Ok(t)) => Params::parse(t, f, "fuzz").map_err(|_| RPS3_ERR_INVALID_PARAMS),
                }
            };
            // rps3_hydraulics_load on the same file: the same verdict on the file, then its
            // table or RPS3_ERR_NO_HYDRAULICS.
            let mut h_out = rps3_hydraulics { bore_diameter: SENTINEL, rod_diameter: SENTINEL, return_pressure: SENTINEL, supply_pressure: SENTINEL };
            let h_untouched = h_out;
            let h_ptr = mut_or_null(*null_out, &mut h_out);
            let (h_status, h_msg) =
                with_err_buf(*err_len, false, |e, n| unsafe { rps3_hydraulics_load(c_path.as_ptr(), h_ptr, e, n) });
            check_status(h_status, "rps3_hydraulics_load");
            check_message(h_status, h_msg, *err_len, "rps3_hydraulics_load");
            match &expected {
                Ok(parsed) => match parsed.hydraulics() {
                    Some(h) => {
                        assert_eq!(h_status, RPS3_OK, "rps3_hydraulics_load of a file with a table");
                        let want = rps3_hydraulics::from_model(h);
                        let got = [h_out.bore_diameter, h_out.rod_diameter, h_out.return_pressure, h_out.supply_pressure];
                        let want = [want.bore_diameter, want.rod_diameter, want.return_pressure, want.supply_pressure];
                        assert!(same_bits(&got, &want), "rps3_hydraulics_load {got:?} vs {want:?}");
                        assert_eq!(unsafe { rps3_hydraulics_validate(&h_out, null_mut(), 0) }, RPS3_OK);
                    }
                    None => assert_eq!(h_status, RPS3_ERR_NO_HYDRAULICS, "a file without [hydraulics]"),
                },
                Err(code) => assert_eq!(h_status, *code, "rps3_hydraulics_load vs rps3_params_load"),
            }
            if h_status != RPS3_OK {
                assert_eq!(h_out.bore_diameter.to_bits(), h_untouched.bore_diameter.to_bits(), "written on failure");
                assert_eq!(h_out.supply_pressure.to_bits(), h_untouched.supply_pressure.to_bits(), "written on failure");
            }
            match expected {
                Ok(parsed) => {
                    assert_eq!(status, RPS3_OK, "rps3_params_load vs Params::parse");
                    assert_eq!(out, rps3_params::from_params(&parsed));
                }
                Err(code) => {
                    assert_eq!(status, code, "rps3_params_load");
                    assert!(same_bits(&out.to_array(), &untouched.to_array()), "rps3_params_load wrote *out on failure");
                    assert!(same_bits(&out.limits_array(), &untouched.limits_array()), "rps3_params_load wrote the limits on failure");
                }
            }
            // A NULL path is refused, and a missing file is an I/O error.
            let mut p2 = rps3_params::default();
            assert_eq!(unsafe { rps3_params_load(null(), &mut p2, null_mut(), 0) }, RPS3_ERR_NULL_POINTER);
            let missing = std::ffi::CString::new(scratch.join("missing.toml").into_os_string().into_encoded_bytes()).unwrap();
            assert_eq!(unsafe { rps3_params_load(missing.as_ptr(), &mut p2, null_mut(), 0) }, RPS3_ERR_IO);
        }
        Call::Explain { forward, nulls, state, force, err_len, null_err } => {
            let s = state.array();
            let f = values(force, &[8600.0, 8600.0, 8600.0]);
            let third = if *forward { f.as_ptr() } else { s[6..].as_ptr() };
            let (pp, qp, qdp, tp) = (
                ptr_or_null(nulls.is(0), p as *const rps3_params),
                ptr_or_null(nulls.is(1), s.as_ptr()),
                ptr_or_null(nulls.is(2), s[3..].as_ptr()),
                ptr_or_null(nulls.is(3), third),
            );
            let what = if *forward { "rps3_forward_dynamics_explain" } else { "rps3_inverse_dynamics_explain" };
            let (status, msg) = with_err_buf(*err_len, *null_err, |e, n| unsafe {
                if *forward {
                    rps3_forward_dynamics_explain(pp, qp, qdp, tp, e, n)
                } else {
                    rps3_inverse_dynamics_explain(pp, qp, qdp, tp, e, n)
                }
            });
            check_status(status, what);
            let mut out = [SENTINEL; 3];
            let plain = unsafe {
                if *forward {
                    rps3_forward_dynamics(pp, qp, qdp, tp, out.as_mut_ptr())
                } else {
                    rps3_inverse_dynamics(pp, qp, qdp, tp, out.as_mut_ptr())
                }
            };
            assert_eq!(status, plain, "{what}: status vs the call it explains ({msg:?})");
            check_message(status, msg.clone(), *err_len, what);
            if let Some(m) = msg {
                // A message that fits names the limit (one cut to the buffer, by a value
                // printed with hundreds of digits, may end before it).
                let fits = m.len() + 1 < usize::from(*err_len % 600);
                if status == RPS3_ERR_WORKSPACE && fits {
                    assert!(m.contains(" limits."), "{what}: workspace message without the limit: {m:?}");
                }
                if status == RPS3_ERR_NULL_POINTER && usize::from(*err_len % 600) >= 64 {
                    assert!(m.contains(" is NULL"), "{what}: {m:?}");
                }
            }
        }
        Call::Reactions { nulls, state, alias } => {
            call_reactions(p, validity, nulls, state, alias);
        }
        Call::ReactionsBatch { rows, nulls, overlap } => {
            call_reactions_batch(p, validity, rows, nulls, overlap);
        }
        Call::Hydraulics { sizes, force, rate, nulls, alias } => {
            call_hydraulics(sizes, force, rate, nulls, alias);
        }
        Call::HydraulicsBatch { sizes, rows, nulls, overlap } => {
            call_hydraulics_batch(sizes, rows, nulls, overlap);
        }
        Call::HydraulicsValidate { sizes, null_h, err_len, null_err } => {
            call_hydraulics_validate(sizes, null_h, err_len, null_err);
        }
        Call::StatusString(code) => {
            let s = rps3_status_string(*code);
            assert!(!s.is_null());
            let text = unsafe { CStr::from_ptr(s) }.to_str().expect("UTF-8");
            assert!(!text.is_empty());
            assert_eq!(CODES.contains(code), text != "unknown rps3 status code", "status {code}: {text}");
        }
        Call::Version => {
            let v = unsafe { CStr::from_ptr(rps3_version()) }.to_str().expect("UTF-8");
            assert_eq!(v.split('.').count(), 3, "version {v}");
        }
        Call::Prepared { state, force, edit, err_len } => call_prepared(p, validity, state, force, edit, *err_len),
        Call::StatusBatch { rows, forward, prepared } => call_status_batch(p, validity, rows, *forward, *prepared),
        Call::Flat { major, minor } => {
            let mut flat = [SENTINEL; RPS3_N_PARAMS_ALL];
            assert_eq!(unsafe { rps3_params_to_flat(p, flat.as_mut_ptr()) }, RPS3_OK);
            assert!(same_bits(&flat[..N_PARAMS], &p.to_array()) && same_bits(&flat[N_PARAMS..], &p.limits_array()));
            let mut back = rps3_params::default();
            assert_eq!(unsafe { rps3_params_from_flat(flat.as_ptr(), &mut back) }, RPS3_OK);
            assert!(same_bits(&back.to_array(), &p.to_array()) && same_bits(&back.limits_array(), &p.limits_array()));
            let ok = *major == RPS3_VERSION_MAJOR && (0..=RPS3_VERSION_MINOR).contains(minor);
            let status = rps3_version_check(*major, *minor);
            assert_eq!(status, if ok { RPS3_OK } else { RPS3_ERR_VERSION }, "version check {major}.{minor}");
        }
    }
}

/// rps3_prepare agrees with the validation, and the prepared functions with the rps3_params
/// ones (statuses and bits) on a valid set; an edited struct is refused.
fn call_prepared(p: &rps3_params, validity: Validity, state: &StateIn, force: &[Num; 3], edit: &Option<(u8, u64)>, err_len: u16) {
    let mut pp = rps3_prepared::default();
    let mut needed = usize::MAX;
    let (status, msg) = with_err_buf(err_len, false, |e, n| unsafe { rps3_prepare(p, &mut pp, e, n, &mut needed) });
    check_status(status, "rps3_prepare");
    check_message(status, msg.clone(), err_len, "rps3_prepare");
    let valid = validity == Validity::Valid;
    assert_eq!(status, if valid { RPS3_OK } else { RPS3_ERR_INVALID_PARAMS }, "rps3_prepare of a {validity:?} set");
    if let Some(m) = &msg {
        // The whole length is reported, whatever fitted.
        assert!(needed >= m.len(), "needed {needed} < written {}", m.len());
        if (m.len() + 1) < usize::from(err_len % 600) {
            assert_eq!(needed, m.len(), "rps3_prepare: needed {needed}, message {m:?}");
        }
    }
    if !valid {
        assert_eq!(pp, rps3_prepared::default(), "rps3_prepare wrote a refused set");
        return;
    }
    let s = state.array();
    let f = values(force, &[8600.0, 4700.0, 4700.0]);
    let (q, qd, qdd) = (s.as_ptr(), s[3..].as_ptr(), s[6..].as_ptr());
    let (mut a, mut b) = ([SENTINEL; 3], [SENTINEL; 3]);
    let sa = unsafe { rps3_inverse_dynamics(p, q, qd, qdd, a.as_mut_ptr()) };
    let sb = unsafe { rps3_prepared_inverse_dynamics(&pp, q, qd, qdd, b.as_mut_ptr()) };
    assert_eq!(sa, sb, "prepared inverse status");
    assert!(same_bits(&a, &b), "prepared inverse {b:?} vs {a:?}");
    let (mut a, mut b) = ([SENTINEL; 3], [SENTINEL; 3]);
    let sa = unsafe { rps3_forward_dynamics(p, q, qd, f.as_ptr(), a.as_mut_ptr()) };
    let sb = unsafe { rps3_prepared_forward_dynamics(&pp, q, qd, f.as_ptr(), b.as_mut_ptr()) };
    assert_eq!(sa, sb, "prepared forward status");
    assert!(same_bits(&a, &b), "prepared forward {b:?} vs {a:?}");
    let (mut ma, mut ha, mut mb, mut hb) = ([SENTINEL; 9], [SENTINEL; 3], [SENTINEL; 9], [SENTINEL; 3]);
    let sa = unsafe { rps3_mass_and_bias(p, q, qd, ma.as_mut_ptr(), ha.as_mut_ptr()) };
    let sb = unsafe { rps3_prepared_mass_and_bias(&pp, q, qd, mb.as_mut_ptr(), hb.as_mut_ptr()) };
    check_status(sa, "rps3_mass_and_bias");
    assert_eq!(sa, sb, "prepared mass and bias status");
    assert!(same_bits(&ma, &mb) && same_bits(&ha, &hb), "prepared M, h");
    if sa == RPS3_OK {
        assert!(ma.iter().chain(&ha).all(|v| v.is_finite()), "M, h not finite: {ma:?} {ha:?}");
    } else {
        assert!(same_bits(&ma, &[SENTINEL; 9]) && same_bits(&ha, &[SENTINEL; 3]), "M, h written on failure");
    }
    if let Some((word, bits)) = edit {
        let mut edited = pp;
        let w = usize::from(*word) % RPS3_PREPARED_WORDS;
        edited.opaque[w] = f64::from_bits(edited.opaque[w].to_bits() ^ bits);
        let mut c = [SENTINEL; 3];
        let st = unsafe { rps3_prepared_inverse_dynamics(&edited, q, qd, qdd, c.as_mut_ptr()) };
        if *bits != 0 {
            assert_eq!(st, RPS3_ERR_NOT_PREPARED, "an edited prepared struct (word {w}, bits {bits:#x}) was evaluated");
            assert!(same_bits(&c, &[SENTINEL; 3]));
        }
    }
}

/// A batch with a status per row against single calls, row by row.
fn call_status_batch(p: &rps3_params, validity: Validity, rows: &[(StateIn, [Num; 3])], forward: bool, prepared: bool) {
    let rows = &rows[..rows.len().min(64)];
    let n = rows.len();
    let states: Vec<[f64; 9]> = rows.iter().map(|(s, _)| s.array()).collect();
    let forces: Vec<f64> = rows.iter().flat_map(|(_, f)| values(f, &[8600.0, 4700.0, 4700.0])).collect();
    let mut pp = rps3_prepared::default();
    if prepared && unsafe { rps3_prepare(p, &mut pp, std::ptr::null_mut(), 0, std::ptr::null_mut()) } != RPS3_OK {
        assert_ne!(validity, Validity::Valid);
        return;
    }
    let mut out = vec![SENTINEL; 3 * n];
    let mut st = vec![-1; n];
    let status = if forward {
        let s6: Vec<f64> = states.iter().flat_map(|s| s[..6].to_vec()).collect();
        unsafe {
            if prepared {
                rps3_prepared_forward_dynamics_batch(&pp, n, s6.as_ptr(), forces.as_ptr(), out.as_mut_ptr(), st.as_mut_ptr())
            } else {
                rps3_forward_dynamics_batch_status(p, n, s6.as_ptr(), forces.as_ptr(), out.as_mut_ptr(), st.as_mut_ptr())
            }
        }
    } else {
        let s9: Vec<f64> = states.iter().flatten().copied().collect();
        unsafe {
            if prepared {
                rps3_prepared_inverse_dynamics_batch(&pp, n, s9.as_ptr(), out.as_mut_ptr(), st.as_mut_ptr())
            } else {
                rps3_inverse_dynamics_batch_status(p, n, s9.as_ptr(), out.as_mut_ptr(), st.as_mut_ptr())
            }
        }
    };
    check_status(status, "status batch");
    if n == 0 {
        assert_eq!(status, RPS3_OK);
        return;
    }
    if status == RPS3_ERR_INVALID_PARAMS && st.iter().all(|&r| r == -1) {
        assert_ne!(validity, Validity::Valid, "a valid set refused by the status batch");
        assert!(same_bits(&out, &vec![SENTINEL; 3 * n]));
        return;
    }
    let mut first = RPS3_OK;
    for (i, s) in states.iter().enumerate() {
        let mut single = [SENTINEL; 3];
        let ss = unsafe {
            if forward {
                rps3_forward_dynamics(p, s.as_ptr(), s[3..].as_ptr(), forces[3 * i..].as_ptr(), single.as_mut_ptr())
            } else {
                rps3_inverse_dynamics(p, s.as_ptr(), s[3..].as_ptr(), s[6..].as_ptr(), single.as_mut_ptr())
            }
        };
        assert_eq!(st[i], ss, "row {i}: batch status {} vs single {ss}", st[i]);
        let row = &out[3 * i..3 * i + 3];
        if ss == RPS3_OK {
            assert!(same_bits(row, &single), "row {i}: {row:?} vs {single:?}");
        } else {
            assert!(row.iter().all(|v| v.is_nan()), "row {i} failed with {ss} but holds {row:?}");
            if first == RPS3_OK {
                first = ss;
            }
        }
    }
    assert_eq!(status, first, "the batch returns the first failed row's status");
}

fn scratch_dir() -> &'static std::path::Path {
    static DIR: OnceLock<std::path::PathBuf> = OnceLock::new();
    DIR.get_or_init(|| {
        let dir = std::env::temp_dir().join(format!("rps3-fuzz-ffi-{}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("create the scratch directory");
        dir
    })
}

fuzz_target!(|input: Input| {
    let p = build_params(&input.params);
    let v = validity(&p);
    for call in input.calls.iter().take(32) {
        run_call(&p, v, call, scratch_dir());
    }
});
