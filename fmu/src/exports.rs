//! The functions of FMI 2.0 co-simulation (34) and Model Exchange (the common ones and 10
//! more), exported with their standard names; `fmi2Instantiate` makes an instance of either
//! interface, and a function of the other interface is an illegal call for it.
//!
//! Every function follows one pattern (after Reference-FMUs' `fmi2Functions.c`): inside a
//! panic boundary, first the state-machine check of `state_machine.rs` ("illegal call
//! sequence" is logged and returned as `fmi2Error`), then the pointer checks, then the work
//! in `Instance`. Any `fmi2Error` puts the instance into the Error state, as the standard
//! says (only inspection, `fmi2SetFMUstate`, `fmi2Reset` and `fmi2FreeInstance` remain).
//! A panic (a bug) is logged and returned as `fmi2Error`; it never unwinds into C.
//!
//! A state the model refuses (outside the workspace limits of MODEL.md section 14, or not
//! evaluable) is not an error: `fmi2DoStep` returns `fmi2Discard` and moves to StepFailed
//! (the instance keeps the state of the last communication point; `fmi2SetFMUstate` rolls
//! back), `fmi2GetReal` returns `fmi2Discard` with the outputs' last valid values. The
//! reason is logged under `logStatusDiscard`. Unknown log categories are an `fmi2Warning`.

use std::any::Any;
use std::ffi::{c_char, c_int, CStr, CString};
use std::panic::{catch_unwind, AssertUnwindSafe};

use crate::fmi2::*;
use crate::instance::{Fallible, Instance, Verdict, INSTANCE_MAGIC};
use crate::logging::Logger;
use crate::snapshot::{Snapshot, SNAPSHOT_MAGIC};
use crate::state_machine::{self as sm, Call, Mode};
use crate::variables::VarType;

fn panic_message(p: &(dyn Any + Send)) -> String {
    p.downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| p.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "unknown panic".into())
}

/// The instance behind `c`, or `None` for NULL or a pointer that is not a live instance.
///
/// # Safety
/// `c` must be NULL or a pointer returned by `fmi2Instantiate` and not yet freed.
unsafe fn instance<'a>(c: Fmi2Component) -> Option<&'a mut Instance> {
    let inst = (c as *mut Instance).as_mut()?;
    (inst.magic == INSTANCE_MAGIC).then_some(inst)
}

/// The common frame of every function that takes an instance.
fn run(
    c: Fmi2Component,
    call: Call,
    body: impl FnOnce(&mut Instance) -> Fallible<Fmi2Status>,
) -> Fmi2Status {
    let result = catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: the importer passes what fmi2Instantiate returned (FMI 2.0, 2.1.5).
        let Some(inst) = (unsafe { instance(c) }) else {
            return Fmi2Status::Error;
        };
        let outcome = catch_unwind(AssertUnwindSafe(|| {
            if !call.belongs_to(inst.interface) {
                return Err(format!(
                    "{}: illegal call: a function of {} only, and this instance was instantiated for {}",
                    call.name,
                    call.only.map_or("both interfaces", |i| i.name()),
                    inst.interface.name()
                ));
            }
            if !call.allows(inst.mode) {
                return Err(format!(
                    "{}: illegal call sequence: the instance is in state {}, the call is allowed in {}",
                    call.name,
                    inst.mode.name(),
                    match call.allowed_names() {
                        v if v.is_empty() => "no state of this FMU (it has no asynchronous steps)".to_string(),
                        v => v.join(", "),
                    }
                ));
            }
            body(&mut *inst)
        }));
        let message = match outcome {
            Ok(Ok(status)) => return status,
            Ok(Err(message)) => message,
            Err(panic) => format!(
                "{}: internal error (please report): {}",
                call.name,
                panic_message(&*panic)
            ),
        };
        inst.log.error(&message);
        if inst.mode != Mode::Fatal {
            inst.mode = Mode::Error;
        }
        Fmi2Status::Error
    }));
    // Only a panic inside the logger itself can get here.
    result.unwrap_or(Fmi2Status::Error)
}

/// The status of a call that evaluated the model: a discarded one is logged (with the
/// reason) and returns `fmi2Discard`.
fn status_of(inst: &Instance, verdict: Verdict) -> Fmi2Status {
    match verdict {
        Verdict::Done => Fmi2Status::Ok,
        Verdict::Discarded(why) => {
            inst.log.discard(&why);
            Fmi2Status::Discard
        }
    }
}

/// # Safety
/// `p` must be NULL or point to `n` readable values.
unsafe fn slice<'a, T>(p: *const T, n: usize, what: &str) -> Fallible<&'a [T]> {
    if n == 0 {
        return Ok(&[]);
    }
    if p.is_null() {
        return Err(format!("{what} is NULL but {n} values were announced"));
    }
    Ok(std::slice::from_raw_parts(p, n))
}

/// # Safety
/// `p` must be NULL or point to `n` writable values.
unsafe fn slice_mut<'a, T>(p: *mut T, n: usize, what: &str) -> Fallible<&'a mut [T]> {
    if n == 0 {
        return Ok(&mut []);
    }
    if p.is_null() {
        return Err(format!("{what} is NULL but {n} values were announced"));
    }
    Ok(std::slice::from_raw_parts_mut(p, n))
}

/// # Safety
/// `p` must be NULL or point to a writable `T`.
unsafe fn out<'a, T>(p: *mut T, what: &str) -> Fallible<&'a mut T> {
    p.as_mut().ok_or_else(|| format!("{what} is NULL"))
}

/// # Safety
/// `s` must be NULL or what `fmi2GetFMUstate` / `fmi2DeSerializeFMUstate` returned.
unsafe fn snapshot<'a>(s: Fmi2FmuState, func: &str) -> Fallible<&'a mut Snapshot> {
    match (s as *mut Snapshot).as_mut() {
        None => Err(format!("{func}: FMUstate is NULL")),
        Some(snap) if snap.magic == SNAPSHOT_MAGIC => Ok(snap),
        Some(_) => Err(format!("{func}: FMUstate was not made by this FMU")),
    }
}

/// # Safety
/// `s` must be NULL or a NUL-terminated string.
unsafe fn string(s: *const c_char) -> Option<String> {
    (!s.is_null()).then(|| CStr::from_ptr(s).to_string_lossy().into_owned())
}

#[no_mangle]
pub extern "C" fn fmi2GetTypesPlatform() -> *const c_char {
    catch_unwind(|| c"default".as_ptr()).unwrap_or(std::ptr::null())
}

#[no_mangle]
pub extern "C" fn fmi2GetVersion() -> *const c_char {
    catch_unwind(|| c"2.0".as_ptr()).unwrap_or(std::ptr::null())
}

/// # Safety
/// FMI 2.0: `categories` holds `n_categories` strings.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetDebugLogging(
    c: Fmi2Component,
    logging_on: Fmi2Boolean,
    n_categories: usize,
    categories: *const Fmi2String,
) -> Fmi2Status {
    run(c, sm::SET_DEBUG_LOGGING, |inst| {
        let ptrs = slice(categories, n_categories, "fmi2SetDebugLogging: categories")?;
        let mut names = Vec::with_capacity(ptrs.len());
        for (i, p) in ptrs.iter().enumerate() {
            names.push(
                string(*p)
                    .ok_or_else(|| format!("fmi2SetDebugLogging: categories[{i}] is NULL"))?,
            );
        }
        let unknown = inst.log.configure(logging_on != FMI2_FALSE, &names);
        inst.log.call(|| {
            format!("fmi2SetDebugLogging(loggingOn = {logging_on}, categories = {names:?})")
        });
        match unknown {
            None => Ok(Fmi2Status::Ok),
            Some(why) => {
                inst.log.warning(&format!("fmi2SetDebugLogging: {why}"));
                Ok(Fmi2Status::Warning)
            }
        }
    })
}

/// # Safety
/// FMI 2.0: strings are NULL or NUL-terminated; `functions` is NULL or a valid struct.
#[no_mangle]
pub unsafe extern "C" fn fmi2Instantiate(
    instance_name: Fmi2String,
    fmu_type: c_int,
    fmu_guid: Fmi2String,
    fmu_resource_location: Fmi2String,
    functions: *const Fmi2CallbackFunctions,
    _visible: Fmi2Boolean,
    logging_on: Fmi2Boolean,
) -> Fmi2Component {
    let made = catch_unwind(AssertUnwindSafe(|| {
        // Without callbacks (or a logger) nothing can be reported: refuse silently.
        let callbacks = *functions.as_ref()?;
        callbacks.logger?;
        let name = string(instance_name);
        let log = Logger::new(
            callbacks,
            CString::new(name.clone().unwrap_or_default()).ok()?,
            true,
        );
        let fail = |m: String| {
            log.error(&format!("fmi2Instantiate: {m}"));
            None
        };
        let Some(name) = name else {
            return fail("instanceName is NULL".into());
        };
        let interface = match fmu_type {
            FMI2_CO_SIMULATION => crate::state_machine::Interface::CoSimulation,
            FMI2_MODEL_EXCHANGE => crate::state_machine::Interface::ModelExchange,
            k => {
                return fail(format!(
                    "fmuType {k} is not supported: expected fmi2ModelExchange = 0 or fmi2CoSimulation = 1"
                ))
            }
        };
        let Some(guid) = string(fmu_guid) else {
            return fail("fmuGUID is NULL".into());
        };
        let resources = string(fmu_resource_location);
        let res = match crate::resources::load(resources.as_deref()) {
            Ok(found) => found,
            Err(e) => return fail(e),
        };
        let (params, source, dir) = (res.params, res.source, res.dir);
        let kind = match res.model {
            // The archive records the model it was written for and the GUID of its description.
            Some((kind, recorded)) if recorded == guid => kind,
            Some((kind, recorded)) => {
                return fail(format!("fmuGUID {guid} does not match the GUID {recorded} that this {} archive was written with", kind.model_identifier()))
            }
            None => match crate::FmuKind::ALL.into_iter().find(|k| crate::guid(*k, &params) == guid) {
                Some(kind) => kind,
                None => {
                    let known: Vec<String> = crate::FmuKind::ALL.iter().map(|k| format!("{} {}", k.model_identifier(), crate::guid(*k, &params))).collect();
                    return fail(format!("fmuGUID {guid} is not one of this binary's models with the parameters of {source} ({})", known.join(", ")));
                }
            },
        };
        let inst = Instance::new(
            kind,
            &params,
            CString::new(name).ok()?,
            callbacks,
            logging_on != FMI2_FALSE,
            dir,
            interface,
        );
        inst.log.call(|| {
            format!(
                "fmi2Instantiate: {} ({}) with parameters from {source}",
                kind.model_identifier(),
                interface.name()
            )
        });
        Some(Box::into_raw(Box::new(inst)) as Fmi2Component)
    }));
    made.ok().flatten().unwrap_or(std::ptr::null_mut())
}

/// # Safety
/// `c` is NULL or an instance not yet freed; it is invalid afterwards.
#[no_mangle]
pub unsafe extern "C" fn fmi2FreeInstance(c: Fmi2Component) {
    let mut free = false;
    run(c, sm::FREE_INSTANCE, |inst| {
        inst.log.call(|| "fmi2FreeInstance".into());
        free = true;
        Ok(Fmi2Status::Ok)
    });
    if free {
        let _ = catch_unwind(|| {
            // SAFETY: `c` is a live instance made by Box::into_raw in fmi2Instantiate.
            let mut b = Box::from_raw(c as *mut Instance);
            b.magic = 0;
            drop(b);
        });
    }
}

/// # Safety
/// `c` is NULL or a live instance.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetupExperiment(
    c: Fmi2Component,
    _tolerance_defined: Fmi2Boolean,
    _tolerance: Fmi2Real,
    start_time: Fmi2Real,
    stop_time_defined: Fmi2Boolean,
    stop_time: Fmi2Real,
) -> Fmi2Status {
    run(c, sm::SETUP_EXPERIMENT, |inst| {
        let stop = (stop_time_defined != FMI2_FALSE).then_some(stop_time);
        inst.log
            .call(|| format!("fmi2SetupExperiment(startTime = {start_time}, stopTime = {stop:?})"));
        inst.setup_experiment(start_time, stop)?;
        Ok(Fmi2Status::Ok)
    })
}

/// # Safety
/// `c` is NULL or a live instance.
#[no_mangle]
pub unsafe extern "C" fn fmi2EnterInitializationMode(c: Fmi2Component) -> Fmi2Status {
    run(c, sm::ENTER_INITIALIZATION_MODE, |inst| {
        inst.log.call(|| "fmi2EnterInitializationMode".into());
        inst.mode = Mode::InitializationMode;
        Ok(Fmi2Status::Ok)
    })
}

/// # Safety
/// `c` is NULL or a live instance.
#[no_mangle]
pub unsafe extern "C" fn fmi2ExitInitializationMode(c: Fmi2Component) -> Fmi2Status {
    run(c, sm::EXIT_INITIALIZATION_MODE, |inst| {
        inst.log.call(|| "fmi2ExitInitializationMode".into());
        inst.exit_initialization()
            .map_err(|e| format!("fmi2ExitInitializationMode: {e}"))?;
        Ok(Fmi2Status::Ok)
    })
}

/// # Safety
/// `c` is NULL or a live instance.
#[no_mangle]
pub unsafe extern "C" fn fmi2Terminate(c: Fmi2Component) -> Fmi2Status {
    run(c, sm::TERMINATE, |inst| {
        inst.log.call(|| "fmi2Terminate".into());
        inst.mode = Mode::Terminated;
        Ok(Fmi2Status::Ok)
    })
}

/// # Safety
/// `c` is NULL or a live instance.
#[no_mangle]
pub unsafe extern "C" fn fmi2Reset(c: Fmi2Component) -> Fmi2Status {
    run(c, sm::RESET, |inst| {
        inst.log.call(|| "fmi2Reset".into());
        inst.reset();
        Ok(Fmi2Status::Ok)
    })
}

/// # Safety
/// FMI 2.0: arrays hold `nvr` elements.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetReal(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    nvr: usize,
    value: *mut Fmi2Real,
) -> Fmi2Status {
    run(c, sm::GET_REAL, |inst| {
        let vrs = slice(vr, nvr, "fmi2GetReal: vr")?;
        let values = slice_mut(value, nvr, "fmi2GetReal: value")?;
        let verdict = inst.get_values(vrs, values, VarType::Real, "fmi2GetReal")?;
        inst.log
            .call(|| format!("fmi2GetReal(vr = {vrs:?}) -> {values:?}"));
        Ok(status_of(inst, verdict))
    })
}

/// # Safety
/// FMI 2.0: arrays hold `nvr` elements.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetInteger(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    nvr: usize,
    value: *mut Fmi2Integer,
) -> Fmi2Status {
    run(c, sm::GET_INTEGER, |inst| {
        let vrs = slice(vr, nvr, "fmi2GetInteger: vr")?;
        let values = slice_mut(value, nvr, "fmi2GetInteger: value")?;
        let mut tmp = vec![0.0; nvr];
        // No output is an Integer: this reads stored values and never evaluates the model.
        let verdict = inst.get_values(vrs, &mut tmp, VarType::Integer, "fmi2GetInteger")?;
        for (o, v) in values.iter_mut().zip(&tmp) {
            *o = *v as Fmi2Integer;
        }
        inst.log
            .call(|| format!("fmi2GetInteger(vr = {vrs:?}) -> {values:?}"));
        Ok(status_of(inst, verdict))
    })
}

fn no_variables_of(func: &str, ty: &str, vrs: &[u32]) -> Fallible<Fmi2Status> {
    match vrs.first() {
        None => Ok(Fmi2Status::Ok),
        Some(vr) => Err(format!(
            "{func}: unknown value reference {vr}: this FMU has no {ty} variables"
        )),
    }
}

/// # Safety
/// FMI 2.0: arrays hold `nvr` elements.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetBoolean(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    nvr: usize,
    value: *mut Fmi2Boolean,
) -> Fmi2Status {
    run(c, sm::GET_BOOLEAN, |_| {
        let vrs = slice(vr, nvr, "fmi2GetBoolean: vr")?;
        slice_mut(value, nvr, "fmi2GetBoolean: value")?;
        no_variables_of("fmi2GetBoolean", "Boolean", vrs)
    })
}

/// # Safety
/// FMI 2.0: arrays hold `nvr` elements.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetString(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    nvr: usize,
    value: *mut Fmi2String,
) -> Fmi2Status {
    run(c, sm::GET_STRING, |inst| {
        const F: &str = "fmi2GetString";
        let vrs = slice(vr, nvr, "fmi2GetString: vr")?;
        let values = slice_mut(value, nvr, "fmi2GetString: value")?;
        let strings = inst
            .get_strings(vrs, F)?
            .into_iter()
            .map(|s| CString::new(s).map_err(|_| format!("{F}: the value holds a NUL byte")))
            .collect::<Fallible<Vec<CString>>>()?;
        // The strings stay valid until the next call (FMI 2.0, 2.1.7).
        inst.strings_out = strings;
        for (out, s) in values.iter_mut().zip(&inst.strings_out) {
            *out = s.as_ptr();
        }
        inst.log.call(|| format!("{F}(vr = {vrs:?}) -> {:?}", inst.strings_out));
        Ok(Fmi2Status::Ok)
    })
}

/// # Safety
/// FMI 2.0: arrays hold `nvr` elements.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetReal(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    nvr: usize,
    value: *const Fmi2Real,
) -> Fmi2Status {
    run(c, sm::SET_REAL, |inst| {
        let vrs = slice(vr, nvr, "fmi2SetReal: vr")?;
        let values = slice(value, nvr, "fmi2SetReal: value")?;
        inst.log
            .call(|| format!("fmi2SetReal(vr = {vrs:?}, value = {values:?})"));
        inst.set_values(vrs, values, VarType::Real, "fmi2SetReal")?;
        Ok(Fmi2Status::Ok)
    })
}

/// # Safety
/// FMI 2.0: arrays hold `nvr` elements.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetInteger(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    nvr: usize,
    value: *const Fmi2Integer,
) -> Fmi2Status {
    run(c, sm::SET_INTEGER, |inst| {
        let vrs = slice(vr, nvr, "fmi2SetInteger: vr")?;
        let values = slice(value, nvr, "fmi2SetInteger: value")?;
        inst.log
            .call(|| format!("fmi2SetInteger(vr = {vrs:?}, value = {values:?})"));
        let as_f64: Vec<f64> = values.iter().map(|v| *v as f64).collect();
        inst.set_values(vrs, &as_f64, VarType::Integer, "fmi2SetInteger")?;
        Ok(Fmi2Status::Ok)
    })
}

/// # Safety
/// FMI 2.0: arrays hold `nvr` elements.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetBoolean(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    nvr: usize,
    value: *const Fmi2Boolean,
) -> Fmi2Status {
    run(c, sm::SET_BOOLEAN, |_| {
        let vrs = slice(vr, nvr, "fmi2SetBoolean: vr")?;
        slice(value, nvr, "fmi2SetBoolean: value")?;
        no_variables_of("fmi2SetBoolean", "Boolean", vrs)
    })
}

/// # Safety
/// FMI 2.0: arrays hold `nvr` elements.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetString(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    nvr: usize,
    value: *const Fmi2String,
) -> Fmi2Status {
    run(c, sm::SET_STRING, |inst| {
        const F: &str = "fmi2SetString";
        let vrs = slice(vr, nvr, "fmi2SetString: vr")?;
        let ptrs = slice(value, nvr, "fmi2SetString: value")?;
        let mut values = Vec::with_capacity(nvr);
        for (i, p) in ptrs.iter().enumerate() {
            values.push(string(*p).ok_or_else(|| format!("{F}: value[{i}] is NULL"))?);
        }
        inst.log.call(|| format!("{F}(vr = {vrs:?}, value = {values:?})"));
        inst.set_strings(vrs, values, F)?;
        Ok(Fmi2Status::Ok)
    })
}

/// # Safety
/// `state` points to NULL or to a state of this FMU, which is then overwritten.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetFMUstate(c: Fmi2Component, state: *mut Fmi2FmuState) -> Fmi2Status {
    run(c, sm::GET_FMU_STATE, |inst| {
        inst.log.call(|| "fmi2GetFMUstate".into());
        let slot = out(state, "fmi2GetFMUstate: FMUstate")?;
        let snap = Snapshot::of(inst);
        if slot.is_null() {
            *slot = Box::into_raw(Box::new(snap)) as Fmi2FmuState;
        } else {
            *snapshot(*slot, "fmi2GetFMUstate")? = snap;
        }
        Ok(Fmi2Status::Ok)
    })
}

/// # Safety
/// `state` is NULL or a state of this FMU.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetFMUstate(c: Fmi2Component, state: Fmi2FmuState) -> Fmi2Status {
    run(c, sm::SET_FMU_STATE, |inst| {
        inst.log.call(|| "fmi2SetFMUstate".into());
        snapshot(state, "fmi2SetFMUstate")?
            .clone()
            .restore_into(inst)?;
        Ok(Fmi2Status::Ok)
    })
}

/// # Safety
/// `state` points to NULL or to a state of this FMU; it is NULL afterwards.
#[no_mangle]
pub unsafe extern "C" fn fmi2FreeFMUstate(
    c: Fmi2Component,
    state: *mut Fmi2FmuState,
) -> Fmi2Status {
    run(c, sm::FREE_FMU_STATE, |inst| {
        inst.log.call(|| "fmi2FreeFMUstate".into());
        let slot = out(state, "fmi2FreeFMUstate: FMUstate")?;
        if !slot.is_null() {
            let snap = snapshot(*slot, "fmi2FreeFMUstate")?;
            snap.magic = 0;
            drop(Box::from_raw(snap as *mut Snapshot));
            *slot = std::ptr::null_mut();
        }
        Ok(Fmi2Status::Ok)
    })
}

/// # Safety
/// `state` is NULL or a state of this FMU; `size` is NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn fmi2SerializedFMUstateSize(
    c: Fmi2Component,
    state: Fmi2FmuState,
    size: *mut usize,
) -> Fmi2Status {
    run(c, sm::SERIALIZED_FMU_STATE_SIZE, |_| {
        let snap = snapshot(state, "fmi2SerializedFMUstateSize")?;
        *out(size, "fmi2SerializedFMUstateSize: size")? = snap.serialized_size();
        Ok(Fmi2Status::Ok)
    })
}

/// # Safety
/// `serialized` holds `size` writable bytes.
#[no_mangle]
pub unsafe extern "C" fn fmi2SerializeFMUstate(
    c: Fmi2Component,
    state: Fmi2FmuState,
    serialized: *mut Fmi2Byte,
    size: usize,
) -> Fmi2Status {
    run(c, sm::SERIALIZE_FMU_STATE, |_| {
        let bytes = snapshot(state, "fmi2SerializeFMUstate")?.to_bytes();
        if size < bytes.len() {
            return Err(format!("fmi2SerializeFMUstate: the buffer has {size} bytes, the state needs {} (fmi2SerializedFMUstateSize)", bytes.len()));
        }
        let buf = slice_mut(
            serialized as *mut u8,
            size,
            "fmi2SerializeFMUstate: serializedState",
        )?;
        buf[..bytes.len()].copy_from_slice(&bytes);
        Ok(Fmi2Status::Ok)
    })
}

/// # Safety
/// `serialized` holds `size` readable bytes; `state` points to NULL or a state of this FMU.
#[no_mangle]
pub unsafe extern "C" fn fmi2DeSerializeFMUstate(
    c: Fmi2Component,
    serialized: *const Fmi2Byte,
    size: usize,
    state: *mut Fmi2FmuState,
) -> Fmi2Status {
    run(c, sm::DESERIALIZE_FMU_STATE, |inst| {
        let bytes = slice(
            serialized as *const u8,
            size,
            "fmi2DeSerializeFMUstate: serializedState",
        )?;
        let snap = Snapshot::from_bytes(bytes, inst.kind, inst.interface)?;
        if snap.data.values.len() != inst.table.len() {
            return Err(format!(
                "fmi2DeSerializeFMUstate: the state has {} values, expected {}",
                snap.data.values.len(),
                inst.table.len()
            ));
        }
        let slot = out(state, "fmi2DeSerializeFMUstate: FMUstate")?;
        if slot.is_null() {
            *slot = Box::into_raw(Box::new(snap)) as Fmi2FmuState;
        } else {
            *snapshot(*slot, "fmi2DeSerializeFMUstate")? = snap;
        }
        Ok(Fmi2Status::Ok)
    })
}

/// # Safety
/// FMI 2.0: `unknown` and `dv_unknown` hold `n_unknown` elements, `known` and `dv_known`
/// `n_known`.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetDirectionalDerivative(
    c: Fmi2Component,
    unknown: *const Fmi2ValueReference,
    n_unknown: usize,
    known: *const Fmi2ValueReference,
    n_known: usize,
    dv_known: *const Fmi2Real,
    dv_unknown: *mut Fmi2Real,
) -> Fmi2Status {
    run(c, sm::GET_DIRECTIONAL_DERIVATIVE, |inst| {
        const F: &str = "fmi2GetDirectionalDerivative";
        let unknowns = slice(unknown, n_unknown, "fmi2GetDirectionalDerivative: vUnknown_ref")?;
        let knowns = slice(known, n_known, "fmi2GetDirectionalDerivative: vKnown_ref")?;
        let seeds = slice(dv_known, n_known, "fmi2GetDirectionalDerivative: dvKnown")?;
        let out = slice_mut(dv_unknown, n_unknown, "fmi2GetDirectionalDerivative: dvUnknown")?;
        let verdict = inst.directional_derivative(unknowns, knowns, seeds, out)?;
        inst.log.call(|| format!("{F}(vUnknown_ref = {unknowns:?}, vKnown_ref = {knowns:?}, dvKnown = {seeds:?}) -> {out:?}"));
        Ok(status_of(inst, verdict))
    })
}

/// # Safety
/// FMI 2.0: arrays hold `nvr` elements.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetRealInputDerivatives(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    nvr: usize,
    order: *const Fmi2Integer,
    value: *const Fmi2Real,
) -> Fmi2Status {
    run(c, sm::SET_REAL_INPUT_DERIVATIVES, |inst| {
        let vrs = slice(vr, nvr, "fmi2SetRealInputDerivatives: vr")?;
        let orders = slice(order, nvr, "fmi2SetRealInputDerivatives: order")?;
        let values = slice(value, nvr, "fmi2SetRealInputDerivatives: value")?;
        inst.log.call(|| {
            format!(
                "fmi2SetRealInputDerivatives(vr = {vrs:?}, order = {orders:?}, value = {values:?})"
            )
        });
        inst.set_input_derivatives(vrs, orders, values)?;
        Ok(Fmi2Status::Ok)
    })
}

/// # Safety
/// `c` is NULL or a live instance.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetRealOutputDerivatives(
    c: Fmi2Component,
    _vr: *const Fmi2ValueReference,
    _nvr: usize,
    _order: *const Fmi2Integer,
    _value: *mut Fmi2Real,
) -> Fmi2Status {
    run(c, sm::GET_REAL_OUTPUT_DERIVATIVES, |_| {
        Err("fmi2GetRealOutputDerivatives: not supported (maxOutputDerivativeOrder = 0)".into())
    })
}

/// # Safety
/// `c` is NULL or a live instance.
#[no_mangle]
pub unsafe extern "C" fn fmi2DoStep(
    c: Fmi2Component,
    current_communication_point: Fmi2Real,
    communication_step_size: Fmi2Real,
    _no_set_fmu_state_prior: Fmi2Boolean,
) -> Fmi2Status {
    run(c, sm::DO_STEP, |inst| {
        inst.log.call(|| format!("fmi2DoStep(currentCommunicationPoint = {current_communication_point}, communicationStepSize = {communication_step_size})"));
        let verdict = inst.do_step(current_communication_point, communication_step_size)?;
        let status = status_of(inst, verdict);
        if status == Fmi2Status::Discard {
            // FMI 2.0, 4.2.4: a discarded step leads to slaveStepFailed.
            inst.mode = Mode::StepFailed;
        }
        Ok(status)
    })
}

/// # Safety
/// `c` is NULL or a live instance.
#[no_mangle]
pub unsafe extern "C" fn fmi2CancelStep(c: Fmi2Component) -> Fmi2Status {
    run(c, sm::CANCEL_STEP, |_| {
        Err("fmi2CancelStep: no asynchronous step to cancel".into())
    })
}

fn status_kind_name(kind: c_int) -> String {
    match kind {
        FMI2_DO_STEP_STATUS => "fmi2DoStepStatus".into(),
        FMI2_PENDING_STATUS => "fmi2PendingStatus".into(),
        FMI2_LAST_SUCCESSFUL_TIME => "fmi2LastSuccessfulTime".into(),
        FMI2_TERMINATED => "fmi2Terminated".into(),
        k => format!("unknown status kind {k}"),
    }
}

/// # Safety
/// `value` is NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetStatus(
    c: Fmi2Component,
    kind: c_int,
    value: *mut Fmi2Status,
) -> Fmi2Status {
    run(c, sm::GET_STATUS, |inst| {
        let v = out(value, "fmi2GetStatus: value")?;
        match kind {
            // Steps are synchronous: the last one is complete; it was discarded in
            // StepFailed and succeeded otherwise (after an error the instance is in the
            // Error state, where this call is illegal).
            FMI2_DO_STEP_STATUS => {
                *v = if inst.mode == Mode::StepFailed {
                    Fmi2Status::Discard
                } else {
                    Fmi2Status::Ok
                };
                Ok(Fmi2Status::Ok)
            }
            k => Err(format!("fmi2GetStatus: {} is not available (no asynchronous steps; see the standard's table of status kinds)", status_kind_name(k))),
        }
    })
}

/// # Safety
/// `value` is NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetRealStatus(
    c: Fmi2Component,
    kind: c_int,
    value: *mut Fmi2Real,
) -> Fmi2Status {
    run(c, sm::GET_REAL_STATUS, |inst| {
        let v = out(value, "fmi2GetRealStatus: value")?;
        match kind {
            FMI2_LAST_SUCCESSFUL_TIME => {
                *v = inst.data.time;
                Ok(Fmi2Status::Ok)
            }
            k => Err(format!(
                "fmi2GetRealStatus: {} has no Real value (only fmi2LastSuccessfulTime)",
                status_kind_name(k)
            )),
        }
    })
}

/// # Safety
/// `value` is NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetIntegerStatus(
    c: Fmi2Component,
    kind: c_int,
    value: *mut Fmi2Integer,
) -> Fmi2Status {
    run(c, sm::GET_INTEGER_STATUS, |_| {
        out(value, "fmi2GetIntegerStatus: value")?;
        Err(format!(
            "fmi2GetIntegerStatus: {} has no Integer value (FMI 2.0 defines none)",
            status_kind_name(kind)
        ))
    })
}

/// # Safety
/// `value` is NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetBooleanStatus(
    c: Fmi2Component,
    kind: c_int,
    value: *mut Fmi2Boolean,
) -> Fmi2Status {
    run(c, sm::GET_BOOLEAN_STATUS, |inst| {
        let v = out(value, "fmi2GetBooleanStatus: value")?;
        match kind {
            // After a discarded step (StepFailed) the slave cannot go on from its state with
            // its inputs: it asks the master to end the simulation at fmi2LastSuccessfulTime
            // (a master that saved an FMU state may still roll back with fmi2SetFMUstate).
            FMI2_TERMINATED => {
                *v = if inst.mode == Mode::StepFailed {
                    FMI2_TRUE
                } else {
                    FMI2_FALSE
                };
                Ok(Fmi2Status::Ok)
            }
            k => Err(format!(
                "fmi2GetBooleanStatus: {} has no Boolean value (only fmi2Terminated)",
                status_kind_name(k)
            )),
        }
    })
}

/// # Safety
/// `value` is NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetStringStatus(
    c: Fmi2Component,
    kind: c_int,
    value: *mut Fmi2String,
) -> Fmi2Status {
    run(c, sm::GET_STRING_STATUS, |_| {
        out(value, "fmi2GetStringStatus: value")?;
        Err(format!(
            "fmi2GetStringStatus: {} is not available (no asynchronous steps)",
            status_kind_name(kind)
        ))
    })
}

// ---------------------------------------------------------------------------------------
// Model Exchange (FMI 2.0, section 3). No event indicators, no time events, no discrete
// states: the event iteration is trivial.

/// `fmi2EventInfo`.
#[repr(C)]
#[derive(Debug, Clone, Copy)]
pub struct Fmi2EventInfo {
    pub new_discrete_states_needed: Fmi2Boolean,
    pub terminate_simulation: Fmi2Boolean,
    pub nominals_of_continuous_states_changed: Fmi2Boolean,
    pub values_of_continuous_states_changed: Fmi2Boolean,
    pub next_event_time_defined: Fmi2Boolean,
    pub next_event_time: Fmi2Real,
}

/// # Safety
/// `c` is NULL or a live instance.
#[no_mangle]
pub unsafe extern "C" fn fmi2EnterEventMode(c: Fmi2Component) -> Fmi2Status {
    run(c, sm::ENTER_EVENT_MODE, |inst| {
        inst.log.call(|| "fmi2EnterEventMode".into());
        inst.mode = Mode::EventMode;
        Ok(Fmi2Status::Ok)
    })
}

/// # Safety
/// `event_info` is NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn fmi2NewDiscreteStates(c: Fmi2Component, event_info: *mut Fmi2EventInfo) -> Fmi2Status {
    run(c, sm::NEW_DISCRETE_STATES, |inst| {
        let info = out(event_info, "fmi2NewDiscreteStates: fmi2eventInfo")?;
        *info = Fmi2EventInfo {
            new_discrete_states_needed: FMI2_FALSE,
            terminate_simulation: FMI2_FALSE,
            nominals_of_continuous_states_changed: FMI2_FALSE,
            values_of_continuous_states_changed: FMI2_FALSE,
            next_event_time_defined: FMI2_FALSE,
            next_event_time: 0.0,
        };
        inst.log.call(|| "fmi2NewDiscreteStates -> no discrete states, no time event".into());
        Ok(Fmi2Status::Ok)
    })
}

/// # Safety
/// `c` is NULL or a live instance.
#[no_mangle]
pub unsafe extern "C" fn fmi2EnterContinuousTimeMode(c: Fmi2Component) -> Fmi2Status {
    run(c, sm::ENTER_CONTINUOUS_TIME_MODE, |inst| {
        inst.log.call(|| "fmi2EnterContinuousTimeMode".into());
        inst.mode = Mode::ContinuousTimeMode;
        Ok(Fmi2Status::Ok)
    })
}

/// # Safety
/// `enter_event_mode` and `terminate_simulation` are NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn fmi2CompletedIntegratorStep(
    c: Fmi2Component,
    _no_set_fmu_state_prior_to_current_point: Fmi2Boolean,
    enter_event_mode: *mut Fmi2Boolean,
    terminate_simulation: *mut Fmi2Boolean,
) -> Fmi2Status {
    run(c, sm::COMPLETED_INTEGRATOR_STEP, |inst| {
        const F: &str = "fmi2CompletedIntegratorStep";
        let event = out(enter_event_mode, "fmi2CompletedIntegratorStep: enterEventMode")?;
        let terminate = out(terminate_simulation, "fmi2CompletedIntegratorStep: terminateSimulation")?;
        let stop = inst.completed_integrator_step()?;
        *event = FMI2_FALSE;
        *terminate = if stop.is_some() { FMI2_TRUE } else { FMI2_FALSE };
        inst.log.call(|| format!("{F} -> enterEventMode = false, terminateSimulation = {}", stop.is_some()));
        // The accepted state is outside the workspace: the run ends here, with the reason.
        match stop {
            Some(why) => {
                inst.log.warning(&why);
                Ok(Fmi2Status::Warning)
            }
            None => Ok(Fmi2Status::Ok),
        }
    })
}

/// # Safety
/// `c` is NULL or a live instance.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetTime(c: Fmi2Component, time: Fmi2Real) -> Fmi2Status {
    run(c, sm::SET_TIME, |inst| {
        inst.log.call(|| format!("fmi2SetTime({time})"));
        inst.set_time(time)?;
        Ok(Fmi2Status::Ok)
    })
}

/// # Safety
/// `x` holds `nx` values.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetContinuousStates(c: Fmi2Component, x: *const Fmi2Real, nx: usize) -> Fmi2Status {
    run(c, sm::SET_CONTINUOUS_STATES, |inst| {
        let values = slice(x, nx, "fmi2SetContinuousStates: x")?;
        inst.log.call(|| format!("fmi2SetContinuousStates({values:?})"));
        inst.set_states(values)?;
        Ok(Fmi2Status::Ok)
    })
}

/// # Safety
/// `derivatives` holds `nx` writable values.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetDerivatives(c: Fmi2Component, derivatives: *mut Fmi2Real, nx: usize) -> Fmi2Status {
    run(c, sm::GET_DERIVATIVES, |inst| {
        let values = slice_mut(derivatives, nx, "fmi2GetDerivatives: derivatives")?;
        let verdict = inst.get_derivatives(values)?;
        inst.log.call(|| format!("fmi2GetDerivatives -> {values:?}"));
        Ok(status_of(inst, verdict))
    })
}

/// # Safety
/// `indicators` holds `ni` writable values.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetEventIndicators(c: Fmi2Component, indicators: *mut Fmi2Real, ni: usize) -> Fmi2Status {
    run(c, sm::GET_EVENT_INDICATORS, |inst| {
        slice_mut(indicators, ni, "fmi2GetEventIndicators: eventIndicators")?;
        inst.get_event_indicators(ni)?;
        Ok(Fmi2Status::Ok)
    })
}

/// # Safety
/// `x` holds `nx` writable values.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetContinuousStates(c: Fmi2Component, x: *mut Fmi2Real, nx: usize) -> Fmi2Status {
    run(c, sm::GET_CONTINUOUS_STATES, |inst| {
        let values = slice_mut(x, nx, "fmi2GetContinuousStates: x")?;
        inst.get_states(values)?;
        inst.log.call(|| format!("fmi2GetContinuousStates -> {values:?}"));
        Ok(Fmi2Status::Ok)
    })
}

/// # Safety
/// `x_nominal` holds `nx` writable values.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetNominalsOfContinuousStates(
    c: Fmi2Component,
    x_nominal: *mut Fmi2Real,
    nx: usize,
) -> Fmi2Status {
    run(c, sm::GET_NOMINALS_OF_CONTINUOUS_STATES, |inst| {
        let values = slice_mut(x_nominal, nx, "fmi2GetNominalsOfContinuousStates: x_nominal")?;
        inst.get_nominals(values)?;
        Ok(Fmi2Status::Ok)
    })
}
