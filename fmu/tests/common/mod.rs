//! A minimal FMI 2.0 importer for the tests: loads the cdylib with libloading, resolves the
//! functions by their standard names, and records what the FMU logs.

#![allow(dead_code)]

use std::ffi::{c_char, c_int, c_uint, c_void, CStr, CString};
use std::path::PathBuf;
use std::sync::{Mutex, OnceLock};

use libloading::Library;
use rps3_fmu::fmi2::{Fmi2CallbackFunctions, Fmi2CallbackLogger, Fmi2Status};
use rps3_fmu::FmuKind;

pub type C = *mut c_void;
pub type St = Fmi2Status;

/// The shared library under test: $RPS3_FMU_LIB when set (a runner that has just built
/// it: `cargo xtask test` points it at the distribution's shipped linux64 binary), otherwise
/// the C FMU runtime as fmu/build.rs compiles it with the system C compiler (strict C99,
/// the shipped flags), `$OUT_DIR/librps3_fmu_c.so`.
pub fn library_path() -> PathBuf {
    static PATH: OnceLock<PathBuf> = OnceLock::new();
    PATH.get_or_init(|| {
        if let Some(given) = std::env::var_os("RPS3_FMU_LIB") {
            let lib = PathBuf::from(given);
            assert!(
                lib.is_file(),
                "RPS3_FMU_LIB={} is not a file",
                lib.display()
            );
            return lib;
        }
        let lib = PathBuf::from(rps3_fmu::C_LIBRARY);
        if let Ok(why) = std::fs::read_to_string(rps3_fmu::C_LIBRARY_ERROR) {
            panic!("{why}");
        }
        assert!(lib.is_file(), "{} was not built (see rps3-fmu's build script)", lib.display());
        lib
    })
    .clone()
}

/// The inverse FMU `i` initialized in input mode (trajectory = 0: the motion from the
/// inputs), in StepComplete at t = 0.
pub fn input_mode(i: &Inst) {
    let a = api();
    unsafe {
        assert_eq!((a.setup_experiment)(i.c, 0, 0.0, 0.0, 0, 0.0), St::Ok);
        assert_eq!((a.enter_init)(i.c), St::Ok);
        assert_eq!((a.set_integer)(i.c, [i.vr("trajectory")].as_ptr(), 1, [0 as c_int].as_ptr()), St::Ok);
        assert_eq!((a.exit_init)(i.c), St::Ok, "{}", i.log.dump());
    }
}

/// The resources folder `write_fmu` puts in an archive of `kind` for `params`:
/// `params.toml` (for people), `params.txt` (what the C runtime reads) and `model.txt` (the
/// model and its GUID).
pub fn write_resources(kind: FmuKind, params: &rps3_model::Params, dir: &std::path::Path) {
    std::fs::create_dir_all(dir).unwrap();
    std::fs::write(dir.join(rps3_fmu::PARAMS_FILE), params.get().to_toml_string()).unwrap();
    std::fs::write(dir.join(rps3_fmu::PARAMS_TXT_FILE), rps3_fmu::params_txt(params)).unwrap();
    let record = format!("{} {}\n", kind.model_identifier(), rps3_fmu::guid(kind, params));
    std::fs::write(dir.join(rps3_fmu::MODEL_FILE), record).unwrap();
}

/// Messages received by the logger of one instance: (status, category, message).
#[derive(Default, Debug)]
pub struct Log(pub Mutex<Vec<(c_int, String, String)>>);

impl Log {
    pub fn contains(&self, category: &str, needle: &str) -> bool {
        self.0
            .lock()
            .unwrap()
            .iter()
            .any(|(_, c, m)| c == category && m.contains(needle))
    }
    pub fn count(&self, category: &str) -> usize {
        self.0
            .lock()
            .unwrap()
            .iter()
            .filter(|(_, c, _)| c == category)
            .count()
    }
    pub fn clear(&self) {
        self.0.lock().unwrap().clear();
    }
    pub fn dump(&self) -> String {
        format!("{:#?}", self.0.lock().unwrap())
    }
}

/// The logger the FMU calls. FMI declares it variadic; the FMU always calls it with the
/// format "%s" and one string argument, so this non-variadic function with that argument
/// receives exactly what a printf-like logger would (on the x86-64 and AArch64 Linux ABIs
/// a variadic call passes these pointer arguments like a fixed-argument call).
unsafe extern "C" fn record(
    env: *mut c_void,
    _name: *const c_char,
    status: c_int,
    category: *const c_char,
    format: *const c_char,
    arg: *const c_char,
) {
    let log = &*(env as *const Log);
    let format = CStr::from_ptr(format).to_string_lossy();
    assert_eq!(
        format, "%s",
        "the FMU must pass its message as the argument of \"%s\""
    );
    let category = CStr::from_ptr(category).to_string_lossy().into_owned();
    let message = CStr::from_ptr(arg).to_string_lossy().into_owned();
    log.0.lock().unwrap().push((status, category, message));
}

pub fn callbacks(log: &Log) -> Fmi2CallbackFunctions {
    type Fixed = unsafe extern "C" fn(
        *mut c_void,
        *const c_char,
        c_int,
        *const c_char,
        *const c_char,
        *const c_char,
    );
    let fixed: Fixed = record;
    // SAFETY: see `record`; the tests run on x86-64 / AArch64 Linux, where FMUs are built.
    let logger: Fmi2CallbackLogger =
        unsafe { std::mem::transmute::<Option<Fixed>, Fmi2CallbackLogger>(Some(fixed)) };
    Fmi2CallbackFunctions {
        logger,
        allocate_memory: None,
        free_memory: None,
        step_finished: None,
        component_environment: log as *const Log as *mut c_void,
    }
}

macro_rules! api {
    ($($field:ident: $name:literal => fn($($arg:ty),*) $(-> $ret:ty)?;)*) => {
        /// The 34 functions, resolved by name.
        pub struct Api {
            _lib: Library,
            $(pub $field: unsafe extern "C" fn($($arg),*) $(-> $ret)?,)*
        }
        pub const NAMES: &[&str] = &[$($name),*];
        impl Api {
            pub fn load() -> Api {
                // SAFETY: loading the FMU's own library runs no initialisers of concern.
                let lib = unsafe { Library::new(library_path()) }.expect("load the FMU shared library");
                unsafe {
                    $(let $field = *lib.get::<unsafe extern "C" fn($($arg),*) $(-> $ret)?>(concat!($name, "\0").as_bytes()).expect($name);)*
                    Api { _lib: lib, $($field),* }
                }
            }
        }
    };
}

type Vr = c_uint;
api! {
    get_types_platform: "fmi2GetTypesPlatform" => fn() -> *const c_char;
    get_version: "fmi2GetVersion" => fn() -> *const c_char;
    set_debug_logging: "fmi2SetDebugLogging" => fn(C, c_int, usize, *const *const c_char) -> St;
    instantiate: "fmi2Instantiate" => fn(*const c_char, c_int, *const c_char, *const c_char, *const Fmi2CallbackFunctions, c_int, c_int) -> C;
    free_instance: "fmi2FreeInstance" => fn(C);
    setup_experiment: "fmi2SetupExperiment" => fn(C, c_int, f64, f64, c_int, f64) -> St;
    enter_init: "fmi2EnterInitializationMode" => fn(C) -> St;
    exit_init: "fmi2ExitInitializationMode" => fn(C) -> St;
    terminate: "fmi2Terminate" => fn(C) -> St;
    reset: "fmi2Reset" => fn(C) -> St;
    get_real: "fmi2GetReal" => fn(C, *const Vr, usize, *mut f64) -> St;
    get_integer: "fmi2GetInteger" => fn(C, *const Vr, usize, *mut c_int) -> St;
    get_boolean: "fmi2GetBoolean" => fn(C, *const Vr, usize, *mut c_int) -> St;
    get_string: "fmi2GetString" => fn(C, *const Vr, usize, *mut *const c_char) -> St;
    set_real: "fmi2SetReal" => fn(C, *const Vr, usize, *const f64) -> St;
    set_integer: "fmi2SetInteger" => fn(C, *const Vr, usize, *const c_int) -> St;
    set_boolean: "fmi2SetBoolean" => fn(C, *const Vr, usize, *const c_int) -> St;
    set_string: "fmi2SetString" => fn(C, *const Vr, usize, *const *const c_char) -> St;
    get_fmu_state: "fmi2GetFMUstate" => fn(C, *mut C) -> St;
    set_fmu_state: "fmi2SetFMUstate" => fn(C, C) -> St;
    free_fmu_state: "fmi2FreeFMUstate" => fn(C, *mut C) -> St;
    serialized_size: "fmi2SerializedFMUstateSize" => fn(C, C, *mut usize) -> St;
    serialize: "fmi2SerializeFMUstate" => fn(C, C, *mut c_char, usize) -> St;
    deserialize: "fmi2DeSerializeFMUstate" => fn(C, *const c_char, usize, *mut C) -> St;
    get_directional_derivative: "fmi2GetDirectionalDerivative" => fn(C, *const Vr, usize, *const Vr, usize, *const f64, *mut f64) -> St;
    set_input_derivatives: "fmi2SetRealInputDerivatives" => fn(C, *const Vr, usize, *const c_int, *const f64) -> St;
    get_output_derivatives: "fmi2GetRealOutputDerivatives" => fn(C, *const Vr, usize, *const c_int, *mut f64) -> St;
    do_step: "fmi2DoStep" => fn(C, f64, f64, c_int) -> St;
    cancel_step: "fmi2CancelStep" => fn(C) -> St;
    get_status: "fmi2GetStatus" => fn(C, c_int, *mut St) -> St;
    get_real_status: "fmi2GetRealStatus" => fn(C, c_int, *mut f64) -> St;
    get_integer_status: "fmi2GetIntegerStatus" => fn(C, c_int, *mut c_int) -> St;
    get_boolean_status: "fmi2GetBooleanStatus" => fn(C, c_int, *mut c_int) -> St;
    get_string_status: "fmi2GetStringStatus" => fn(C, c_int, *mut *const c_char) -> St;
    enter_event_mode: "fmi2EnterEventMode" => fn(C) -> St;
    new_discrete_states: "fmi2NewDiscreteStates" => fn(C, *mut rps3_fmu::fmi2::Fmi2EventInfo) -> St;
    enter_continuous_time_mode: "fmi2EnterContinuousTimeMode" => fn(C) -> St;
    completed_integrator_step: "fmi2CompletedIntegratorStep" => fn(C, c_int, *mut c_int, *mut c_int) -> St;
    set_time: "fmi2SetTime" => fn(C, f64) -> St;
    set_continuous_states: "fmi2SetContinuousStates" => fn(C, *const f64, usize) -> St;
    get_derivatives: "fmi2GetDerivatives" => fn(C, *mut f64, usize) -> St;
    get_event_indicators: "fmi2GetEventIndicators" => fn(C, *mut f64, usize) -> St;
    get_continuous_states: "fmi2GetContinuousStates" => fn(C, *mut f64, usize) -> St;
    get_nominals: "fmi2GetNominalsOfContinuousStates" => fn(C, *mut f64, usize) -> St;
}

pub fn api() -> &'static Api {
    static API: OnceLock<Api> = OnceLock::new();
    API.get_or_init(Api::load)
}

/// Value reference of a variable by name.
pub fn vr(kind: FmuKind, name: &str) -> Vr {
    rps3_fmu::variables::table(kind, &rps3_model::Params::paper())
        .iter()
        .position(|v| v.name == name)
        .unwrap_or_else(|| panic!("no variable {name}")) as Vr
}

/// One instance with its own log; freed on drop.
pub struct Inst {
    pub c: C,
    pub log: Box<Log>,
    pub kind: FmuKind,
    /// The variables of the robot the instance was made for (the paper robot's unless
    /// [`Inst::of`] made it).
    pub table: Vec<rps3_fmu::variables::Variable>,
}

// The instance is used by one thread at a time, as FMI requires; moving it is allowed.
unsafe impl Send for Inst {}

impl Inst {
    pub fn new(kind: FmuKind) -> Inst {
        Inst::with(
            kind,
            &rps3_fmu::guid(kind, &rps3_model::Params::paper()),
            None,
            false,
        )
        .expect("instantiate")
    }

    pub fn with(
        kind: FmuKind,
        guid: &str,
        resources: Option<&str>,
        logging_on: bool,
    ) -> Result<Inst, Box<Log>> {
        Inst::with_type(kind, guid, resources, logging_on, 1)
    }

    /// A Model Exchange instance of the paper robot's FMU.
    pub fn model_exchange(kind: FmuKind) -> Inst {
        Inst::with_type(kind, &rps3_fmu::guid(kind, &rps3_model::Params::paper()), None, false, 0)
            .unwrap_or_else(|log| panic!("instantiate: {}", log.dump()))
    }

    /// `fmu_type`: 0 Model Exchange, 1 co-simulation.
    pub fn with_type(
        kind: FmuKind,
        guid: &str,
        resources: Option<&str>,
        logging_on: bool,
        fmu_type: c_int,
    ) -> Result<Inst, Box<Log>> {
        let log = Box::new(Log::default());
        let cb = callbacks(&log);
        let name = CString::new(format!("test-{kind:?}")).unwrap();
        let guid = CString::new(guid).unwrap();
        let res = resources.map(|r| CString::new(r).unwrap());
        let c = unsafe {
            (api().instantiate)(
                name.as_ptr(),
                fmu_type,
                guid.as_ptr(),
                res.as_ref().map_or(std::ptr::null(), |r| r.as_ptr()),
                &cb,
                0,
                logging_on as c_int,
            )
        };
        if c.is_null() {
            Err(log)
        } else {
            let table = rps3_fmu::variables::table(kind, &rps3_model::Params::paper());
            Ok(Inst { c, log, kind, table })
        }
    }

    /// An instance of the FMU built for `params`: its resources folder (`dir`, made here)
    /// holds the parameter files and the model's record, as in an archive written by
    /// `write_fmu`.
    pub fn of(kind: FmuKind, params: &rps3_model::Params, dir: &std::path::Path) -> Inst {
        write_resources(kind, params, dir);
        let uri = format!("file://{}", dir.display());
        let mut inst = Inst::with(kind, &rps3_fmu::guid(kind, params), Some(&uri), false)
            .unwrap_or_else(|log| panic!("instantiate: {}", log.dump()));
        inst.table = rps3_fmu::variables::table(kind, params);
        inst
    }

    pub fn vr(&self, name: &str) -> Vr {
        self.table
            .iter()
            .position(|v| v.name == name)
            .unwrap_or_else(|| panic!("no variable {name}")) as Vr
    }

    /// The names of the variables with `causality`.
    pub fn names(&self, causality: rps3_fmu::variables::Causality) -> Vec<String> {
        self.table.iter().filter(|v| v.causality == causality).map(|v| v.name.clone()).collect()
    }

    /// Instantiated -> StepComplete at t = 0.
    pub fn init(&self) {
        unsafe {
            assert_eq!(
                (api().setup_experiment)(self.c, 0, 0.0, 0.0, 0, 0.0),
                St::Ok
            );
            assert_eq!((api().enter_init)(self.c), St::Ok);
            assert_eq!((api().exit_init)(self.c), St::Ok, "{}", self.log.dump());
        }
    }

    pub fn get(&self, names: &[&str]) -> Vec<f64> {
        let vrs: Vec<Vr> = names.iter().map(|n| self.vr(n)).collect();
        let mut out = vec![f64::NAN; vrs.len()];
        let st = unsafe { (api().get_real)(self.c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr()) };
        assert_eq!(st, St::Ok, "fmi2GetReal {names:?}: {}", self.log.dump());
        out
    }

    /// fmi2GetReal that may be discarded: the status and the values written.
    pub fn try_get(&self, names: &[&str]) -> (St, Vec<f64>) {
        let vrs: Vec<Vr> = names.iter().map(|n| self.vr(n)).collect();
        let mut out = vec![f64::NAN; vrs.len()];
        let st = unsafe { (api().get_real)(self.c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr()) };
        (st, out)
    }

    /// fmi2GetRealStatus(fmi2LastSuccessfulTime).
    pub fn last_successful_time(&self) -> f64 {
        let mut t = f64::NAN;
        let st = unsafe { (api().get_real_status)(self.c, 2, &mut t) };
        assert_eq!(st, St::Ok, "{}", self.log.dump());
        t
    }

    /// fmi2GetBooleanStatus(fmi2Terminated).
    pub fn terminated(&self) -> bool {
        let mut v = 7;
        let st = unsafe { (api().get_boolean_status)(self.c, 3, &mut v) };
        assert_eq!(st, St::Ok, "{}", self.log.dump());
        v != 0
    }

    /// fmi2GetFMUstate into a new state object (freed with [`Inst::free_state`]).
    pub fn save(&self) -> C {
        let mut s: C = std::ptr::null_mut();
        let st = unsafe { (api().get_fmu_state)(self.c, &mut s) };
        assert_eq!(st, St::Ok, "{}", self.log.dump());
        s
    }

    pub fn restore(&self, s: C) {
        let st = unsafe { (api().set_fmu_state)(self.c, s) };
        assert_eq!(st, St::Ok, "{}", self.log.dump());
    }

    pub fn free_state(&self, mut s: C) {
        let st = unsafe { (api().free_fmu_state)(self.c, &mut s) };
        assert_eq!(st, St::Ok, "{}", self.log.dump());
    }

    /// The last message logged under `category`.
    pub fn last(&self, category: &str) -> Option<String> {
        self.log
            .0
            .lock()
            .unwrap()
            .iter()
            .rev()
            .find(|(_, c, _)| c == category)
            .map(|(_, _, m)| m.clone())
    }

    pub fn set(&self, names: &[&str], values: &[f64]) -> St {
        let vrs: Vec<Vr> = names.iter().map(|n| self.vr(n)).collect();
        unsafe { (api().set_real)(self.c, vrs.as_ptr(), vrs.len(), values.as_ptr()) }
    }

    /// fmi2SetString of one variable.
    pub fn set_string(&self, name: &str, value: &str) -> St {
        let vr = [self.vr(name)];
        let v = CString::new(value).unwrap();
        unsafe { (api().set_string)(self.c, vr.as_ptr(), 1, [v.as_ptr()].as_ptr()) }
    }

    /// fmi2GetString of one variable (asserting fmi2OK).
    pub fn get_string(&self, name: &str) -> String {
        let vr = [self.vr(name)];
        let mut p = [std::ptr::null::<c_char>()];
        let st = unsafe { (api().get_string)(self.c, vr.as_ptr(), 1, p.as_mut_ptr()) };
        assert_eq!(st, St::Ok, "fmi2GetString {name}: {}", self.log.dump());
        unsafe { CStr::from_ptr(p[0]) }.to_str().unwrap().to_string()
    }

    pub fn step(&self, t: f64, h: f64) -> St {
        unsafe { (api().do_step)(self.c, t, h, 0) }
    }
}

impl Drop for Inst {
    fn drop(&mut self) {
        unsafe { (api().free_instance)(self.c) }
    }
}

/// Every output of the forward FMU.
pub const FORWARD_OUTPUTS: [&str; 18] = [
    "z", "beta", "gamma", "zd", "betad", "gammad", "zdd", "betadd", "gammadd", "L1", "L2", "L3",
    "Ld1", "Ld2", "Ld3", "x", "y", "detJA",
];
pub const INVERSE_OUTPUTS: [&str; 12] = [
    "F1", "F2", "F3", "L1", "L2", "L3", "Ld1", "Ld2", "Ld3", "x", "y", "detJA",
];
