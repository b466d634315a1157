//! Random sequences of FMI 2.0 co-simulation calls with random arguments, against the
//! fmi2* functions of the C FMU runtime (fmu/c/, linked statically by fuzz/build.rs: the
//! code of the FMUs' binaries), on two
//! instances at once (one of each model by default), with valid callback structs.
//!
//! The target keeps its own model of the FMI 2.0 co-simulation state machine (the table of
//! section 4.2.4 of the standard) and of each function's documented argument checks, and
//! predicts for each call whether it must succeed or must fail. What must hold, beyond "no
//! panic" (libFuzzer's panic hook aborts even inside the FMU's catch_unwind, so a caught
//! panic is found too):
//! - every status is fmi2OK or fmi2Error, except: fmi2Warning from fmi2SetDebugLogging exactly
//!   when it names an unknown category (the known ones are set), and fmi2Discard from
//!   fmi2DoStep and from fmi2GetReal of outputs (a state outside the workspace limits or one
//!   that cannot be evaluated; the FMU has no asynchronous steps);
//! - a call that is illegal in the current state fails, and any failure moves the instance
//!   to the Error state (Fatal stays Fatal); success moves it as the standard says; a
//!   discarded fmi2DoStep moves it to StepFailed and keeps its time
//!   (fmi2LastSuccessfulTime), where fmi2DoStepStatus is fmi2Discard and fmi2Terminated true;
//!   a discarded fmi2GetReal changes no state;
//! - every fmi2Error, fmi2Discard and fmi2Warning is reported through the logger (categories
//!   "logStatusError", "logStatusDiscard", "logStatusWarning"), every message is passed as
//!   the argument of a "%s" format with the instance's name;
//! - the predicted outcome (for calls whose outcome the arguments decide) is the real one;
//! - fmi2GetReal values are finite (the workspace limits of z, beta, gamma may be -INF or
//!   INF), and reading twice without a change gives the same bits (a discarded read gives
//!   the outputs' last valid values);
//! - nothing leaks (LeakSanitizer): every instance and FMU state is freed at the end.
#![no_main]
#![feature(c_variadic)]

use std::cell::{Cell, RefCell};
use std::ffi::{c_char, c_int, c_void, CStr, CString};
use std::ptr::{null, null_mut};
use std::sync::OnceLock;

use arbitrary::Arbitrary;
use libfuzzer_sys::fuzz_target;
use rps3_fmu::fmi2::*;
use rps3_fuzz::fmi2_c::*;
use rps3_fmu::variables::{table, Causality, Role, VarType, Variable};
use rps3_fmu::FmuKind;
use rps3_fuzz::{same_bits, Num};
use rps3_model::{Format, Params};

// ---------------------------------------------------------------------------------------
// The standard's state machine, written out independently of the FMU's own table.

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Mode {
    Instantiated = 0,
    Init = 1,
    StepComplete = 2,
    StepFailed = 3,
    StepCanceled = 4,
    Terminated = 5,
    Error = 6,
    Fatal = 7,
    /// Model Exchange (FMI 2.0, section 3.2.3).
    EventMode = 8,
    ContinuousTime = 9,
}

use Mode::*;

impl Mode {
    /// The byte 9 of a serialized state (see fmu/src/snapshot.rs).
    fn from_byte(b: u8) -> Option<Mode> {
        [Instantiated, Init, StepComplete, StepFailed, StepCanceled, Terminated, Error, Fatal, EventMode, ContinuousTime]
            .get(usize::from(b))
            .copied()
    }
}

// The states of both machines: an instance only ever enters those of its interface.
const ALIVE: &[Mode] =
    &[Instantiated, Init, StepComplete, StepFailed, StepCanceled, Terminated, Error, EventMode, ContinuousTime];
const READABLE: &[Mode] = &[Init, StepComplete, StepFailed, StepCanceled, Terminated, Error, EventMode, ContinuousTime];
/// fmi2SetReal (Model Exchange: also in ContinuousTimeMode).
const SETTABLE: &[Mode] = &[Instantiated, Init, StepComplete, EventMode, ContinuousTime];
/// fmi2SetInteger, fmi2SetBoolean, fmi2SetString.
const SETTABLE_DISCRETE: &[Mode] = &[Instantiated, Init, StepComplete, EventMode];
const STATUS_QUERY: &[Mode] = &[StepComplete, StepFailed, Terminated];
/// Model Exchange's fmi2GetDerivatives, fmi2GetEventIndicators, fmi2GetContinuousStates,
/// fmi2GetNominalsOfContinuousStates.
const ME_READABLE: &[Mode] = &[Init, EventMode, ContinuousTime, Terminated, Error];

/// fmuType of fmi2Instantiate.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Interface {
    ModelExchange,
    CoSimulation,
}

// ---------------------------------------------------------------------------------------
// Callbacks: a logger that records what it is given, per instance (its environment).

#[derive(Default)]
struct Sink {
    name: CString,
    errors: Cell<u32>,
    discards: Cell<u32>,
    warnings: Cell<u32>,
    messages: Cell<u32>,
    last: RefCell<String>,
}

unsafe extern "C" fn logger(
    env: Fmi2ComponentEnvironment,
    instance_name: Fmi2String,
    status: Fmi2Status,
    category: Fmi2String,
    message: Fmi2String,
    mut args: ...
) {
    let sink = unsafe { &*(env as *const Sink) };
    assert!(!instance_name.is_null() && !category.is_null() && !message.is_null());
    let name = unsafe { CStr::from_ptr(instance_name) };
    assert_eq!(name, sink.name.as_c_str(), "the logger got another instance's name");
    assert_eq!(unsafe { CStr::from_ptr(message) }, c"%s", "messages must be passed through \"%s\"");
    let text_ptr: *const c_char = unsafe { args.arg::<*const c_char>() };
    assert!(!text_ptr.is_null());
    let text = unsafe { CStr::from_ptr(text_ptr) }.to_str().expect("UTF-8 message").to_string();
    let category = unsafe { CStr::from_ptr(category) }.to_str().expect("UTF-8 category");
    assert!(
        rps3_fmu::LOG_CATEGORIES.iter().any(|(n, _)| *n == category),
        "category {category:?} is not declared in modelDescription.xml"
    );
    // The category of each status, by name (written out here, not taken from the FMU).
    let (counter, expected) = match status {
        Fmi2Status::Error => (Some(&sink.errors), "logStatusError"),
        Fmi2Status::Discard => (Some(&sink.discards), "logStatusDiscard"),
        Fmi2Status::Warning => (Some(&sink.warnings), "logStatusWarning"),
        Fmi2Status::Ok => (None, "logCalls"),
        other => panic!("a message logged with status {other:?}: {text}"),
    };
    assert_eq!(category, expected, "a {status:?} message logged under {category}: {text}");
    if let Some(c) = counter {
        c.set(c.get() + 1);
    }
    assert!(!text.is_empty(), "an empty log message");
    sink.messages.set(sink.messages.get() + 1);
    *sink.last.borrow_mut() = text;
}

extern "C" {
    fn calloc(n: usize, size: usize) -> *mut c_void;
    fn free(p: *mut c_void);
}

unsafe extern "C" fn allocate(n: usize, size: usize) -> *mut c_void {
    unsafe { calloc(n, size) }
}

unsafe extern "C" fn release(p: *mut c_void) {
    unsafe { free(p) }
}

unsafe extern "C" fn step_finished(_env: Fmi2ComponentEnvironment, _status: Fmi2Status) {
    panic!("fmi2StepFinished called: the FMU has no asynchronous steps");
}

// ---------------------------------------------------------------------------------------
// The fuzzed input.

#[derive(Arbitrary, Debug, Clone, Copy)]
enum Resources {
    /// NULL: the embedded paper robot.
    Null,
    Empty,
    /// A folder without params.toml: the paper robot.
    Missing,
    /// Not a file: URI.
    Http,
    /// A folder with params.toml = params/h2.toml (the GUID must be h2's).
    H2,
    /// A folder with a params.toml that is not valid.
    Invalid,
    /// A folder with params.toml = the paper robot with a [hydraulics] table (supply pressure
    /// included): the inverse FMU has the hydraulic parameters and outputs.
    Hydraulic,
}

#[derive(Arbitrary, Debug, Clone, Copy)]
enum Guid {
    /// The GUID of the chosen model with the parameters the resources give.
    Right,
    /// The paper robot's GUID whatever the resources.
    Paper,
    /// The h2 robot's GUID whatever the resources.
    H2,
    Garbage,
    Null,
}

/// The robots the target instantiates, by index into [`robots`].
const PAPER: usize = 0;
const H2_ROBOT: usize = 1;
const HYDRAULIC: usize = 2;

#[derive(Arbitrary, Debug, Clone, Copy)]
struct Instantiate {
    forward: bool,
    guid: Guid,
    resources: Resources,
    /// `% 3`: 1 = co-simulation, 0 = Model Exchange; 2 is refused.
    fmu_type: u8,
    null_name: bool,
    null_functions: bool,
    null_logger: bool,
    logging_on: bool,
    /// Below 32: the fields above as they are (most combinations fail); otherwise a valid
    /// instantiation with the chosen model, resources and logging, so that most inputs get
    /// instances to call.
    spoil: u8,
}

impl Instantiate {
    fn effective(&self) -> Instantiate {
        if self.spoil < 32 {
            return *self;
        }
        let resources = match self.resources {
            Resources::Http | Resources::Invalid => Resources::Null,
            r => r,
        };
        Instantiate {
            guid: Guid::Right,
            resources,
            // Model Exchange (0) or co-simulation (1).
            fmu_type: if self.fmu_type % 3 == 0 { 0 } else { 1 },
            null_name: false,
            null_functions: false,
            null_logger: false,
            ..*self
        }
    }
}

/// Value references: mostly valid ones, sometimes anything.
#[derive(Arbitrary, Debug, Clone, Copy)]
enum Vr {
    Valid(u8),
    Any(u32),
}

#[derive(Arbitrary, Debug, Clone)]
struct Values {
    vrs: Vec<Vr>,
    nums: Vec<Num>,
    null_vr: bool,
    null_value: bool,
}

#[derive(Arbitrary, Debug, Clone)]
enum Op {
    Instantiate(Instantiate),
    Free,
    SetDebugLogging { on: bool, categories: Vec<u8>, null_list: bool },
    SetupExperiment { start: Num, stop_defined: bool, stop: Num },
    EnterInit,
    ExitInit,
    Terminate,
    Reset,
    GetReal(Values),
    GetInteger(Values),
    GetBoolean(Values),
    GetString(Values),
    SetReal(Values),
    SetInteger { values: Values, ints: Vec<i32> },
    SetBoolean(Values),
    /// `texts[i] % 5` picks the i-th string: "", "x", "lift.toml" (in the resources folders
    /// made here), the absolute path of a valid motion file, of one with a waypoint outside
    /// the workspace.
    SetString { values: Values, texts: Vec<u8> },
    GetState { slot: u8, null_out: bool },
    SetState { slot: u8 },
    FreeState { slot: u8, null_out: bool },
    Serialize { slot: u8, shrink: u8 },
    Deserialize { slot: u8, bytes: SerialBytes, null_out: bool },
    /// fmi2GetDirectionalDerivative: `unknowns.vrs` (NULL out array if `unknowns.null_value`),
    /// `knowns.vrs` with the seeds `knowns.nums` (relative to 1).
    DirectionalDerivative { unknowns: Values, knowns: Values },
    SetInputDerivatives { values: Values, orders: Vec<i8> },
    GetOutputDerivatives,
    DoStep { at: Num, h: Num },
    CancelStep,
    GetStatus { kind: i8, null_value: bool, which: u8 },
    // Model Exchange.
    EnterEventMode,
    NewDiscreteStates { null_info: bool },
    EnterContinuousTimeMode,
    CompletedIntegratorStep { null_event: bool, null_terminate: bool },
    SetTime { t: Num },
    /// `nums` relative to the home pose at rest; `n % 8` values.
    SetContinuousStates { n: u8, nums: Vec<Num>, null_x: bool },
    /// `which % 4`: fmi2GetDerivatives, fmi2GetEventIndicators, fmi2GetContinuousStates,
    /// fmi2GetNominalsOfContinuousStates, of `n % 8` values.
    GetStateVector { which: u8, n: u8, null_x: bool },
}

/// Bytes handed to fmi2DeSerializeFMUstate.
#[derive(Arbitrary, Debug, Clone)]
enum SerialBytes {
    /// What the last fmi2SerializeFMUstate of that slot produced, with some bytes changed.
    Last { slot: u8, patches: Vec<(u16, u8)>, truncate: Option<u16> },
    Raw(Vec<u8>),
}

#[derive(Arbitrary, Debug)]
struct Input {
    first: Instantiate,
    second: Instantiate,
    ops: Vec<(bool, Op)>,
}

// ---------------------------------------------------------------------------------------
// The target's model of each instance.

struct Inst {
    c: Fmi2Component,
    kind: FmuKind,
    interface: Interface,
    mode: Mode,
    sink: Box<Sink>,
    table: &'static [Variable],
    /// Values read by fmi2GetReal since the last call that may change them.
    last_read: Option<(Vec<u32>, Vec<f64>)>,
    /// Restored from a state the fuzzer made up: its values may be anything (NaN times,
    /// trajectory = 2), so the finiteness checks of read values do not apply.
    tainted: bool,
}

const SLOTS: usize = 4;

struct Slot {
    state: Fmi2FmuState,
    mode: Mode,
    kind: FmuKind,
    interface: Interface,
    /// How many variable values the state holds (the instance's table: robots differ).
    values: usize,
    serialized: Vec<u8>,
    tainted: bool,
    serialized_tainted: bool,
}

struct World {
    insts: [Option<Inst>; 2],
    slots: [Slot; SLOTS],
}

/// The variables of each model for each robot (the hydraulic robot's inverse FMU has more).
fn tables() -> &'static [[Vec<Variable>; 2]; 3] {
    static T: OnceLock<[[Vec<Variable>; 2]; 3]> = OnceLock::new();
    T.get_or_init(|| robots().map(|p| [table(FmuKind::Inverse, p), table(FmuKind::Forward, p)]))
}

/// The paper robot, the h2 robot and the paper robot with a [hydraulics] table.
fn robots() -> [&'static Params; 3] {
    [paper(), h2(), hydraulic()]
}

const HYDRAULICS_TABLE: &str =
    "\n[hydraulics]\nbore_diameter = 0.125\nrod_diameter = 0.07\nreturn_pressure = 3e5\nsupply_pressure = 2.1e7\n";

fn hydraulic() -> &'static Params {
    static P: OnceLock<Params> = OnceLock::new();
    P.get_or_init(|| {
        let text = format!("{}{HYDRAULICS_TABLE}", rps3_model::PAPER_TOML);
        let p = Params::parse(&text, Format::Toml, "hydraulic").unwrap();
        assert!(p.hydraulics().is_some_and(|h| h.supply_pressure.is_some()));
        p
    })
}

fn kind_index(kind: FmuKind) -> usize {
    match kind {
        FmuKind::Inverse => 0,
        FmuKind::Forward => 1,
    }
}

/// A motion file whose second waypoint is below the paper robot's shortest legs.
const OUTSIDE_MOTION: &str =
    "[[waypoint]]\nt = 0.0\nz = 0.516\nbeta = 0.0\ngamma = 0.0\n[[waypoint]]\nt = 1.0\nz = 0.3\nbeta = 0.0\ngamma = 0.0\n";

/// The strings `Op::SetString` chooses from.
fn motion_strings() -> &'static [CString; 5] {
    static S: OnceLock<[CString; 5]> = OnceLock::new();
    S.get_or_init(|| {
        resource_dirs();
        let base = std::env::temp_dir().join(format!("rps3-fuzz-fmu-{}", std::process::id()));
        let abs = |f: &str| base.join(f).display().to_string();
        ["".to_string(), "x".into(), "lift.toml".into(), abs("valid.toml"), abs("outside.toml")]
            .map(|s| CString::new(s).unwrap())
    })
}

/// The scratch resource folders of each model (h2, invalid, missing, hydraulic), made once
/// per process, as `write_fmu` makes them: `params.txt` (what the runtime reads),
/// `params.toml` and the record `model.txt` of the model and its GUID (none in the invalid
/// and missing folders, so that the runtime falls back to what it knows: the paper robot's
/// GUIDs). The example motion file lift.toml in each that is valid.
fn resource_dirs() -> &'static [[String; 4]; 2] {
    static D: OnceLock<[[String; 4]; 2]> = OnceLock::new();
    D.get_or_init(|| {
        let base = std::env::temp_dir().join(format!("rps3-fuzz-fmu-{}", std::process::id()));
        let (motion, text) = rps3_fmu::EXAMPLE_MOTION;
        std::fs::create_dir_all(&base).expect("create the scratch folder");
        std::fs::write(base.join("valid.toml"), text).unwrap();
        std::fs::write(base.join("outside.toml"), OUTSIDE_MOTION).unwrap();
        [FmuKind::Inverse, FmuKind::Forward].map(|kind| {
            let dirs = ["h2", "invalid", "missing", "hydraulic"].map(|d| base.join(format!("{d}-{kind:?}")));
            for d in &dirs {
                std::fs::create_dir_all(d).expect("create a scratch resource folder");
            }
            for (d, robot) in [(&dirs[0], H2_ROBOT), (&dirs[3], HYDRAULIC)] {
                let p = robots()[robot];
                std::fs::write(d.join(rps3_fmu::PARAMS_TXT_FILE), rps3_fmu::params_txt(p)).unwrap();
                std::fs::write(d.join(rps3_fmu::PARAMS_FILE), p.get().to_toml_string()).unwrap();
                let record = format!("{} {}\n", kind.model_identifier(), rps3_fmu::guid(kind, p));
                std::fs::write(d.join(rps3_fmu::MODEL_FILE), record).unwrap();
            }
            // A negative platform mass.
            let invalid: String = rps3_fmu::params_txt(paper())
                .lines()
                .map(|l| if l.starts_with("platform.mass ") { "platform.mass -1".to_string() } else { l.to_string() })
                .map(|l| l + "\n")
                .collect();
            std::fs::write(dirs[1].join(rps3_fmu::PARAMS_TXT_FILE), invalid).unwrap();
            for d in [&dirs[0], &dirs[2], &dirs[3]] {
                std::fs::write(d.join(motion), text).unwrap();
            }
            dirs.map(|d| format!("file://{}", d.display()))
        })
    })
}

fn h2() -> &'static Params {
    static P: OnceLock<Params> = OnceLock::new();
    P.get_or_init(|| Params::parse(include_str!("../../params/h2.toml"), Format::Toml, "h2").unwrap())
}

fn callbacks(sink: &Sink, null_logger: bool) -> Fmi2CallbackFunctions {
    Fmi2CallbackFunctions {
        logger: if null_logger { None } else { Some(logger) },
        allocate_memory: Some(allocate),
        free_memory: Some(release),
        step_finished: Some(step_finished),
        component_environment: sink as *const Sink as *mut c_void,
    }
}

fn instantiate(spec: &Instantiate, which: usize) -> Option<Inst> {
    let spec = &spec.effective();
    let kind = if spec.forward { FmuKind::Forward } else { FmuKind::Inverse };
    let [h2_uri, invalid_uri, missing_uri, hydraulic_uri] = &resource_dirs()[kind_index(kind)];
    let (location, robot): (Option<&str>, Option<usize>) = match spec.resources {
        Resources::Null => (None, Some(PAPER)),
        Resources::Empty => (Some(""), Some(PAPER)),
        Resources::Missing => (Some(missing_uri), Some(PAPER)),
        Resources::Http => (Some("http://example.com/resources"), None),
        Resources::H2 => (Some(h2_uri), Some(H2_ROBOT)),
        Resources::Invalid => (Some(invalid_uri), None),
        Resources::Hydraulic => (Some(hydraulic_uri), Some(HYDRAULIC)),
    };
    let params = robot.map(|r| robots()[r]);
    let guid = match (spec.guid, robot) {
        (Guid::Right, Some(r)) => Some(guid(kind, r)),
        (Guid::Right, None) | (Guid::Paper, _) => Some(guid(kind, PAPER)),
        (Guid::H2, _) => Some(guid(kind, H2_ROBOT)),
        (Guid::Garbage, _) => Some("{not-a-guid}".to_string()),
        (Guid::Null, _) => None,
    };
    let name = CString::new(format!("fuzz{which}")).unwrap();
    // Without a name the FMU can only log with an empty one.
    let logged_name = if spec.null_name { CString::default() } else { name.clone() };
    let sink = Box::new(Sink { name: logged_name, ..Sink::default() });
    let cb = callbacks(&sink, spec.null_logger);
    let guid_c = guid.as_ref().map(|g| CString::new(g.as_str()).unwrap());
    let loc_c = location.map(|l| CString::new(l).unwrap());
    let fmu_type = c_int::from(spec.fmu_type % 3);
    let c = unsafe {
        fmi2Instantiate(
            if spec.null_name { null() } else { name.as_ptr() },
            fmu_type,
            guid_c.as_ref().map_or(null(), |g| g.as_ptr()),
            loc_c.as_ref().map_or(null(), |l| l.as_ptr()),
            if spec.null_functions { null() } else { &cb },
            FMI2_FALSE,
            if spec.logging_on { FMI2_TRUE } else { FMI2_FALSE },
        )
    };
    // The FMU accepts exactly the GUID of its own description. Two robots can share one: the
    // forward FMU has no hydraulic variables, so the paper robot with a [hydraulics] table has
    // the paper robot's forward GUID.
    let guid_right = match (guid.as_ref(), robot) {
        (Some(g), Some(r)) => *g == self::guid(kind, r),
        _ => false,
    };
    let interface = match fmu_type {
        FMI2_CO_SIMULATION => Some(Interface::CoSimulation),
        FMI2_MODEL_EXCHANGE => Some(Interface::ModelExchange),
        _ => None,
    };
    let must_work = guid_right && params.is_some() && !spec.null_name && !spec.null_functions && !spec.null_logger && interface.is_some();
    assert_eq!(!c.is_null(), must_work, "fmi2Instantiate({spec:?}): got {c:?}");
    if c.is_null() {
        if !spec.null_functions && !spec.null_logger {
            assert!(sink.errors.get() > 0, "fmi2Instantiate failed without logging why ({spec:?})");
        }
        return None;
    }
    let table = &tables()[robot.expect("an instance has a robot")][kind_index(kind)];
    let interface = interface.expect("an instance has an interface");
    Some(Inst { c, kind, interface, mode: Instantiated, sink, table, last_read: None, tainted: false })
}

/// The GUIDs of both models for each robot (computed once: a GUID is a hash of the whole
/// model description).
fn guid(kind: FmuKind, robot: usize) -> String {
    static G: OnceLock<[[String; 3]; 2]> = OnceLock::new();
    let g = G.get_or_init(|| [FmuKind::Inverse, FmuKind::Forward].map(|k| robots().map(|p| rps3_fmu::guid(k, p))));
    g[kind_index(kind)][robot].clone()
}

fn paper() -> &'static Params {
    static P: OnceLock<Params> = OnceLock::new();
    P.get_or_init(Params::paper)
}

// ---------------------------------------------------------------------------------------
// Running one call against one instance.

/// `Some(true)`: the call must succeed; `Some(false)`: it must fail; `None`: either.
type Expect = Option<bool>;

fn allowed(mode: Mode, modes: &[Mode]) -> bool {
    modes.contains(&mode)
}

/// Combines the state-machine rule with the argument rule.
fn expect(mode: Mode, modes: &[Mode], args_ok: Expect) -> Expect {
    if allowed(mode, modes) {
        args_ok
    } else {
        Some(false)
    }
}

fn vr_list(inst_table: &[Variable], v: &Values) -> Vec<u32> {
    v.vrs
        .iter()
        .take(24)
        .map(|vr| match vr {
            Vr::Valid(k) => u32::from(*k) % (inst_table.len() as u32 + 2),
            Vr::Any(x) => *x,
        })
        .collect()
}

fn var(table: &[Variable], vr: u32) -> Option<&Variable> {
    table.get(vr as usize)
}

fn base_of(v: &Variable) -> f64 {
    v.start.unwrap_or(1.0)
}

struct Arrays {
    vrs: Vec<u32>,
    vr_ptr: *const u32,
    nulls_ok: bool,
}

fn arrays(table: &[Variable], v: &Values) -> Arrays {
    let vrs = vr_list(table, v);
    let n = vrs.len();
    let vr_ptr = if v.null_vr { null() } else { vrs.as_ptr() };
    // NULL arrays are fine exactly when no values are announced.
    let nulls_ok = n == 0 || (!v.null_vr && !v.null_value);
    Arrays { vrs, vr_ptr, nulls_ok }
}

fn run_op(w: &mut World, which: usize, op: &Op) {
    // Instantiation does not need a live instance.
    if let Op::Instantiate(spec) = op {
        if let Some(old) = w.insts[which].take() {
            free_instance(old);
        }
        w.insts[which] = instantiate(spec, which);
        return;
    }
    if let Op::Free = op {
        if let Some(inst) = w.insts[which].take() {
            free_instance(inst);
        }
        return;
    }
    let Some(inst) = w.insts[which].as_mut() else {
        // No instance: every call on NULL fails (and has nobody to log to).
        let status = unsafe { fmi2EnterInitializationMode(null_mut()) };
        assert_eq!(status, Fmi2Status::Error);
        return;
    };
    let c = inst.c;
    let mode = inst.mode;
    let before = Counts::of(&inst.sink);
    let table = inst.table;
    let mut changes_values = true;
    let mut new_mode_on_ok = mode;
    // The statuses other than fmi2Error that the call may return.
    let mut also: &[Fmi2Status] = &[Fmi2Status::Ok];
    let mut new_mode_on_discard = mode;
    let (status, exp): (Fmi2Status, Expect) = match op {
        Op::Instantiate(_) | Op::Free => unreachable!(),
        Op::SetDebugLogging { on, categories, null_list } => {
            changes_values = false;
            let names: Vec<CString> = categories
                .iter()
                .take(4)
                .map(|k| match usize::from(*k) % 5 {
                    i @ 0..=3 => CString::new(rps3_fmu::LOG_CATEGORIES[i].0).unwrap(),
                    _ => CString::new("logBogus").unwrap(),
                })
                .collect();
            let ptrs: Vec<*const c_char> = names.iter().map(|n| n.as_ptr()).collect();
            let n = ptrs.len();
            let list = if *null_list { null() } else { ptrs.as_ptr() };
            let st = unsafe { fmi2SetDebugLogging(c, Fmi2Boolean::from(*on), n, list) };
            let args_ok = n == 0 || !null_list;
            // Unknown categories are a warning, not a failure.
            let bogus = args_ok && names.iter().any(|n| n.to_bytes() == b"logBogus");
            also = if bogus { &[Fmi2Status::Warning] } else { &[Fmi2Status::Ok] };
            (st, expect(mode, ALIVE, Some(args_ok)))
        }
        Op::SetupExperiment { start, stop_defined, stop } => {
            let (t0, t1) = (start.value(0.0), stop.value(10.0));
            let st = unsafe { fmi2SetupExperiment(c, FMI2_FALSE, 0.0, t0, Fmi2Boolean::from(*stop_defined), t1) };
            let args_ok = t0.is_finite() && (!stop_defined || t1 >= t0);
            (st, expect(mode, &[Instantiated], Some(args_ok)))
        }
        Op::EnterInit => {
            new_mode_on_ok = Init;
            (unsafe { fmi2EnterInitializationMode(c) }, expect(mode, &[Instantiated], Some(true)))
        }
        Op::ExitInit => {
            new_mode_on_ok = match inst.interface {
                Interface::CoSimulation => StepComplete,
                Interface::ModelExchange => EventMode,
            };
            // Whether the set parameters and start state are usable is the model's business.
            (unsafe { fmi2ExitInitializationMode(c) }, expect(mode, &[Init], None))
        }
        Op::Terminate => {
            new_mode_on_ok = Terminated;
            (unsafe { fmi2Terminate(c) }, expect(mode, &[StepComplete, StepFailed, EventMode, ContinuousTime], Some(true)))
        }
        Op::Reset => {
            new_mode_on_ok = Instantiated;
            let st = unsafe { fmi2Reset(c) };
            if st == Fmi2Status::Ok {
                // Back to the values right after instantiation.
                inst.tainted = false;
            }
            (st, expect(mode, ALIVE, Some(true)))
        }
        Op::GetReal(v) => {
            changes_values = false;
            let a = arrays(table, v);
            let mut out = vec![f64::NAN; a.vrs.len()];
            let out_ptr = if v.null_value { null_mut() } else { out.as_mut_ptr() };
            let st = unsafe { fmi2GetReal(c, a.vr_ptr, a.vrs.len(), out_ptr) };
            let vars: Option<Vec<&Variable>> = a.vrs.iter().map(|&vr| var(table, vr)).collect();
            let typed = vars.as_ref().is_some_and(|vs| vs.iter().all(|v| v.var_type == VarType::Real));
            let any_output = vars
                .as_ref()
                .is_some_and(|vs| vs.iter().any(|v| matches!(v.causality, Causality::Output | Causality::Local)));
            // Outputs need a state the model can evaluate (a refused one is a discard, with
            // the last valid values); everything else is stored.
            let args_ok = if !(a.nulls_ok && typed) { Some(false) } else if any_output { None } else { Some(true) };
            if any_output {
                also = &[Fmi2Status::Ok, Fmi2Status::Discard];
            }
            if matches!(st, Fmi2Status::Ok | Fmi2Status::Discard) {
                let finite = a.vrs.iter().zip(&out).all(|(&vr, x)| x.is_finite() || (unbounded_limit(table, vr) && x.is_infinite()));
                assert!(inst.tainted || finite, "fmi2GetReal({:?}) = {out:?}", a.vrs);
                if let Some((vrs, vals)) = &inst.last_read {
                    if *vrs == a.vrs {
                        assert!(same_bits(vals, &out), "fmi2GetReal({vrs:?}) changed without a call in between: {vals:?} then {out:?}");
                    }
                }
                inst.last_read = Some((a.vrs.clone(), out));
            }
            (st, expect(mode, READABLE, args_ok))
        }
        Op::GetInteger(v) => {
            changes_values = false;
            let a = arrays(table, v);
            let mut out = vec![-1; a.vrs.len()];
            let out_ptr = if v.null_value { null_mut() } else { out.as_mut_ptr() };
            let st = unsafe { fmi2GetInteger(c, a.vr_ptr, a.vrs.len(), out_ptr) };
            let typed = a.vrs.iter().all(|&vr| var(table, vr).is_some_and(|v| v.var_type == VarType::Integer));
            if st == Fmi2Status::Ok {
                assert!(inst.tainted || out.iter().all(|&x| x == 0 || x == 1), "trajectory is 0 or 1: {out:?}");
            }
            (st, expect(mode, READABLE, Some(a.nulls_ok && typed)))
        }
        Op::GetBoolean(v) => {
            changes_values = false;
            let a = arrays(table, v);
            let n = a.vrs.len();
            let mut out = vec![0; n];
            let p = if v.null_value { null_mut() } else { out.as_mut_ptr() };
            let st = unsafe { fmi2GetBoolean(c, a.vr_ptr, n, p) };
            // Neither FMU has Boolean variables.
            (st, expect(mode, READABLE, Some(n == 0)))
        }
        Op::GetString(v) => {
            changes_values = false;
            let a = arrays(table, v);
            let n = a.vrs.len();
            let mut out = vec![null(); n];
            let p = if v.null_value { null_mut() } else { out.as_mut_ptr() };
            let st = unsafe { fmi2GetString(c, a.vr_ptr, n, p) };
            // The inverse FMU's motion_file is the only String variable.
            let typed = a.vrs.iter().all(|&vr| var(table, vr).is_some_and(|v| v.var_type == VarType::String));
            if st == Fmi2Status::Ok {
                for s in &out {
                    assert!(!s.is_null(), "fmi2GetString returned a NULL string");
                    let text = unsafe { CStr::from_ptr(*s) };
                    assert!(inst.tainted || text.to_str().is_ok(), "fmi2GetString: not UTF-8: {text:?}");
                }
            }
            (st, expect(mode, READABLE, Some(a.nulls_ok && typed)))
        }
        Op::SetReal(v) => {
            let a = arrays(table, v);
            let values: Vec<f64> = a
                .vrs
                .iter()
                .enumerate()
                .map(|(i, &vr)| v.nums.get(i).copied().unwrap_or(Num::Base).value(var(table, vr).map_or(0.0, base_of)))
                .collect();
            let p = if v.null_value { null() } else { values.as_ptr() };
            let st = unsafe { fmi2SetReal(c, a.vr_ptr, a.vrs.len(), p) };
            let each_ok = a.vrs.iter().zip(&values).all(|(&vr, x)| {
                var(table, vr).is_some_and(|v| {
                    v.var_type == VarType::Real
                        && !matches!(v.causality, Causality::Output | Causality::Local)
                        && (v.causality != Causality::Parameter || matches!(mode, Instantiated | Init))
                        && (x.is_finite() || (unbounded_limit(table, vr) && x.is_infinite()))
                })
            });
            (st, expect(mode, SETTABLE, Some(a.nulls_ok && each_ok)))
        }
        Op::SetInteger { values: v, ints } => {
            let a = arrays(table, v);
            let values: Vec<i32> = (0..a.vrs.len()).map(|i| ints.get(i).copied().unwrap_or(1)).collect();
            let p = if v.null_value { null() } else { values.as_ptr() };
            let st = unsafe { fmi2SetInteger(c, a.vr_ptr, a.vrs.len(), p) };
            // The only Integer variable is the inverse FMU's `trajectory` parameter (0 or 1).
            let each_ok = a.vrs.iter().zip(&values).all(|(&vr, &x)| {
                var(table, vr).is_some_and(|v| v.var_type == VarType::Integer && matches!(mode, Instantiated | Init) && (x == 0 || x == 1))
            });
            (st, expect(mode, SETTABLE_DISCRETE, Some(a.nulls_ok && each_ok)))
        }
        Op::SetBoolean(v) => {
            let a = arrays(table, v);
            let n = a.vrs.len();
            let vals = vec![FMI2_TRUE; n];
            let st = unsafe { fmi2SetBoolean(c, a.vr_ptr, n, if v.null_value { null() } else { vals.as_ptr() }) };
            (st, expect(mode, SETTABLE_DISCRETE, Some(n == 0)))
        }
        Op::SetString { values: v, texts } => {
            let a = arrays(table, v);
            let n = a.vrs.len();
            let strings: Vec<CString> =
                (0..n).map(|i| motion_strings()[usize::from(texts.get(i).copied().unwrap_or(0)) % 5].clone()).collect();
            let ptrs: Vec<*const c_char> = strings.iter().map(|s| s.as_ptr()).collect();
            let st = unsafe { fmi2SetString(c, a.vr_ptr, n, if v.null_value { null() } else { ptrs.as_ptr() }) };
            // motion_file is a fixed parameter: before the end of initialization only.
            let each_ok = a.vrs.iter().all(|&vr| {
                var(table, vr).is_some_and(|v| v.var_type == VarType::String && matches!(mode, Instantiated | Init))
            });
            (st, expect(mode, SETTABLE_DISCRETE, Some(a.nulls_ok && each_ok)))
        }
        Op::GetState { slot, null_out } => {
            changes_values = false;
            let s = &mut w.slots[usize::from(*slot) % SLOTS];
            let out: *mut Fmi2FmuState = if *null_out { null_mut() } else { &mut s.state };
            let st = unsafe { fmi2GetFMUstate(c, out) };
            if st == Fmi2Status::Ok {
                s.mode = mode;
                s.kind = inst.kind;
                s.interface = inst.interface;
                s.values = inst.table.len();
                s.tainted = inst.tainted;
            }
            (st, expect(mode, ALIVE, Some(!null_out)))
        }
        Op::SetState { slot } => {
            let s = &w.slots[usize::from(*slot) % SLOTS];
            let st = unsafe { fmi2SetFMUstate(c, s.state) };
            new_mode_on_ok = s.mode;
            if st == Fmi2Status::Ok {
                inst.tainted = s.tainted;
            }
            let fits = s.kind == inst.kind && s.interface == inst.interface && s.values == inst.table.len();
            (st, expect(mode, ALIVE, Some(!s.state.is_null() && fits)))
        }
        Op::FreeState { slot, null_out } => {
            changes_values = false;
            let s = &mut w.slots[usize::from(*slot) % SLOTS];
            let out: *mut Fmi2FmuState = if *null_out { null_mut() } else { &mut s.state };
            let st = unsafe { fmi2FreeFMUstate(c, out) };
            if st == Fmi2Status::Ok && !null_out {
                assert!(s.state.is_null(), "fmi2FreeFMUstate leaves the pointer set");
            }
            (st, expect(mode, ALIVE, Some(!null_out)))
        }
        Op::Serialize { slot, shrink } => {
            changes_values = false;
            let s = &mut w.slots[usize::from(*slot) % SLOTS];
            let mut size = usize::MAX;
            let st = unsafe { fmi2SerializedFMUstateSize(c, s.state, &mut size) };
            let exp_size = expect(mode, ALIVE, Some(!s.state.is_null()));
            check(inst, mode, &before, st, exp_size, &[Fmi2Status::Ok], "fmi2SerializedFMUstateSize");
            if st != Fmi2Status::Ok {
                return finish(inst, mode, st, mode, mode, true);
            }
            let given = size.saturating_sub(usize::from(*shrink % 4));
            let mut buf = vec![0u8; given];
            let st = unsafe { fmi2SerializeFMUstate(c, s.state, buf.as_mut_ptr() as *mut Fmi2Byte, given) };
            if st == Fmi2Status::Ok {
                s.serialized = buf;
                s.serialized_tainted = s.tainted;
            }
            (st, expect(mode, ALIVE, Some(given == size)))
        }
        Op::Deserialize { slot, bytes, null_out } => {
            changes_values = false;
            let (bytes, tainted): (Vec<u8>, bool) = match bytes {
                SerialBytes::Last { slot, patches, truncate } => {
                    let from = &w.slots[usize::from(*slot) % SLOTS];
                    let mut b = from.serialized.clone();
                    for (at, v) in patches.iter().take(8) {
                        if !b.is_empty() {
                            let i = usize::from(*at) % b.len();
                            b[i] = *v;
                        }
                    }
                    if let Some(t) = truncate {
                        b.truncate(usize::from(*t));
                    }
                    let tainted = from.serialized_tainted || b != from.serialized;
                    (b, tainted)
                }
                SerialBytes::Raw(b) => (b.clone(), true),
            };
            let s = &mut w.slots[usize::from(*slot) % SLOTS];
            let out: *mut Fmi2FmuState = if *null_out { null_mut() } else { &mut s.state };
            let st = unsafe { fmi2DeSerializeFMUstate(c, bytes.as_ptr() as *const Fmi2Byte, bytes.len(), out) };
            if st == Fmi2Status::Ok {
                let kind = if bytes[8] == 0 { FmuKind::Inverse } else { FmuKind::Forward };
                assert_eq!(kind, inst.kind, "deserialized a state of the other model");
                s.kind = kind;
                s.interface = if bytes[11] == 1 { Interface::ModelExchange } else { Interface::CoSimulation };
                assert_eq!(s.interface, inst.interface, "deserialized a state of the other interface");
                s.values = u32::from_le_bytes([bytes[12], bytes[13], bytes[14], bytes[15]]) as usize;
                assert_eq!(s.values, inst.table.len(), "deserialized a state of another variable table");
                s.mode = Mode::from_byte(bytes[9]).expect("a state with an unknown mode was accepted");
                // A state may carry any values: fmi2GetReal is not expected to be finite
                // after restoring one made up by the fuzzer.
                s.serialized = bytes;
                s.tainted = tainted;
                s.serialized_tainted = tainted;
            }
            (st, expect(mode, ALIVE, if *null_out { Some(false) } else { None }))
        }
        Op::DirectionalDerivative { unknowns, knowns } => {
            changes_values = false;
            let u = arrays(table, unknowns);
            let k = arrays(table, knowns);
            let seeds: Vec<f64> = (0..k.vrs.len()).map(|i| knowns.nums.get(i).copied().unwrap_or(Num::Base).value(1.0)).collect();
            let mut out = vec![f64::NAN; u.vrs.len()];
            let out_ptr = if unknowns.null_value { null_mut() } else { out.as_mut_ptr() };
            let seed_ptr = if knowns.null_value { null() } else { seeds.as_ptr() };
            let st = unsafe { fmi2GetDirectionalDerivative(c, u.vr_ptr, u.vrs.len(), k.vr_ptr, k.vrs.len(), seed_ptr, out_ptr) };
            // The unknowns are outputs, the knowns inputs (Real, not parameters), the seeds
            // finite. Which pairs the inverse FMU provides is the model's business (the
            // derivatives of the reactions with respect to the pose, e.g., are not provided);
            // every pair of the forward FMU is. A refused state is a discard.
            let outputs = u
                .vrs
                .iter()
                .all(|&vr| var(table, vr).is_some_and(|v| matches!(v.causality, Causality::Output | Causality::Local)));
            // Model Exchange: the forward FMU's continuous states are knowns too.
            let state = |vr: u32| {
                inst.interface == Interface::ModelExchange
                    && inst.kind == FmuKind::Forward
                    && var(table, vr).is_some_and(|v| v.causality == Causality::Output && STATES.contains(&v.name.as_str()))
            };
            let any_state = k.vrs.iter().any(|&vr| state(vr));
            let inputs = k.vrs.iter().all(|&vr| state(vr) || var(table, vr).is_some_and(|v| v.causality == Causality::Input));
            let args_ok = u.nulls_ok && k.nulls_ok && outputs && inputs && seeds.iter().all(|x| x.is_finite());
            also = &[Fmi2Status::Ok, Fmi2Status::Discard];
            if st == Fmi2Status::Ok {
                assert!(inst.tainted || out.iter().all(|x| x.is_finite()), "fmi2GetDirectionalDerivative = {out:?}");
            }
            // After a successful initialization the parameters are valid and fixed.
            let initialized = !inst.tainted && matches!(mode, StepComplete | StepFailed | Terminated);
            let exp = match (args_ok, inst.kind) {
                (false, _) => Some(false),
                // With respect to a state, not every pair is provided (dLd/dz, e.g.).
                (true, FmuKind::Forward) if initialized && !any_state => Some(true),
                (true, _) => None,
            };
            (st, expect(mode, READABLE, exp))
        }
        Op::SetInputDerivatives { values: v, orders } => {
            let a = arrays(table, v);
            let n = a.vrs.len();
            let ord: Vec<i32> = (0..n).map(|i| i32::from(orders.get(i).copied().unwrap_or(1))).collect();
            let vals: Vec<f64> = (0..n).map(|i| v.nums.get(i).copied().unwrap_or(Num::Base).value(10.0)).collect();
            let st = unsafe {
                fmi2SetRealInputDerivatives(c, a.vr_ptr, n, if v.null_value { null() } else { ord.as_ptr() }, if v.null_value { null() } else { vals.as_ptr() })
            };
            let each_ok = a.vrs.iter().zip(&ord).zip(&vals).all(|((&vr, &o), x)| {
                var(table, vr).is_some_and(|v| matches!(v.role, Role::Force(_))) && (1..=2).contains(&o) && x.is_finite()
            });
            let args_ok = inst.kind == FmuKind::Forward && inst.interface == Interface::CoSimulation && a.nulls_ok && each_ok;
            (st, expect(mode, SETTABLE, Some(args_ok)))
        }
        Op::GetOutputDerivatives => {
            changes_values = false;
            (unsafe { fmi2GetRealOutputDerivatives(c, null(), 0, null(), null_mut()) }, Some(false))
        }
        Op::CancelStep => {
            changes_values = false;
            (unsafe { fmi2CancelStep(c) }, Some(false))
        }
        Op::DoStep { at, h } => {
            if mode != StepComplete {
                let st = unsafe { fmi2DoStep(c, 0.0, 1e-3, FMI2_FALSE) };
                (st, Some(false))
            } else {
                // Where the FMU is, and (forward FMU) its RK4 step, to bound the work of one
                // step: at most 256 RK4 sub-steps per call, except for steps of 1e20 or more
                // sub-steps, which the FMU must refuse at once (more than 2^64 sub-steps: an
                // overflow of the sub-step count, not a long loop).
                let mut time = f64::NAN;
                let st = unsafe { fmi2GetRealStatus(c, FMI2_LAST_SUCCESSFUL_TIME, &mut time) };
                assert_eq!(st, Fmi2Status::Ok, "fmi2GetRealStatus(fmi2LastSuccessfulTime) in StepComplete");
                let max_step = match inst.kind {
                    FmuKind::Inverse => f64::INFINITY,
                    FmuKind::Forward => {
                        let vr = table.iter().position(|v| v.role == Role::IntegratorStep).unwrap() as u32;
                        let mut x = f64::NAN;
                        let st = unsafe { fmi2GetReal(c, &vr, 1, &mut x) };
                        assert_eq!(st, Fmi2Status::Ok, "reading integrator_step in StepComplete");
                        x
                    }
                };
                let tc = at.value(time);
                let mut step = h.value(1e-3);
                if !(step.abs() <= 256.0 * max_step || step / max_step >= 1e20) {
                    step = step.signum() * max_step;
                }
                let st = unsafe { fmi2DoStep(c, tc, step, FMI2_FALSE) };
                let tol = 1e-9 * (1.0 + time.abs());
                let bad_args = !tc.is_finite() || (tc - time).abs() > tol || !(step > 0.0 && step.is_finite());
                // A state outside the workspace (or not evaluable) in the step: a discard.
                also = &[Fmi2Status::Ok, Fmi2Status::Discard];
                new_mode_on_discard = StepFailed;
                if st == Fmi2Status::Discard {
                    let mut after = f64::NAN;
                    let q = unsafe { fmi2GetRealStatus(c, FMI2_LAST_SUCCESSFUL_TIME, &mut after) };
                    assert_eq!(q, Fmi2Status::Ok, "fmi2GetRealStatus(fmi2LastSuccessfulTime) after a discarded step");
                    assert_eq!(after.to_bits(), time.to_bits(), "a discarded step must keep the time");
                }
                (st, if bad_args { Some(false) } else { None })
            }
        }
        Op::GetStatus { kind, null_value, which } => {
            changes_values = false;
            let k = c_int::from(*kind % 5);
            let (st, ok) = match which % 5 {
                0 => {
                    let mut v = Fmi2Status::Pending;
                    let p = if *null_value { null_mut() } else { &mut v };
                    let st = unsafe { fmi2GetStatus(c, k, p) };
                    if st == Fmi2Status::Ok {
                        // The last (synchronous) step: discarded in StepFailed, done otherwise.
                        let last = if mode == StepFailed { Fmi2Status::Discard } else { Fmi2Status::Ok };
                        assert_eq!(v, last, "fmi2DoStepStatus in {mode:?}");
                    }
                    (st, k == FMI2_DO_STEP_STATUS)
                }
                1 => {
                    let mut v = f64::NAN;
                    let p = if *null_value { null_mut() } else { &mut v };
                    let st = unsafe { fmi2GetRealStatus(c, k, p) };
                    if st == Fmi2Status::Ok {
                        assert!(inst.tainted || v.is_finite(), "fmi2LastSuccessfulTime = {v}");
                    }
                    (st, k == FMI2_LAST_SUCCESSFUL_TIME)
                }
                2 => {
                    let mut v = 0;
                    let p = if *null_value { null_mut() } else { &mut v };
                    (unsafe { fmi2GetIntegerStatus(c, k, p) }, false)
                }
                3 => {
                    let mut v = 7;
                    let p = if *null_value { null_mut() } else { &mut v };
                    let st = unsafe { fmi2GetBooleanStatus(c, k, p) };
                    if st == Fmi2Status::Ok {
                        // After a discarded step the slave asks to end the simulation.
                        let want = if mode == StepFailed { FMI2_TRUE } else { FMI2_FALSE };
                        assert_eq!(v, want, "fmi2Terminated in {mode:?}");
                    }
                    (st, k == FMI2_TERMINATED)
                }
                _ => {
                    let mut v = null();
                    let p = if *null_value { null_mut() } else { &mut v };
                    (unsafe { fmi2GetStringStatus(c, k, p) }, false)
                }
            };
            // Co-simulation only.
            let cs = inst.interface == Interface::CoSimulation;
            (st, expect(mode, STATUS_QUERY, Some(ok && !null_value && cs)))
        }
        Op::EnterEventMode => {
            changes_values = false;
            new_mode_on_ok = EventMode;
            (unsafe { fmi2EnterEventMode(c) }, me_only(inst, expect(mode, &[EventMode, ContinuousTime], Some(true))))
        }
        Op::NewDiscreteStates { null_info } => {
            changes_values = false;
            let mut info = Fmi2EventInfo {
                new_discrete_states_needed: 7,
                terminate_simulation: 7,
                nominals_of_continuous_states_changed: 7,
                values_of_continuous_states_changed: 7,
                next_event_time_defined: 7,
                next_event_time: f64::NAN,
            };
            let p: *mut Fmi2EventInfo = if *null_info { null_mut() } else { &mut info };
            let st = unsafe { fmi2NewDiscreteStates(c, p) };
            if st == Fmi2Status::Ok {
                // No discrete states, no time events, no event indicators.
                let flags = [
                    info.new_discrete_states_needed,
                    info.terminate_simulation,
                    info.nominals_of_continuous_states_changed,
                    info.values_of_continuous_states_changed,
                    info.next_event_time_defined,
                ];
                assert_eq!(flags, [FMI2_FALSE; 5], "fmi2NewDiscreteStates: {info:?}");
            }
            (st, me_only(inst, expect(mode, &[EventMode], Some(!null_info))))
        }
        Op::EnterContinuousTimeMode => {
            changes_values = false;
            new_mode_on_ok = ContinuousTime;
            (unsafe { fmi2EnterContinuousTimeMode(c) }, me_only(inst, expect(mode, &[EventMode], Some(true))))
        }
        Op::CompletedIntegratorStep { null_event, null_terminate } => {
            let (mut event, mut terminate) = (7, 7);
            let pe: *mut Fmi2Boolean = if *null_event { null_mut() } else { &mut event };
            let pt: *mut Fmi2Boolean = if *null_terminate { null_mut() } else { &mut terminate };
            let st = unsafe { fmi2CompletedIntegratorStep(c, FMI2_TRUE, pe, pt) };
            // fmi2Warning with terminateSimulation when the accepted state is refused.
            also = &[Fmi2Status::Ok, Fmi2Status::Warning];
            if matches!(st, Fmi2Status::Ok | Fmi2Status::Warning) {
                assert_eq!(event, FMI2_FALSE, "enterEventMode without event indicators");
                assert_eq!(terminate == FMI2_TRUE, st == Fmi2Status::Warning, "terminateSimulation with {st:?}");
            }
            let args_ok = if *null_event || *null_terminate { Some(false) } else if inst.tainted { None } else { Some(true) };
            (st, me_only(inst, expect(mode, &[ContinuousTime], args_ok)))
        }
        Op::SetTime { t } => {
            let t = t.value(0.5);
            let st = unsafe { fmi2SetTime(c, t) };
            (st, me_only(inst, expect(mode, &[EventMode, ContinuousTime], Some(t.is_finite()))))
        }
        Op::SetContinuousStates { n, nums, null_x } => {
            let n = usize::from(*n % 8);
            let home = [0.516, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0];
            let x: Vec<f64> = (0..n).map(|i| nums.get(i).copied().unwrap_or(Num::Base).value(home[i])).collect();
            let p = if *null_x { null() } else { x.as_ptr() };
            let st = unsafe { fmi2SetContinuousStates(c, p, n) };
            let args_ok = n == n_states(inst) && (n == 0 || !null_x);
            (st, me_only(inst, expect(mode, &[ContinuousTime], Some(args_ok))))
        }
        Op::GetStateVector { which, n, null_x } => {
            changes_values = false;
            let n = usize::from(*n % 8);
            let mut x = vec![f64::NAN; n];
            let p = if *null_x { null_mut() } else { x.as_mut_ptr() };
            let nulls_ok = n == 0 || !null_x;
            let initialized = !inst.tainted && matches!(mode, EventMode | ContinuousTime | Terminated);
            let (st, args_ok) = match which % 4 {
                0 => {
                    let st = unsafe { fmi2GetDerivatives(c, p, n) };
                    // A refused state is a discard (the integrator retries).
                    also = &[Fmi2Status::Ok, Fmi2Status::Discard];
                    if st == Fmi2Status::Ok {
                        assert!(inst.tainted || x.iter().all(|v| v.is_finite()), "fmi2GetDerivatives = {x:?}");
                    }
                    let ok = nulls_ok && n == n_states(inst);
                    (st, if !ok { Some(false) } else if initialized || n == 0 { Some(true) } else { None })
                }
                1 => (unsafe { fmi2GetEventIndicators(c, p, n) }, Some(n == 0)),
                2 => (unsafe { fmi2GetContinuousStates(c, p, n) }, Some(nulls_ok && n == n_states(inst))),
                _ => {
                    let st = unsafe { fmi2GetNominalsOfContinuousStates(c, p, n) };
                    if st == Fmi2Status::Ok {
                        assert!(x.iter().all(|v| *v == 1.0), "nominals {x:?}");
                    }
                    (st, Some(nulls_ok && n == n_states(inst)))
                }
            };
            (st, me_only(inst, expect(mode, ME_READABLE, args_ok)))
        }
    };
    check(inst, mode, &before, status, exp, also, op_name(op));
    finish(inst, mode, status, new_mode_on_ok, new_mode_on_discard, changes_values);
}

/// The forward FMU's continuous states (Model Exchange), by name.
const STATES: [&str; 6] = ["z", "beta", "gamma", "zd", "betad", "gammad"];

fn n_states(inst: &Inst) -> usize {
    match inst.kind {
        FmuKind::Forward => 6,
        FmuKind::Inverse => 0,
    }
}

/// A Model Exchange function: illegal for a co-simulation instance.
fn me_only(inst: &Inst, exp: Expect) -> Expect {
    if inst.interface == Interface::ModelExchange {
        exp
    } else {
        Some(false)
    }
}

/// Whether `vr` is one of the workspace limits that may be unbounded (-INF / INF): the
/// ranges of z, beta and gamma (MODEL.md section 14; written out here by name).
fn unbounded_limit(table: &[Variable], vr: u32) -> bool {
    var(table, vr).is_some_and(|v| ["limits.z[", "limits.beta[", "limits.gamma["].iter().any(|p| v.name.starts_with(p)))
}

/// How many messages of each status an instance's logger has received.
struct Counts {
    errors: u32,
    discards: u32,
    warnings: u32,
}

impl Counts {
    fn of(sink: &Sink) -> Counts {
        Counts { errors: sink.errors.get(), discards: sink.discards.get(), warnings: sink.warnings.get() }
    }
}

fn op_name(op: &Op) -> &'static str {
    match op {
        Op::Instantiate(_) => "fmi2Instantiate",
        Op::Free => "fmi2FreeInstance",
        Op::SetDebugLogging { .. } => "fmi2SetDebugLogging",
        Op::SetupExperiment { .. } => "fmi2SetupExperiment",
        Op::EnterInit => "fmi2EnterInitializationMode",
        Op::ExitInit => "fmi2ExitInitializationMode",
        Op::Terminate => "fmi2Terminate",
        Op::Reset => "fmi2Reset",
        Op::GetReal(_) => "fmi2GetReal",
        Op::GetInteger(_) => "fmi2GetInteger",
        Op::GetBoolean(_) => "fmi2GetBoolean",
        Op::GetString(_) => "fmi2GetString",
        Op::SetReal(_) => "fmi2SetReal",
        Op::SetInteger { .. } => "fmi2SetInteger",
        Op::SetBoolean(_) => "fmi2SetBoolean",
        Op::SetString { .. } => "fmi2SetString",
        Op::GetState { .. } => "fmi2GetFMUstate",
        Op::SetState { .. } => "fmi2SetFMUstate",
        Op::FreeState { .. } => "fmi2FreeFMUstate",
        Op::Serialize { .. } => "fmi2SerializeFMUstate",
        Op::Deserialize { .. } => "fmi2DeSerializeFMUstate",
        Op::DirectionalDerivative { .. } => "fmi2GetDirectionalDerivative",
        Op::SetInputDerivatives { .. } => "fmi2SetRealInputDerivatives",
        Op::GetOutputDerivatives => "fmi2GetRealOutputDerivatives",
        Op::DoStep { .. } => "fmi2DoStep",
        Op::CancelStep => "fmi2CancelStep",
        Op::GetStatus { .. } => "fmi2Get*Status",
        Op::EnterEventMode => "fmi2EnterEventMode",
        Op::NewDiscreteStates { .. } => "fmi2NewDiscreteStates",
        Op::EnterContinuousTimeMode => "fmi2EnterContinuousTimeMode",
        Op::CompletedIntegratorStep { .. } => "fmi2CompletedIntegratorStep",
        Op::SetTime { .. } => "fmi2SetTime",
        Op::SetContinuousStates { .. } => "fmi2SetContinuousStates",
        Op::GetStateVector { which, .. } => {
            ["fmi2GetDerivatives", "fmi2GetEventIndicators", "fmi2GetContinuousStates", "fmi2GetNominalsOfContinuousStates"]
                [usize::from(*which % 4)]
        }
    }
}

/// RPS3_FUZZ_TRACE=1 prints every call and its outcome (for reading a reproduced input).
fn trace() -> bool {
    static T: OnceLock<bool> = OnceLock::new();
    *T.get_or_init(|| std::env::var_os("RPS3_FUZZ_TRACE").is_some())
}

/// `also`: the statuses besides fmi2Error the call may return; `exp` predicts whether it
/// fails (fmi2Error) or not.
fn check(inst: &Inst, mode: Mode, before: &Counts, status: Fmi2Status, exp: Expect, also: &[Fmi2Status], what: &str) {
    if trace() {
        eprintln!("{} {:?}: {what} in {mode:?} -> {status:?} (predicted {exp:?})", inst.sink.name.to_string_lossy(), inst.kind);
    }
    assert!(status == Fmi2Status::Error || also.contains(&status), "{what} in state {mode:?}: status {status:?}, expected fmi2Error or one of {also:?}; last log message: {}", inst.sink.last.borrow());
    if let Some(ok) = exp {
        assert_eq!(
            status != Fmi2Status::Error,
            ok,
            "{what} in state {mode:?} returned {status:?}, expected {}; last log message: {}",
            if ok { format!("{also:?}") } else { "fmi2Error".into() },
            inst.sink.last.borrow()
        );
    }
    let now = Counts::of(&inst.sink);
    match status {
        Fmi2Status::Error => assert!(now.errors > before.errors, "{what} failed without logging an error"),
        Fmi2Status::Discard => assert!(now.discards > before.discards, "{what} was discarded without logging why"),
        Fmi2Status::Warning => assert!(now.warnings > before.warnings, "{what} warned without logging why"),
        _ => {}
    }
}

fn finish(inst: &mut Inst, mode: Mode, status: Fmi2Status, new_mode_on_ok: Mode, new_mode_on_discard: Mode, changes_values: bool) {
    inst.mode = match status {
        Fmi2Status::Ok | Fmi2Status::Warning => new_mode_on_ok,
        Fmi2Status::Discard => new_mode_on_discard,
        _ if mode == Fatal => Fatal,
        _ => Error,
    };
    if changes_values || inst.mode != mode {
        inst.last_read = None;
    }
}

fn free_instance(inst: Inst) {
    unsafe { fmi2FreeInstance(inst.c) };
    drop(inst.sink);
}

/// Frees every FMU state through an instance that may still do it (a fresh one if needed),
/// then the instances.
fn cleanup(w: &mut World) {
    let mut helper = None;
    for s in &mut w.slots {
        if s.state.is_null() {
            continue;
        }
        let c = match w.insts.iter().flatten().find(|i| i.mode != Fatal) {
            Some(i) => i.c,
            None => {
                let spec = Instantiate {
                    forward: false,
                    guid: Guid::Right,
                    resources: Resources::Null,
                    fmu_type: 1,
                    null_name: false,
                    null_functions: false,
                    null_logger: false,
                    logging_on: false,
                    spoil: 255,
                };
                helper.get_or_insert_with(|| instantiate(&spec, 9).expect("a plain instance")).c
            }
        };
        let st = unsafe { fmi2FreeFMUstate(c, &mut s.state) };
        assert_eq!(st, Fmi2Status::Ok, "freeing an FMU state at the end");
        assert!(s.state.is_null());
    }
    for inst in w.insts.iter_mut().filter_map(Option::take).chain(helper) {
        free_instance(inst);
    }
}

fuzz_target!(|input: Input| {
    let mut w = World {
        insts: [instantiate(&input.first, 0), instantiate(&input.second, 1)],
        slots: std::array::from_fn(|_| Slot {
            state: null_mut(),
            mode: Instantiated,
            kind: FmuKind::Inverse,
            interface: Interface::CoSimulation,
            values: 0,
            serialized: Vec::new(),
            tainted: false,
            serialized_tainted: false,
        }),
    };
    for (second, op) in input.ops.iter().take(64) {
        run_op(&mut w, usize::from(*second), op);
    }
    cleanup(&mut w);
});
