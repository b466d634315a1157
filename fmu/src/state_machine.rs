//! The co-simulation state machine of FMI 2.0 (section 4.2.4 of the standard) as a table:
//! for every entry point, the set of states in which it may be called. Every exported
//! function checks this first.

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
}

impl Mode {
    pub const ALL: [Mode; 8] = [
        Mode::Instantiated,
        Mode::InitializationMode,
        Mode::StepComplete,
        Mode::StepFailed,
        Mode::StepCanceled,
        Mode::Terminated,
        Mode::Error,
        Mode::Fatal,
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

/// Every state but Fatal: where an instance can still be freed, reset or inspected.
const ALIVE: u16 = INST | INIT | DONE | FAIL | CANC | TERM | ERR;
/// States in which values can be read.
const READABLE: u16 = INIT | DONE | FAIL | CANC | TERM | ERR;

/// An entry point and the states that allow it.
#[derive(Debug, Clone, Copy)]
pub struct Call {
    pub name: &'static str,
    allowed: u16,
}

impl Call {
    pub fn allows(self, mode: Mode) -> bool {
        self.allowed & mode.bit() != 0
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

macro_rules! calls {
    ($($id:ident = $name:literal : $mask:expr;)*) => {
        $(pub const $id: Call = Call { name: $name, allowed: $mask };)*
    };
}

calls! {
    SET_DEBUG_LOGGING = "fmi2SetDebugLogging": ALIVE;
    // Fatal is admitted too: freeing must always be possible, or the importer leaks.
    FREE_INSTANCE = "fmi2FreeInstance": ALIVE | Mode::Fatal.bit();
    SETUP_EXPERIMENT = "fmi2SetupExperiment": INST;
    ENTER_INITIALIZATION_MODE = "fmi2EnterInitializationMode": INST;
    EXIT_INITIALIZATION_MODE = "fmi2ExitInitializationMode": INIT;
    TERMINATE = "fmi2Terminate": DONE | FAIL;
    RESET = "fmi2Reset": ALIVE;
    GET_REAL = "fmi2GetReal": READABLE;
    GET_INTEGER = "fmi2GetInteger": READABLE;
    GET_BOOLEAN = "fmi2GetBoolean": READABLE;
    GET_STRING = "fmi2GetString": READABLE;
    SET_REAL = "fmi2SetReal": INST | INIT | DONE;
    SET_INTEGER = "fmi2SetInteger": INST | INIT | DONE;
    SET_BOOLEAN = "fmi2SetBoolean": INST | INIT | DONE;
    SET_STRING = "fmi2SetString": INST | INIT | DONE;
    GET_FMU_STATE = "fmi2GetFMUstate": ALIVE;
    SET_FMU_STATE = "fmi2SetFMUstate": ALIVE;
    FREE_FMU_STATE = "fmi2FreeFMUstate": ALIVE;
    SERIALIZED_FMU_STATE_SIZE = "fmi2SerializedFMUstateSize": ALIVE;
    SERIALIZE_FMU_STATE = "fmi2SerializeFMUstate": ALIVE;
    DESERIALIZE_FMU_STATE = "fmi2DeSerializeFMUstate": ALIVE;
    GET_DIRECTIONAL_DERIVATIVE = "fmi2GetDirectionalDerivative": READABLE;
    SET_REAL_INPUT_DERIVATIVES = "fmi2SetRealInputDerivatives": INST | INIT | DONE;
    GET_REAL_OUTPUT_DERIVATIVES = "fmi2GetRealOutputDerivatives": DONE | FAIL | CANC | TERM | ERR;
    DO_STEP = "fmi2DoStep": DONE;
    // Only legal while an asynchronous step runs, which never happens here.
    CANCEL_STEP = "fmi2CancelStep": 0;
    GET_STATUS = "fmi2GetStatus": DONE | FAIL | TERM;
    GET_REAL_STATUS = "fmi2GetRealStatus": DONE | FAIL | TERM;
    GET_INTEGER_STATUS = "fmi2GetIntegerStatus": DONE | FAIL | TERM;
    GET_BOOLEAN_STATUS = "fmi2GetBooleanStatus": DONE | FAIL | TERM;
    GET_STRING_STATUS = "fmi2GetStringStatus": DONE | FAIL | TERM;
}
