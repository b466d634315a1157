//! The state machines of FMI 2.0 as a table: co-simulation (section 4.2.4 of the standard)
//! and Model Exchange (section 3.2.3), for every entry point the set of states in which it may
//! be called, and the interface it belongs to. The two machines share Instantiated,
//! InitializationMode, Terminated, Error and Fatal; an instance enters only the other states
//! of its own interface. Every exported function checks this first.

/// The states of an instance. `StepInProgress` is never entered: steps are synchronous.
// The variant names are the standard's state names (InitializationMode included).
#[allow(clippy::enum_variant_names)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u8)]
pub enum Mode {
    Instantiated = 0,
    InitializationMode = 1,
    StepComplete = 2,
    StepFailed = 3,
    StepCanceled = 4,
    Terminated = 5,
    Error = 6,
    Fatal = 7,
    /// Model Exchange.
    EventMode = 8,
    /// Model Exchange.
    ContinuousTimeMode = 9,
}

/// The interface an instance was made for (`fmuType` of `fmi2Instantiate`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Interface {
    ModelExchange,
    CoSimulation,
}

impl Interface {
    pub fn name(self) -> &'static str {
        match self {
            Interface::ModelExchange => "Model Exchange",
            Interface::CoSimulation => "co-simulation",
        }
    }
}

impl Mode {
    pub const ALL: [Mode; 10] = [
        Mode::Instantiated,
        Mode::InitializationMode,
        Mode::StepComplete,
        Mode::StepFailed,
        Mode::StepCanceled,
        Mode::Terminated,
        Mode::Error,
        Mode::Fatal,
        Mode::EventMode,
        Mode::ContinuousTimeMode,
    ];

    const fn bit(self) -> u16 {
        1 << self as u8
    }

    pub fn from_u8(v: u8) -> Option<Mode> {
        Mode::ALL.get(v as usize).copied()
    }

    pub fn name(self) -> &'static str {
        match self {
            Mode::Instantiated => "Instantiated",
            Mode::InitializationMode => "InitializationMode",
            Mode::StepComplete => "StepComplete",
            Mode::StepFailed => "StepFailed",
            Mode::StepCanceled => "StepCanceled",
            Mode::Terminated => "Terminated",
            Mode::Error => "Error",
            Mode::Fatal => "Fatal",
            Mode::EventMode => "EventMode",
            Mode::ContinuousTimeMode => "ContinuousTimeMode",
        }
    }
}

const INST: u16 = Mode::Instantiated.bit();
const INIT: u16 = Mode::InitializationMode.bit();
const DONE: u16 = Mode::StepComplete.bit();
const FAIL: u16 = Mode::StepFailed.bit();
const CANC: u16 = Mode::StepCanceled.bit();
const TERM: u16 = Mode::Terminated.bit();
const ERR: u16 = Mode::Error.bit();
const EVENT: u16 = Mode::EventMode.bit();
const CONT: u16 = Mode::ContinuousTimeMode.bit();

/// Every state but Fatal: where an instance can still be freed, reset or inspected.
const ALIVE: u16 = INST | INIT | DONE | FAIL | CANC | TERM | ERR | EVENT | CONT;
/// States in which values can be read.
const READABLE: u16 = INIT | DONE | FAIL | CANC | TERM | ERR | EVENT | CONT;

/// An entry point, the states that allow it, and the interface it belongs to (`None`: both).
#[derive(Debug, Clone, Copy)]
pub struct Call {
    pub name: &'static str,
    allowed: u16,
    pub only: Option<Interface>,
}

impl Call {
    /// The allowed states as a bit set (bit `1 << mode`).
    pub fn allowed_mask(self) -> u16 {
        self.allowed
    }

    pub fn allows(self, mode: Mode) -> bool {
        self.allowed & mode.bit() != 0
    }

    /// Whether an instance of `interface` may make this call at all.
    pub fn belongs_to(self, interface: Interface) -> bool {
        self.only.is_none_or(|i| i == interface)
    }

    /// The allowed states, for the "illegal call sequence" message.
    pub fn allowed_names(self) -> Vec<&'static str> {
        Mode::ALL
            .iter()
            .filter(|m| self.allows(**m))
            .map(|m| m.name())
            .collect()
    }
}

const CS: Option<Interface> = Some(Interface::CoSimulation);
const ME: Option<Interface> = Some(Interface::ModelExchange);

macro_rules! calls {
    ($($id:ident = $name:literal : $mask:expr $(, $only:expr)?;)*) => {
        $(pub const $id: Call = Call { name: $name, allowed: $mask, only: calls!(@only $($only)?) };)*
        /// Every entry point with its constant's name, in declaration order (the generated C
        /// table `rps3_calls` and its `RPS3_CALL_<NAME>` indices).
        pub const ALL_CALLS: &[(&str, Call)] = &[$((stringify!($id), $id)),*];
    };
    (@only) => { None };
    (@only $only:expr) => { $only };
}

calls! {
    SET_DEBUG_LOGGING = "fmi2SetDebugLogging": ALIVE;
    // Fatal is admitted too: freeing must always be possible, or the importer leaks.
    FREE_INSTANCE = "fmi2FreeInstance": ALIVE | Mode::Fatal.bit();
    SETUP_EXPERIMENT = "fmi2SetupExperiment": INST;
    ENTER_INITIALIZATION_MODE = "fmi2EnterInitializationMode": INST;
    // To StepComplete (co-simulation) or EventMode (Model Exchange).
    EXIT_INITIALIZATION_MODE = "fmi2ExitInitializationMode": INIT;
    TERMINATE = "fmi2Terminate": DONE | FAIL | EVENT | CONT;
    RESET = "fmi2Reset": ALIVE;
    GET_REAL = "fmi2GetReal": READABLE;
    GET_INTEGER = "fmi2GetInteger": READABLE;
    GET_BOOLEAN = "fmi2GetBoolean": READABLE;
    GET_STRING = "fmi2GetString": READABLE;
    // Model Exchange: inputs in EventMode and ContinuousTimeMode, Integer and String (only
    // fixed parameters here) in EventMode by the standard's table; the value checks refuse a
    // fixed parameter after initialization.
    SET_REAL = "fmi2SetReal": INST | INIT | DONE | EVENT | CONT;
    SET_INTEGER = "fmi2SetInteger": INST | INIT | DONE | EVENT;
    SET_BOOLEAN = "fmi2SetBoolean": INST | INIT | DONE | EVENT;
    SET_STRING = "fmi2SetString": INST | INIT | DONE | EVENT;
    GET_FMU_STATE = "fmi2GetFMUstate": ALIVE;
    SET_FMU_STATE = "fmi2SetFMUstate": ALIVE;
    FREE_FMU_STATE = "fmi2FreeFMUstate": ALIVE;
    SERIALIZED_FMU_STATE_SIZE = "fmi2SerializedFMUstateSize": ALIVE;
    SERIALIZE_FMU_STATE = "fmi2SerializeFMUstate": ALIVE;
    DESERIALIZE_FMU_STATE = "fmi2DeSerializeFMUstate": ALIVE;
    GET_DIRECTIONAL_DERIVATIVE = "fmi2GetDirectionalDerivative": READABLE;
    SET_REAL_INPUT_DERIVATIVES = "fmi2SetRealInputDerivatives": INST | INIT | DONE, CS;
    GET_REAL_OUTPUT_DERIVATIVES = "fmi2GetRealOutputDerivatives": DONE | FAIL | CANC | TERM | ERR, CS;
    DO_STEP = "fmi2DoStep": DONE, CS;
    // Only legal while an asynchronous step runs, which never happens here.
    CANCEL_STEP = "fmi2CancelStep": 0, CS;
    GET_STATUS = "fmi2GetStatus": DONE | FAIL | TERM, CS;
    GET_REAL_STATUS = "fmi2GetRealStatus": DONE | FAIL | TERM, CS;
    GET_INTEGER_STATUS = "fmi2GetIntegerStatus": DONE | FAIL | TERM, CS;
    GET_BOOLEAN_STATUS = "fmi2GetBooleanStatus": DONE | FAIL | TERM, CS;
    GET_STRING_STATUS = "fmi2GetStringStatus": DONE | FAIL | TERM, CS;
    // Model Exchange (FMI 2.0, section 3.2.3).
    ENTER_EVENT_MODE = "fmi2EnterEventMode": EVENT | CONT, ME;
    NEW_DISCRETE_STATES = "fmi2NewDiscreteStates": EVENT, ME;
    ENTER_CONTINUOUS_TIME_MODE = "fmi2EnterContinuousTimeMode": EVENT, ME;
    COMPLETED_INTEGRATOR_STEP = "fmi2CompletedIntegratorStep": CONT, ME;
    SET_TIME = "fmi2SetTime": EVENT | CONT, ME;
    SET_CONTINUOUS_STATES = "fmi2SetContinuousStates": CONT, ME;
    GET_DERIVATIVES = "fmi2GetDerivatives": INIT | EVENT | CONT | TERM | ERR, ME;
    GET_EVENT_INDICATORS = "fmi2GetEventIndicators": INIT | EVENT | CONT | TERM | ERR, ME;
    GET_CONTINUOUS_STATES = "fmi2GetContinuousStates": INIT | EVENT | CONT | TERM | ERR, ME;
    GET_NOMINALS_OF_CONTINUOUS_STATES = "fmi2GetNominalsOfContinuousStates": INIT | EVENT | CONT | TERM | ERR, ME;
}
