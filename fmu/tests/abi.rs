//! The shared library driven through its C ABI, as an importer would: illegal call
//! sequences, NULL pointers, unknown value references, reset, FMU state save / restore /
//! serialization, logging, and instances in parallel threads.

mod common;
mod derivatives;
mod design;
mod limits;
mod model_exchange;
mod motion;

use std::ffi::{c_char, c_int, CString};

use common::*;
use rps3_fmu::FmuKind::{Forward, Inverse};
use rps3_model::{paper_state, Params, State};

fn bits(v: &[f64]) -> Vec<u64> {
    v.iter().map(|x| x.to_bits()).collect()
}

#[test]
fn every_fmi2_function_of_both_interfaces_is_exported() {
    let lib = unsafe { libloading::Library::new(library_path()) }.unwrap();
    // 34 of co-simulation (27 shared with Model Exchange) and 10 of Model Exchange only.
    assert_eq!(NAMES.len(), 44);
    for name in NAMES {
        let sym = unsafe { lib.get::<unsafe extern "C" fn()>(format!("{name}\0").as_bytes()) };
        assert!(sym.is_ok(), "{name} is not exported");
    }
    let a = api();
    unsafe {
        assert_eq!(
            std::ffi::CStr::from_ptr((a.get_types_platform)())
                .to_str()
                .unwrap(),
            "default"
        );
        assert_eq!(
            std::ffi::CStr::from_ptr((a.get_version)())
                .to_str()
                .unwrap(),
            "2.0"
        );
    }
}

#[test]
fn illegal_call_sequences_are_logged_errors() {
    let a = api();
    let i = Inst::new(Forward);
    unsafe {
        // DoStep before initialization.
        assert_eq!(i.step(0.0, 0.01), St::Error);
        assert!(
            i.log
                .contains("logStatusError", "fmi2DoStep: illegal call sequence"),
            "{}",
            i.log.dump()
        );
        // The instance is in the Error state now: only Reset brings it back.
        assert_eq!((a.enter_init)(i.c), St::Error);
        assert!(i
            .log
            .contains("logStatusError", "the instance is in state Error"));
        assert_eq!((a.reset)(i.c), St::Ok);
        // ExitInitializationMode without EnterInitializationMode.
        assert_eq!((a.exit_init)(i.c), St::Error);
        assert!(i.log.contains(
            "logStatusError",
            "fmi2ExitInitializationMode: illegal call sequence"
        ));
        assert_eq!((a.reset)(i.c), St::Ok);
        i.init();
        // SetupExperiment after initialization, Terminate twice, DoStep after Terminate.
        assert_eq!((a.setup_experiment)(i.c, 0, 0.0, 0.0, 0, 0.0), St::Error);
        assert_eq!((a.reset)(i.c), St::Ok);
        i.init();
        assert_eq!((a.terminate)(i.c), St::Ok);
        assert_eq!(i.step(0.0, 0.01), St::Error);
        assert!(i.log.contains("logStatusError", "in state Terminated"));
        // CancelStep is never legal (steps are synchronous).
        assert_eq!((a.reset)(i.c), St::Ok);
        i.init();
        assert_eq!((a.cancel_step)(i.c), St::Error);
        assert!(i
            .log
            .contains("logStatusError", "fmi2CancelStep: illegal call sequence"));
    }
}

#[test]
fn null_pointers_are_errors_not_crashes() {
    let a = api();
    let i = Inst::new(Inverse);
    i.init();
    let mut v = [0.0f64; 1];
    let r = [0u32];
    unsafe {
        assert_eq!(
            (a.get_real)(std::ptr::null_mut(), r.as_ptr(), 1, v.as_mut_ptr()),
            St::Error
        );
        assert_eq!((a.do_step)(std::ptr::null_mut(), 0.0, 0.1, 0), St::Error);
        (a.free_instance)(std::ptr::null_mut());
        assert_eq!(
            (a.get_real)(i.c, std::ptr::null(), 1, v.as_mut_ptr()),
            St::Error
        );
        assert!(
            i.log.contains("logStatusError", "fmi2GetReal: vr is NULL"),
            "{}",
            i.log.dump()
        );
        assert_eq!((a.reset)(i.c), St::Ok);
        i.init();
        assert_eq!(
            (a.get_real)(i.c, r.as_ptr(), 1, std::ptr::null_mut()),
            St::Error
        );
        assert!(i
            .log
            .contains("logStatusError", "fmi2GetReal: value is NULL"));
        // Zero values with NULL arrays are fine.
        assert_eq!((a.reset)(i.c), St::Ok);
        i.init();
        assert_eq!(
            (a.get_real)(i.c, std::ptr::null(), 0, std::ptr::null_mut()),
            St::Ok
        );
        assert_eq!((a.get_fmu_state)(i.c, std::ptr::null_mut()), St::Error);
        assert!(i.log.contains("logStatusError", "FMUstate is NULL"));
        assert_eq!((a.reset)(i.c), St::Ok);
        assert_eq!((a.set_fmu_state)(i.c, std::ptr::null_mut()), St::Error);
        assert_eq!((a.reset)(i.c), St::Ok);
        let cat: [*const c_char; 1] = [std::ptr::null()];
        assert_eq!((a.set_debug_logging)(i.c, 1, 1, cat.as_ptr()), St::Error);
        assert!(i.log.contains("logStatusError", "categories[0] is NULL"));

        // fmi2Instantiate: NULL callbacks, NULL GUID, NULL name.
        let guid = CString::new(rps3_fmu::guid(Inverse, &Params::paper())).unwrap();
        let name = CString::new("x").unwrap();
        assert!((a.instantiate)(
            name.as_ptr(),
            1,
            guid.as_ptr(),
            std::ptr::null(),
            std::ptr::null(),
            0,
            0
        )
        .is_null());
        let log = Log::default();
        let cb = callbacks(&log);
        assert!((a.instantiate)(
            name.as_ptr(),
            1,
            std::ptr::null(),
            std::ptr::null(),
            &cb,
            0,
            0
        )
        .is_null());
        assert!(log.contains("logStatusError", "fmuGUID is NULL"));
        assert!((a.instantiate)(
            std::ptr::null(),
            1,
            guid.as_ptr(),
            std::ptr::null(),
            &cb,
            0,
            0
        )
        .is_null());
        assert!(log.contains("logStatusError", "instanceName is NULL"));
    }
}

#[test]
fn instantiate_checks_guid_and_type() {
    let wrong = Inst::with(
        Inverse,
        "{00000000-0000-0000-0000-000000000000}",
        None,
        false,
    )
    .err()
    .expect("a wrong GUID is refused");
    assert!(
        wrong.contains("logStatusError", "is not one of this binary's models"),
        "{}",
        wrong.dump()
    );
    // The forward GUID gives the forward model.
    let f = Inst::with(
        Forward,
        &rps3_fmu::guid(Forward, &Params::paper()),
        None,
        false,
    )
    .unwrap();
    f.init();
    assert_eq!(f.get(&["z"]), vec![0.516]);
    // Another fmuType is refused with a reason; Model Exchange (0) is served.
    let log = Log::default();
    let cb = callbacks(&log);
    let guid = CString::new(rps3_fmu::guid(Inverse, &Params::paper())).unwrap();
    let name = CString::new("me").unwrap();
    let c = unsafe {
        (api().instantiate)(name.as_ptr(), 2, guid.as_ptr(), std::ptr::null(), &cb, 0, 0)
    };
    assert!(c.is_null());
    assert!(log.contains("logStatusError", "fmuType 2 is not supported: expected fmi2ModelExchange = 0 or fmi2CoSimulation = 1"));
    let c = unsafe {
        (api().instantiate)(name.as_ptr(), 0, guid.as_ptr(), std::ptr::null(), &cb, 0, 0)
    };
    assert!(!c.is_null(), "{}", log.dump());
    unsafe { (api().free_instance)(c) };
}

#[test]
fn unknown_value_references_outputs_and_fixed_parameters() {
    let a = api();
    let i = Inst::new(Inverse);
    i.init();
    let mut v = [0.0f64; 2];
    let mut n = [0 as c_int; 1];
    unsafe {
        let bad = [0u32, 9999];
        assert_eq!(
            (a.get_real)(i.c, bad.as_ptr(), 2, v.as_mut_ptr()),
            St::Error
        );
        assert!(
            i.log
                .contains("logStatusError", "unknown value reference 9999"),
            "{}",
            i.log.dump()
        );
        assert_eq!((a.reset)(i.c), St::Ok);
        i.init();
        // A Real through fmi2GetInteger.
        let mass = [i.vr("platform.mass")];
        assert_eq!(
            (a.get_integer)(i.c, mass.as_ptr(), 1, n.as_mut_ptr()),
            St::Error
        );
        assert!(i.log.contains(
            "logStatusError",
            "(platform.mass) is a Real variable, not Integer"
        ));
        assert_eq!((a.reset)(i.c), St::Ok);
        i.init();
        // No Boolean or String variables.
        assert_eq!(
            (a.get_boolean)(i.c, [0u32].as_ptr(), 1, n.as_mut_ptr()),
            St::Error
        );
        assert!(i.log.contains("logStatusError", "no Boolean variables"));
        assert_eq!((a.reset)(i.c), St::Ok);
        i.init();
        // Outputs cannot be set; fixed parameters not after initialization.
        assert_eq!(i.set(&["F1"], &[1.0]), St::Error);
        assert!(i.log.contains("logStatusError", "F1 (value reference"));
        assert!(i.log.contains("logStatusError", "is an output"));
        assert_eq!((a.reset)(i.c), St::Ok);
        i.init();
        assert_eq!(i.set(&["platform.mass"], &[2000.0]), St::Error);
        assert!(i.log.contains(
            "logStatusError",
            "platform.mass (value reference 3) is a fixed parameter"
        ));
        assert_eq!((a.reset)(i.c), St::Ok);
        // A refused SetReal changes nothing, also not its valid part.
        assert_eq!((a.enter_init)(i.c), St::Ok);
        assert_eq!(
            i.set(&["platform.mass", "paper.omega"], &[2000.0, f64::NAN]),
            St::Error
        );
        assert!(i.log.contains(
            "logStatusError",
            "paper.omega = NaN: expected a finite number"
        ));
        assert_eq!((a.reset)(i.c), St::Ok);
        i.init();
        assert_eq!(i.get(&["platform.mass"]), vec![1821.55]);
        // The Integer parameter accepts 0 and 1 only.
        assert_eq!((a.reset)(i.c), St::Ok);
        let traj = [i.vr("trajectory")];
        assert_eq!(
            (a.set_integer)(i.c, traj.as_ptr(), 1, [2 as c_int].as_ptr()),
            St::Error
        );
        assert!(i
            .log
            .contains("logStatusError", "trajectory = 2: expected 0"));
    }
}

#[test]
fn invalid_parameters_are_refused_at_the_end_of_initialization_naming_the_parameter() {
    let a = api();
    let i = Inst::new(Forward);
    unsafe {
        assert_eq!((a.enter_init)(i.c), St::Ok);
        assert_eq!(
            i.set(
                &["platform.mass", "leg[3].platform[3]", "integrator_step"],
                &[-5.0, 0.1, 0.0]
            ),
            St::Ok
        );
        assert_eq!((a.exit_init)(i.c), St::Error);
    }
    assert!(
        i.log
            .contains("logStatusError", "platform.mass = -5: expected a mass > 0"),
        "{}",
        i.log.dump()
    );
    assert!(i.log.contains("logStatusError", "leg[3].platform[3] = 0.1"));
    assert!(i.log.contains(
        "logStatusError",
        "integrator_step = 0: expected a finite step > 0 s"
    ));
}

fn reference(p: &Params, s: &State) -> Vec<f64> {
    let o = rps3_reference::inverse_dynamics(p, s).unwrap();
    vec![
        o.force[0],
        o.force[1],
        o.force[2],
        o.leg_len[0],
        o.leg_len[1],
        o.leg_len[2],
        o.leg_rate[0],
        o.leg_rate[1],
        o.leg_rate[2],
        o.x,
        o.y,
        o.det_ja,
    ]
}

fn assert_close(got: &[f64], want: &[f64], rel: f64, what: &str) {
    for (k, (g, w)) in got.iter().zip(want).enumerate() {
        assert!(
            (g - w).abs() <= rel * w.abs().max(1.0),
            "{what} [{k}]: {g} vs {w}"
        );
    }
}

#[test]
fn inverse_outputs_follow_the_paper_trajectory_and_the_inputs() {
    let p = Params::paper();
    let i = Inst::new(Inverse);
    i.init();
    assert_close(
        &i.get(&INVERSE_OUTPUTS),
        &reference(&p, &paper_state(0.0)),
        1e-12,
        "t = 0",
    );
    let h = 0.25;
    for k in 0..8 {
        assert_eq!(i.step(k as f64 * h, h), St::Ok);
    }
    assert_close(
        &i.get(&INVERSE_OUTPUTS),
        &reference(&p, &paper_state(2.0)),
        1e-12,
        "t = 2",
    );
    // MODEL.md section 9, t = 2.
    assert_close(
        &i.get(&["F1", "F2", "F3"]),
        &[8473.619479031, 2291.498561751, 7397.340424732],
        1e-9,
        "checkpoint",
    );

    // Input mode: the outputs follow whatever motion is set, at once.
    let j = Inst::new(Inverse);
    let a = api();
    unsafe {
        assert_eq!((a.enter_init)(j.c), St::Ok);
        assert_eq!(
            (a.set_integer)(j.c, [j.vr("trajectory")].as_ptr(), 1, [0 as c_int].as_ptr()),
            St::Ok
        );
        assert_eq!((a.exit_init)(j.c), St::Ok);
    }
    assert_close(
        &j.get(&INVERSE_OUTPUTS),
        &reference(&p, &State::nominal()),
        1e-12,
        "nominal",
    );
    let s = paper_state(1.3);
    assert_eq!(j.set(&rps3_model::STATE_NAMES, &s.to_array()), St::Ok);
    assert_close(
        &j.get(&INVERSE_OUTPUTS),
        &reference(&p, &s),
        1e-12,
        "inputs of t = 1.3",
    );
}

#[test]
fn do_step_checks_the_communication_point_the_step_and_the_stop_time() {
    let a = api();
    let i = Inst::new(Inverse);
    unsafe {
        assert_eq!((a.setup_experiment)(i.c, 0, 0.0, 0.0, 1, 1.0), St::Ok);
        assert_eq!((a.enter_init)(i.c), St::Ok);
        assert_eq!((a.exit_init)(i.c), St::Ok);
    }
    assert_eq!(i.step(0.5, 0.1), St::Error);
    assert!(
        i.log.contains(
            "logStatusError",
            "currentCommunicationPoint = 0.5 s does not match the FMU's time 0 s"
        ),
        "{}",
        i.log.dump()
    );
    unsafe { assert_eq!((a.reset)(i.c), St::Ok) };
    i.init();
    // A tiny mismatch (rounding of the master's time grid) is accepted.
    assert_eq!(i.step(1e-13, 0.1), St::Ok);
    assert_eq!(i.step(0.1, 0.0), St::Error);
    assert!(i.log.contains(
        "logStatusError",
        "communicationStepSize = 0 s: expected a finite step > 0"
    ));
    unsafe {
        assert_eq!((a.reset)(i.c), St::Ok);
        assert_eq!((a.setup_experiment)(i.c, 0, 0.0, 0.0, 1, 1.0), St::Ok);
        assert_eq!((a.enter_init)(i.c), St::Ok);
        assert_eq!((a.exit_init)(i.c), St::Ok);
    }
    assert_eq!(i.step(0.0, 0.6), St::Ok);
    assert_eq!(i.step(0.6, 0.6), St::Error);
    assert!(i
        .log
        .contains("logStatusError", "ends after the stop time 1 s"));
    let mut t = 0.0;
    unsafe { assert_eq!((a.get_real_status)(i.c, 2, &mut t), St::Error) }; // Error state now
    unsafe { assert_eq!((a.reset)(i.c), St::Ok) };
    i.init();
    assert_eq!(i.step(0.0, 0.25), St::Ok);
    unsafe { assert_eq!((a.get_real_status)(i.c, 2, &mut t), St::Ok) };
    assert_eq!(t, 0.25);
}

#[test]
fn reset_restores_the_start_values() {
    let a = api();
    let i = Inst::new(Forward);
    i.init();
    let start = i.get(&FORWARD_OUTPUTS);
    unsafe {
        assert_eq!((a.reset)(i.c), St::Ok);
        assert_eq!((a.enter_init)(i.c), St::Ok);
    }
    assert_eq!(
        i.set(&["z_start", "platform.mass", "F1"], &[0.55, 2500.0, 9000.0]),
        St::Ok
    );
    unsafe { assert_eq!((a.exit_init)(i.c), St::Ok) };
    for k in 0..20 {
        assert_eq!(i.step(k as f64 * 0.01, 0.01), St::Ok);
    }
    assert_ne!(bits(&i.get(&FORWARD_OUTPUTS)), bits(&start));
    unsafe { assert_eq!((a.reset)(i.c), St::Ok) };
    i.init();
    assert_eq!(bits(&i.get(&FORWARD_OUTPUTS)), bits(&start));
    assert_eq!(i.get(&["z_start", "platform.mass"]), vec![0.516, 1821.55]);
    let hold = i.get(&["F1"])[0];
    assert!(
        (hold
            - rps3_fmu::variables::table(Forward, &Params::paper())
                .iter()
                .find(|v| v.name == "F1")
                .unwrap()
                .start
                .unwrap())
        .abs()
            == 0.0
    );
}

/// Steps the forward FMU with a slowly varying force near the holding forces of the home
/// pose (8525.55, 4777.65, 4777.65 N), returning all outputs after each step.
fn run_forward(i: &Inst, t0: f64, n: usize, h: f64) -> Vec<Vec<f64>> {
    let mut rows = Vec::new();
    for k in 0..n {
        let t = t0 + k as f64 * h;
        let f = [
            8525.0 + 30.0 * (3.0 * t).sin(),
            4777.0 + 50.0 * t,
            4777.0 - 20.0 * t,
        ];
        assert_eq!(i.set(&["F1", "F2", "F3"], &f), St::Ok);
        assert_eq!(i.step(t, h), St::Ok, "{}", i.log.dump());
        rows.push(i.get(&FORWARD_OUTPUTS));
    }
    rows
}

#[test]
fn fmu_state_save_restore_and_serialize_round_trips() {
    let a = api();
    let i = Inst::new(Forward);
    i.init();
    run_forward(&i, 0.0, 10, 0.01);
    let mut s: C = std::ptr::null_mut();
    unsafe { assert_eq!((a.get_fmu_state)(i.c, &mut s), St::Ok) };
    assert!(!s.is_null());
    let at_save = i.get(&FORWARD_OUTPUTS);
    let after = run_forward(&i, 0.1, 10, 0.01);
    unsafe { assert_eq!((a.set_fmu_state)(i.c, s), St::Ok) };
    assert_eq!(bits(&i.get(&FORWARD_OUTPUTS)), bits(&at_save));
    let again = run_forward(&i, 0.1, 10, 0.01);
    assert_eq!(
        after.iter().map(|r| bits(r)).collect::<Vec<_>>(),
        again.iter().map(|r| bits(r)).collect::<Vec<_>>()
    );

    // Overwriting an existing state object (the standard allows passing it back in).
    unsafe { assert_eq!((a.get_fmu_state)(i.c, &mut s), St::Ok) };

    // Serialize, deserialize in another instance, continue there: bit for bit the same.
    let mut size = 0usize;
    unsafe { assert_eq!((a.set_fmu_state)(i.c, s), St::Ok) };
    unsafe { assert_eq!((a.serialized_size)(i.c, s, &mut size), St::Ok) };
    let mut buf = vec![0 as c_char; size];
    unsafe { assert_eq!((a.serialize)(i.c, s, buf.as_mut_ptr(), size), St::Ok) };
    let j = Inst::new(Forward);
    let mut s2: C = std::ptr::null_mut();
    unsafe {
        assert_eq!(
            (a.deserialize)(j.c, buf.as_ptr(), size, &mut s2),
            St::Ok,
            "{}",
            j.log.dump()
        );
        assert_eq!((a.set_fmu_state)(j.c, s2), St::Ok);
    }
    assert_eq!(
        bits(&j.get(&FORWARD_OUTPUTS)),
        bits(&i.get(&FORWARD_OUTPUTS))
    );
    let from_i = run_forward(&i, 0.2, 5, 0.01);
    let from_j = run_forward(&j, 0.2, 5, 0.01);
    assert_eq!(
        from_i.iter().map(|r| bits(r)).collect::<Vec<_>>(),
        from_j.iter().map(|r| bits(r)).collect::<Vec<_>>()
    );

    // A damaged buffer, a short buffer and a state of the other model are refused.
    unsafe {
        let mut bad = buf.clone();
        bad[0] = b'X' as c_char;
        let mut s3: C = std::ptr::null_mut();
        assert_eq!((a.deserialize)(j.c, bad.as_ptr(), size, &mut s3), St::Error);
        assert!(j
            .log
            .contains("logStatusError", "not a serialized rps3-fmu state"));
        assert_eq!((a.reset)(j.c), St::Ok);
        assert_eq!((a.serialize)(i.c, s, buf.as_mut_ptr(), size - 1), St::Error);
        assert!(i.log.contains("logStatusError", "the state needs"));
        let inv = Inst::new(Inverse);
        assert_eq!(
            (a.deserialize)(inv.c, buf.as_ptr(), size, &mut s3),
            St::Error
        );
        assert!(inv
            .log
            .contains("logStatusError", "the state belongs to RPS3ForwardDynamics"));
        assert!(s3.is_null());
    }
    unsafe {
        assert_eq!((a.reset)(i.c), St::Ok);
        assert_eq!((a.free_fmu_state)(i.c, &mut s), St::Ok);
        assert!(s.is_null());
        assert_eq!((a.free_fmu_state)(j.c, &mut s2), St::Ok);
        // Freeing NULL is allowed.
        assert_eq!((a.free_fmu_state)(j.c, &mut s2), St::Ok);
    }
}

/// A serialized FMU state carries a format version and a CRC-32 of its bytes: every single
/// flipped bit (each bit of each byte of a state with a motion file) and every truncation is
/// refused with fmi2Error naming the problem, and the intact buffer still restores.
#[test]
fn corrupted_serialized_states_are_refused() {
    let a = api();
    let dir = std::env::temp_dir().join(format!("rps3-fmu-corrupt-{}", std::process::id()));
    let i = Inst::of(Inverse, &Params::paper(), &dir);
    let (motion, text) = rps3_fmu::EXAMPLE_MOTION;
    std::fs::write(dir.join(motion), text).unwrap();
    let file = CString::new(motion).unwrap();
    unsafe {
        assert_eq!((a.setup_experiment)(i.c, 0, 0.0, 0.0, 0, 0.0), St::Ok);
        assert_eq!((a.enter_init)(i.c), St::Ok);
        assert_eq!((a.set_string)(i.c, [i.vr("motion_file")].as_ptr(), 1, [file.as_ptr()].as_ptr()), St::Ok);
        assert_eq!((a.exit_init)(i.c), St::Ok, "{}", i.log.dump());
    }
    assert_eq!(i.step(0.0, 0.5), St::Ok);
    let mut s: C = std::ptr::null_mut();
    let mut size = 0usize;
    unsafe {
        assert_eq!((a.get_fmu_state)(i.c, &mut s), St::Ok);
        assert_eq!((a.serialized_size)(i.c, s, &mut size), St::Ok);
    }
    let mut buf = vec![0 as c_char; size];
    unsafe { assert_eq!((a.serialize)(i.c, s, buf.as_mut_ptr(), size), St::Ok) };
    let j = Inst::of(Inverse, &Params::paper(), &dir);
    let mut refused = 0;
    for byte in 0..size {
        for bit in 0..8 {
            let mut bad = buf.clone();
            bad[byte] ^= (1u8 << bit) as c_char;
            let mut t: C = std::ptr::null_mut();
            let st = unsafe { (a.deserialize)(j.c, bad.as_ptr(), size, &mut t) };
            assert_eq!(st, St::Error, "byte {byte} bit {bit} of {size}: accepted");
            assert!(t.is_null());
            unsafe { assert_eq!((a.reset)(j.c), St::Ok) };
            refused += 1;
        }
    }
    assert!(j.log.contains("logStatusError", "checksum mismatch: the state is corrupted"), "{}", j.log.dump());
    for len in [0, 1, 15, 16, size / 2, size - 4, size - 1] {
        let mut t: C = std::ptr::null_mut();
        let st = unsafe { (a.deserialize)(j.c, buf.as_ptr(), len, &mut t) };
        assert_eq!(st, St::Error, "a state cut to {len} of {size} bytes was accepted");
        unsafe { assert_eq!((a.reset)(j.c), St::Ok) };
    }
    // The intact state restores into the other instance and continues identically.
    let mut t: C = std::ptr::null_mut();
    unsafe {
        assert_eq!((a.deserialize)(j.c, buf.as_ptr(), size, &mut t), St::Ok, "{}", j.log.dump());
        assert_eq!((a.set_fmu_state)(j.c, t), St::Ok);
    }
    assert_eq!(i.step(0.5, 0.5), St::Ok);
    assert_eq!(j.step(0.5, 0.5), St::Ok, "{}", j.log.dump());
    assert_eq!(bits(&i.get(&INVERSE_OUTPUTS)), bits(&j.get(&INVERSE_OUTPUTS)));
    unsafe {
        assert_eq!((a.free_fmu_state)(i.c, &mut s), St::Ok);
        assert_eq!((a.free_fmu_state)(j.c, &mut t), St::Ok);
    }
    println!("serialized FMU state of {size} bytes: {refused} single-bit corruptions, all refused");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn two_instances_in_two_threads_equal_serial_runs_bit_for_bit() {
    let serial: Vec<Vec<Vec<f64>>> = (0..2)
        .map(|k| {
            let i = Inst::new(Forward);
            i.init();
            run_forward(&i, 0.0, 40 + 20 * k, 0.01)
        })
        .collect();
    let handles: Vec<_> = (0..2)
        .map(|k| {
            let i = Inst::new(Forward);
            std::thread::spawn(move || {
                i.init();
                run_forward(&i, 0.0, 40 + 20 * k, 0.01)
            })
        })
        .collect();
    for (k, h) in handles.into_iter().enumerate() {
        let parallel = h.join().unwrap();
        assert_eq!(parallel.len(), serial[k].len());
        for (a, b) in parallel.iter().zip(&serial[k]) {
            assert_eq!(bits(a), bits(b), "instance {k}");
        }
    }
}

#[test]
fn logging_honours_debug_logging_and_categories_and_keeps_percent_signs() {
    let a = api();
    // Off: no call trace, but errors still come through.
    let i = Inst::new(Inverse);
    i.init();
    i.get(&["F1"]);
    assert_eq!(i.log.count("logCalls"), 0, "{}", i.log.dump());
    // On, only logCalls.
    let cats = [c"logCalls".as_ptr()];
    unsafe { assert_eq!((a.set_debug_logging)(i.c, 1, 1, cats.as_ptr()), St::Ok) };
    assert_eq!(i.step(0.0, 0.5), St::Ok);
    assert!(
        i.log.contains(
            "logCalls",
            "fmi2DoStep(currentCommunicationPoint = 0, communicationStepSize = 0.5)"
        ),
        "{}",
        i.log.dump()
    );
    // On, only logStatusError: the trace stops.
    i.log.clear();
    let cats = [c"logStatusError".as_ptr()];
    unsafe { assert_eq!((a.set_debug_logging)(i.c, 1, 1, cats.as_ptr()), St::Ok) };
    assert_eq!(i.step(0.5, 0.5), St::Ok);
    assert_eq!(i.log.count("logCalls"), 0);
    // Unknown categories are a warning naming the known ones, not an error state: the known
    // categories of the same call are set, and the instance goes on.
    let cats = [c"logEverything".as_ptr(), c"logCalls".as_ptr()];
    unsafe { assert_eq!((a.set_debug_logging)(i.c, 1, 2, cats.as_ptr()), St::Warning) };
    assert!(
        i.log.contains(
            "logStatusWarning",
            "fmi2SetDebugLogging: unknown log category \"logEverything\" ignored (known: logStatusError, logStatusDiscard, logStatusWarning, logCalls)"
        ),
        "{}",
        i.log.dump()
    );
    assert!(
        i.log
            .0
            .lock()
            .unwrap()
            .iter()
            .any(|(st, c, _)| c == "logStatusWarning" && *st == St::Warning as c_int),
        "a warning is logged with the status fmi2Warning"
    );
    i.log.clear();
    assert_eq!(i.step(1.0, 0.5), St::Ok, "{}", i.log.dump());
    assert_eq!(
        i.log.count("logCalls"),
        1,
        "logCalls, listed with the unknown name, is on"
    );

    // '%' arrives verbatim (the FMU passes messages through "%s", checked in `record`).
    let dir = std::env::temp_dir().join(format!("rps3 100%done {}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let uri = format!(
        "file://{}",
        dir.display()
            .to_string()
            .replace('%', "%25")
            .replace(' ', "%20")
    );
    let j = Inst::with(
        Inverse,
        &rps3_fmu::guid(Inverse, &Params::paper()),
        Some(&uri),
        true,
    )
    .unwrap();
    assert!(j.log.contains("logCalls", "100%done"), "{}", j.log.dump());
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn parameters_come_from_the_resources_folder() {
    let dir = std::env::temp_dir().join(format!("rps3-fmu-res-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let h2 = Params::load(concat!(env!("CARGO_MANIFEST_DIR"), "/../params/h2.toml")).unwrap();
    std::fs::write(dir.join(rps3_fmu::PARAMS_TXT_FILE), rps3_fmu::params_txt(&h2)).unwrap();
    let uri = format!("file://{}", dir.display());
    // Without the archive's record (model.txt) the runtime knows only the paper robot's
    // GUIDs: the h2 GUID is refused, naming where the parameters came from.
    let refused = Inst::with(Inverse, &rps3_fmu::guid(Inverse, &h2), Some(&uri), false).err().unwrap();
    assert!(refused.contains("logStatusError", "rps3-fmu-res"), "{}", refused.dump());
    // With the record: the paper GUID does not match the h2 resources; the h2 GUID does.
    write_resources(Inverse, &h2, &dir);
    let refused = Inst::with(
        Inverse,
        &rps3_fmu::guid(Inverse, &Params::paper()),
        Some(&uri),
        false,
    )
    .err()
    .unwrap();
    let want = format!("does not match the GUID {} that this RPS3InverseDynamics archive was written with", rps3_fmu::guid(Inverse, &h2));
    assert!(refused.contains("logStatusError", &want), "{}", refused.dump());
    let i = Inst::with(Inverse, &rps3_fmu::guid(Inverse, &h2), Some(&uri), false).unwrap();
    i.init();
    assert_eq!(i.get(&["platform.mass"]), vec![2100.0]);
    assert_close(
        &i.get(&INVERSE_OUTPUTS),
        &reference(&h2, &paper_state(0.0)),
        1e-12,
        "h2 at t = 0",
    );
    // With the archive's record of model and GUID, that record decides.
    let recorded = rps3_fmu::guid(Forward, &h2);
    std::fs::write(
        dir.join(rps3_fmu::MODEL_FILE),
        format!("RPS3ForwardDynamics {recorded}\n"),
    )
    .unwrap();
    let f = Inst::with(Forward, &recorded, Some(&uri), false).unwrap();
    f.init();
    assert_eq!(f.get(&["platform.mass"]), vec![2100.0]);
    let refused = Inst::with(Inverse, &rps3_fmu::guid(Inverse, &h2), Some(&uri), false)
        .err()
        .unwrap();
    assert!(refused.contains("logStatusError", &format!("does not match the GUID {recorded} that this RPS3ForwardDynamics archive was written with")), "{}", refused.dump());
    std::fs::write(dir.join(rps3_fmu::MODEL_FILE), "garbage").unwrap();
    let refused = Inst::with(Forward, &recorded, Some(&uri), false)
        .err()
        .unwrap();
    assert!(
        refused.contains("logStatusError", "model.txt: expected one line"),
        "{}",
        refused.dump()
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn unsupported_functions_say_so() {
    let a = api();
    for kind in [Inverse, Forward] {
        let i = Inst::new(kind);
        i.init();
        unsafe {
            // Directional derivatives are provided (see derivatives.rs); nothing asked for,
            // nothing to do.
            assert_eq!(
                (a.get_directional_derivative)(
                    i.c,
                    std::ptr::null(),
                    0,
                    std::ptr::null(),
                    0,
                    std::ptr::null(),
                    std::ptr::null_mut()
                ),
                St::Ok
            );
            assert_eq!(
                (a.get_output_derivatives)(
                    i.c,
                    std::ptr::null(),
                    0,
                    std::ptr::null(),
                    std::ptr::null_mut()
                ),
                St::Error
            );
            assert!(i
                .log
                .contains("logStatusError", "maxOutputDerivativeOrder = 0"));
        }
    }
    let i = Inst::new(Inverse);
    i.init();
    let vr = [i.vr("z")];
    unsafe {
        assert_eq!(
            (a.set_input_derivatives)(i.c, vr.as_ptr(), 1, [1 as c_int].as_ptr(), [0.0].as_ptr()),
            St::Error
        );
        assert!(i
            .log
            .contains("logStatusError", "canInterpolateInputs = false"));
    }
}

#[test]
fn input_derivatives_extrapolate_the_forces_within_one_step() {
    // A slope on F1 must change the motion against a held force; order 3 is refused.
    let a = api();
    let i = Inst::new(Forward);
    i.init();
    let j = Inst::new(Forward);
    j.init();
    let vrs = [i.vr("F1"), i.vr("F2"), i.vr("F3")];
    unsafe {
        assert_eq!(
            (a.set_input_derivatives)(
                i.c,
                vrs.as_ptr(),
                3,
                [1, 1, 1].as_ptr(),
                [1000.0, 0.0, 0.0].as_ptr()
            ),
            St::Ok
        );
    }
    assert_eq!(i.step(0.0, 0.1), St::Ok);
    assert_eq!(j.step(0.0, 0.1), St::Ok);
    let (zi, zj) = (i.get(&["z"])[0], j.get(&["z"])[0]);
    assert!(zi != zj, "the slope of F1 must change the motion");
    unsafe {
        assert_eq!(
            (a.set_input_derivatives)(i.c, vrs.as_ptr(), 1, [3].as_ptr(), [1.0].as_ptr()),
            St::Error
        );
        assert!(i
            .log
            .contains("logStatusError", "order 3 for F1: expected 1 or 2"));
    }
}

/// Found by the fmu_sequence fuzz target: a step needing 2^64 sub-steps wrapped the count
/// (no integration at all), fewer but still absurd counts hung the host, and a step ending
/// at infinity was accepted.
#[test]
fn absurd_step_ratios_and_end_times_are_errors_not_hangs() {
    let a = api();
    let i = Inst::new(Forward);
    assert_eq!(i.set(&["integrator_step"], &[1e-300]), St::Ok);
    i.init();
    assert_eq!(i.step(0.0, 1e-3), St::Error);
    assert!(
        i.log.contains(
            "logStatusError",
            "integrator_step = 1e-300 s needs 1e297 RK4 sub-steps: at most 1e7"
        ),
        "{}",
        i.log.dump()
    );
    let j = Inst::new(Forward);
    j.init();
    assert_eq!(j.step(0.0, 1e6), St::Error);
    assert!(
        j.log
            .contains("logStatusError", "RK4 sub-steps: at most 1e7"),
        "{}",
        j.log.dump()
    );
    // 1e4 s at the default 1 ms step is 1e7 sub-steps: still allowed by the bound.
    let k = Inst::new(Inverse);
    unsafe {
        assert_eq!((a.setup_experiment)(k.c, 0, 0.0, f64::MAX, 0, 0.0), St::Ok);
        assert_eq!((a.enter_init)(k.c), St::Ok);
        assert_eq!((a.exit_init)(k.c), St::Ok);
    }
    assert_eq!(k.step(f64::MAX, f64::MAX), St::Error);
    assert!(
        k.log
            .contains("logStatusError", "expected a finite end time"),
        "{}",
        k.log.dump()
    );
}
