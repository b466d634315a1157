//! The design outputs of the inverse FMU (MODEL.md sections 11, 12: joint reactions and
//! hydraulic quantities, the motion outputs added later, the evaluated motion `traj_*`) and
//! the external-wrench inputs of both FMUs, through the C ABI, against rps3-reference.
//!
//! A module of the `abi` test crate, so that `.ci/sanitize.sh` runs it under valgrind too.
//! Run with `--nocapture` to see the measured numbers.

use std::ffi::c_int;
use std::path::PathBuf;

use crate::common::*;
use rps3_fmu::variables::{Causality, HYDRAULIC_PARAM_NAMES, WRENCH_NAMES};
use rps3_fmu::FmuKind::{Forward, Inverse};
use rps3_model::testing::{random_state, SplitMix64};
use rps3_model::{paper_state, Hydraulics, Params, State, OUTPUTS, STATE_NAMES};

/// Agreement with the reference solver: relative to the largest magnitude the output takes
/// over the compared states (values cross zero).
const TOL: f64 = 1e-9;

fn scratch(name: &str) -> PathBuf {
    std::env::temp_dir().join(format!("rps3-fmu-design-{name}-{}", std::process::id()))
}

fn hydraulic(base: Params, supply: Option<f64>) -> Params {
    let mut f = base.into_inner();
    f.hydraulics = Some(Hydraulics {
        bore_diameter: 0.125,
        rod_diameter: 0.07,
        return_pressure: 3e5,
        supply_pressure: supply,
    });
    Params::new(f).unwrap()
}

fn h2() -> Params {
    Params::load(concat!(env!("CARGO_MANIFEST_DIR"), "/../params/h2.toml")).unwrap()
}

/// The registry outputs `inst` shows, by name.
fn registry_outputs(inst: &Inst) -> Vec<&'static str> {
    OUTPUTS
        .iter()
        .filter(|o| inst.table.iter().any(|v| v.name == o.name))
        .map(|o| o.name)
        .collect()
}

/// The reference's values of `names` (registry outputs and `traj_*`) at `s`.
fn reference(p: &Params, s: &State, names: &[&str]) -> Vec<f64> {
    let d = rps3_reference::design_outputs(p, s).unwrap().to_array();
    names
        .iter()
        .map(|n| match rps3_model::output(n) {
            Some(o) => o.of(&d),
            None => s.to_array()[STATE_NAMES.iter().position(|q| format!("traj_{q}") == *n).unwrap()],
        })
        .collect()
}

fn unit_of(name: &str) -> String {
    match rps3_model::output(name) {
        Some(o) => o.unit.to_string(),
        None => format!("motion {}", STATE_NAMES.iter().position(|q| format!("traj_{q}") == name).unwrap() / 3),
    }
}

/// The largest difference of `got` from `want` (rows of values of `names`), relative to
/// the largest magnitude of the outputs of the same unit (values cross zero, and some are
/// zero but for rounding: nR1x, for one, is n_R,1 along leg 1's revolute axis); asserts it
/// is within `TOL`.
fn compare(got: &[Vec<f64>], want: &[Vec<f64>], names: &[&str], what: &str) -> f64 {
    let mut worst: f64 = 0.0;
    for (c, name) in names.iter().enumerate() {
        let unit = unit_of(name);
        let scale = (0..names.len())
            .filter(|&d| unit_of(names[d]) == unit)
            .flat_map(|d| want.iter().map(move |r| r[d].abs()))
            .fold(0.0, f64::max)
            .max(f64::MIN_POSITIVE);
        for (k, (g, w)) in got.iter().zip(want).enumerate() {
            let rel = (g[c] - w[c]).abs() / scale;
            assert!(rel <= TOL, "{what}: {name} row {k}: FMU {} vs reference {} (rel {rel:.3e})", g[c], w[c]);
            worst = worst.max(rel);
        }
    }
    worst
}

/// Every registry output the robot has (motion, reactions, hydraulics with and without the
/// margins) and traj_*, in trajectory mode along the paper trajectory and in input mode at
/// random states, for the paper robot and the h2 robot (tilted gravity, external wrench),
/// with and without a supply pressure.
#[test]
fn every_design_output_agrees_with_the_reference() {
    let robots = [
        ("paper", Params::paper()),
        ("paper + hydraulics with supply", hydraulic(Params::paper(), Some(2.1e7))),
        ("h2 + hydraulics without supply", hydraulic(h2(), None)),
    ];
    for (k, (label, p)) in robots.iter().enumerate() {
        let dir = scratch(&format!("robot{k}"));
        let traj: Vec<String> = STATE_NAMES.iter().map(|q| format!("traj_{q}")).collect();
        let mut names = vec![];
        let mut worst: f64 = 0.0;
        for mode in ["trajectory", "inputs"] {
            let i = Inst::of(Inverse, p, &dir);
            names = registry_outputs(&i);
            names.extend(traj.iter().map(String::as_str));
            let (mut got, mut want) = (vec![], vec![]);
            if mode == "trajectory" {
                i.init();
                for step in 0..40 {
                    got.push(i.get(&names));
                    want.push(reference(p, &paper_state(step as f64 * 0.25), &names));
                    assert_eq!(i.step(step as f64 * 0.25, 0.25), St::Ok, "{}", i.log.dump());
                }
            } else {
                input_mode(&i);
                let mut rng = SplitMix64::new(0x5eed + k as u64);
                for _ in 0..200 {
                    let s = random_state(&mut rng, p);
                    assert_eq!(i.set(&STATE_NAMES, &s.to_array()), St::Ok);
                    got.push(i.get(&names));
                    want.push(reference(p, &s, &names));
                }
            }
            worst = worst.max(compare(&got, &want, &names, &format!("{label}, {mode}")));
        }
        let shown = names.len() - 9;
        match k {
            0 => assert_eq!(shown, 17 + 27),
            1 => assert_eq!(shown, 17 + 27 + 15),
            _ => assert_eq!(shown, 17 + 27 + 12),
        }
        println!("inverse FMU, {label}: {shown} registry outputs and traj_*: max rel. diff from rps3_reference {worst:.3e}");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}

/// The hydraulic parameters are parameters like the others: changed before initialization
/// they change the outputs as the reference says, and invalid ones are refused when
/// initialization ends, naming each.
#[test]
fn hydraulic_parameters_are_validated_and_used() {
    let p = hydraulic(Params::paper(), Some(2.1e7));
    let dir = scratch("hydraulic-params");
    let i = Inst::of(Inverse, &p, &dir);
    let a = api();
    unsafe { assert_eq!((a.enter_init)(i.c), St::Ok) };
    let new = [0.14, 0.1, 1e5, 1.5e7];
    assert_eq!(i.set(&HYDRAULIC_PARAM_NAMES, &new), St::Ok);
    unsafe { assert_eq!((a.exit_init)(i.c), St::Ok, "{}", i.log.dump()) };
    let mut f = p.get().clone();
    f.hydraulics = Some(Hydraulics { bore_diameter: new[0], rod_diameter: new[1], return_pressure: new[2], supply_pressure: Some(new[3]) });
    let changed = Params::new(f).unwrap();
    let names = ["p1", "p2", "p3", "Q1", "margin2", "P3", "side1"];
    let got = i.get(&names);
    let want = reference(&changed, &paper_state(0.0), &names);
    compare(std::slice::from_ref(&got), &[want], &names, "changed hydraulic parameters");
    let old = reference(&p, &paper_state(0.0), &names);
    assert!((got[0] - old[0]).abs() > 1e-3 * old[0].abs(), "the bore must change p1: {} vs {}", got[0], old[0]);

    let j = Inst::of(Inverse, &p, &dir);
    unsafe { assert_eq!((a.enter_init)(j.c), St::Ok) };
    assert_eq!(j.set(&HYDRAULIC_PARAM_NAMES, &[0.1, 0.1, -1.0, 2e7]), St::Ok);
    unsafe { assert_eq!((a.exit_init)(j.c), St::Error) };
    let msg = j.last("logStatusError").unwrap();
    assert!(msg.contains("hydraulics.rod_diameter = 0.1: expected < hydraulics.bore_diameter = 0.1"), "{msg}");
    assert!(msg.contains("hydraulics.return_pressure = -1: expected a finite pressure >= 0 (Pa)"), "{msg}");
    // Not finite: refused by fmi2SetReal at once.
    assert_eq!(j.set(&["hydraulics.supply_pressure"], &[f64::INFINITY]), St::Error);
    std::fs::remove_dir_all(&dir).unwrap();
}

const WRENCH_PARAMS: [&str; 6] = [
    "platform.external_force[1]",
    "platform.external_force[2]",
    "platform.external_force[3]",
    "platform.external_torque[1]",
    "platform.external_torque[2]",
    "platform.external_torque[3]",
];

fn bits(v: &[f64]) -> Vec<u64> {
    v.iter().map(|x| x.to_bits()).collect()
}

/// The external-wrench inputs (frame B) are the parameters platform.external_force and
/// external_torque plus the input: an FMU with inputs u and parameters p gives bit for bit
/// the outputs of one with parameters p + u, in both FMUs; the outputs that do not depend on
/// the loads (ModelStructure) do not change, the others do.
#[test]
fn the_external_wrench_inputs_equal_changing_the_parameters() {
    let u = [120.0, -75.0, -900.0, 40.0, -25.0, 60.0];
    for (label, p) in [("paper", hydraulic(Params::paper(), Some(2.1e7))), ("h2", hydraulic(h2(), Some(2.1e7)))] {
        let dir = scratch(&format!("wrench-{label}"));
        let base: Vec<f64> = WRENCH_PARAMS.iter().map(|n| p.to_array()[rps3_model::param_index(n).unwrap()]).collect();
        let summed: Vec<f64> = base.iter().zip(&u).map(|(b, x)| b + x).collect();
        // Inverse, input mode, at random states.
        let with_input = Inst::of(Inverse, &p, &dir);
        input_mode(&with_input);
        let with_param = Inst::of(Inverse, &p, &dir);
        let plain = Inst::of(Inverse, &p, &dir);
        input_mode(&plain);
        let a = api();
        unsafe {
            assert_eq!((a.enter_init)(with_param.c), St::Ok);
            assert_eq!((a.set_integer)(with_param.c, [with_param.vr("trajectory")].as_ptr(), 1, [0 as c_int].as_ptr()), St::Ok);
        }
        assert_eq!(with_param.set(&WRENCH_PARAMS, &summed), St::Ok);
        unsafe { assert_eq!((a.exit_init)(with_param.c), St::Ok, "{}", with_param.log.dump()) };
        assert_eq!(with_input.set(&WRENCH_NAMES, &u), St::Ok);
        let outputs = with_input.names(Causality::Output);
        let names: Vec<&str> = outputs.iter().map(String::as_str).collect();
        let mut rng = SplitMix64::new(77);
        let mut changed = vec![false; names.len()];
        for _ in 0..20 {
            let s = random_state(&mut rng, &p).to_array();
            for i in [&with_input, &with_param, &plain] {
                assert_eq!(i.set(&STATE_NAMES, &s), St::Ok);
            }
            let got = with_input.get(&names);
            assert_eq!(bits(&got), bits(&with_param.get(&names)), "{label}: inverse FMU, inputs vs parameters");
            let without = plain.get(&names);
            for (c, name) in names.iter().enumerate() {
                let loads = rps3_model::output(name).is_some_and(|o| o.depends_on_loads);
                if !loads {
                    assert_eq!(got[c].to_bits(), without[c].to_bits(), "{label}: {name} must not depend on the wrench");
                }
                changed[c] |= got[c] != without[c];
            }
        }
        for (c, name) in names.iter().enumerate() {
            let loads = rps3_model::output(name).is_some_and(|o| o.depends_on_loads);
            // side1..3 depend on the wrench only through the sign of F.
            assert!(changed[c] == loads || name.starts_with("side"), "{label}: {name}: changed {} with depends_on_loads {loads}", changed[c]);
        }
        // The wrench inputs can change in a run (inputs, not parameters): back to 0.
        assert_eq!(with_input.set(&WRENCH_NAMES, &[0.0; 6]), St::Ok);
        assert_eq!(bits(&with_input.get(&names)), bits(&plain.get(&names)));

        // Forward: the same steps with the wrench as inputs and as parameters.
        let f_in = Inst::of(Forward, &p, &dir);
        f_in.init();
        assert_eq!(f_in.set(&WRENCH_NAMES, &u), St::Ok);
        let f_par = Inst::of(Forward, &p, &dir);
        unsafe { assert_eq!((a.enter_init)(f_par.c), St::Ok) };
        assert_eq!(f_par.set(&WRENCH_PARAMS, &summed), St::Ok);
        unsafe { assert_eq!((a.exit_init)(f_par.c), St::Ok, "{}", f_par.log.dump()) };
        let f_plain = Inst::of(Forward, &p, &dir);
        f_plain.init();
        let names: Vec<&str> = FORWARD_OUTPUTS.to_vec();
        assert_eq!(bits(&f_in.get(&names)), bits(&f_par.get(&names)), "{label}: forward FMU at t = 0");
        for k in 0..30 {
            for i in [&f_in, &f_par, &f_plain] {
                assert_eq!(i.step(k as f64 * 0.01, 0.01), St::Ok, "{}", i.log.dump());
            }
            assert_eq!(bits(&f_in.get(&names)), bits(&f_par.get(&names)), "{label}: forward FMU, step {k}");
        }
        assert_ne!(f_in.get(&["z"]), f_plain.get(&["z"]), "{label}: the wrench must move the platform");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}

/// A wrench input whose sum with the parameter is not finite is a refused state
/// (fmi2Discard naming the input and the parameter), not an error, and the instance goes on.
#[test]
fn a_wrench_that_overflows_is_refused_by_name() {
    let i = Inst::new(Inverse);
    let a = api();
    unsafe {
        assert_eq!((a.enter_init)(i.c), St::Ok);
        assert_eq!((a.set_integer)(i.c, [i.vr("trajectory")].as_ptr(), 1, [0 as c_int].as_ptr()), St::Ok);
    }
    assert_eq!(i.set(&["platform.external_force[3]"], &[1e308]), St::Ok);
    unsafe { assert_eq!((a.exit_init)(i.c), St::Ok, "{}", i.log.dump()) };
    assert_eq!(i.set(&["F_ext_z"], &[1e308]), St::Ok);
    let (st, _) = i.try_get(&["F1"]);
    assert_eq!(st, St::Discard, "{}", i.log.dump());
    let msg = i.last("logStatusDiscard").unwrap();
    assert!(msg.contains("the input F_ext_z = 1e308 added to platform.external_force[3] = 1e308 gives inf: expected a finite load"), "{msg}");
    assert_eq!(i.step(0.0, 0.01), St::Discard);
    assert!(i.last("logStatusDiscard").unwrap().contains("F_ext_z"));
    unsafe { assert_eq!((a.reset)(i.c), St::Ok) };
}
