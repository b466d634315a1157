//! The C FMU runtime (fmu/c/), linked statically into the fuzz targets by build.rs: the 44
//! exported fmi2* functions with the standard's signatures (the types of rps3_fmu::fmi2).
#![allow(non_snake_case, clippy::missing_safety_doc)]

use std::ffi::{c_char, c_int};

use rps3_fmu::fmi2::*;

extern "C" {
    pub fn fmi2GetTypesPlatform() -> *const c_char;
    pub fn fmi2GetVersion() -> *const c_char;
    pub fn fmi2SetDebugLogging(c: Fmi2Component, logging_on: Fmi2Boolean, n_categories: usize, categories: *const Fmi2String) -> Fmi2Status;
    pub fn fmi2Instantiate(instance_name: Fmi2String, fmu_type: c_int, fmu_guid: Fmi2String, fmu_resource_location: Fmi2String, functions: *const Fmi2CallbackFunctions, visible: Fmi2Boolean, logging_on: Fmi2Boolean) -> Fmi2Component;
    pub fn fmi2FreeInstance(c: Fmi2Component);
    pub fn fmi2SetupExperiment(c: Fmi2Component, tolerance_defined: Fmi2Boolean, tolerance: Fmi2Real, start_time: Fmi2Real, stop_time_defined: Fmi2Boolean, stop_time: Fmi2Real) -> Fmi2Status;
    pub fn fmi2EnterInitializationMode(c: Fmi2Component) -> Fmi2Status;
    pub fn fmi2ExitInitializationMode(c: Fmi2Component) -> Fmi2Status;
    pub fn fmi2Terminate(c: Fmi2Component) -> Fmi2Status;
    pub fn fmi2Reset(c: Fmi2Component) -> Fmi2Status;
    pub fn fmi2GetReal(c: Fmi2Component, vr: *const Fmi2ValueReference, nvr: usize, value: *mut Fmi2Real) -> Fmi2Status;
    pub fn fmi2GetInteger(c: Fmi2Component, vr: *const Fmi2ValueReference, nvr: usize, value: *mut Fmi2Integer) -> Fmi2Status;
    pub fn fmi2GetBoolean(c: Fmi2Component, vr: *const Fmi2ValueReference, nvr: usize, value: *mut Fmi2Boolean) -> Fmi2Status;
    pub fn fmi2GetString(c: Fmi2Component, vr: *const Fmi2ValueReference, nvr: usize, value: *mut Fmi2String) -> Fmi2Status;
    pub fn fmi2SetReal(c: Fmi2Component, vr: *const Fmi2ValueReference, nvr: usize, value: *const Fmi2Real) -> Fmi2Status;
    pub fn fmi2SetInteger(c: Fmi2Component, vr: *const Fmi2ValueReference, nvr: usize, value: *const Fmi2Integer) -> Fmi2Status;
    pub fn fmi2SetBoolean(c: Fmi2Component, vr: *const Fmi2ValueReference, nvr: usize, value: *const Fmi2Boolean) -> Fmi2Status;
    pub fn fmi2SetString(c: Fmi2Component, vr: *const Fmi2ValueReference, nvr: usize, value: *const Fmi2String) -> Fmi2Status;
    pub fn fmi2GetFMUstate(c: Fmi2Component, state: *mut Fmi2FmuState) -> Fmi2Status;
    pub fn fmi2SetFMUstate(c: Fmi2Component, state: Fmi2FmuState) -> Fmi2Status;
    pub fn fmi2FreeFMUstate(c: Fmi2Component, state: *mut Fmi2FmuState) -> Fmi2Status;
    pub fn fmi2SerializedFMUstateSize(c: Fmi2Component, state: Fmi2FmuState, size: *mut usize) -> Fmi2Status;
    pub fn fmi2SerializeFMUstate(c: Fmi2Component, state: Fmi2FmuState, serialized: *mut Fmi2Byte, size: usize) -> Fmi2Status;
    pub fn fmi2DeSerializeFMUstate(c: Fmi2Component, serialized: *const Fmi2Byte, size: usize, state: *mut Fmi2FmuState) -> Fmi2Status;
    pub fn fmi2GetDirectionalDerivative(c: Fmi2Component, unknown: *const Fmi2ValueReference, n_unknown: usize, known: *const Fmi2ValueReference, n_known: usize, dv_known: *const Fmi2Real, dv_unknown: *mut Fmi2Real) -> Fmi2Status;
    pub fn fmi2SetRealInputDerivatives(c: Fmi2Component, vr: *const Fmi2ValueReference, nvr: usize, order: *const Fmi2Integer, value: *const Fmi2Real) -> Fmi2Status;
    pub fn fmi2GetRealOutputDerivatives(c: Fmi2Component, vr: *const Fmi2ValueReference, nvr: usize, order: *const Fmi2Integer, value: *mut Fmi2Real) -> Fmi2Status;
    pub fn fmi2DoStep(c: Fmi2Component, current_communication_point: Fmi2Real, communication_step_size: Fmi2Real, no_set_fmu_state_prior: Fmi2Boolean) -> Fmi2Status;
    pub fn fmi2CancelStep(c: Fmi2Component) -> Fmi2Status;
    pub fn fmi2GetStatus(c: Fmi2Component, kind: c_int, value: *mut Fmi2Status) -> Fmi2Status;
    pub fn fmi2GetRealStatus(c: Fmi2Component, kind: c_int, value: *mut Fmi2Real) -> Fmi2Status;
    pub fn fmi2GetIntegerStatus(c: Fmi2Component, kind: c_int, value: *mut Fmi2Integer) -> Fmi2Status;
    pub fn fmi2GetBooleanStatus(c: Fmi2Component, kind: c_int, value: *mut Fmi2Boolean) -> Fmi2Status;
    pub fn fmi2GetStringStatus(c: Fmi2Component, kind: c_int, value: *mut Fmi2String) -> Fmi2Status;
    pub fn fmi2EnterEventMode(c: Fmi2Component) -> Fmi2Status;
    pub fn fmi2NewDiscreteStates(c: Fmi2Component, event_info: *mut Fmi2EventInfo) -> Fmi2Status;
    pub fn fmi2EnterContinuousTimeMode(c: Fmi2Component) -> Fmi2Status;
    pub fn fmi2CompletedIntegratorStep(c: Fmi2Component, no_set_fmu_state_prior_to_current_point: Fmi2Boolean, enter_event_mode: *mut Fmi2Boolean, terminate_simulation: *mut Fmi2Boolean) -> Fmi2Status;
    pub fn fmi2SetTime(c: Fmi2Component, time: Fmi2Real) -> Fmi2Status;
    pub fn fmi2SetContinuousStates(c: Fmi2Component, x: *const Fmi2Real, nx: usize) -> Fmi2Status;
    pub fn fmi2GetDerivatives(c: Fmi2Component, derivatives: *mut Fmi2Real, nx: usize) -> Fmi2Status;
    pub fn fmi2GetEventIndicators(c: Fmi2Component, indicators: *mut Fmi2Real, ni: usize) -> Fmi2Status;
    pub fn fmi2GetContinuousStates(c: Fmi2Component, x: *mut Fmi2Real, nx: usize) -> Fmi2Status;
    pub fn fmi2GetNominalsOfContinuousStates(c: Fmi2Component, x_nominal: *mut Fmi2Real, nx: usize) -> Fmi2Status;
}
