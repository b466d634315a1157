//! The workspace limits of MODEL.md section 14 through the FMUs' C ABI: the limits are
//! parameters, a state outside them is refused with `fmi2Discard` naming the limit (never
//! absurd outputs, never `fmi2Error`), a discarded step keeps the last communication point
//! and can be rolled back with a saved FMU state.
//!
//! A module of the `abi` test crate, so that `.ci/sanitize.sh` runs it under valgrind too.
//! Run with `--nocapture` to see the measured numbers.

use std::ffi::c_int;

use crate::common::*;
use rps3_fmu::FmuKind::{Forward, Inverse};
use rps3_model::{home_pose, Params, State, LIMIT_NAMES, PAPER_FLAT, PAPER_LIMITS, STATE_NAMES};

const INF: f64 = f64::INFINITY;

/// The limit names as `&str`s, for `Inst::set`.
fn limit_names() -> Vec<&'static str> {
    LIMIT_NAMES.to_vec()
}

/// What the check of MODEL.md section 14 must say about the pose `q` with the paper robot
/// and the limits `l`: `None` if inside, otherwise fragments of the message naming the
/// first limit passed (in the documented order: z, beta, gamma, each leg, the ratio).
/// Worked out here from the position kinematics (`home_pose`) and the limits, not with
/// the engines' check. `Err` for a pose within 1e-9 of a bound (too close to call).
fn expected_refusal(l: &[f64; 12], q: &[f64; 3]) -> Result<Option<Vec<String>>, ()> {
    let k = home_pose(&PAPER_FLAT, q);
    let det_home = home_pose(&PAPER_FLAT, &[l[8], l[9], l[10]]).det_ja;
    let ratio = k.det_ja / det_home;
    let near = |v: f64, b: f64| b.is_finite() && (v - b).abs() < 1e-9;
    for (c, name, unit) in [(0, "z", "m"), (1, "beta", "rad"), (2, "gamma", "rad")] {
        let (lo, hi) = (l[2 + 2 * c], l[3 + 2 * c]);
        if near(q[c], lo) || near(q[c], hi) {
            return Err(());
        }
        if q[c] < lo {
            return Ok(Some(vec![format!(
                "{name} = {} {unit} is below limits.{name} min {lo} {unit}",
                q[c]
            )]));
        }
        if q[c] > hi {
            return Ok(Some(vec![format!(
                "{name} = {} {unit} is above limits.{name} max {hi} {unit}",
                q[c]
            )]));
        }
    }
    let (lo, hi) = (l[0], l[1]);
    for (i, len) in k.leg_len.iter().enumerate() {
        if near(*len, lo) || near(*len, hi) {
            return Err(());
        }
        let leg = format!("leg {} length ", i + 1);
        if *len < lo {
            return Ok(Some(vec![
                leg,
                format!(" m is below limits.leg_length min {lo} m"),
            ]));
        }
        if *len > hi {
            return Ok(Some(vec![
                leg,
                format!(" m is above limits.leg_length max {hi} m"),
            ]));
        }
    }
    if near(ratio, l[11]) {
        return Err(());
    }
    if ratio < l[11] {
        return Ok(Some(vec![
            "det JA / det JA(home) = ".into(),
            format!(" is below limits.det_ja_ratio {}", l[11]),
        ]));
    }
    Ok(None)
}

/// The key of a refusal, for counting (`limits.leg_length` and so on).
fn key_of(needles: &[String]) -> String {
    let text = needles.join(" ");
    [
        "limits.leg_length",
        "limits.z",
        "limits.beta",
        "limits.gamma",
        "limits.det_ja_ratio",
    ]
    .into_iter()
    .find(|k| text.contains(&format!("{k} ")))
    .unwrap_or("?")
    .to_string()
}

fn contains_all(message: &str, needles: &[String]) -> bool {
    needles.iter().all(|n| message.contains(n.as_str()))
}

/// An inverse FMU in input mode (trajectory = 0) with the limits `l`.
fn inverse_input_mode(l: &[f64; 12]) -> Inst {
    let i = Inst::new(Inverse);
    let a = api();
    unsafe {
        assert_eq!((a.setup_experiment)(i.c, 0, 0.0, 0.0, 0, 0.0), St::Ok);
        assert_eq!((a.enter_init)(i.c), St::Ok);
        assert_eq!(
            (a.set_integer)(i.c, [i.vr("trajectory")].as_ptr(), 1, [0 as c_int].as_ptr()),
            St::Ok
        );
    }
    assert_eq!(i.set(&limit_names(), l), St::Ok, "{}", i.log.dump());
    unsafe { assert_eq!((a.exit_init)(i.c), St::Ok, "{}", i.log.dump()) };
    i
}

fn reference_outputs(p: &Params, s: &State) -> Vec<f64> {
    let o = rps3_reference::inverse_dynamics(p, s)
        .unwrap_or_else(|e| panic!("the reference refuses {s:?}: {e}"));
    let mut v = o.force.to_vec();
    v.extend(o.leg_len);
    v.extend(o.leg_rate);
    v.extend([o.x, o.y, o.det_ja]);
    v
}

#[derive(Default, Debug)]
struct ScanResult {
    accepted: usize,
    refused: std::collections::BTreeMap<String, usize>,
    too_close_to_call: usize,
    max_rel_err: f64,
}

/// Drives the inverse FMU in input mode through the poses `path` (with fixed rates and
/// accelerations): each one through fmi2GetReal and through fmi2DoStep.
fn scan(l: &[f64; 12], path: &[[f64; 3]]) -> ScanResult {
    let p = Params::from_arrays(&PAPER_FLAT, l).expect("valid limits");
    let i = inverse_input_mode(l);
    let mut r = ScanResult::default();
    let mut last_valid: Option<Vec<f64>> = None;
    for q in path {
        let s = State {
            q: *q,
            qd: [-0.05, 0.02, -0.01],
            qdd: [0.1, -0.2, 0.05],
        };
        let Ok(expected) = expected_refusal(l, q) else {
            r.too_close_to_call += 1;
            continue;
        };
        assert_eq!(i.set(&STATE_NAMES, &s.to_array()), St::Ok);
        let errors = i.log.count("logStatusError");
        let (st, got) = i.try_get(&INVERSE_OUTPUTS);
        match &expected {
            None => {
                assert_eq!(st, St::Ok, "q = {q:?} is inside: {}", i.log.dump());
                let want = reference_outputs(&p, &s);
                for (k, (g, w)) in got.iter().zip(&want).enumerate() {
                    let rel = (g - w).abs() / w.abs().max(1.0);
                    assert!(
                        rel <= 1e-9,
                        "q = {q:?}, {}: FMU {g} vs reference {w}",
                        INVERSE_OUTPUTS[k]
                    );
                    r.max_rel_err = r.max_rel_err.max(rel);
                }
                last_valid = Some(got);
                r.accepted += 1;
            }
            Some(needles) => {
                assert_eq!(
                    st,
                    St::Discard,
                    "q = {q:?} is outside ({needles:?}): {}",
                    i.log.dump()
                );
                let msg = i.last("logStatusDiscard").expect("a discard is logged");
                assert!(
                    msg.starts_with("fmi2GetReal: ") && contains_all(&msg, needles),
                    "q = {q:?}: expected {needles:?} in {msg:?}"
                );
                assert!(
                    msg.contains("the outputs keep their last valid values"),
                    "{msg}"
                );
                // No forces of the refused state: the last valid values, bit for bit.
                let kept = last_valid.clone().unwrap_or_else(|| got.clone());
                assert_eq!(
                    got.iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
                    kept.iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
                    "q = {q:?}"
                );
                assert!(got.iter().all(|v| v.is_finite()));
                *r.refused.entry(key_of(needles)).or_default() += 1;
            }
        }
        // The same verdict from fmi2DoStep, which holds the inputs over the step.
        let t = i.last_successful_time();
        let saved = i.save();
        let st = i.step(t, 0.01);
        match &expected {
            None => assert_eq!(st, St::Ok, "q = {q:?}: {}", i.log.dump()),
            Some(needles) => {
                assert_eq!(st, St::Discard, "q = {q:?}: {}", i.log.dump());
                let msg = i.last("logStatusDiscard").unwrap();
                assert!(
                    msg.starts_with("fmi2DoStep: the step from ") && contains_all(&msg, needles),
                    "{msg}"
                );
                assert_eq!(
                    i.last_successful_time(),
                    t,
                    "a discarded step keeps the time"
                );
                assert!(
                    i.terminated(),
                    "after a discarded step the slave asks to terminate"
                );
                i.restore(saved);
            }
        }
        i.free_state(saved);
        assert_eq!(
            i.log.count("logStatusError"),
            errors,
            "a refused state is no error: {}",
            i.log.dump()
        );
    }
    r
}

/// Input mode: a scan in beta through the singularity (det JA changes sign near beta = 0.245
/// rad at z = 0.516 m, with every leg inside [0.30, 0.60] m), and one in z down to z = 0
/// (below the leg-length limit; with the leg-length limit relaxed, through z limits, the
/// ratio and the sign change of det JA near z = 0.062 m).
#[test]
fn an_input_mode_scan_through_the_singularity_and_down_to_z0_refuses_exactly_the_states_outside() {
    let beta_path: Vec<[f64; 3]> = (0..200)
        .map(|k| [0.516, (k as f64 + 0.5) * 0.002, 0.0])
        .collect();
    let mut z_path: Vec<[f64; 3]> = (0..517)
        .map(|k| [0.5165 - k as f64 * 0.001, 0.0, 0.0])
        .collect();
    z_path.push([0.0, 0.0, 0.0]);

    let paper_beta = scan(&PAPER_LIMITS, &beta_path);
    let paper_z = scan(&PAPER_LIMITS, &z_path);
    let mut relaxed = PAPER_LIMITS;
    relaxed[0] = 0.001; // limits.leg_length[1]
    relaxed[2] = 0.02; // limits.z[1]
    let relaxed_z = scan(&relaxed, &z_path);
    for (what, r) in [
        ("paper limits, beta 0..0.4 rad", &paper_beta),
        ("paper limits, z 0.5165..0 m", &paper_z),
        (
            "leg_length [0.001, 0.6] m, z >= 0.02 m, z 0.5165..0 m",
            &relaxed_z,
        ),
    ] {
        println!("scan ({what}): {} accepted (max rel. error vs reference {:.2e}), refused {:?}, {} too close to a bound to call", r.accepted, r.max_rel_err, r.refused, r.too_close_to_call);
        assert!(r.accepted > 50 && r.too_close_to_call == 0, "{what}: {r:?}");
    }
    // Each scan meets the limits it is meant to: the singularity is refused by the ratio,
    // before and after the sign change of det JA.
    assert!(
        paper_beta.refused["limits.det_ja_ratio"] >= 15
            && paper_beta.refused["limits.leg_length"] >= 50,
        "{paper_beta:?}"
    );
    assert_eq!(
        paper_z.refused.keys().collect::<Vec<_>>(),
        ["limits.leg_length"],
        "{paper_z:?}"
    );
    for key in ["limits.leg_length", "limits.z", "limits.det_ja_ratio"] {
        assert!(
            relaxed_z.refused.get(key).is_some_and(|n| *n > 0),
            "{key}: {relaxed_z:?}"
        );
    }
}

/// Trajectory mode: a built-in trajectory that tilts into the singularity (beta amplitude
/// 0.3 rad) is followed while inside and discarded at the first communication point outside.
#[test]
fn trajectory_mode_is_discarded_at_the_first_state_outside_and_rolls_back() {
    let i = Inst::new(Inverse);
    let a = api();
    unsafe {
        assert_eq!((a.setup_experiment)(i.c, 0, 0.0, 0.0, 0, 0.0), St::Ok);
        assert_eq!((a.enter_init)(i.c), St::Ok);
    }
    assert_eq!(
        i.set(
            &["paper.beta_amplitude", "paper.gamma_amplitude"],
            &[0.3, 0.0]
        ),
        St::Ok
    );
    unsafe { assert_eq!((a.exit_init)(i.c), St::Ok, "{}", i.log.dump()) };
    let p = Params::paper();
    let traj = rps3_model::PaperTrajectory {
        beta_amplitude: 0.3,
        gamma_amplitude: 0.0,
        ..Default::default()
    };
    let h = 0.01;
    let mut k = 0;
    let discarded_at = loop {
        let t = k as f64 * h;
        let saved = i.save();
        let st = i.step(t, h);
        let next = traj.state(t + h);
        match expected_refusal(&PAPER_LIMITS, &next.q).expect("not on a bound") {
            None => {
                assert_eq!(st, St::Ok, "t = {}: {}", t + h, i.log.dump());
                let want = reference_outputs(&p, &next);
                let got = i.get(&INVERSE_OUTPUTS);
                for (g, w) in got.iter().zip(&want) {
                    assert!(
                        (g - w).abs() <= 1e-9 * w.abs().max(1.0),
                        "t = {}: {g} vs {w}",
                        t + h
                    );
                }
            }
            Some(needles) => {
                assert_eq!(st, St::Discard, "t = {}: {}", t + h, i.log.dump());
                let msg = i.last("logStatusDiscard").unwrap();
                assert!(
                    contains_all(&msg, &needles)
                        && msg.contains("the built-in trajectory (trajectory = 1)"),
                    "{msg}"
                );
                assert_eq!(i.last_successful_time(), t);
                // In StepFailed the outputs are those of the last communication point.
                let (st, got) = i.try_get(&INVERSE_OUTPUTS);
                assert_eq!(st, St::Ok);
                let want = reference_outputs(&p, &traj.state(t));
                assert!(got
                    .iter()
                    .zip(&want)
                    .all(|(g, w)| (g - w).abs() <= 1e-9 * w.abs().max(1.0)));
                i.restore(saved);
                i.free_state(saved);
                break t;
            }
        }
        i.free_state(saved);
        k += 1;
        assert!(
            k < 200,
            "the trajectory reaches beta = 0.3 rad by t = 1.6 s"
        );
    };
    println!("trajectory mode, beta = 0.3 sin t: discarded at the step from t = {discarded_at} s (beta = {:.4} rad)", traj.state(discarded_at + h).q[1]);
    assert!(discarded_at > 0.5 && discarded_at < 1.0, "{discarded_at}");
    // Rolled back: a shorter step inside the workspace is taken.
    assert_eq!(i.step(discarded_at, h / 100.0), St::Ok, "{}", i.log.dump());
    assert_eq!(i.log.count("logStatusError"), 0, "{}", i.log.dump());
}

#[test]
fn the_limits_are_parameters_with_the_builds_values_and_are_validated() {
    let a = api();
    for kind in [Inverse, Forward] {
        let i = Inst::new(kind);
        i.init();
        let got = i.get(&limit_names());
        assert_eq!(got.map_bits(), PAPER_LIMITS.to_vec().map_bits(), "{kind:?}");
    }
    // Bounds may be -INF / INF for z, beta, gamma; NaN nowhere, INF not for leg lengths.
    let i = Inst::new(Inverse);
    unsafe { assert_eq!((a.enter_init)(i.c), St::Ok) };
    assert_eq!(
        i.set(
            &["limits.z[1]", "limits.z[2]", "limits.gamma[1]"],
            &[-INF, INF, -INF]
        ),
        St::Ok
    );
    assert_eq!(i.set(&["limits.leg_length[2]"], &[INF]), St::Error);
    assert!(
        i.log.contains(
            "logStatusError",
            "limits.leg_length[2] = inf: expected a finite number"
        ),
        "{}",
        i.log.dump()
    );
    unsafe { assert_eq!((a.reset)(i.c), St::Ok) };
    unsafe { assert_eq!((a.enter_init)(i.c), St::Ok) };
    assert_eq!(i.set(&["limits.beta[2]"], &[f64::NAN]), St::Error);
    assert!(i.log.contains(
        "logStatusError",
        "limits.beta[2] = NaN: expected a number (-INF or INF for no bound)"
    ));
    // Unsound limits are refused at the end of initialization, each named.
    unsafe { assert_eq!((a.reset)(i.c), St::Ok) };
    unsafe { assert_eq!((a.enter_init)(i.c), St::Ok) };
    assert_eq!(
        i.set(
            &[
                "limits.leg_length[1]",
                "limits.leg_length[2]",
                "limits.det_ja_ratio"
            ],
            &[0.5, 0.4, 1.5]
        ),
        St::Ok
    );
    unsafe { assert_eq!((a.exit_init)(i.c), St::Error) };
    assert!(
        i.log.contains(
            "logStatusError",
            "limits.leg_length[2] = 0.4: expected > limits.leg_length[1] = 0.5"
        ),
        "{}",
        i.log.dump()
    );
    assert!(
        i.log.contains(
            "logStatusError",
            "limits.det_ja_ratio = 1.5: expected a ratio in (0, 1]"
        ),
        "{}",
        i.log.dump()
    );
    // A home pose outside its own limits.
    unsafe { assert_eq!((a.reset)(i.c), St::Ok) };
    unsafe { assert_eq!((a.enter_init)(i.c), St::Ok) };
    assert_eq!(i.set(&["limits.home[1]"], &[0.3]), St::Ok);
    unsafe { assert_eq!((a.exit_init)(i.c), St::Error) };
    assert!(
        i.log.contains("logStatusError", "limits.home"),
        "{}",
        i.log.dump()
    );

    // Narrower coordinate limits act at once: the paper trajectory has |beta| up to 0.03.
    let j = Inst::new(Inverse);
    unsafe { assert_eq!((a.enter_init)(j.c), St::Ok) };
    assert_eq!(
        j.set(&["limits.beta[1]", "limits.beta[2]"], &[-0.01, 0.01]),
        St::Ok
    );
    unsafe { assert_eq!((a.exit_init)(j.c), St::Ok) };
    let mut t = 0.0;
    while j.step(t, 0.001) == St::Ok {
        t = j.last_successful_time();
        assert!(t < 1.0);
    }
    let msg = j.last("logStatusDiscard").unwrap();
    assert!(
        msg.contains("rad is above limits.beta max 0.01 rad"),
        "{msg}"
    );
    assert!(
        0.03 * t.sin() <= 0.01 && 0.03 * (t + 0.001).sin() > 0.01,
        "discarded at the first step past beta = 0.01: t = {t}"
    );
}

trait Bits {
    fn map_bits(&self) -> Vec<u64>;
}
impl Bits for Vec<f64> {
    fn map_bits(&self) -> Vec<u64> {
        self.iter().map(|v| v.to_bits()).collect()
    }
}

/// A start state, or a built-in trajectory at the start time, outside the workspace: the
/// run cannot start, an error naming the limit.
#[test]
fn a_start_outside_the_workspace_is_an_error_at_the_end_of_initialization() {
    let a = api();
    let f = Inst::new(Forward);
    unsafe { assert_eq!((a.enter_init)(f.c), St::Ok) };
    assert_eq!(f.set(&["z_start"], &[0.3]), St::Ok);
    // Read in initialization mode: the start state is refused, a discard (not an error).
    let (st, z) = f.try_get(&["z", "detJA"]);
    assert_eq!(st, St::Discard, "{}", f.log.dump());
    assert!(z.iter().all(|v| v.is_finite()));
    unsafe { assert_eq!((a.exit_init)(f.c), St::Error) };
    assert!(f.log.contains("logStatusError", "the start state (z_start .. gammad_start) = [0.3, 0.0, 0.0, 0.0, 0.0, 0.0] is refused: leg 1 length"), "{}", f.log.dump());
    assert!(f
        .log
        .contains("logStatusError", "m is below limits.leg_length min 0.3 m"));

    let i = Inst::new(Inverse);
    unsafe { assert_eq!((a.enter_init)(i.c), St::Ok) };
    assert_eq!(i.set(&["paper.z0"], &[0.35]), St::Ok);
    unsafe { assert_eq!((a.exit_init)(i.c), St::Error) };
    assert!(
        i.log.contains(
            "logStatusError",
            "fmi2ExitInitializationMode: the run cannot start: at t = 0 s the built-in trajectory"
        ),
        "{}",
        i.log.dump()
    );
    assert!(i
        .log
        .contains("logStatusError", "is below limits.leg_length min 0.3 m"));

    // Input mode: the inputs may still change, so initialization ends; reading the refused
    // motion is a discard, with the outputs at the home pose at rest as the last valid ones.
    let j = Inst::new(Inverse);
    unsafe {
        assert_eq!((a.enter_init)(j.c), St::Ok);
        assert_eq!(
            (a.set_integer)(j.c, [j.vr("trajectory")].as_ptr(), 1, [0 as c_int].as_ptr()),
            St::Ok
        );
    }
    assert_eq!(j.set(&["z"], &[0.3]), St::Ok);
    unsafe { assert_eq!((a.exit_init)(j.c), St::Ok, "{}", j.log.dump()) };
    let (st, got) = j.try_get(&INVERSE_OUTPUTS);
    assert_eq!(st, St::Discard);
    let home = reference_outputs(&Params::paper(), &State::nominal());
    assert!(
        got.iter()
            .zip(&home)
            .all(|(g, w)| (g - w).abs() <= 1e-9 * w.abs().max(1.0)),
        "{got:?}"
    );
}

/// The forward FMU pushed by a force difference between legs 2 and 3 tilts towards the
/// singularity near beta = 0.245 rad: the step that would leave the workspace is discarded
/// while every output so far is inside the limits, and a saved FMU state lets the run go on.
#[test]
fn a_forward_run_driven_into_the_singularity_is_discarded_then_rolled_back_and_continued() {
    let i = Inst::new(Forward);
    i.init();
    let hold = i.get(&["F1", "F2", "F3"]);
    let det_home = i.get(&["detJA"])[0];
    let push = [hold[0], hold[1] + 500.0, hold[2] - 500.0];
    assert_eq!(i.set(&["F1", "F2", "F3"], &push), St::Ok);
    let h = 0.01;
    let mut saved = Vec::new();
    let mut last = i.get(&FORWARD_OUTPUTS);
    let mut t = 0.0;
    loop {
        saved.push((t, i.save()));
        let st = i.step(t, h);
        if st == St::Discard {
            break;
        }
        assert_eq!(st, St::Ok, "{}", i.log.dump());
        t = i.last_successful_time();
        last = i.get(&FORWARD_OUTPUTS);
        let out = |n: &str| last[FORWARD_OUTPUTS.iter().position(|m| *m == n).unwrap()];
        assert!(last.iter().all(|v| v.is_finite()));
        assert!(out("detJA") / det_home >= 0.05, "t = {t}: {last:?}");
        for leg in ["L1", "L2", "L3"] {
            assert!(
                (0.3..=0.6).contains(&out(leg)),
                "t = {t}: {leg} = {}",
                out(leg)
            );
        }
        for acc in ["zdd", "betadd", "gammadd"] {
            assert!(out(acc).abs() < 50.0, "t = {t}: {acc} = {}", out(acc));
        }
        assert!(t < 5.0, "the push must reach the singularity");
    }
    let msg = i.last("logStatusDiscard").expect("the discard is logged");
    assert!(msg.contains("is below limits.det_ja_ratio 0.05 (near a singular pose or on another assembly branch)"), "{msg}");
    assert!(
        msg.contains("RK4 stage") || msg.contains("the state the step ends in"),
        "{msg}"
    );
    assert_eq!(i.last_successful_time(), t);
    assert!(i.terminated());
    // The state of the last communication point is kept: the same outputs, bit for bit.
    let (st, kept) = i.try_get(&FORWARD_OUTPUTS);
    assert_eq!(st, St::Ok);
    assert_eq!(kept.map_bits(), last.map_bits());
    let o = |n: &str| last[FORWARD_OUTPUTS.iter().position(|m| *m == n).unwrap()];
    println!(
        "forward run pushed by +-500 N on legs 2 and 3: fmi2Discard on the step from t = {t} s; last outputs: z = {:.5} m, beta = {:.5} rad, gamma = {:.5} rad, betad = {:.4} rad/s, L = [{:.4}, {:.4}, {:.4}] m, det JA / det JA(home) = {:.4}; {msg}",
        o("z"), o("beta"), o("gamma"), o("betad"), o("L1"), o("L2"), o("L3"), o("detJA") / det_home
    );
    assert_eq!(i.log.count("logStatusError"), 0, "{}", i.log.dump());

    // Roll back to t = 0.5 s and pull the other way (harder: the tilt is open-loop
    // unstable and already under way): the run goes on.
    let (t_back, state) = saved[50];
    i.restore(state);
    assert_eq!(i.last_successful_time(), t_back);
    assert!(!i.terminated());
    let pull = [hold[0], hold[1] - 3000.0, hold[2] + 3000.0];
    assert_eq!(i.set(&["F1", "F2", "F3"], &pull), St::Ok);
    let beta_back = i.get(&["beta"])[0];
    for k in 0..50 {
        assert_eq!(i.step(t_back + k as f64 * h, h), St::Ok, "{}", i.log.dump());
    }
    let beta_after = i.get(&["beta"])[0];
    println!("rolled back to t = {t_back} s (beta = {beta_back:.5} rad), pulled for 0.5 s: beta = {beta_after:.5} rad");
    assert!(
        beta_after < beta_back,
        "the pull turns the tilt back: {beta_back} -> {beta_after}"
    );
    for (_, s) in saved {
        i.free_state(s);
    }
}

/// Two checked states on either side of the singular pose: a single RK4 step of 0.1 s
/// from beta = 0.165 rad at 1 rad/s has its middle stages near beta = 0.215 rad (ratio
/// above 0.05) and its last stage beyond beta = 0.245 rad, where det JA has the other sign;
/// that stage state is refused by its negative ratio.
#[test]
fn a_jump_across_the_singularity_between_two_checked_states_is_caught() {
    let a = api();
    let i = Inst::new(Forward);
    unsafe { assert_eq!((a.enter_init)(i.c), St::Ok) };
    assert_eq!(
        i.set(
            &["beta_start", "betad_start", "integrator_step"],
            &[0.165, 1.0, 0.1]
        ),
        St::Ok
    );
    unsafe { assert_eq!((a.exit_init)(i.c), St::Ok, "{}", i.log.dump()) };
    assert_eq!(i.step(0.0, 0.1), St::Discard, "{}", i.log.dump());
    let msg = i.last("logStatusDiscard").unwrap();
    assert!(
        msg.contains("RK4 stage 4") && msg.contains("det JA / det JA(home) = -"),
        "{msg}"
    );
    assert!(msg.contains("is below limits.det_ja_ratio 0.05"), "{msg}");
    println!("{msg}");
}

/// Forces of 1e300 N: the step is discarded with a reason, never NaN outputs, no error.
#[test]
fn a_runaway_state_is_discarded_with_a_reason_never_nan_outputs() {
    let i = Inst::new(Forward);
    i.init();
    assert_eq!(i.set(&["F1", "F2", "F3"], &[1e300, -1e300, 1e300]), St::Ok);
    assert_eq!(i.step(0.0, 0.1), St::Discard, "{}", i.log.dump());
    assert!(
        i.last("logStatusDiscard")
            .unwrap()
            .starts_with("fmi2DoStep: the step from 0 s by 0.1 s is discarded: at t = "),
        "{}",
        i.log.dump()
    );
    let (st, out) = i.try_get(&FORWARD_OUTPUTS);
    assert!(matches!(st, St::Ok | St::Discard), "{st:?}");
    assert!(out.iter().all(|v| v.is_finite()), "{out:?}");
    assert_eq!(i.log.count("logStatusError"), 0, "{}", i.log.dump());
}

/// The forward FMU's default experiment (DefaultExperiment 0..5 s by 0.01 s, every
/// parameter and input at its start value): it starts at rest at the home pose and its
/// force inputs start at the holding forces, so it stays there.
#[test]
fn the_forward_default_experiment_stays_at_rest_at_home() {
    let xml = rps3_fmu::model_description(Forward, &Params::paper());
    assert!(
        xml.contains(r#"<DefaultExperiment startTime="0.0" stopTime="5.0" stepSize="0.01"/>"#),
        "{xml}"
    );
    let i = Inst::new(Forward);
    i.init();
    for k in 0..500 {
        assert_eq!(i.step(k as f64 * 0.01, 0.01), St::Ok, "{}", i.log.dump());
    }
    let x = i.get(&["z", "beta", "gamma", "zd", "betad", "gammad"]);
    let home = [0.516, 0.0, 0.0, 0.0, 0.0, 0.0];
    let dev = x
        .iter()
        .zip(home)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    println!("forward default experiment: state at t = 5 s {x:?}, largest deviation from home at rest {dev:.2e}");
    assert!(dev < 1e-6, "{x:?}");
}
