//! The design outputs through the C entry points (MODEL.md sections 11 and 12): the joint
//! reactions against the reference solver's 12x12 solve (`rps3_reference::joint_reactions`)
//! and the section's checkpoints; their batch against single calls, bit for bit; the
//! hydraulic quantities against `rps3_model::Hydraulics::evaluate` and the reference's
//! `design_outputs`; the `[hydraulics]` table from a file and its validation; and every
//! documented status: NULL pointers, NaN inputs, workspace refusals, invalid parameters and
//! invalid cylinder sizes, with the outputs untouched.

use std::ffi::{c_char, c_int, CStr, CString};
use std::ptr::{null, null_mut};

use rps3::*;
use rps3_model::testing::{checkpoints, random_params, random_state, SplitMix64};
use rps3_model::{paper_state, Hydraulics, Params, State, N_REACTIONS};

/// Written into outputs before a call, to see whether the call wrote them.
const SENTINEL: f64 = -7.777e77;

fn sentinel_reactions() -> rps3_reactions {
    rps3_reactions {
        f_s: [[SENTINEL; 3]; 3],
        f_r: [[SENTINEL; 3]; 3],
        n_r: [[SENTINEL; 3]; 3],
    }
}

fn sentinel_hydraulics_out() -> rps3_hydraulic_output {
    rps3_hydraulic_output {
        pressure: [SENTINEL; 3],
        side: [SENTINEL; 3],
        flow: [SENTINEL; 3],
        power: [SENTINEL; 3],
        margin: [SENTINEL; 3],
    }
}

fn bits<const N: usize>(v: &[f64; N]) -> [u64; N] {
    v.map(f64::to_bits)
}

fn reactions_of(p: &rps3_params, s: &[f64; 9]) -> (c_int, rps3_reactions) {
    let mut out = sentinel_reactions();
    let status =
        unsafe { rps3_joint_reactions(p, s.as_ptr(), s[3..].as_ptr(), s[6..].as_ptr(), &mut out) };
    (status, out)
}

fn explain_reactions(p: &rps3_params, s: &[f64; 9]) -> (c_int, String) {
    let mut buf = [0x55 as c_char; 256];
    let status = unsafe {
        rps3_joint_reactions_explain(
            p,
            s.as_ptr(),
            s[3..].as_ptr(),
            s[6..].as_ptr(),
            buf.as_mut_ptr(),
            buf.len(),
        )
    };
    let text = unsafe { CStr::from_ptr(buf.as_ptr()) };
    (status, text.to_str().unwrap().to_string())
}

fn h2() -> Params {
    Params::load(concat!(env!("CARGO_MANIFEST_DIR"), "/../params/h2.toml")).unwrap()
}

/// The paper robot, h2 and six random parameter sets (perturbed masses, inertias, geometry,
/// gravity and external wrench).
fn robots() -> Vec<(String, Params)> {
    let mut rng = SplitMix64::new(0xD35_1C4);
    let mut v = vec![
        ("paper".to_string(), Params::paper()),
        ("h2".to_string(), h2()),
    ];
    for k in 0..6 {
        v.push((format!("random {k}"), random_params(&mut rng)));
    }
    v
}

/// Relative error of `got` against `want`, relative to the largest reaction of the state.
fn max_rel_error(got: &[f64; N_REACTIONS], want: &[f64; N_REACTIONS]) -> f64 {
    let scale = want.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    got.iter()
        .zip(want)
        .map(|(a, b)| (a - b).abs() / scale)
        .fold(0.0, f64::max)
}

#[test]
fn reactions_agree_with_the_reference_solver() {
    let mut rng = SplitMix64::new(0x5EED_0011);
    let (mut states, mut worst) = (0usize, 0.0f64);
    for (name, params) in robots() {
        let p = rps3_params::from_params(&params);
        for _ in 0..400 {
            let s = random_state(&mut rng, &params);
            let (status, ours) = reactions_of(&p, &s.to_array());
            assert_eq!(status, RPS3_OK, "{name}: {s:?}");
            let want = rps3_reference::joint_reactions(&params, &s).expect("inside the workspace");
            let err = max_rel_error(&ours.to_array(), &want.to_array());
            assert!(
                err <= 1e-9,
                "{name}: {s:?}: relative error {err:e}\nC ABI {ours:?}\nreference {want:?}"
            );
            // The engine's own safe API, exactly.
            let generated = rps3_generated::design_outputs(&params, &s)
                .unwrap()
                .reactions;
            assert_eq!(
                bits(&ours.to_array()),
                bits(&generated.to_array()),
                "{name}: {s:?}"
            );
            worst = worst.max(err);
            states += 1;
        }
    }
    println!("joint reactions: {states} states of 8 parameter sets, max relative error {worst:e} (to the largest reaction of the state)");
    assert!(states >= 3000);
}

/// MODEL.md section 11's checkpoints (the paper trajectory at t = 0 and pi/2), to their
/// printed precision, through the C ABI.
#[test]
fn reactions_match_the_checkpoints_of_section_11() {
    let p = rps3_params::from_params(&Params::paper());
    let c = checkpoints();
    assert!(c.reactions.len() >= 5);
    for cp in &c.reactions {
        let (status, r) = reactions_of(&p, &paper_state(cp.t).to_array());
        assert_eq!(status, RPS3_OK);
        let i = cp.leg - 1;
        for (got, want, what) in [
            (r.f_s[i], cp.f_s, "f_S"),
            (r.f_r[i], cp.f_r, "f_R"),
            (r.n_r[i], cp.n_r, "n_R"),
        ] {
            for k in 0..3 {
                let err =
                    (got[k] - want[k]).abs() / want.iter().fold(1.0f64, |m, v| m.max(v.abs()));
                assert!(
                    err <= 1e-8,
                    "{what} of leg {} at t = {}: {got:?}, MODEL.md says {want:?}",
                    cp.leg,
                    cp.t
                );
            }
        }
        // The revolute joint is frictionless: no moment about its axis (X for leg 1, Y else).
        let axis = if i == 0 { 0 } else { 1 };
        assert!(r.n_r[i][axis].abs() <= 1e-9 * r.n_r[i].iter().fold(1.0f64, |m, v| m.max(v.abs())));
    }
}

/// The batch writes bit for bit the single calls' results, stops at the first failing row
/// with its status, and leaves that row and the later ones untouched.
#[test]
fn reactions_batch_equals_single_calls() {
    let mut rng = SplitMix64::new(0xBA7C_4000);
    let (mut compared, mut failures_seen) = (0usize, 0usize);
    for (name, params) in robots().into_iter().take(4) {
        let p = rps3_params::from_params(&params);
        for trial in 0..12 {
            let n = 1 + (rng.next_u64() % 70) as usize;
            let mut states: Vec<[f64; 9]> = (0..n)
                .map(|_| random_state(&mut rng, &params).to_array())
                .collect();
            // Two trials in three put a failing row somewhere: outside the workspace, NaN,
            // or overflowing velocities.
            let bad = (trial % 3 != 0).then(|| (rng.next_u64() % n as u64) as usize);
            if let Some(k) = bad {
                match trial % 3 {
                    1 => states[k][0] = 0.2,
                    _ => states[k][4] = f64::NAN,
                }
            }
            let flat: Vec<f64> = states.iter().flatten().copied().collect();
            let mut out = vec![sentinel_reactions(); n];
            let mut first_failed = usize::MAX;
            let status = unsafe {
                rps3_joint_reactions_batch(
                    &p,
                    n,
                    flat.as_ptr(),
                    out.as_mut_ptr(),
                    &mut first_failed,
                )
            };
            let expected_fail = states.iter().position(|s| reactions_of(&p, s).0 != RPS3_OK);
            assert_eq!(
                bad, expected_fail,
                "{name}: the injected row is the only failing one"
            );
            match expected_fail {
                None => {
                    assert_eq!((status, first_failed), (RPS3_OK, n), "{name}");
                }
                Some(k) => {
                    failures_seen += 1;
                    assert_eq!(first_failed, k, "{name}");
                    assert_eq!(status, reactions_of(&p, &states[k]).0, "{name}: row {k}");
                    assert!(status == RPS3_ERR_WORKSPACE || status == RPS3_ERR_NON_FINITE_INPUT);
                }
            }
            for (i, s) in states.iter().enumerate() {
                if i < first_failed {
                    let (st, single) = reactions_of(&p, s);
                    assert_eq!(st, RPS3_OK);
                    assert_eq!(
                        bits(&out[i].to_array()),
                        bits(&single.to_array()),
                        "{name}: row {i}"
                    );
                    compared += 1;
                } else {
                    assert_eq!(
                        out[i],
                        sentinel_reactions(),
                        "{name}: row {i} written after the failure"
                    );
                }
            }
        }
    }
    assert!(
        compared > 500 && failures_seen > 10,
        "compared {compared}, failures {failures_seen}"
    );
    println!("reactions batch: {compared} rows equal to single calls bit for bit, {failures_seen} batches stopped at their failing row");
}

#[test]
fn reactions_batch_argument_errors() {
    let p = rps3_params::from_params(&Params::paper());
    let s = State::nominal().to_array();
    let mut out = [sentinel_reactions(); 2];
    let mut ff = usize::MAX;
    let two: Vec<f64> = s.iter().chain(&s).copied().collect();
    // n = 0: NULL arrays are fine.
    let status = unsafe { rps3_joint_reactions_batch(&p, 0, null(), null_mut(), &mut ff) };
    assert_eq!((status, ff), (RPS3_OK, 0));
    for (pp, sp, op, want) in [
        (
            null(),
            two.as_ptr(),
            out.as_mut_ptr(),
            RPS3_ERR_NULL_POINTER,
        ),
        (
            &p as *const _,
            null(),
            out.as_mut_ptr(),
            RPS3_ERR_NULL_POINTER,
        ),
        (
            &p as *const _,
            two.as_ptr(),
            null_mut(),
            RPS3_ERR_NULL_POINTER,
        ),
    ] {
        ff = usize::MAX;
        let status = unsafe { rps3_joint_reactions_batch(pp, 2, sp, op, &mut ff) };
        assert_eq!((status, ff), (want, 0));
    }
    assert_eq!(out, [sentinel_reactions(); 2]);
    // n so large that the arrays cannot exist.
    let status = unsafe {
        rps3_joint_reactions_batch(
            &p,
            usize::MAX / 100,
            two.as_ptr(),
            out.as_mut_ptr(),
            &mut ff,
        )
    };
    assert_eq!((status, ff), (RPS3_ERR_BAD_ARGUMENT, 0));
    // Invalid parameters: checked once, nothing written.
    let mut bad = p;
    bad.piston.mass = 0.0;
    let status =
        unsafe { rps3_joint_reactions_batch(&bad, 2, two.as_ptr(), out.as_mut_ptr(), &mut ff) };
    assert_eq!((status, ff), (RPS3_ERR_INVALID_PARAMS, 0));
    assert_eq!(out, [sentinel_reactions(); 2]);
    // Outputs overlapping the states are refused (a row of 27 would overwrite later states).
    let mut buf = vec![0.0f64; 27 * 3];
    buf[..9].copy_from_slice(&s);
    buf[9..18].copy_from_slice(&s);
    let copy = buf.clone();
    let status = unsafe {
        rps3_joint_reactions_batch(&p, 2, buf.as_ptr(), buf.as_mut_ptr().cast(), &mut ff)
    };
    assert_eq!((status, ff), (RPS3_ERR_BAD_ARGUMENT, 0));
    assert_eq!(buf, copy);
    // Adjacent but separate is fine: states right after the two output rows.
    let (outs, ins) = buf.split_at_mut(54);
    ins[..18].copy_from_slice(&two);
    let status = unsafe {
        rps3_joint_reactions_batch(&p, 2, ins.as_ptr(), outs.as_mut_ptr().cast(), &mut ff)
    };
    assert_eq!((status, ff), (RPS3_OK, 2));
    assert_eq!(outs[..27], reactions_of(&p, &s).1.to_array());
    // A NULL first_failed is allowed.
    let status =
        unsafe { rps3_joint_reactions_batch(&p, 2, two.as_ptr(), out.as_mut_ptr(), null_mut()) };
    assert_eq!(status, RPS3_OK);
}

/// Every documented status of rps3_joint_reactions, the output untouched on error, and the
/// explain function's status and message.
#[test]
fn reactions_statuses() {
    let p = rps3_params::from_params(&Params::paper());
    let s = State::nominal().to_array();
    // NULL pointers, each one.
    for k in 0..5 {
        let ptr = |i: usize, v: *const f64| if i == k { null() } else { v };
        let pp: *const rps3_params = if k == 0 { null() } else { &p };
        let mut out = sentinel_reactions();
        let op: *mut rps3_reactions = if k == 4 { null_mut() } else { &mut out };
        let status = unsafe {
            rps3_joint_reactions(
                pp,
                ptr(1, s.as_ptr()),
                ptr(2, s[3..].as_ptr()),
                ptr(3, s[6..].as_ptr()),
                op,
            )
        };
        assert_eq!(status, RPS3_ERR_NULL_POINTER, "NULL argument {k}");
        assert_eq!(out, sentinel_reactions());
        if k < 4 {
            let mut buf = [0 as c_char; 128];
            let status = unsafe {
                rps3_joint_reactions_explain(
                    pp,
                    ptr(1, s.as_ptr()),
                    ptr(2, s[3..].as_ptr()),
                    ptr(3, s[6..].as_ptr()),
                    buf.as_mut_ptr(),
                    buf.len(),
                )
            };
            let msg = unsafe { CStr::from_ptr(buf.as_ptr()) }.to_str().unwrap();
            let arg = ["p", "q", "qd", "qdd"][k];
            assert_eq!(status, RPS3_ERR_NULL_POINTER);
            assert_eq!(msg, format!("rps3_joint_reactions_explain: {arg} is NULL"));
        }
    }
    let mut bad = p;
    bad.cylinder.inertia_transverse = -1.0;
    let mut loose = p;
    loose.limits.leg_length = [0.01, 3.0];
    loose.limits.det_ja_ratio = 1e-300;
    let z_singular = 0.086 - 0.416 * 0.101868 / 1.729312;
    let with = |i: usize, v: f64| {
        let mut a = s;
        a[i] = v;
        a
    };
    let cases: [(&rps3_params, [f64; 9], c_int, &str); 9] = [
        (&p, s, RPS3_OK, ""),
        (
            &p,
            with(0, f64::NAN),
            RPS3_ERR_NON_FINITE_INPUT,
            "non-finite input: z = NaN",
        ),
        (
            &p,
            with(8, f64::INFINITY),
            RPS3_ERR_NON_FINITE_INPUT,
            "gammadd = inf",
        ),
        (
            &p,
            with(0, 0.2),
            RPS3_ERR_WORKSPACE,
            "limits.leg_length min 0.3 m",
        ),
        (
            &p,
            with(0, 0.9),
            RPS3_ERR_WORKSPACE,
            "limits.leg_length max 0.6 m",
        ),
        (&p, with(0, z_singular), RPS3_ERR_WORKSPACE, "limits."),
        (
            &loose,
            with(0, z_singular + 2e-8),
            RPS3_ERR_SINGULAR_POSE,
            "singular pose",
        ),
        (
            &p,
            with(4, 1e160),
            RPS3_ERR_NON_FINITE_OUTPUT,
            "the result is not finite",
        ),
        (
            &bad,
            s,
            RPS3_ERR_INVALID_PARAMS,
            "cylinder.inertia_transverse",
        ),
    ];
    for (params, state, want, text) in cases {
        let (status, out) = reactions_of(params, &state);
        assert_eq!(status, want, "{state:?}");
        if want != RPS3_OK {
            assert_eq!(out, sentinel_reactions(), "written on error {want}");
        }
        // The same verdict as the inverse dynamics of the same state.
        let mut f = [SENTINEL; 3];
        let inv = unsafe {
            rps3_inverse_dynamics(
                params,
                state.as_ptr(),
                state[3..].as_ptr(),
                state[6..].as_ptr(),
                f.as_mut_ptr(),
            )
        };
        assert_eq!(inv, want, "{state:?}");
        let (explained, msg) = explain_reactions(params, &state);
        assert_eq!(explained, want);
        assert_eq!(msg.is_empty(), want == RPS3_OK, "{msg:?}");
        assert!(msg.contains(text), "{msg:?} lacks {text:?}");
    }
    // The output may alias an input: the reactions written over the state's memory.
    let mut buf = [0.0f64; 27];
    buf[..9].copy_from_slice(&s);
    let status = unsafe {
        rps3_joint_reactions(
            &p,
            buf.as_ptr(),
            buf[3..].as_ptr(),
            buf[6..].as_ptr(),
            buf.as_mut_ptr().cast(),
        )
    };
    assert_eq!(status, RPS3_OK);
    assert_eq!(bits(&buf), bits(&reactions_of(&p, &s).1.to_array()));
}

// ---- Hydraulics ----

fn cylinders() -> rps3_hydraulics {
    rps3_hydraulics {
        bore_diameter: 0.1,
        rod_diameter: 0.056,
        return_pressure: 3e5,
        supply_pressure: 2.1e7,
    }
}

/// A scratch directory of this test process.
fn scratch() -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("rps3-ffi-design-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn paper_with(table: &str) -> String {
    format!("{}\n{table}", rps3_model::PAPER_TOML)
}

fn load(path: &std::path::Path) -> (c_int, rps3_hydraulics, String) {
    let c_path = CString::new(path.as_os_str().as_encoded_bytes()).unwrap();
    let mut out = rps3_hydraulics {
        bore_diameter: SENTINEL,
        rod_diameter: SENTINEL,
        return_pressure: SENTINEL,
        supply_pressure: SENTINEL,
    };
    let mut err = [0x55 as c_char; 1024];
    let status =
        unsafe { rps3_hydraulics_load(c_path.as_ptr(), &mut out, err.as_mut_ptr(), err.len()) };
    let msg = unsafe { CStr::from_ptr(err.as_ptr()) }
        .to_str()
        .unwrap()
        .to_string();
    (status, out, msg)
}

fn validate(h: &rps3_hydraulics) -> (c_int, String) {
    let mut err = [0x55 as c_char; 1024];
    let status = unsafe { rps3_hydraulics_validate(h, err.as_mut_ptr(), err.len()) };
    let msg = unsafe { CStr::from_ptr(err.as_ptr()) }
        .to_str()
        .unwrap()
        .to_string();
    (status, msg)
}

fn quantities(h: &rps3_hydraulics, f: &[f64; 3], ld: &[f64; 3]) -> (c_int, rps3_hydraulic_output) {
    let mut out = sentinel_hydraulics_out();
    let status = unsafe { rps3_hydraulic_quantities(h, f.as_ptr(), ld.as_ptr(), &mut out) };
    (status, out)
}

#[test]
fn hydraulics_from_a_parameter_file() {
    let dir = scratch();
    let sentinel = load(&dir.join("missing.toml")).1;
    // A full table.
    let full = dir.join("full.toml");
    std::fs::write(
        &full,
        paper_with("[hydraulics]\nbore_diameter = 0.1\nrod_diameter = 0.056\nreturn_pressure = 3e5\nsupply_pressure = 2.1e7\n"),
    )
    .unwrap();
    let (status, h, msg) = load(&full);
    assert_eq!((status, msg.as_str()), (RPS3_OK, ""));
    assert_eq!(h, cylinders());
    let params = Params::load(&full).unwrap();
    assert_eq!(h.to_model(), *params.hydraulics().unwrap());
    // The defaults: no return pressure is 0, no supply pressure is NaN.
    let minimal = dir.join("minimal.json");
    let mut json: String =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../params/h2.toml")).unwrap();
    json.push_str("\n[hydraulics]\nbore_diameter = 0.08\nrod_diameter = 0.04\n");
    let h2_toml = dir.join("h2_hyd.toml");
    std::fs::write(&h2_toml, &json).unwrap();
    let p = Params::load(&h2_toml).unwrap();
    std::fs::write(&minimal, p.get().to_json_string()).unwrap();
    for path in [&h2_toml, &minimal] {
        let (status, h, msg) = load(path);
        assert_eq!((status, msg.as_str()), (RPS3_OK, ""), "{}", path.display());
        assert_eq!(
            (h.bore_diameter, h.rod_diameter, h.return_pressure),
            (0.08, 0.04, 0.0)
        );
        assert!(h.supply_pressure.is_nan());
        assert_eq!(h.to_model().supply_pressure, None);
    }
    // No table: its own status, a message naming the fix, nothing written.
    let (status, out, msg) = load(std::path::Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../params/paper.toml"
    )));
    assert_eq!(status, RPS3_ERR_NO_HYDRAULICS);
    assert!(
        msg.contains("paper.toml: no [hydraulics] table") && msg.contains("bore_diameter"),
        "{msg}"
    );
    assert_eq!(
        bits(&[
            out.bore_diameter,
            out.rod_diameter,
            out.return_pressure,
            out.supply_pressure
        ]),
        bits(&[SENTINEL; 4])
    );
    let described = unsafe { CStr::from_ptr(rps3_status_string(RPS3_ERR_NO_HYDRAULICS)) };
    assert!(described.to_str().unwrap().contains("[hydraulics]"));
    // An invalid table is invalid parameters, with the key named.
    let invalid = dir.join("invalid.toml");
    std::fs::write(
        &invalid,
        paper_with(
            "[hydraulics]\nbore_diameter = 0.05\nrod_diameter = 0.056\nreturn_pressure = -1\n",
        ),
    )
    .unwrap();
    let (status, out, msg) = load(&invalid);
    assert_eq!(status, RPS3_ERR_INVALID_PARAMS);
    assert!(
        msg.contains("hydraulics.rod_diameter") && msg.contains("hydraulics.return_pressure"),
        "{msg}"
    );
    assert_eq!(out.bore_diameter.to_bits(), SENTINEL.to_bits());
    // And the other failures of rps3_params_load, with its statuses.
    let unknown = dir.join("unknown.toml");
    std::fs::write(
        &unknown,
        paper_with("[hydraulics]\nbore_diameter = 0.1\nrod_diameter = 0.05\nbore = 1\n"),
    )
    .unwrap();
    assert_eq!(load(&unknown).0, RPS3_ERR_INVALID_PARAMS);
    assert_eq!(load(&dir.join("missing.toml")).0, RPS3_ERR_IO);
    assert_eq!(load(&dir.join("params.txt")).0, RPS3_ERR_BAD_ARGUMENT);
    assert_eq!(sentinel.bore_diameter.to_bits(), SENTINEL.to_bits());
    let mut out = cylinders();
    assert_eq!(
        unsafe { rps3_hydraulics_load(null(), &mut out, null_mut(), 0) },
        RPS3_ERR_NULL_POINTER
    );
    let c_path = CString::new(full.as_os_str().as_encoded_bytes()).unwrap();
    let mut err = [0 as c_char; 64];
    let status = unsafe { rps3_hydraulics_load(c_path.as_ptr(), null_mut(), err.as_mut_ptr(), 64) };
    assert_eq!(status, RPS3_ERR_NULL_POINTER);
    assert_eq!(
        unsafe { CStr::from_ptr(err.as_ptr()) }.to_str().unwrap(),
        "rps3_hydraulics_load: out is NULL"
    );
    // rps3_params_load reads the same file (the table is not part of rps3_params).
    let mut p = rps3_params::default();
    assert_eq!(
        unsafe { rps3_params_load(c_path.as_ptr(), &mut p, null_mut(), 0) },
        RPS3_OK
    );
    assert_eq!(p, rps3_params::from_params(&Params::paper()));
}

#[test]
fn hydraulics_validation_names_each_rule() {
    let ok = cylinders();
    assert_eq!(validate(&ok), (RPS3_OK, String::new()));
    let mut none = ok;
    none.supply_pressure = f64::NAN;
    assert_eq!(validate(&none).0, RPS3_OK);
    let edit = |f: fn(&mut rps3_hydraulics)| {
        let mut h = ok;
        f(&mut h);
        h
    };
    let cases: [(rps3_hydraulics, &str); 9] = [
        (
            edit(|h| h.rod_diameter = 0.1),
            "hydraulics.rod_diameter = 0.1: expected < hydraulics.bore_diameter",
        ),
        (edit(|h| h.rod_diameter = 0.2), "hydraulics.rod_diameter"),
        (
            edit(|h| h.rod_diameter = 0.0),
            "hydraulics.rod_diameter = 0",
        ),
        (
            edit(|h| h.bore_diameter = -0.1),
            "hydraulics.bore_diameter = -0.1",
        ),
        (
            edit(|h| h.bore_diameter = f64::NAN),
            "hydraulics.bore_diameter = NaN",
        ),
        (
            edit(|h| h.return_pressure = -1.0),
            "hydraulics.return_pressure = -1",
        ),
        (
            edit(|h| h.return_pressure = f64::NAN),
            "hydraulics.return_pressure = NaN",
        ),
        (
            edit(|h| h.supply_pressure = -2e7),
            "hydraulics.supply_pressure = -20000000",
        ),
        (
            edit(|h| h.supply_pressure = f64::INFINITY),
            "hydraulics.supply_pressure = inf",
        ),
    ];
    for (h, text) in cases {
        let (status, msg) = validate(&h);
        assert_eq!(status, RPS3_ERR_INVALID_PARAMS, "{h:?}");
        assert!(msg.contains(text), "{msg:?} lacks {text:?}");
        // The evaluation function refuses the same set, writing nothing.
        let (status, out) = quantities(&h, &[1000.0, -1000.0, 0.0], &[0.01, -0.01, 0.0]);
        assert_eq!(status, RPS3_ERR_INVALID_PARAMS, "{h:?}");
        assert_eq!(
            bits(&out.to_array()),
            bits(&sentinel_hydraulics_out().to_array())
        );
    }
    assert_eq!(
        unsafe { rps3_hydraulics_validate(null(), null_mut(), 0) },
        RPS3_ERR_NULL_POINTER
    );
}

/// Bit for bit `Hydraulics::evaluate` on the same forces and rates, and within rounding the
/// reference's design outputs of random states (whose forces it computes itself).
#[test]
fn hydraulic_quantities_are_those_of_rps3_model_and_the_reference() {
    let mut rng = SplitMix64::new(0x4D_D5);
    let tables = [
        cylinders(),
        rps3_hydraulics {
            supply_pressure: f64::NAN,
            ..cylinders()
        },
        rps3_hydraulics {
            bore_diameter: 0.063,
            rod_diameter: 0.036,
            return_pressure: 0.0,
            supply_pressure: 1.6e7,
        },
    ];
    let (mut n, mut worst, mut sides) = (0usize, 0.0f64, [0usize; 2]);
    for (name, params) in robots().into_iter().take(4) {
        let p = rps3_params::from_params(&params);
        for h in &tables {
            let mut file = params.get().clone();
            file.hydraulics = Some(h.to_model());
            let with_table = Params::new(file).expect("a valid table");
            for _ in 0..150 {
                let s = random_state(&mut rng, &params);
                let a = s.to_array();
                let mut full = rps3_output::default();
                let status = unsafe {
                    rps3_inverse_dynamics_full(
                        &p,
                        a.as_ptr(),
                        a[3..].as_ptr(),
                        a[6..].as_ptr(),
                        &mut full,
                    )
                };
                assert_eq!(status, RPS3_OK);
                let (status, ours) = quantities(h, &full.force, &full.leg_rate);
                assert_eq!(status, RPS3_OK, "{name}: {s:?}");
                let model: Hydraulics = *with_table.hydraulics().unwrap();
                let want = model.evaluate(&full.force, &full.leg_rate);
                assert_eq!(
                    bits(&ours.to_array()),
                    bits(&want.to_array()),
                    "{name}: {s:?}"
                );
                let reference = rps3_reference::design_outputs(&with_table, &s)
                    .unwrap()
                    .hydraulics;
                for (k, (a, b)) in ours.to_array().iter().zip(reference.to_array()).enumerate() {
                    if b.is_nan() {
                        assert!(
                            a.is_nan() && h.supply_pressure.is_nan(),
                            "{name}: value {k}"
                        );
                        continue;
                    }
                    let err = (a - b).abs() / b.abs().max(1e-9);
                    assert!(
                        err <= 1e-9,
                        "{name}: {} = {a} vs reference {b}",
                        rps3_model::HYDRAULIC_NAMES[k]
                    );
                    worst = worst.max(err);
                }
                for side in ours.side {
                    sides[(side > 0.0) as usize] += 1;
                }
                n += 1;
            }
        }
    }
    assert!(
        sides[0] > 100 && sides[1] > 100,
        "both sides loaded: {sides:?}"
    );
    println!("hydraulics: {n} states, equal to Hydraulics::evaluate bit for bit, max relative difference to the reference {worst:e}; rod/cap side rows {sides:?}");
}

#[test]
fn hydraulic_quantities_statuses_and_formulas() {
    let h = cylinders();
    let (a_cap, a_ann) = (
        std::f64::consts::PI * 0.01 / 4.0,
        std::f64::consts::PI * (0.01 - 0.056f64.powi(2)) / 4.0,
    );
    let (status, out) = quantities(&h, &[8600.0, -4700.0, 0.0], &[0.02, -0.01, 0.0]);
    assert_eq!(status, RPS3_OK);
    let close = |a: f64, b: f64| (a - b).abs() <= 1e-12 * b.abs().max(1.0);
    assert!(close(out.pressure[0], (8600.0 + 3e5 * a_ann) / a_cap));
    assert!(close(out.pressure[1], (4700.0 + 3e5 * a_cap) / a_ann));
    assert_eq!(out.side, [1.0, -1.0, 1.0]);
    assert!(
        close(out.flow[0], a_cap * 0.02) && close(out.flow[1], a_ann * 0.01) && out.flow[2] == 0.0
    );
    assert_eq!(out.power, [8600.0 * 0.02, 4700.0 * 0.01, 0.0]);
    assert!(close(out.margin[0], 2.1e7 - out.pressure[0]));
    // NULL pointers, each one; nothing written.
    let (f, ld) = ([1.0; 3], [0.0; 3]);
    for k in 0..4 {
        let mut out = sentinel_hydraulics_out();
        let status = unsafe {
            rps3_hydraulic_quantities(
                if k == 0 { null() } else { &h },
                if k == 1 { null() } else { f.as_ptr() },
                if k == 2 { null() } else { ld.as_ptr() },
                if k == 3 { null_mut() } else { &mut out },
            )
        };
        assert_eq!(status, RPS3_ERR_NULL_POINTER, "NULL argument {k}");
        assert_eq!(
            bits(&out.to_array()),
            bits(&sentinel_hydraulics_out().to_array())
        );
    }
    // Non-finite inputs; overflowing results.
    for (f, ld, want) in [
        ([f64::NAN, 0.0, 0.0], [0.0; 3], RPS3_ERR_NON_FINITE_INPUT),
        (
            [0.0; 3],
            [0.0, f64::INFINITY, 0.0],
            RPS3_ERR_NON_FINITE_INPUT,
        ),
        ([0.0; 3], [0.0, 0.0, -f64::NAN], RPS3_ERR_NON_FINITE_INPUT),
        ([f64::MAX, 0.0, 0.0], [0.0; 3], RPS3_ERR_NON_FINITE_OUTPUT),
        (
            [1e300, 0.0, 0.0],
            [1e10, 0.0, 0.0],
            RPS3_ERR_NON_FINITE_OUTPUT,
        ),
        (
            [0.0, -1e300, 0.0],
            [0.0, -1e10, 0.0],
            RPS3_ERR_NON_FINITE_OUTPUT,
        ),
    ] {
        let (status, out) = quantities(&h, &f, &ld);
        assert_eq!(status, want, "{f:?} {ld:?}");
        assert_eq!(
            bits(&out.to_array()),
            bits(&sentinel_hydraulics_out().to_array())
        );
    }
    // Without a supply pressure the margins are NaN and the call succeeds.
    let none = rps3_hydraulics {
        supply_pressure: f64::NAN,
        ..h
    };
    let (status, out) = quantities(&none, &[8600.0, -4700.0, 0.0], &[0.02, -0.01, 0.0]);
    assert_eq!(status, RPS3_OK);
    assert!(out.margin.iter().all(|m| m.is_nan()));
    // The output may alias the inputs.
    let mut buf = [0.0f64; 15];
    buf[..3].copy_from_slice(&[8600.0, -4700.0, 0.0]);
    buf[3..6].copy_from_slice(&[0.02, -0.01, 0.0]);
    let status = unsafe {
        rps3_hydraulic_quantities(&h, buf.as_ptr(), buf[3..].as_ptr(), buf.as_mut_ptr().cast())
    };
    assert_eq!(status, RPS3_OK);
    assert_eq!(
        bits(&buf),
        bits(
            &quantities(&h, &[8600.0, -4700.0, 0.0], &[0.02, -0.01, 0.0])
                .1
                .to_array()
        )
    );
}

#[test]
fn hydraulic_batch_equals_single_calls() {
    let h = cylinders();
    let mut rng = SplitMix64::new(0xB47C_0012);
    let mut compared = 0;
    for trial in 0..40 {
        let n = 1 + (rng.next_u64() % 50) as usize;
        let mut forces: Vec<f64> = (0..3 * n).map(|_| rng.uniform(-2e4, 2e4)).collect();
        let rates: Vec<f64> = (0..3 * n).map(|_| rng.uniform(-0.1, 0.1)).collect();
        let bad = (trial % 2 == 1).then(|| (rng.next_u64() % n as u64) as usize);
        if let Some(k) = bad {
            forces[3 * k + 1] = f64::NAN;
        }
        let mut out = vec![sentinel_hydraulics_out(); n];
        let mut ff = usize::MAX;
        let status = unsafe {
            rps3_hydraulic_quantities_batch(
                &h,
                n,
                forces.as_ptr(),
                rates.as_ptr(),
                out.as_mut_ptr(),
                &mut ff,
            )
        };
        let done = bad.unwrap_or(n);
        assert_eq!(ff, done);
        assert_eq!(
            status,
            if bad.is_some() {
                RPS3_ERR_NON_FINITE_INPUT
            } else {
                RPS3_OK
            }
        );
        for i in 0..n {
            let f: [f64; 3] = forces[3 * i..3 * i + 3].try_into().unwrap();
            let ld: [f64; 3] = rates[3 * i..3 * i + 3].try_into().unwrap();
            if i < done {
                let (st, single) = quantities(&h, &f, &ld);
                assert_eq!(st, RPS3_OK);
                assert_eq!(
                    bits(&out[i].to_array()),
                    bits(&single.to_array()),
                    "row {i}"
                );
                compared += 1;
            } else {
                assert_eq!(
                    bits(&out[i].to_array()),
                    bits(&sentinel_hydraulics_out().to_array()),
                    "row {i}"
                );
            }
        }
    }
    assert!(compared > 300, "{compared}");
    // Argument errors: first_failed 0, nothing written.
    let (f, ld) = ([1.0; 6], [0.0; 6]);
    let mut out = [sentinel_hydraulics_out(); 2];
    let mut ff = usize::MAX;
    assert_eq!(
        unsafe { rps3_hydraulic_quantities_batch(&h, 0, null(), null(), null_mut(), &mut ff) },
        RPS3_OK
    );
    assert_eq!(ff, 0);
    let mut bad_h = h;
    bad_h.rod_diameter = 0.2;
    for (hp, fp, lp, op, n, want) in [
        (
            null(),
            f.as_ptr(),
            ld.as_ptr(),
            out.as_mut_ptr(),
            2,
            RPS3_ERR_NULL_POINTER,
        ),
        (
            &h as *const _,
            null(),
            ld.as_ptr(),
            out.as_mut_ptr(),
            2,
            RPS3_ERR_NULL_POINTER,
        ),
        (
            &h as *const _,
            f.as_ptr(),
            null(),
            out.as_mut_ptr(),
            2,
            RPS3_ERR_NULL_POINTER,
        ),
        (
            &h as *const _,
            f.as_ptr(),
            ld.as_ptr(),
            null_mut(),
            2,
            RPS3_ERR_NULL_POINTER,
        ),
        (
            &bad_h as *const _,
            f.as_ptr(),
            ld.as_ptr(),
            out.as_mut_ptr(),
            2,
            RPS3_ERR_INVALID_PARAMS,
        ),
        (
            &h as *const _,
            f.as_ptr(),
            ld.as_ptr(),
            out.as_mut_ptr(),
            usize::MAX / 64,
            RPS3_ERR_BAD_ARGUMENT,
        ),
    ] {
        ff = usize::MAX;
        let status = unsafe { rps3_hydraulic_quantities_batch(hp, n, fp, lp, op, &mut ff) };
        assert_eq!((status, ff), (want, 0));
    }
    assert_eq!(
        bits(&out[0].to_array()),
        bits(&sentinel_hydraulics_out().to_array())
    );
    // Outputs overlapping an input are refused.
    let mut buf = [0.5f64; 40];
    let copy = buf;
    let status = unsafe {
        rps3_hydraulic_quantities_batch(
            &h,
            2,
            f.as_ptr(),
            buf[20..].as_ptr(),
            buf.as_mut_ptr().cast(),
            &mut ff,
        )
    };
    assert_eq!((status, ff), (RPS3_ERR_BAD_ARGUMENT, 0));
    assert_eq!(bits(&buf), bits(&copy));
}

#[test]
fn the_header_declares_the_design_functions() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("include")
        .join("rps3.h");
    let header = std::fs::read_to_string(&path).unwrap();
    for decl in [
        "int rps3_joint_reactions(const struct rps3_params *p,",
        "int rps3_joint_reactions_batch(",
        "int rps3_joint_reactions_explain(",
        "int rps3_hydraulics_load(",
        "int rps3_hydraulics_validate(",
        "int rps3_hydraulic_quantities(",
        "int rps3_hydraulic_quantities_batch(",
        "#define RPS3_ERR_NO_HYDRAULICS 12",
        "typedef struct rps3_reactions {",
        "double f_s[3][3];",
        "typedef struct rps3_hydraulics {",
        "typedef struct rps3_hydraulic_output {",
        "must not add the\n * leg masses again",
    ] {
        assert!(header.contains(decl), "{} lacks `{decl}`", path.display());
    }
}
