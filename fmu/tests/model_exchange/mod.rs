//! Model Exchange through the C ABI: the forward FMU's continuous states z .. gammad with
//! derivatives (qd, qdd) against rps3-reference, an RK4 of the test over fmi2SetTime /
//! fmi2SetContinuousStates / fmi2GetDerivatives equal to the co-simulation FMU's RK4, states
//! outside the workspace refused (fmi2Discard from fmi2GetDerivatives, terminateSimulation
//! from fmi2CompletedIntegratorStep), the inverse FMU without states, the two state machines
//! kept apart, derivatives with respect to the states, and FMU states.
//!
//! A module of the `abi` test crate, so that `.ci/sanitize.sh` runs it under valgrind too.

use std::ffi::c_int;

use crate::common::*;
use rps3_fmu::fmi2::Fmi2EventInfo;
use rps3_fmu::FmuKind::{Forward, Inverse};
use rps3_model::{paper_state, Params, STATE_NAMES};

/// Instantiated -> ContinuousTimeMode at t0, with `set` applied in initialization mode.
fn to_continuous_time(i: &Inst, t0: f64, set: &[(&str, f64)]) {
    let a = api();
    unsafe {
        assert_eq!((a.setup_experiment)(i.c, 0, 0.0, t0, 0, 0.0), St::Ok);
        assert_eq!((a.enter_init)(i.c), St::Ok);
    }
    for (n, v) in set {
        assert_eq!(i.set(&[n], &[*v]), St::Ok, "{}", i.log.dump());
    }
    unsafe {
        assert_eq!((a.exit_init)(i.c), St::Ok, "{}", i.log.dump());
        let mut info = Fmi2EventInfo {
            new_discrete_states_needed: 1,
            terminate_simulation: 1,
            nominals_of_continuous_states_changed: 1,
            values_of_continuous_states_changed: 1,
            next_event_time_defined: 1,
            next_event_time: -1.0,
        };
        assert_eq!((a.new_discrete_states)(i.c, &mut info), St::Ok);
        assert_eq!(
            (info.new_discrete_states_needed, info.terminate_simulation, info.next_event_time_defined),
            (0, 0, 0)
        );
        assert_eq!((a.enter_continuous_time_mode)(i.c), St::Ok);
    }
}

fn states(i: &Inst) -> [f64; 6] {
    let mut x = [f64::NAN; 6];
    assert_eq!(unsafe { (api().get_continuous_states)(i.c, x.as_mut_ptr(), 6) }, St::Ok, "{}", i.log.dump());
    x
}

fn derivatives(i: &Inst) -> (St, [f64; 6]) {
    let mut dx = [f64::NAN; 6];
    let st = unsafe { (api().get_derivatives)(i.c, dx.as_mut_ptr(), 6) };
    (st, dx)
}

fn set_states(i: &Inst, x: &[f64; 6]) {
    assert_eq!(unsafe { (api().set_continuous_states)(i.c, x.as_ptr(), 6) }, St::Ok, "{}", i.log.dump());
}

fn set_time(i: &Inst, t: f64) {
    assert_eq!(unsafe { (api().set_time)(i.c, t) }, St::Ok, "{}", i.log.dump());
}

fn rel(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x - y).abs() / y.abs().max(1.0)).fold(0.0, f64::max)
}

/// The state derivative is (qd, qdd) of the reference's forward dynamics, with the force and
/// wrench inputs; the start state is the start parameters'; outputs and der(*) agree.
#[test]
fn the_forward_fmu_s_state_derivative_is_the_forward_dynamics() {
    let p = Params::paper();
    let i = Inst::model_exchange(Forward);
    to_continuous_time(&i, 0.0, &[("z_start", 0.5), ("gammad_start", 0.02)]);
    assert_eq!(states(&i), [0.5, 0.0, 0.0, 0.0, 0.0, 0.02]);
    let mut nominal = [0.0; 6];
    assert_eq!(unsafe { (api().get_nominals)(i.c, nominal.as_mut_ptr(), 6) }, St::Ok);
    assert_eq!(nominal, [1.0; 6]);
    let mut worst: f64 = 0.0;
    for k in 0..20 {
        let s = paper_state(0.3 * k as f64);
        let x = [s.q[0], s.q[1], s.q[2], s.qd[0], s.qd[1], s.qd[2]];
        let f = [8500.0 + 10.0 * k as f64, 4700.0, 4800.0 - 5.0 * k as f64];
        let w = [0.0, 0.0, -50.0 * k as f64, 0.0, 3.0 * k as f64, 0.0];
        set_time(&i, 0.1 * k as f64);
        set_states(&i, &x);
        assert_eq!(i.set(&["F1", "F2", "F3"], &f), St::Ok);
        assert_eq!(i.set(&rps3_fmu::variables::WRENCH_NAMES, &w), St::Ok);
        let (st, dx) = derivatives(&i);
        assert_eq!(st, St::Ok, "{}", i.log.dump());
        let mut file = p.get().clone();
        file.platform.external_force[2] += w[2];
        file.platform.external_torque[1] += w[4];
        let loaded = Params::new(file).unwrap();
        let qdd = rps3_reference::forward_dynamics(&loaded, &s.q, &s.qd, &f).unwrap().qdd;
        let want = [s.qd[0], s.qd[1], s.qd[2], qdd[0], qdd[1], qdd[2]];
        worst = worst.max(rel(&dx, &want));
        assert!(rel(&dx, &want) <= 1e-9, "{dx:?} vs {want:?}");
        let der: Vec<&str> = vec!["der(z)", "der(beta)", "der(gamma)", "der(zd)", "der(betad)", "der(gammad)"];
        assert_eq!(i.get(&der), dx.to_vec());
        assert_eq!(i.get(&STATE_NAMES[3..]), dx.to_vec());
        assert_eq!(i.get(&STATE_NAMES[..6]), x.to_vec());
    }
    println!("forward FMU, Model Exchange: fmi2GetDerivatives vs rps3_reference::forward_dynamics: max rel. diff {worst:.3e}");
}

/// RK4 written here over the Model Exchange calls equals the co-simulation FMU's RK4 (the
/// same sub-steps) over 1 s of a pushed platform.
#[test]
fn model_exchange_integrated_by_rk4_equals_co_simulation() {
    let start = [("z_start", 0.516), ("gamma_start", 0.0)];
    let me = Inst::model_exchange(Forward);
    to_continuous_time(&me, 0.0, &start);
    let cs = Inst::new(Forward);
    let a = api();
    unsafe {
        assert_eq!((a.setup_experiment)(cs.c, 0, 0.0, 0.0, 0, 0.0), St::Ok);
        assert_eq!((a.enter_init)(cs.c), St::Ok);
    }
    for (n, v) in start {
        assert_eq!(cs.set(&[n], &[v]), St::Ok);
    }
    unsafe { assert_eq!((a.exit_init)(cs.c), St::Ok) };
    let f = [8540.0, 4780.0, 4775.0];
    for i in [&me, &cs] {
        assert_eq!(i.set(&["F1", "F2", "F3"], &f), St::Ok);
        assert_eq!(i.set(&["F_ext_x"], &[10.0]), St::Ok);
    }
    let h = 1e-3;
    let mut x = states(&me);
    let mut t = 0.0;
    let rhs = |t: f64, x: &[f64; 6]| {
        set_time(&me, t);
        set_states(&me, x);
        let (st, dx) = derivatives(&me);
        assert_eq!(st, St::Ok, "{}", me.log.dump());
        dx
    };
    let axpy = |x: &[f64; 6], a: f64, k: &[f64; 6]| -> [f64; 6] { std::array::from_fn(|i| x[i] + a * k[i]) };
    let mut worst: f64 = 0.0;
    for n in 0..1000 {
        let k1 = rhs(t, &x);
        let k2 = rhs(t + h / 2.0, &axpy(&x, h / 2.0, &k1));
        let k3 = rhs(t + h / 2.0, &axpy(&x, h / 2.0, &k2));
        let k4 = rhs(t + h, &axpy(&x, h, &k3));
        x = std::array::from_fn(|i| x[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]));
        t = (n + 1) as f64 * h;
        set_time(&me, t);
        set_states(&me, &x);
        let (mut ev, mut term) = (7, 7);
        assert_eq!(unsafe { (a.completed_integrator_step)(me.c, 1, &mut ev, &mut term) }, St::Ok);
        assert_eq!((ev, term), (0, 0));
        assert_eq!(cs.step(n as f64 * h, h), St::Ok, "{}", cs.log.dump());
        let y = cs.get(&STATE_NAMES[..6]);
        worst = worst.max(rel(&x, &y));
    }
    assert!(worst <= 1e-12, "{worst:e}");
    assert!((x[0] - 0.516).abs() > 1e-3, "the push must move the platform: {x:?}");
    println!("forward FMU over 1 s: RK4 on Model Exchange vs co-simulation: max rel. diff {worst:.3e}");
}

/// A state outside the workspace: fmi2GetDerivatives is discarded naming the limit (the
/// integrator retries), fmi2CompletedIntegratorStep asks to end the run.
#[test]
fn a_state_outside_the_workspace_is_refused() {
    let i = Inst::model_exchange(Forward);
    to_continuous_time(&i, 0.0, &[]);
    let mut x = states(&i);
    x[0] = 0.35;
    set_states(&i, &x);
    let (st, dx) = derivatives(&i);
    assert_eq!(st, St::Discard);
    assert!(dx.iter().all(|v| v.is_nan()), "not written: {dx:?}");
    assert!(i.last("logStatusDiscard").unwrap().contains("fmi2GetDerivatives: at t = 0 s the state"), "{}", i.log.dump());
    assert!(i.last("logStatusDiscard").unwrap().contains("below limits.leg_length min 0.3 m"));
    let (mut ev, mut term) = (7, 7);
    assert_eq!(unsafe { (api().completed_integrator_step)(i.c, 1, &mut ev, &mut term) }, St::Warning);
    assert_eq!((ev, term), (0, 1));
    assert!(i.last("logStatusWarning").unwrap().contains("terminateSimulation = fmi2True"));
    // Back inside, it goes on.
    x[0] = 0.516;
    set_states(&i, &x);
    assert_eq!(derivatives(&i).0, St::Ok);
    unsafe { assert_eq!((api().terminate)(i.c), St::Ok) };
}

/// The inverse FMU has no states; its trajectory follows fmi2SetTime.
#[test]
fn the_inverse_fmu_is_algebraic() {
    let i = Inst::model_exchange(Inverse);
    to_continuous_time(&i, 0.0, &[]);
    let mut none = [0.0; 0];
    let a = api();
    unsafe {
        assert_eq!((a.get_continuous_states)(i.c, none.as_mut_ptr(), 0), St::Ok);
        assert_eq!((a.get_derivatives)(i.c, none.as_mut_ptr(), 0), St::Ok);
        assert_eq!((a.get_event_indicators)(i.c, none.as_mut_ptr(), 0), St::Ok);
        let mut six = [0.0; 6];
        assert_eq!((a.get_derivatives)(i.c, six.as_mut_ptr(), 6), St::Error);
        assert!(i.last("logStatusError").unwrap().contains("nx = 6: RPS3InverseDynamics has 0 continuous states"));
    }
    let j = Inst::model_exchange(Inverse);
    to_continuous_time(&j, 0.0, &[]);
    set_time(&j, 2.0);
    // MODEL.md section 9, t = 2.
    let f = j.get(&["F1", "F2", "F3"]);
    assert!(rel(&f, &[8473.619479031, 2291.498561751, 7397.340424732]) < 1e-9, "{f:?}");
    unsafe { assert_eq!((a.enter_event_mode)(j.c), St::Ok) };
    unsafe { assert_eq!((a.terminate)(j.c), St::Ok) };
}

/// Each interface's functions are illegal for the other's instances, and the Model Exchange
/// state machine is kept.
#[test]
fn the_two_state_machines_are_kept_apart() {
    let a = api();
    let me = Inst::model_exchange(Forward);
    unsafe {
        assert_eq!((a.setup_experiment)(me.c, 0, 0.0, 0.0, 0, 0.0), St::Ok);
        assert_eq!((a.enter_init)(me.c), St::Ok);
        assert_eq!((a.exit_init)(me.c), St::Ok);
        // EventMode: no continuous states to set yet.
        let x = [0.5; 6];
        assert_eq!((a.set_continuous_states)(me.c, x.as_ptr(), 6), St::Error);
        assert!(me.last("logStatusError").unwrap().contains("fmi2SetContinuousStates: illegal call sequence: the instance is in state EventMode"));
        assert_eq!((a.reset)(me.c), St::Ok);
    }
    assert_eq!(me.step(0.0, 0.1), St::Error);
    assert!(me.last("logStatusError").unwrap().contains("fmi2DoStep: illegal call: a function of co-simulation only, and this instance was instantiated for Model Exchange"));
    let cs = Inst::new(Forward);
    cs.init();
    let (st, _) = derivatives(&cs);
    assert_eq!(st, St::Error);
    assert!(cs.last("logStatusError").unwrap().contains("fmi2GetDerivatives: illegal call: a function of Model Exchange only"));
    // FMU states: restored within an interface, refused across.
    let m = Inst::model_exchange(Forward);
    to_continuous_time(&m, 0.0, &[]);
    let mut x = states(&m);
    x[1] = 0.01;
    set_states(&m, &x);
    let s = m.save();
    x[1] = 0.02;
    set_states(&m, &x);
    m.restore(s);
    assert_eq!(states(&m)[1], 0.01);
    let c = Inst::new(Forward);
    c.init();
    assert_eq!(unsafe { (a.set_fmu_state)(c.c, s) }, St::Error);
    assert!(c.last("logStatusError").unwrap().contains("the state belongs to a Model Exchange instance, this instance is co-simulation"));
    m.free_state(s);
    let _ = c_int::default();
}

/// Model Exchange's directional derivatives: with respect to the states, der(z..gammad) and
/// the state outputs are [0 I; A] from the linearize kernel, against the reference.
#[test]
fn derivatives_with_respect_to_the_states_are_a() {
    let p = Params::paper();
    let i = Inst::model_exchange(Forward);
    to_continuous_time(&i, 0.0, &[]);
    let s = paper_state(0.7);
    let x = [s.q[0], s.q[1], s.q[2], s.qd[0], s.qd[1], s.qd[2]];
    set_states(&i, &x);
    let f = [8550.0, 4790.0, 4750.0];
    assert_eq!(i.set(&["F1", "F2", "F3"], &f), St::Ok);
    let lin = rps3_reference::linearize(&p, &s.q, &s.qd, &f).unwrap();
    let der = ["der(z)", "der(beta)", "der(gamma)", "der(zd)", "der(betad)", "der(gammad)"];
    let mut worst: f64 = 0.0;
    for (k, known) in STATE_NAMES[..6].iter().enumerate() {
        let u: Vec<u32> = der.iter().map(|n| i.vr(n)).collect();
        let mut out = [f64::NAN; 6];
        let st = unsafe { (api().get_directional_derivative)(i.c, u.as_ptr(), 6, [i.vr(known)].as_ptr(), 1, [1.0].as_ptr(), out.as_mut_ptr()) };
        assert_eq!(st, St::Ok, "{}", i.log.dump());
        let want: Vec<f64> = (0..6).map(|r| lin.a[r][k]).collect();
        let scale = want.iter().fold(1e-300f64, |m, w| m.max(w.abs()));
        let r = out.iter().zip(&want).map(|(g, w)| (g - w).abs() / scale).fold(0.0, f64::max);
        assert!(r <= 1e-9, "d der/d{known}: {out:?} vs {want:?}");
        worst = worst.max(r);
    }
    println!("forward FMU, Model Exchange: d der(x)/dx vs rps3_reference::linearize A: max rel. diff {worst:.3e}");
    // The leg kinematics with respect to every state, on the reference's duals.
    let kin = ["L1", "L2", "L3", "Ld1", "Ld2", "Ld3", "x", "y", "detJA"];
    let u: Vec<u32> = kin.iter().map(|n| i.vr(n)).collect();
    for (k, known) in STATE_NAMES[..6].iter().enumerate() {
        let a = [s.q, s.qd].concat();
        let d = |j: usize| rps3_reference::dual::Dual::new(a[j], if j == k { 1.0 } else { 0.0 });
        let z = rps3_reference::dual::Dual::new(0.0, 0.0);
        let c = rps3_reference::chain::ChainOf::<rps3_reference::dual::Dual>::evaluate_at(&p, [d(0), d(1), d(2)], [d(3), d(4), d(5)], [z; 3], rps3_reference::chain::Loads::All);
        let want: Vec<f64> = (0..3).map(|r| c.leg_len[r].d).chain((0..3).map(|r| c.leg_rate[r].d)).chain([c.pos[0].d, c.pos[1].d, c.det_ja.d]).collect();
        let mut out = [f64::NAN; 9];
        let st = unsafe { (api().get_directional_derivative)(i.c, u.as_ptr(), 9, [i.vr(known)].as_ptr(), 1, [1.0].as_ptr(), out.as_mut_ptr()) };
        assert_eq!(st, St::Ok, "{}", i.log.dump());
        let scale = want.iter().fold(1.0f64, |m, w| m.max(w.abs()));
        for (g, w) in out.iter().zip(&want) {
            assert!((g - w).abs() <= 1e-9 * scale, "d kinematics/d{known}: {out:?} vs {want:?}");
        }
    }
    // The states are not knowns in co-simulation.
    let k = [i.vr("z")];
    let mut out = [0.0];
    let cs = Inst::new(Forward);
    cs.init();
    assert_eq!(unsafe { (api().get_directional_derivative)(cs.c, [cs.vr("zdd")].as_ptr(), 1, k.as_ptr(), 1, [1.0].as_ptr(), out.as_mut_ptr()) }, St::Error);
    assert!(cs.last("logStatusError").unwrap().contains("z (value reference 67) is not a known: the knowns are the inputs"));
}
