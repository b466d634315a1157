//! The inverse FMU's trajectory mode following a motion file (`motion_file`, a String
//! parameter): from the resources folder or an absolute path, validated at the end of
//! initialization with named errors, against rps3-reference on the motion's states, through
//! FMU states (the motion travels with the state), and fmi2GetString / fmi2SetString.
//!
//! A module of the `abi` test crate, so that `.ci/sanitize.sh` runs it under valgrind too.

use std::ffi::{c_char, c_int};
use std::path::PathBuf;

use crate::common::*;
use rps3_fmu::FmuKind::{Forward, Inverse};
use rps3_model::motion::Motion;
use rps3_model::Params;

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("rps3-fmu-motion-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

const NAMES: [&str; 9] = ["F1", "F2", "F3", "Ldd2", "fS2y", "nR3x", "traj_z", "traj_betad", "traj_gammadd"];

fn reference(p: &Params, m: &Motion, t: f64) -> Vec<f64> {
    let s = m.state(t);
    let d = rps3_reference::design_outputs(p, &s).unwrap().to_array();
    NAMES
        .iter()
        .map(|n| match rps3_model::output(n) {
            Some(o) => o.of(&d),
            None => {
                let q = &n["traj_".len()..];
                s.to_array()[rps3_model::STATE_NAMES.iter().position(|x| *x == q).unwrap()]
            }
        })
        .collect()
}

/// Relative difference, with 1 (N, N.m, m, rad and their rates) as the floor of the scale.
fn rel(got: &[f64], want: &[f64]) -> f64 {
    got.iter().zip(want).map(|(g, w)| (g - w).abs() / w.abs().max(1.0)).fold(0.0, f64::max)
}

/// Instantiated -> StepComplete with `motion_file` set (start time `t0`); the status of
/// fmi2ExitInitializationMode.
fn init_with(i: &Inst, motion_file: &str, t0: f64) -> St {
    let a = api();
    unsafe {
        assert_eq!((a.setup_experiment)(i.c, 0, 0.0, t0, 0, 0.0), St::Ok);
        assert_eq!((a.enter_init)(i.c), St::Ok);
    }
    assert_eq!(i.get_string("motion_file"), "", "the default is the paper trajectory");
    assert_eq!(i.set_string("motion_file", motion_file), St::Ok, "{}", i.log.dump());
    unsafe { (a.exit_init)(i.c) }
}

fn bits(v: &[f64]) -> Vec<u64> {
    v.iter().map(|x| x.to_bits()).collect()
}

/// The example motion of the archive (resources/lift.toml), by its file name from the
/// resources folder and by an absolute path, stepped over its 16 s and past them (at rest),
/// against the reference at the motion's states.
#[test]
fn the_trajectory_mode_follows_a_motion_file() {
    let p = Params::paper();
    let dir = scratch("follow");
    let (name, text) = rps3_fmu::EXAMPLE_MOTION;
    std::fs::write(dir.join(name), text).unwrap();
    let m = Motion::parse(text, "lift.toml").unwrap();
    let mut worst: f64 = 0.0;
    for given in [name.to_string(), dir.join(name).display().to_string()] {
        let i = Inst::of(Inverse, &p, &dir);
        assert_eq!(init_with(&i, &given, 0.0), St::Ok, "{}", i.log.dump());
        assert_eq!(i.get_string("motion_file"), given);
        let h = 0.05;
        for k in 0..=360 {
            let t = k as f64 * h;
            let got = i.get(&NAMES);
            let want = reference(&p, &m, t);
            let r = rel(&got, &want);
            assert!(r <= 1e-9, "{given} at t = {t}: {got:?} vs {want:?} ({r:e})");
            worst = worst.max(r);
            assert_eq!(i.step(t, h), St::Ok, "{}", i.log.dump());
        }
        // After the last waypoint (16 s): at rest there.
        assert_eq!(i.get(&["traj_z", "traj_zd", "traj_gamma"]), vec![0.45, 0.0, 0.01]);
        // The paper trajectory's parameters are not used.
        assert_ne!(i.get(&["F1"]), Inst::new(Inverse).tap_init().get(&["F1"]));
    }
    println!("inverse FMU following lift.toml (0..18 s by 0.05 s): max rel. diff from rps3_reference {worst:.3e}");
    // Input mode ignores the motion file, even one that does not exist.
    let j = Inst::of(Inverse, &p, &dir);
    let a = api();
    unsafe {
        assert_eq!((a.enter_init)(j.c), St::Ok);
        assert_eq!((a.set_integer)(j.c, [j.vr("trajectory")].as_ptr(), 1, [0 as c_int].as_ptr()), St::Ok);
    }
    assert_eq!(j.set_string("motion_file", "nowhere.toml"), St::Ok);
    unsafe { assert_eq!((a.exit_init)(j.c), St::Ok, "{}", j.log.dump()) };
    std::fs::remove_dir_all(&dir).unwrap();
}

trait TapInit {
    fn tap_init(self) -> Self;
}

impl TapInit for Inst {
    fn tap_init(self) -> Inst {
        self.init();
        self
    }
}

/// What is wrong with a motion file is an error at the end of initialization that names the
/// file and the problem; motion_file is a fixed parameter and a String.
#[test]
fn bad_motion_files_are_refused_naming_the_file_and_the_problem() {
    let p = Params::paper();
    let dir = scratch("bad");
    std::fs::write(dir.join("syntax.toml"), "profile = \"sine\"\n").unwrap();
    std::fs::write(
        dir.join("low.toml"),
        "[[waypoint]]\nt = 0.0\nz = 0.516\nbeta = 0.0\ngamma = 0.0\n[[waypoint]]\nt = 2.0\nz = 0.3\nbeta = 0.0\ngamma = 0.0\n",
    )
    .unwrap();
    std::fs::write(
        dir.join("late.toml"),
        "[[waypoint]]\nt = 5.0\nz = 0.5\nbeta = 0.0\ngamma = 0.0\n[[waypoint]]\nt = 5.0\nz = 0.5\nbeta = 0.0\ngamma = 0.0\n",
    )
    .unwrap();
    let shown = |f: &str| dir.join(f).display().to_string();
    let cases = [
        ("missing.toml", vec![format!("motion_file = \"missing.toml\": {}: cannot read the motion file", shown("missing.toml"))]),
        ("syntax.toml", vec![format!("{}:1:11: unknown variant `sine`", shown("syntax.toml"))]),
        (
            "low.toml",
            vec![
                format!("{}: waypoint[2] (t = 2 s) is outside the workspace: leg ", shown("low.toml")),
                "m is below limits.leg_length min 0.3 m".into(),
            ],
        ),
        ("late.toml", vec!["waypoint[2].t = 5: expected a time after waypoint[1].t = 5".into()]),
    ];
    for (given, wants) in cases {
        let i = Inst::of(Inverse, &p, &dir);
        assert_eq!(init_with(&i, given, 0.0), St::Error, "{given}");
        let msg = i.last("logStatusError").unwrap();
        assert!(msg.starts_with("fmi2ExitInitializationMode: motion_file = "), "{msg}");
        for w in wants {
            assert!(msg.contains(&w), "{given}: {msg:?} lacks {w:?}");
        }
    }
    // A relative name without a resources folder.
    let i = Inst::new(Inverse);
    assert_eq!(init_with(&i, "lift.toml", 0.0), St::Error);
    assert!(i
        .last("logStatusError")
        .unwrap()
        .contains("the importer gave no fmuResourceLocation; give an absolute path"));
    // A fixed parameter: not after initialization; not through the other types; NULL refused.
    let j = Inst::new(Inverse);
    j.init();
    assert_eq!(j.set_string("motion_file", "x.toml"), St::Error);
    assert!(
        j.last("logStatusError").unwrap().contains("motion_file (value reference 130) is a fixed parameter"),
        "{}",
        j.log.dump()
    );
    let k = Inst::new(Inverse);
    let vr = [k.vr("motion_file")];
    unsafe {
        assert_eq!((api().set_string)(k.c, vr.as_ptr(), 1, [std::ptr::null::<c_char>()].as_ptr()), St::Error);
        assert!(k.last("logStatusError").unwrap().contains("fmi2SetString: value[0] is NULL"));
        assert_eq!((api().reset)(k.c), St::Ok);
        let mut x = [0.0];
        assert_eq!((api().enter_init)(k.c), St::Ok);
        assert_eq!((api().get_real)(k.c, vr.as_ptr(), 1, x.as_mut_ptr()), St::Error);
        assert!(k.last("logStatusError").unwrap().contains("(motion_file) is a String variable, not Real"));
    }
    // The forward FMU has no String variable.
    let f = Inst::new(Forward);
    f.init();
    let mut s = [std::ptr::null::<c_char>()];
    unsafe { assert_eq!((api().get_string)(f.c, [0u32].as_ptr(), 1, s.as_mut_ptr()), St::Error) };
    std::fs::remove_dir_all(&dir).unwrap();
}

/// The motion travels with an FMU state: serialized, deserialized into an instance of an FMU
/// whose resources folder has no motion file, it goes on bit for bit.
#[test]
fn an_fmu_state_carries_the_motion() {
    let p = Params::paper();
    let dir = scratch("state");
    let (name, text) = rps3_fmu::EXAMPLE_MOTION;
    std::fs::write(dir.join(name), text).unwrap();
    let i = Inst::of(Inverse, &p, &dir);
    assert_eq!(init_with(&i, name, 0.0), St::Ok);
    for k in 0..20 {
        assert_eq!(i.step(k as f64 * 0.1, 0.1), St::Ok);
    }
    let s = i.save();
    let mut size = 0usize;
    let a = api();
    unsafe { assert_eq!((a.serialized_size)(i.c, s, &mut size), St::Ok) };
    let mut buf = vec![0 as c_char; size];
    unsafe { assert_eq!((a.serialize)(i.c, s, buf.as_mut_ptr(), size), St::Ok) };
    i.free_state(s);
    let other = scratch("state-other");
    let j = Inst::of(Inverse, &p, &other);
    let mut s2: C = std::ptr::null_mut();
    unsafe { assert_eq!((a.deserialize)(j.c, buf.as_ptr(), size, &mut s2), St::Ok, "{}", j.log.dump()) };
    j.restore(s2);
    j.free_state(s2);
    assert_eq!(j.get_string("motion_file"), name);
    for k in 20..60 {
        let t = k as f64 * 0.1;
        assert_eq!(bits(&i.get(&NAMES)), bits(&j.get(&NAMES)), "t = {t}");
        assert_eq!(i.step(t, 0.1), St::Ok);
        assert_eq!(j.step(t, 0.1), St::Ok, "{}", j.log.dump());
    }
    // A truncated string section is refused, naming where.
    let mut s3: C = std::ptr::null_mut();
    unsafe { assert_eq!((a.deserialize)(j.c, buf.as_ptr(), size - 3, &mut s3), St::Error) };
    assert!(j.last("logStatusError").unwrap().contains("the state ends at byte"), "{}", j.log.dump());
    std::fs::remove_dir_all(&dir).unwrap();
    std::fs::remove_dir_all(&other).unwrap();
}
