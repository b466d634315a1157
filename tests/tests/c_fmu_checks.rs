//! The C FMU runtime's parameter and motion files (fmu/c/rps3_fmu_params.c,
//! fmu/c/rps3_fmu_motion.c) against the Rust they replace, called through a test shim
//! (tests/c/fmu_test_shim.c) in a static library that tests/build.rs compiles:
//!
//! - validation: the same verdict and the same message (every problem, in order, joined as
//!   the Rust FMU runtime joins them) as rps3-model on every rule's case
//!   (tests/fixtures/validation_cases.rs), on the fuzz corpus and on random parameter sets,
//!   valid and broken;
//! - the home-pose kinematics bit for bit, the workspace check's verdict and message on random
//!   states;
//! - Rust's float formatting (`{}`, `{:?}`, `{:e}`) on random doubles;
//! - `params_txt` through the C reader bit for bit, the resources folder, file: URIs;
//! - motion files: the same verdict as `Motion::parse` (and the same message for every rule
//!   and schema error), the same waypoints, and `Motion::state` on sampled times.
//!
//! Every comparison prints what it counted, so that a run shows the agreement measured.

use std::ffi::{c_char, c_int, c_void, CStr, CString};

use rps3_model::motion::Motion;
use rps3_model::testing::{parse_unvalidated, random_params, SplitMix64};
use rps3_model::{
    home_pose, Format, Hydraulics, LimitSpec, Limits, ParamFile, Params, DEFAULT_DET_JA_RATIO, DEFAULT_HOME,
    DEFAULT_LEG_LENGTH_FACTORS, LIMIT_NAMES, N_LIMITS, N_PARAMS, PAPER_FLAT, PAPER_LIMITS, PAPER_TOML, PARAM_NAMES,
};

include!("../fixtures/validation_cases.rs");

#[repr(C)]
struct CMotion {
    _opaque: [u8; 0],
}

#[cfg(rps3_c_fmu_checks)]
#[link(name = "rps3_c_fmu_checks", kind = "static")]
extern "C" {
    fn rps3_test_validate(
        model: *const f64,
        limits: *const f64,
        hydraulics: *const f64,
        has_hydraulics: c_int,
        has_supply: c_int,
        det_ja_home: *mut f64,
        msg: *mut c_char,
        size: usize,
    ) -> c_int;
    fn rps3_test_workspace(
        model: *const f64,
        limits: *const f64,
        det_ja_home: f64,
        q: *const f64,
        leg_len: *const f64,
        det_ja: f64,
        msg: *mut c_char,
        size: usize,
    ) -> c_int;
    fn rps3_test_paper(model: *mut f64, limits: *mut f64, has_hydraulics: *mut c_int);
    fn rps3_test_resources(
        location: *const c_char,
        model: *mut f64,
        limits: *mut f64,
        hydraulics: *mut f64,
        flags: *mut c_int,
        guid: *mut c_char,
        source: *mut c_char,
        dir: *mut c_char,
        msg: *mut c_char,
        size: usize,
    ) -> c_int;
    fn rps3_test_params_txt(
        text: *const c_char,
        file: *const c_char,
        model: *mut f64,
        limits: *mut f64,
        hydraulics: *mut f64,
        flags: *mut c_int,
        msg: *mut c_char,
        size: usize,
    ) -> c_int;
    fn rps3_test_uri(uri: *const c_char, msg: *mut c_char, size: usize) -> *mut c_char;
    fn rps3_test_free(p: *mut c_void);
    fn rps3_test_fmt(v: f64, style: c_int, out: *mut c_char);
    fn rps3_test_motion_parse(path: *const c_char, text: *const c_char, msg: *mut c_char, size: usize) -> *mut CMotion;
    fn rps3_test_motion_load(
        dir: *const c_char,
        name: *const c_char,
        model: *const f64,
        limits: *const f64,
        det_ja_home: f64,
        msg: *mut c_char,
        size: usize,
    ) -> *mut CMotion;
    fn rps3_test_motion_free(m: *mut CMotion);
    fn rps3_motion_state(m: *const CMotion, t: f64, s: *mut f64);
    fn rps3_motion_path(m: *const CMotion) -> *const c_char;
    fn rps3_motion_text(m: *const CMotion) -> *const c_char;
    fn rps3_pose_kinematics(model: *const f64, q: *const f64, leg_len: *mut f64, det_ja: *mut f64);
    static rps3_param_names: [*const c_char; N_PARAMS];
    static rps3_limit_names: [*const c_char; N_LIMITS];
    static rps3_hydraulic_param_names: [*const c_char; 4];
}

/// Without the library (the C did not compile), every test fails with the compiler's message.
#[cfg(not(rps3_c_fmu_checks))]
fn c_library_missing() -> ! {
    panic!("tests/build.rs could not build the C FMU runtime's files: {}", env!("RPS3_C_FMU_CHECKS_ERROR"))
}

const MSG: usize = 8192;

fn text_of(buf: &[u8]) -> String {
    let end = buf.iter().position(|&b| b == 0).unwrap_or(buf.len());
    String::from_utf8_lossy(&buf[..end]).into_owned()
}

fn cstr(s: &str) -> CString {
    CString::new(s).expect("no NUL in test strings")
}

/// The flat values the C runtime is given: the parameters, the limits with every default
/// filled in (an FMU always has all of them), the hydraulics.
struct Flat {
    model: [f64; N_PARAMS],
    limits: [f64; N_LIMITS],
    hydraulics: Option<Hydraulics>,
}

impl Flat {
    /// A file's values with its `[limits]` defaults resolved as rps3-model resolves them
    /// (the leg length range from the home pose's legs), and the same file with those limits
    /// given explicitly: the Rust side of the comparison.
    fn of(file: &ParamFile) -> (Flat, ParamFile) {
        let model = file.to_array();
        let s = file.limits;
        let home = s.home.unwrap_or(DEFAULT_HOME);
        let leg_length = s.leg_length.unwrap_or_else(|| {
            let kin = home_pose(&model, &home);
            let shortest = kin.leg_len.iter().copied().fold(f64::INFINITY, f64::min);
            let longest = kin.leg_len.iter().copied().fold(0.0, f64::max);
            [DEFAULT_LEG_LENGTH_FACTORS[0] * shortest, DEFAULT_LEG_LENGTH_FACTORS[1] * longest]
        });
        let unbounded = [f64::NEG_INFINITY, f64::INFINITY];
        let l = Limits {
            leg_length,
            z: s.z.unwrap_or(unbounded),
            beta: s.beta.unwrap_or(unbounded),
            gamma: s.gamma.unwrap_or(unbounded),
            home,
            det_ja_ratio: s.det_ja_ratio.unwrap_or(DEFAULT_DET_JA_RATIO),
        };
        let mut explicit = file.clone();
        explicit.limits = LimitSpec {
            leg_length: Some(l.leg_length),
            z: Some(l.z),
            beta: Some(l.beta),
            gamma: Some(l.gamma),
            home: Some(l.home),
            det_ja_ratio: Some(l.det_ja_ratio),
        };
        (Flat { model, limits: l.to_array(), hydraulics: file.hydraulics }, explicit)
    }

    fn hydraulic_array(&self) -> [f64; 4] {
        self.hydraulics.map_or([0.0; 4], |h| [h.bore_diameter, h.rod_diameter, h.return_pressure, h.supply_pressure.unwrap_or(0.0)])
    }
}

/// rps3-model's verdict as the Rust FMU runtime reports it (fmu/src/instance.rs `params`):
/// det JA(home), or "invalid parameters: <key> = <value>: expected <what>; ...".
fn rust_verdict(file: ParamFile) -> Result<f64, String> {
    Params::new(file).map(|p| p.workspace().det_ja_home).map_err(|e| {
        let lines: Vec<String> = e.0.iter().map(|p| format!("{} = {}: expected {}", p.key, p.value, p.expected)).collect();
        format!("invalid parameters: {}", lines.join("; "))
    })
}

#[cfg(rps3_c_fmu_checks)]
fn c_verdict(f: &Flat) -> Result<f64, String> {
    let mut msg = vec![0u8; MSG];
    let mut det = 0.0;
    let h = f.hydraulic_array();
    let (has_h, has_s) = (f.hydraulics.is_some(), f.hydraulics.is_some_and(|h| h.supply_pressure.is_some()));
    // SAFETY: arrays of the sizes the shim reads, a message buffer of MSG bytes.
    let r = unsafe {
        rps3_test_validate(
            f.model.as_ptr(),
            f.limits.as_ptr(),
            h.as_ptr(),
            c_int::from(has_h),
            c_int::from(has_s),
            &mut det,
            msg.as_mut_ptr().cast(),
            MSG,
        )
    };
    if r == 0 {
        Ok(det)
    } else {
        Err(text_of(&msg))
    }
}

#[cfg(not(rps3_c_fmu_checks))]
fn c_verdict(_: &Flat) -> Result<f64, String> {
    c_library_missing()
}

/// Compares C and Rust on one file; returns whether it was valid.
fn compare_file(what: &str, file: &ParamFile) -> bool {
    let (flat, explicit) = Flat::of(file);
    let rust = rust_verdict(explicit);
    let c = c_verdict(&flat);
    match (&rust, &c) {
        (Ok(a), Ok(b)) => assert_eq!(a.to_bits(), b.to_bits(), "{what}: det JA(home) {a:?} (Rust) vs {b:?} (C)"),
        _ => assert_eq!(c, rust, "{what}: C (left) and rps3-model (right) disagree"),
    }
    rust.is_ok()
}

#[test]
fn validation_agrees_on_every_rules_case() {
    let (mut compared, mut structural) = (0, 0);
    let mut texts: Vec<(String, String)> =
        CASES.iter().map(|(what, find, replace, _)| (what.to_string(), PAPER_TOML.replacen(find, replace, 1))).collect();
    // model/tests/validation.rs's other cases: several problems at once, a singular home.
    texts.push((
        "all problems at once".into(),
        PAPER_TOML
            .replacen("mass = 1821.55", "mass = -1.0", 1)
            .replacen("com_from_base = 0.17", "com_from_base = -0.17", 1)
            .replacen("base = [0.208, 2.135, 0.03]", "base = [0.208, 2.2, 0.03]", 1),
    ));
    let flat = Params::paper().to_array();
    let det = |z: f64| home_pose(&flat, &[z, 0.0, 0.0]).det_ja;
    let (mut lo, mut hi) = (0.05, 0.07);
    for _ in 0..80 {
        let mid = 0.5 * (lo + hi);
        if det(mid).signum() == det(lo).signum() {
            lo = mid
        } else {
            hi = mid
        }
    }
    texts.push((
        "singular home".into(),
        PAPER_TOML.replacen("leg_length = [0.30, 0.60]", &format!("leg_length = [0.001, 0.60]\nhome = [{lo}, 0.0, 0.0]"), 1),
    ));
    texts.push(("the paper robot".into(), PAPER_TOML.to_string()));
    texts.push(("no [limits]".into(), PAPER_TOML.split("\n[limits]").next().unwrap().to_string()));
    for (what, text) in &texts {
        match parse_unvalidated(text, Format::Toml, "robot.toml") {
            // Unknown keys, missing keys, wrong types: the file's structure, which the C
            // runtime never sees (its values arrive as FMU variables).
            Err(_) => structural += 1,
            Ok(file) => {
                compare_file(what, &file);
                compared += 1;
            }
        }
    }
    println!("validation cases: {compared} compared (same verdict and message), {structural} structural (not a parameter set)");
    assert!(compared >= 36, "{compared}");
}

#[test]
fn validation_agrees_on_the_fuzz_corpus() {
    let dir = rps3_tests::repo_root().join("fuzz/corpus/params_parse");
    let (mut compared, mut skipped) = (0, 0);
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        // The fuzz target's layout: byte 0 picks the format (even: TOML, odd: JSON), the
        // rest is the file (fuzz/fuzz_targets/params_parse.rs).
        let bytes = std::fs::read(&path).unwrap();
        let Some((&selector, rest)) = bytes.split_first() else { continue };
        let Ok(text) = std::str::from_utf8(rest) else {
            skipped += 1;
            continue;
        };
        let format = if selector % 2 == 0 { Format::Toml } else { Format::Json };
        match parse_unvalidated(&text, format, "corpus") {
            Ok(file) => {
                compare_file(&path.display().to_string(), &file);
                compared += 1;
            }
            Err(_) => skipped += 1,
        }
    }
    println!("fuzz corpus: {compared} parameter files compared, {skipped} not parameter files");
    assert!(compared >= 4);
}

/// One random edit of a parameter set that may break a rule.
fn mutate(r: &mut SplitMix64, file: &mut ParamFile) {
    let pick = |r: &mut SplitMix64, n: usize| (r.next_u64() % n as u64) as usize;
    let specials = [0.0, -0.0, -1.0, f64::NAN, f64::INFINITY, f64::NEG_INFINITY, 1e-300, 1e300, 2.5];
    let mut a = file.to_array();
    let mut l = Limits::from_array(&Flat::of(file).0.limits);
    match pick(r, 10) {
        0 => a[pick(r, N_PARAMS)] = specials[pick(r, specials.len())],
        1 => {
            let i = pick(r, N_PARAMS);
            a[i] *= r.uniform(-3.0, 3.0);
        }
        // Asymmetric inertia, broken geometry, axial inertia above twice the transverse.
        2 => a[[5, 6, 9][pick(r, 3)]] += r.uniform(-10.0, 10.0),
        3 => a[[40, 43, 44][pick(r, 3)]] += r.uniform(-1e-11, 1e-11) * [1.0, 1e3][pick(r, 2)],
        4 => a[[22, 26][pick(r, 2)]] = a[[21, 25][pick(r, 2)]] * r.uniform(1.9, 2.2),
        // Inertia: not positive definite, or against the triangle inequality.
        5 => a[[4, 8, 12][pick(r, 3)]] *= [-1.0, 3.0, 0.1][pick(r, 3)],
        6 => {
            let mut v = l.to_array();
            v[pick(r, N_LIMITS)] = specials[pick(r, specials.len())];
            l = Limits::from_array(&v);
        }
        7 => {
            let k = pick(r, 4);
            let ranges = [&mut l.leg_length, &mut l.z, &mut l.beta, &mut l.gamma];
            let range = ranges.into_iter().nth(k).unwrap();
            let centre = [0.45, 0.516, 0.0, 0.0][k];
            *range = [centre + r.uniform(-0.2, 0.1), centre + r.uniform(-0.1, 0.2)];
        }
        8 => {
            l.home = [r.uniform(0.0, 0.7), r.uniform(-0.3, 0.3), r.uniform(-0.3, 0.3)];
            l.det_ja_ratio = [0.05, 0.5, 1.0, 1.5, -0.1][pick(r, 5)];
        }
        _ => {
            let v = |r: &mut SplitMix64| if r.uniform(0.0, 1.0) < 0.2 { specials[pick(r, specials.len())] } else { r.uniform(0.0, 0.2) };
            let supply = if pick(r, 2) == 0 { None } else { Some(v(r) * 1e8) };
            file.hydraulics =
                Some(Hydraulics { bore_diameter: v(r), rod_diameter: v(r), return_pressure: v(r) * 1e6, supply_pressure: supply });
        }
    }
    let (limits, hydraulics) = (l.to_spec(), file.hydraulics);
    *file = ParamFile::from_array(&a);
    file.limits = LimitSpec { leg_length: Some(l.leg_length), z: Some(l.z), beta: Some(l.beta), gamma: Some(l.gamma), ..limits };
    file.hydraulics = hydraulics;
}

#[test]
fn validation_agrees_on_random_parameter_sets() {
    let mut r = SplitMix64::new(0x18_c0de);
    let (mut valid, mut invalid) = (0, 0);
    for i in 0..1500 {
        let mut file = random_params(&mut r).into_inner();
        if i >= 300 {
            for _ in 0..1 + r.next_u64() % 3 {
                mutate(&mut r, &mut file);
            }
        }
        if compare_file(&format!("random set {i}"), &file) {
            valid += 1;
        } else {
            invalid += 1;
        }
    }
    println!("random parameter sets: {valid} valid, {invalid} invalid, all with the same verdict and message");
    assert!(valid >= 300 && invalid >= 500, "{valid} {invalid}");
}

#[test]
fn paper_robot_and_names_are_rps3_models() {
    #[cfg(not(rps3_c_fmu_checks))]
    c_library_missing();
    #[cfg(rps3_c_fmu_checks)]
    {
        let (mut model, mut limits, mut has_h) = ([0.0; N_PARAMS], [0.0; N_LIMITS], 1);
        // SAFETY: arrays of the sizes the shim writes.
        unsafe { rps3_test_paper(model.as_mut_ptr(), limits.as_mut_ptr(), &mut has_h) };
        assert_eq!(model.map(f64::to_bits), PAPER_FLAT.map(f64::to_bits));
        assert_eq!(limits.map(f64::to_bits), PAPER_LIMITS.map(f64::to_bits));
        assert_eq!(has_h, 0);
        assert_eq!(Params::paper().to_array().map(f64::to_bits), model.map(f64::to_bits));
        // SAFETY: the tables are const arrays of NUL-terminated strings.
        let names = |p: &[*const c_char]| -> Vec<String> {
            p.iter().map(|s| unsafe { CStr::from_ptr(*s) }.to_string_lossy().into_owned()).collect()
        };
        // SAFETY: reading const C tables.
        let (pn, ln, hn) = unsafe { (names(&rps3_param_names), names(&rps3_limit_names), names(&rps3_hydraulic_param_names)) };
        assert_eq!(pn, PARAM_NAMES);
        assert_eq!(ln, LIMIT_NAMES);
        assert_eq!(hn, rps3_fmu::variables::HYDRAULIC_PARAM_NAMES);
    }
}

#[cfg(rps3_c_fmu_checks)]
fn c_kinematics(model: &[f64; N_PARAMS], q: &[f64; 3]) -> ([f64; 3], f64) {
    let (mut l, mut d) = ([0.0; 3], 0.0);
    // SAFETY: arrays of the sizes the C reads and writes.
    unsafe { rps3_pose_kinematics(model.as_ptr(), q.as_ptr(), l.as_mut_ptr(), &mut d) };
    (l, d)
}

#[cfg(rps3_c_fmu_checks)]
fn c_workspace(model: &[f64; N_PARAMS], limits: &[f64; N_LIMITS], det_home: f64, q: &[f64; 3], l: &[f64; 3], d: f64) -> Result<(), String> {
    let mut msg = vec![0u8; MSG];
    // SAFETY: arrays of the sizes the shim reads, a message buffer of MSG bytes.
    let r = unsafe {
        rps3_test_workspace(model.as_ptr(), limits.as_ptr(), det_home, q.as_ptr(), l.as_ptr(), d, msg.as_mut_ptr().cast(), MSG)
    };
    match r {
        0 => Ok(()),
        1 => Err(text_of(&msg)),
        other => panic!("rps3_workspace_check returned {other}"),
    }
}

#[test]
fn kinematics_and_workspace_check_agree_on_random_states() {
    #[cfg(not(rps3_c_fmu_checks))]
    c_library_missing();
    #[cfg(rps3_c_fmu_checks)]
    {
        let mut r = SplitMix64::new(14);
        let (mut inside, mut outside, mut poses) = (0, 0, 0);
        let mut by_limit = std::collections::BTreeMap::<String, usize>::new();
        for i in 0..200 {
            let p = random_params(&mut r);
            // Some sets with coordinate ranges and a stricter ratio.
            let p = if i % 2 == 1 {
                let mut l = *p.limits();
                l.z = [r.uniform(0.4, 0.5), r.uniform(0.53, 0.6)];
                l.beta = [r.uniform(-0.08, -0.01), r.uniform(0.01, 0.08)];
                l.gamma = [f64::NEG_INFINITY, r.uniform(0.01, 0.08)];
                l.det_ja_ratio = r.uniform(0.05, 0.9);
                match Params::from_arrays(&p.to_array(), &l.to_array()) {
                    Ok(q) => q,
                    Err(_) => p,
                }
            } else {
                p
            };
            let (model, limits, ws) = (p.to_array(), p.limits_array(), *p.workspace());
            for j in 0..100 {
                let mut q = [r.uniform(0.0, 0.8), r.uniform(-0.4, 0.4), r.uniform(-0.4, 0.4)];
                if j % 37 == 0 {
                    q[(j / 37) % 3] = f64::NAN;
                }
                let kin = home_pose(&model, &q);
                let (l, d) = c_kinematics(&model, &q);
                // Bit for bit; any NaN equals any NaN (its sign and payload carry nothing).
                let bits = |v: f64| if v.is_nan() { f64::NAN.to_bits() } else { v.to_bits() };
                assert_eq!(l.map(bits), kin.leg_len.map(bits), "leg lengths at {q:?}");
                assert_eq!(bits(d), bits(kin.det_ja), "det JA at {q:?}");
                poses += 1;
                let rust = ws.check(&q, &kin.leg_len, kin.det_ja).map_err(|e| e.to_string());
                let c = c_workspace(&model, &limits, ws.det_ja_home, &q, &l, d);
                assert_eq!(c, rust, "set {i}, q = {q:?}");
                match &rust {
                    Ok(()) => inside += 1,
                    Err(e) => {
                        outside += 1;
                        let key = e.split(" is ").next().unwrap_or("").split(" = ").next().unwrap_or("").to_string();
                        let key = if key.starts_with("leg ") { "leg length".into() } else { key };
                        *by_limit.entry(key).or_default() += 1;
                    }
                }
            }
        }
        println!("kinematics: {poses} poses bit for bit; workspace check: {inside} inside, {outside} outside, same verdict and message; refusals by limit {by_limit:?}");
        assert!(inside > 1000 && outside > 1000, "{inside} {outside}");
    }
}

#[test]
fn float_formatting_is_rusts() {
    #[cfg(not(rps3_c_fmu_checks))]
    c_library_missing();
    #[cfg(rps3_c_fmu_checks)]
    {
        let mut r = SplitMix64::new(3);
        let mut values = vec![0.0, -0.0, 1.0, 0.1, 0.3, 1e-4, 9.999e-5, 1e16, 9.9e15, 1e21, 1e22, 123456.789, 5e-324, f64::MAX, f64::MIN_POSITIVE, f64::NAN, f64::INFINITY, f64::NEG_INFINITY, 1821.55, -9.81, 0.516, 2.0f64.powi(60)];
        for _ in 0..20000 {
            values.push(f64::from_bits(r.next_u64()));
            values.push(r.uniform(-1e3, 1e3));
            values.push(r.uniform(0.0, 1.0) * 10f64.powi((r.next_u64() % 40) as i32 - 20));
        }
        let mut out = vec![0u8; 512];
        for v in &values {
            for (style, want) in [(0, format!("{v}")), (1, format!("{v:?}")), (2, format!("{v:e}"))] {
                // SAFETY: out holds RPS3_F64_BUF (400) bytes and more.
                unsafe { rps3_test_fmt(*v, style, out.as_mut_ptr().cast()) };
                assert_eq!(text_of(&out), want, "style {style} of {:#x}", v.to_bits());
            }
        }
        println!("float formatting: {} doubles in 3 styles, identical to Rust's", values.len());
    }
}

fn hydraulic_flags(h: Option<&Hydraulics>) -> [c_int; 2] {
    [c_int::from(h.is_some()), c_int::from(h.is_some_and(|h| h.supply_pressure.is_some()))]
}

#[cfg(rps3_c_fmu_checks)]
fn c_params_txt(text: &str, file: &str) -> Result<([f64; N_PARAMS], [f64; N_LIMITS], [f64; 4], [c_int; 2]), String> {
    let (mut m, mut l, mut h, mut flags) = ([0.0; N_PARAMS], [0.0; N_LIMITS], [0.0; 4], [0; 2]);
    let mut msg = vec![0u8; MSG];
    let (t, f) = (cstr(text), cstr(file));
    // SAFETY: NUL-terminated strings, arrays of the sizes the shim writes.
    let r = unsafe {
        rps3_test_params_txt(t.as_ptr(), f.as_ptr(), m.as_mut_ptr(), l.as_mut_ptr(), h.as_mut_ptr(), flags.as_mut_ptr(), msg.as_mut_ptr().cast(), MSG)
    };
    if r == 0 {
        Ok((m, l, h, flags))
    } else {
        Err(text_of(&msg))
    }
}

#[test]
fn params_txt_round_trips_through_the_c_reader() {
    #[cfg(not(rps3_c_fmu_checks))]
    c_library_missing();
    #[cfg(rps3_c_fmu_checks)]
    {
        let root = rps3_tests::repo_root();
        let mut sets = vec![Params::paper()];
        for f in ["params/h2.toml", "tests/fixtures/paper_hydraulics.toml", "tests/fixtures/h2.toml"] {
            sets.push(Params::load(root.join(f)).unwrap());
        }
        let mut r = SplitMix64::new(7);
        for i in 0..300 {
            let mut file = random_params(&mut r).into_inner();
            if i % 2 == 0 {
                let supply = (i % 4 == 0).then(|| r.uniform(1e7, 3e7));
                file.hydraulics = Some(Hydraulics { bore_diameter: r.uniform(0.05, 0.2), rod_diameter: r.uniform(0.01, 0.04), return_pressure: r.uniform(0.0, 1e6), supply_pressure: supply });
            }
            sets.push(Params::new(file).unwrap());
        }
        for p in &sets {
            let text = rps3_fmu::params_txt(p);
            let (m, l, h, flags) = c_params_txt(&text, "params.txt").unwrap_or_else(|e| panic!("{e}\n{text}"));
            assert_eq!(m.map(f64::to_bits), p.to_array().map(f64::to_bits));
            assert_eq!(l.map(f64::to_bits), p.limits_array().map(f64::to_bits));
            assert_eq!(flags, hydraulic_flags(p.hydraulics()));
            if let Some(hy) = p.hydraulics() {
                let want = [hy.bore_diameter, hy.rod_diameter, hy.return_pressure, hy.supply_pressure.unwrap_or(0.0)];
                assert_eq!(h.map(f64::to_bits), want.map(f64::to_bits));
            }
        }
        // The reader's errors name the file, the line and the key.
        let paper = rps3_fmu::params_txt(&Params::paper());
        let bad = [
            (paper.replacen("piston.mass 2.52", "piston.mass 2.52\ncolour 1.0", 1), "p.txt:28: unknown key colour"),
            (paper.replacen("piston.mass 2.52", "piston.mass 2,52", 1), "p.txt:27: piston.mass = 2,52: expected a number"),
            (paper.replacen("gravity[1] 0.0\n", "", 1), "p.txt: missing key gravity[1]"),
            (paper.replacen("piston.mass 2.52", "piston.mass 2.52\npiston.mass 2.5", 1), "p.txt:28: duplicate key piston.mass (first on line 27)"),
            (paper.replacen("piston.mass 2.52", "piston.mass", 1), "p.txt:27: expected \"<key> <value>\""),
            (format!("{paper}hydraulics.bore_diameter 0.1\n"), "go together"),
        ];
        for (text, want) in &bad {
            let e = c_params_txt(text, "p.txt").unwrap_err();
            assert!(e.contains(want), "{e:?} lacks {want:?}");
        }
        // Decimal points in any locale, whitespace, comments, CRLF.
        let loose = format!("  # comment\r\n\r\n{}", paper.replace('\n', "  \r\n").replacen("platform.mass 1821.55", "platform.mass\t1.82155e3", 1));
        let (m, ..) = c_params_txt(&loose, "p.txt").unwrap();
        assert_eq!(m.map(f64::to_bits), PAPER_FLAT.map(f64::to_bits));
        println!("params.txt: {} parameter sets round-tripped bit for bit, {} reader errors named", sets.len(), bad.len());
    }
}

#[cfg(rps3_c_fmu_checks)]
#[derive(Debug)]
struct CResources {
    model: [f64; N_PARAMS],
    limits: [f64; N_LIMITS],
    flags: [c_int; 3],
    guid: String,
    source: String,
    dir: String,
}

#[cfg(rps3_c_fmu_checks)]
fn c_resources(location: Option<&str>) -> Result<CResources, String> {
    let (mut model, mut limits, mut h, mut flags) = ([0.0; N_PARAMS], [0.0; N_LIMITS], [0.0; 4], [0; 3]);
    let (mut guid, mut source, mut dir, mut msg) = (vec![0u8; 256], vec![0u8; 2048], vec![0u8; MSG], vec![0u8; MSG]);
    let loc = location.map(cstr);
    // SAFETY: NUL-terminated strings (or NULL), buffers larger than what the shim copies.
    let r = unsafe {
        rps3_test_resources(
            loc.as_ref().map_or(std::ptr::null(), |l| l.as_ptr()),
            model.as_mut_ptr(),
            limits.as_mut_ptr(),
            h.as_mut_ptr(),
            flags.as_mut_ptr(),
            guid.as_mut_ptr().cast(),
            source.as_mut_ptr().cast(),
            dir.as_mut_ptr().cast(),
            msg.as_mut_ptr().cast(),
            MSG,
        )
    };
    if r != 0 {
        return Err(text_of(&msg));
    }
    Ok(CResources { model, limits, flags, guid: text_of(&guid), source: text_of(&source), dir: text_of(&dir) })
}

#[cfg(rps3_c_fmu_checks)]
fn c_uri(uri: &str) -> Result<String, String> {
    let mut msg = vec![0u8; MSG];
    let u = cstr(uri);
    // SAFETY: a NUL-terminated string and a message buffer; the result is malloc'd.
    let p = unsafe { rps3_test_uri(u.as_ptr(), msg.as_mut_ptr().cast(), MSG) };
    if p.is_null() {
        return Err(text_of(&msg));
    }
    // SAFETY: a NUL-terminated string from the shim, freed once.
    let s = unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned();
    unsafe { rps3_test_free(p.cast()) };
    Ok(s)
}

#[test]
fn resources_folder_as_the_rust_runtime_reads_it() {
    #[cfg(not(rps3_c_fmu_checks))]
    c_library_missing();
    #[cfg(rps3_c_fmu_checks)]
    {
        // file: URIs (fmu/src/resources.rs path_of_uri and its tests).
        for (uri, path) in [
            ("file:///tmp/a%20b/resources", "/tmp/a b/resources"),
            ("file://localhost/tmp/x", "/tmp/x"),
            ("file:/tmp/x%25y", "/tmp/x%y"),
            ("file:///C:/dir", "/C:/dir"),
            ("file:///tmp/%c3%a9", "/tmp/é"),
        ] {
            assert_eq!(c_uri(uri).as_deref(), Ok(path), "{uri}");
        }
        assert_eq!(c_uri("http://example/x").unwrap_err(), "fmuResourceLocation \"http://example/x\": expected a file: URI");
        assert_eq!(c_uri("file:///x%zz").unwrap_err(), "fmuResourceLocation \"file:///x%zz\": malformed percent escape at byte 2");
        assert!(c_uri("file:///x%ff").unwrap_err().contains("not UTF-8 after decoding"));

        // No location, no params.txt: the embedded paper robot.
        let none = c_resources(None).unwrap();
        assert_eq!(none.source, "the embedded paper robot (no fmuResourceLocation)");
        assert_eq!(none.model.map(f64::to_bits), PAPER_FLAT.map(f64::to_bits));
        let tmp = std::env::temp_dir().join(format!("rps3 c_fmu_checks {}", std::process::id()));
        std::fs::create_dir_all(&tmp).unwrap();
        let uri = format!("file://{}", tmp.display().to_string().replace(' ', "%20"));
        let empty = c_resources(Some(&uri)).unwrap();
        assert_eq!(empty.source, format!("the embedded paper robot ({}/params.txt not found)", tmp.display()));
        assert_eq!(empty.dir, tmp.display().to_string());
        assert_eq!(empty.flags[2], -1);

        // params.txt and model.txt as the packager writes them.
        let p = Params::load(rps3_tests::repo_root().join("tests/fixtures/paper_hydraulics.toml")).unwrap();
        std::fs::write(tmp.join(rps3_fmu::PARAMS_TXT_FILE), rps3_fmu::params_txt(&p)).unwrap();
        let res = c_resources(Some(&uri)).unwrap();
        assert_eq!(res.model.map(f64::to_bits), p.to_array().map(f64::to_bits));
        assert_eq!(res.limits.map(f64::to_bits), p.limits_array().map(f64::to_bits));
        assert_eq!((res.flags[0], res.flags[1], res.flags[2]), (1, 1, -1));
        assert_eq!(res.source, format!("{}/params.txt", tmp.display()));
        std::fs::write(tmp.join(rps3_fmu::MODEL_FILE), "RPS3ForwardDynamics {1234-abcd}\n").unwrap();
        let res = c_resources(Some(&uri)).unwrap();
        assert_eq!((res.flags[2], res.guid.as_str()), (1, "{1234-abcd}"));
        std::fs::write(tmp.join(rps3_fmu::MODEL_FILE), "RPS3Other {x}").unwrap();
        let e = c_resources(Some(&uri)).unwrap_err();
        assert_eq!(e, format!("{}/model.txt: unknown modelIdentifier \"RPS3Other\" (expected RPS3InverseDynamics or RPS3ForwardDynamics)", tmp.display()));
        std::fs::write(tmp.join(rps3_fmu::MODEL_FILE), "").unwrap();
        assert!(c_resources(Some(&uri)).unwrap_err().ends_with("model.txt: expected one line \"<modelIdentifier> <guid>\""));
        std::fs::remove_file(tmp.join(rps3_fmu::MODEL_FILE)).unwrap();
        // Invalid parameters in the file: named with the file.
        let broken = rps3_fmu::params_txt(&p).replacen("piston.mass 2.52", "piston.mass -2.52", 1);
        std::fs::write(tmp.join(rps3_fmu::PARAMS_TXT_FILE), broken).unwrap();
        let e = c_resources(Some(&uri)).unwrap_err();
        assert_eq!(e, format!("{}/params.txt: invalid parameters: piston.mass = -2.52: expected a mass > 0", tmp.display()));
        std::fs::remove_dir_all(&tmp).unwrap();
    }
}

// ---- motion files ---------------------------------------------------------------------

#[cfg(rps3_c_fmu_checks)]
#[derive(Debug)]
struct CMotionBox(*mut CMotion);

#[cfg(rps3_c_fmu_checks)]
impl Drop for CMotionBox {
    fn drop(&mut self) {
        // SAFETY: a motion from the shim, freed once.
        unsafe { rps3_test_motion_free(self.0) }
    }
}

#[cfg(rps3_c_fmu_checks)]
impl CMotionBox {
    fn state(&self, t: f64) -> [f64; 9] {
        let mut s = [0.0; 9];
        // SAFETY: a live motion, an array of 9.
        unsafe { rps3_motion_state(self.0, t, s.as_mut_ptr()) };
        s
    }
    fn path(&self) -> String {
        // SAFETY: a live motion's NUL-terminated path.
        unsafe { CStr::from_ptr(rps3_motion_path(self.0)) }.to_string_lossy().into_owned()
    }
    fn text(&self) -> String {
        // SAFETY: a live motion's NUL-terminated text.
        unsafe { CStr::from_ptr(rps3_motion_text(self.0)) }.to_string_lossy().into_owned()
    }
}

#[cfg(rps3_c_fmu_checks)]
fn c_motion(text: &str, name: &str) -> Result<CMotionBox, String> {
    let mut msg = vec![0u8; MSG];
    let (t, n) = (cstr(text), cstr(name));
    // SAFETY: NUL-terminated strings and a message buffer.
    let m = unsafe { rps3_test_motion_parse(n.as_ptr(), t.as_ptr(), msg.as_mut_ptr().cast(), MSG) };
    if m.is_null() {
        Err(text_of(&msg))
    } else {
        Ok(CMotionBox(m))
    }
}

const WP2: &str = "[[waypoint]]\nt = 0.0\nz = 0.45\nbeta = 0.0\ngamma = 0.0\n[[waypoint]]\nt = 2.0\nz = 0.56\nbeta = 0.01\ngamma = -0.01\n";

/// The motion files of the repository and of motion.rs's tests, and more: every rule, every
/// schema error, the TOML syntax.
fn motion_cases() -> Vec<(String, String)> {
    let mut v: Vec<(String, String)> = Vec::new();
    let mut add = |what: &str, text: String| v.push((what.to_string(), text));
    add("fmu/motions/lift.toml", rps3_fmu::EXAMPLE_MOTION.1.to_string());
    add(
        "motion.rs documentation",
        "profile = \"quintic\"        # quintic (minimum jerk, the default), cubic, or trapezoid\n\
         # max_acceleration = [0.05, 0.02, 0.02]   # trapezoid only: z (m/s^2), beta, gamma (rad/s^2)\n\
         dt = 0.01                  # optional sampling step (s); --dt overrides it\n\n[[waypoint]]\nt = 0.0\nz = 0.45\nbeta = 0.0\ngamma = 0.0\n\
         [[waypoint]]\nt = 8.0\nz = 0.56\nbeta = 0.02\ngamma = 0.0\n"
            .to_string(),
    );
    let three = |profile: &str, extra: &str| {
        format!(
            "profile = \"{profile}\"\n{extra}\n[[waypoint]]\nt = 1.0\nz = 0.45\nbeta = 0.0\ngamma = 0.01\n\
             [[waypoint]]\nt = 9.0\nz = 0.56\nbeta = 0.02\ngamma = 0.01\n[[waypoint]]\nt = 12.0\nz = 0.5\nbeta = -0.01\ngamma = 0.0\n"
        )
    };
    add("motion.rs tests: quintic", three("quintic", ""));
    add("motion.rs tests: cubic", three("cubic", ""));
    add("motion.rs tests: trapezoid", three("trapezoid", "max_acceleration = [0.05, 0.02, 0.02]"));
    // motion.rs bad_motion_files_name_the_problem.
    add("one waypoint", "[[waypoint]]\nt = 0.0\nz = 0.5\nbeta = 0.0\ngamma = 0.0\n".into());
    add("equal times", "[[waypoint]]\nt = 1.0\nz = 0.5\nbeta = 0.0\ngamma = 0.0\n[[waypoint]]\nt = 1.0\nz = 0.5\nbeta = 0.0\ngamma = 0.0\n".into());
    add("unknown profile", "profile = \"sine\"\n[[waypoint]]\nt = 0.0\nz = 0.5\nbeta = 0.0\ngamma = 0.0\n".into());
    add("missing gamma", "[[waypoint]]\nt = 0.0\nz = 0.5\nbeta = 0.0\n".into());
    add(
        "trapezoid too weak",
        "profile = \"trapezoid\"\nmax_acceleration = [0.001, 1.0, 1.0]\n[[waypoint]]\nt = 0.0\nz = 0.45\nbeta = 0.0\ngamma = 0.0\n\
         [[waypoint]]\nt = 2.0\nz = 0.56\nbeta = 0.0\ngamma = 0.0\n"
            .into(),
    );
    // Every other rule of Motion::parse.
    add("no waypoint", "profile = \"quintic\"\n".into());
    add("empty file", String::new());
    add("zero waypoints", "waypoint = []\n".into());
    add("decreasing time", WP2.replacen("t = 2.0", "t = -1.0", 1));
    add("infinite time", WP2.replacen("t = 2.0", "t = inf", 1));
    add("NaN z", WP2.replacen("z = 0.56", "z = nan", 1));
    add("-inf gamma", WP2.replacen("gamma = -0.01", "gamma = -inf", 1));
    add("dt = 0", format!("dt = 0.0\n{WP2}"));
    add("dt < 0", format!("dt = -0.5\n{WP2}"));
    add("dt NaN", format!("dt = nan\n{WP2}"));
    add("dt integer", format!("dt = 1\n{WP2}"));
    add("dt fine", format!("dt = 0.001\n{WP2}"));
    add("trapezoid without acceleration", format!("profile = \"trapezoid\"\n{WP2}"));
    add("acceleration without trapezoid", format!("profile = \"cubic\"\nmax_acceleration = [1.0, 1.0, 1.0]\n{WP2}"));
    add("acceleration without profile", format!("max_acceleration = [1.0, 1.0, 1.0]\n{WP2}"));
    add("zero acceleration", format!("profile = \"trapezoid\"\nmax_acceleration = [1.0, 0.0, 1.0]\n{WP2}"));
    add("NaN acceleration", format!("profile = \"trapezoid\"\nmax_acceleration = [1.0, 1.0, nan]\n{WP2}"));
    add("trapezoid beta too weak", format!("profile = \"trapezoid\"\nmax_acceleration = [1.0, 0.001, 1.0]\n{WP2}"));
    add("trapezoid fine", format!("profile = \"trapezoid\"\nmax_acceleration = [1.0, 1.0, 1.0]\n{WP2}"));
    add("trapezoid exactly enough", format!("profile = \"trapezoid\"\nmax_acceleration = [0.11, 0.01, 0.01]\n{WP2}"));
    // The schema (serde's messages).
    add("unknown key", format!("speed = 2.0\n{WP2}"));
    add("unknown waypoint key", WP2.replacen("gamma = 0.0\n", "gamma = 0.0\nalpha = 0.0\n", 1));
    add("profile not a string", format!("profile = 3\n{WP2}"));
    add("profile capitalised", format!("profile = \"Quintic\"\n{WP2}"));
    add("time a string", WP2.replacen("t = 2.0", "t = \"2\"", 1));
    add("time a boolean", WP2.replacen("t = 2.0", "t = true", 1));
    add("time an array", WP2.replacen("t = 2.0", "t = [2.0]", 1));
    add("time a date", WP2.replacen("t = 2.0", "t = 1979-05-27", 1));
    add("waypoint a number", "waypoint = 3\n".into());
    add("waypoint numbers", "waypoint = [1, 2]\n".into());
    add("waypoint a table", "[waypoint]\nt = 0.0\nz = 0.5\nbeta = 0.0\ngamma = 0.0\n".into());
    add("waypoint dotted", "waypoint.t = 1.0\n".into());
    add("acceleration short", format!("profile = \"trapezoid\"\nmax_acceleration = [1.0, 1.0]\n{WP2}"));
    add("acceleration long", format!("profile = \"trapezoid\"\nmax_acceleration = [1.0, 1.0, 1.0, 1.0]\n{WP2}"));
    add("acceleration a number", format!("profile = \"trapezoid\"\nmax_acceleration = 1.0\n{WP2}"));
    add("acceleration strings", format!("profile = \"trapezoid\"\nmax_acceleration = [1.0, \"a\", 1.0]\n{WP2}"));
    add("dt a string", format!("dt = \"fast\"\n{WP2}"));
    add("another table", format!("{WP2}[other]\nx = 1\n"));
    add("unicode key", format!("'é' = 1\n{WP2}"));
    // The TOML syntax that must read the same values.
    add(
        "inline waypoints",
        "waypoint = [\n  { t = 0, z = 0.45, beta = 0, gamma = 0 }, # first\n  {t=1.5,z=0.5,beta=1e-2,gamma=-1E-2},\n]\n".into(),
    );
    add(
        "numbers",
        "[[waypoint]]\nt = -1_0.0_1\nz = +4.5e-1\nbeta = 0x0\ngamma = -0.0\n[[waypoint]]\nt = 1_000\nz = 0.56\nbeta = 1e-2\ngamma = 0o7\n[[waypoint]]\nt = 2e3\nz = 0.5\nbeta = 0b1\ngamma = 6.02E+1\n".into(),
    );
    add("crlf and comments", WP2.replace('\n', " # c\r\n").replace("]] # c", "]]   # c"));
    add("literal and multi-line strings", format!("profile = 'cubic'\n{WP2}"));
    add("multi-line string", format!("profile = \"\"\"\ncubic\"\"\"\n{WP2}"));
    add("escaped string", format!("profile = \"cu\\u0062ic\"\n{WP2}"));
    add("quoted keys", WP2.replacen("beta = 0.0", "\"beta\" = 0.0", 1).replacen("gamma = 0.0", "'gamma' = 0.0", 1));
    add("tabs and blank lines", WP2.replace(" = ", "\t=\t").replace("[[waypoint]]", "\n\n  [[ waypoint ]]  "));
    add("many digits", WP2.replacen("z = 0.56", "z = 0.560000000000000000000000000000000000000000000000000000000000001", 1));
    add("huge exponent", WP2.replacen("z = 0.56", "z = 1e400", 1));
    add("tiny exponent", WP2.replacen("beta = 0.01", "beta = 1e-400", 1));
    // Syntax errors.
    add("double equals", WP2.replacen("t = 2.0", "t = = 2.0", 1));
    add("unclosed header", WP2.replacen("[[waypoint]]", "[[waypoint]", 1));
    add("leading zero", WP2.replacen("t = 2.0", "t = 02.0", 1));
    add("trailing point", WP2.replacen("t = 2.0", "t = 2.", 1));
    add("leading point", WP2.replacen("t = 2.0", "t = .5", 1));
    add("double underscore", WP2.replacen("t = 2.0", "t = 2__0.0", 1));
    add("duplicate key", WP2.replacen("t = 2.0", "t = 2.0\nt = 3.0", 1));
    add("unterminated string", format!("profile = \"cubic\n{WP2}"));
    add("no value", WP2.replacen("t = 2.0", "t =", 1));
    add("two values", WP2.replacen("t = 2.0", "t = 2.0 3.0", 1));
    add("bare word", WP2.replacen("t = 2.0", "t = two", 1));
    add("byte-order mark", format!("\u{feff}{WP2}"));
    add("integer overflow", WP2.replacen("t = 2.0", "t = 99999999999999999999", 1));
    add("table redefined", format!("[a]\nx = 1\n[a]\ny = 2\n{WP2}"));
    add("array of tables then table", format!("{WP2}[waypoint]\nt = 5.0\n"));
    add("unclosed array", format!("max_acceleration = [1.0, 1.0\n{WP2}"));
    add("inline table newline", "waypoint = [{ t = 0,\n z = 0.45, beta = 0, gamma = 0 }]\n".into());
    v
}

/// A Rust message that reports a position ("m.toml:<line>:<col>: ..."): the TOML reader's.
fn located(msg: &str, name: &str) -> bool {
    let Some(rest) = msg.strip_prefix(&format!("{name}:")) else { return false };
    let mut parts = rest.splitn(3, ':');
    let (l, c) = (parts.next().unwrap_or(""), parts.next().unwrap_or(""));
    !l.is_empty() && !c.is_empty() && l.bytes().all(|b| b.is_ascii_digit()) && c.bytes().all(|b| b.is_ascii_digit())
}

fn position(msg: &str) -> String {
    msg.splitn(4, ':').take(3).collect::<Vec<_>>().join(":")
}

#[test]
fn motion_files_agree_with_motion_parse() {
    #[cfg(not(rps3_c_fmu_checks))]
    c_library_missing();
    #[cfg(rps3_c_fmu_checks)]
    {
        let name = "m.toml";
        let (mut ok, mut same_msg, mut same_pos, mut verdict_only, mut samples) = (0, 0, 0, 0, 0);
        let mut max_diff = 0.0f64;
        let mut report = Vec::new();
        for (what, text) in motion_cases() {
            let rust = Motion::parse(&text, name);
            let c = c_motion(&text, name);
            match (rust, c) {
                (Ok(m), Ok(cm)) => {
                    ok += 1;
                    assert_eq!(cm.path(), name);
                    assert_eq!(cm.text(), text);
                    let (first, last) = (m.waypoints[0].0, m.waypoints[m.waypoints.len() - 1].0);
                    let span = last - first;
                    for (t, q) in &m.waypoints {
                        let s = cm.state(*t);
                        assert_eq!([s[0], s[1], s[2]].map(f64::to_bits), m.state(*t).q.map(f64::to_bits), "{what}: waypoint at {t}");
                        let _ = q;
                    }
                    for k in 0..=400 {
                        let t = first - 0.1 * span + 1.2 * span * k as f64 / 400.0;
                        let want = m.state(t).to_array();
                        let got = cm.state(t);
                        for i in 0..9 {
                            let d = (got[i] - want[i]).abs();
                            max_diff = max_diff.max(d);
                            assert!(d <= 1e-14, "{what}: t = {t}, component {i}: C {} vs Rust {}", got[i], want[i]);
                        }
                        samples += 1;
                    }
                }
                (Err(r), Err(c)) => {
                    if r == c {
                        same_msg += 1;
                    } else {
                        assert!(located(&r, name), "{what}: a rule's message differs:\n  Rust: {r}\n  C:    {c}");
                        if position(&r) == position(&c) {
                            same_pos += 1;
                        } else {
                            verdict_only += 1;
                        }
                        report.push(format!("  {what}:\n    Rust: {r}\n    C:    {c}"));
                    }
                }
                (Ok(_), Err(c)) => panic!("{what}: Motion::parse accepts it, C refuses: {c}\n{text}"),
                (Err(r), Ok(_)) => panic!("{what}: Motion::parse refuses it ({r}), C accepts it\n{text}"),
            }
        }
        println!(
            "motion files: {} cases: {ok} accepted by both ({samples} sampled states, largest difference {max_diff:e}), \
             {same_msg} refused with the same message, {same_pos} TOML errors at the same position with other words, \
             {verdict_only} TOML errors refused by both elsewhere",
            ok + same_msg + same_pos + verdict_only
        );
        for line in &report {
            println!("{line}");
        }
    }
}

#[test]
fn motion_load_checks_the_waypoints() {
    #[cfg(not(rps3_c_fmu_checks))]
    c_library_missing();
    #[cfg(rps3_c_fmu_checks)]
    {
        let p = Params::paper();
        let (model, limits, det) = (p.to_array(), p.limits_array(), p.workspace().det_ja_home);
        let tmp = std::env::temp_dir().join(format!("rps3-c-fmu-motion-{}", std::process::id()));
        std::fs::create_dir_all(&tmp).unwrap();
        std::fs::write(tmp.join("lift.toml"), rps3_fmu::EXAMPLE_MOTION.1).unwrap();
        std::fs::write(tmp.join("low.toml"), WP2.replacen("z = 0.56", "z = 0.2", 1)).unwrap();
        std::fs::write(tmp.join("bad.toml"), "[[waypoint]]\n").unwrap();
        let dir = tmp.display().to_string();
        let load = |dir: Option<&str>, name: &str| -> Result<CMotionBox, String> {
            let mut msg = vec![0u8; MSG];
            let (d, n) = (dir.map(cstr), cstr(name));
            // SAFETY: NUL-terminated strings (or NULL), arrays of the sizes the shim reads.
            let m = unsafe {
                rps3_test_motion_load(
                    d.as_ref().map_or(std::ptr::null(), |d| d.as_ptr()),
                    n.as_ptr(),
                    model.as_ptr(),
                    limits.as_ptr(),
                    det,
                    msg.as_mut_ptr().cast(),
                    MSG,
                )
            };
            if m.is_null() {
                Err(text_of(&msg))
            } else {
                Ok(CMotionBox(m))
            }
        };
        // LoadedMotion::load (fmu/src/model.rs): the messages it composes.
        let rust_load = |dir: Option<&str>, name: &str| -> Result<String, String> {
            let given = std::path::Path::new(name);
            let path = if given.is_absolute() {
                given.to_path_buf()
            } else {
                match dir {
                    Some(d) => std::path::Path::new(d).join(given),
                    None => return Err(format!("motion_file = {name:?}: a relative name is looked up in the FMU's resources folder, and the importer gave no fmuResourceLocation; give an absolute path")),
                }
            };
            let shown = path.display().to_string();
            let text = std::fs::read_to_string(&path).map_err(|e| format!("motion_file = {name:?}: {shown}: cannot read the motion file: {e}"))?;
            let m = Motion::parse(&text, &shown).map_err(|e| format!("motion_file = {name:?}: {e}"))?;
            for (i, (t, q)) in m.waypoints.iter().enumerate() {
                let kin = home_pose(&model, q);
                p.workspace().check(q, &kin.leg_len, kin.det_ja).map_err(|e| {
                    format!("motion_file = {name:?}: {}: waypoint[{}] (t = {t} s) is outside the workspace: {e}", m.name, i + 1)
                })?;
            }
            Ok(shown)
        };
        let abs = tmp.join("lift.toml").display().to_string();
        let cases = [
            (Some(dir.as_str()), "lift.toml"),
            (None, abs.as_str()),
            (None, "lift.toml"),
            (Some(dir.as_str()), "missing.toml"),
            (Some(dir.as_str()), "low.toml"),
            (Some(dir.as_str()), "bad.toml"),
            (Some(dir.as_str()), "."),
        ];
        for (d, name) in cases {
            let rust = rust_load(d, name);
            let c = load(d, name).map(|m| m.path());
            assert_eq!(c, rust, "{d:?} {name:?}");
        }
        std::fs::remove_dir_all(&tmp).unwrap();
        println!("motion_load: {} cases with the Rust runtime's messages", cases.len());
    }
}
