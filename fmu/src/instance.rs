//! One FMU instance: its values, its state-machine mode and its logger, and the operations
//! the exported functions perform on it. Nothing here is `unsafe` or global: the exported
//! functions in `exports.rs` turn pointers into references and call these methods.

use std::ffi::CString;
use std::path::PathBuf;

use rps3_model::{
    DesignOutput, HydraulicOutput, Hydraulics, LimitSpec, Limits, ParamFile, Params, Reactions, State,
    N_DESIGN_OUT, N_HYDRAULIC_OUT, N_REACTIONS,
};

use crate::fmi2::Fmi2CallbackFunctions;
use crate::logging::Logger;
use crate::derivatives::{self, Known};
use crate::model::{self, ForceSignal, LoadedMotion};
use crate::state_machine::{Interface, Mode};
use crate::variables::{limit_value_admissible, table, Causality, Output, Role, VarType, Variable};
use crate::FmuKind;

/// Marks a live instance, so that a pointer that is not one is refused (best effort).
pub const INSTANCE_MAGIC: u64 = 0x5250_5333_494e_5354; // "RPS3INST"

/// Everything that makes up the simulation state of an instance: what `fmi2GetFMUstate`
/// saves and `fmi2Reset` restores. Values only, no pointers.
#[derive(Debug, Clone, PartialEq)]
pub struct ModelData {
    pub time: f64,
    pub start_time: f64,
    pub stop_time: Option<f64>,
    /// By value reference; output slots are unused (outputs are computed on demand).
    pub values: Vec<f64>,
    /// Forward FMU: (q, qd) at `time`.
    pub x: [f64; 6],
    /// Forward FMU: input derivatives of order 1 and 2 of F1..F3 for the next step.
    pub input_derivs: [[f64; 3]; 2],
    /// The outputs of the last state that was evaluated successfully, by [`output_slot`]:
    /// what `fmi2GetReal` delivers (with `fmi2Discard`) when the current state is refused.
    /// Before the first evaluation: the outputs at the home pose at rest.
    pub last_outputs: [f64; N_OUTPUT_SLOTS],
    /// The String parameter `motion_file` as set (inverse FMU; empty otherwise).
    pub motion_file: String,
    /// The motion file read when initialization ended (trajectory = 1 with a motion file):
    /// what the trajectory mode follows.
    pub motion: Option<LoadedMotion>,
}

/// An error message for the log; the caller returns `fmi2Error`.
pub type Fallible<T> = Result<T, String>;

/// The outcome of a call that evaluates the model: done, or the state it met was refused
/// (outside the workspace of MODEL.md section 14, or not evaluable): the caller logs the
/// reason and returns `fmi2Discard`; the instance is unchanged and still usable.
#[derive(Debug, Clone, PartialEq)]
#[must_use]
pub enum Verdict {
    Done,
    Discarded(String),
}

/// Evaluation of the outputs: `Err` for what breaks the instance (invalid parameters, an
/// `fmi2Error`), `Ok(Err(reason))` for a refused state (an `fmi2Discard`).
type Evaluated = Fallible<Result<[f64; N_OUTPUT_SLOTS], String>>;

pub struct Instance {
    pub magic: u64,
    pub kind: FmuKind,
    /// Co-simulation or Model Exchange (`fmuType` of `fmi2Instantiate`).
    pub interface: Interface,
    pub mode: Mode,
    pub data: ModelData,
    /// The data right after instantiation, for `fmi2Reset`.
    initial: ModelData,
    pub table: Vec<Variable>,
    /// The output slots some variable of `table` shows (the others are kept at 0).
    shown: [bool; N_OUTPUT_SLOTS],
    /// The resources folder the importer gave (relative motion files are read from it).
    resources: Option<PathBuf>,
    /// The strings of the last `fmi2GetString`: the standard lets the importer read them
    /// until the next call.
    pub strings_out: Vec<CString>,
    pub log: Logger,
}

impl Instance {
    pub fn new(
        kind: FmuKind,
        params: &Params,
        name: CString,
        callbacks: Fmi2CallbackFunctions,
        logging_on: bool,
        resources: Option<PathBuf>,
        interface: Interface,
    ) -> Instance {
        let table = table(kind, params);
        let values: Vec<f64> = table.iter().map(|v| v.start.unwrap_or(f64::NAN)).collect();
        let shown = shown_slots(&table);
        let data = ModelData {
            time: 0.0,
            start_time: 0.0,
            stop_time: None,
            values,
            x: [0.0; 6],
            input_derivs: [[0.0; 3]; 2],
            last_outputs: home_outputs(kind, params, &shown, &table),
            motion_file: String::new(),
            motion: None,
        };
        let mut inst = Instance {
            magic: INSTANCE_MAGIC,
            kind,
            interface,
            mode: Mode::Instantiated,
            initial: data.clone(),
            data,
            table,
            shown,
            resources,
            strings_out: Vec::new(),
            log: Logger::new(callbacks, name, logging_on),
        };
        inst.data.x = inst.start_state();
        inst.initial.x = inst.data.x;
        inst
    }

    pub fn reset(&mut self) {
        self.data = self.initial.clone();
        self.mode = Mode::Instantiated;
    }

    fn vr_of(&self, role: Role) -> usize {
        self.table
            .iter()
            .position(|v| v.role == role)
            .expect("the table has every role of its kind")
    }

    fn value(&self, role: Role) -> f64 {
        self.data.values[self.vr_of(role)]
    }

    fn start_state(&self) -> [f64; 6] {
        match self.kind {
            FmuKind::Forward => std::array::from_fn(|i| self.value(Role::StartState(i))),
            FmuKind::Inverse => [0.0; 6],
        }
    }

    fn variable(&self, vr: u32) -> Fallible<&Variable> {
        self.table.get(vr as usize).ok_or_else(|| {
            format!(
                "unknown value reference {vr}: {} has value references 0 to {}",
                self.kind.model_identifier(),
                self.table.len() - 1
            )
        })
    }

    fn typed(&self, vr: u32, ty: VarType, func: &str) -> Fallible<&Variable> {
        let v = self.variable(vr)?;
        if v.var_type != ty {
            return Err(format!(
                "{func}: value reference {vr} ({}) is a {:?} variable, not {ty:?}",
                v.name, v.var_type
            ));
        }
        Ok(v)
    }

    /// The parameters, workspace limits and hydraulic parameters as currently set,
    /// validated (every problem at once, each naming its parameter).
    pub fn params(&self) -> Fallible<Params> {
        let mut flat = [0.0; rps3_model::N_PARAMS];
        let mut limits = [0.0; rps3_model::N_LIMITS];
        let mut hydraulic = [None; 4];
        for (vr, v) in self.table.iter().enumerate() {
            match v.role {
                Role::Model(i) => flat[i] = self.data.values[vr],
                Role::Limit(i) => limits[i] = self.data.values[vr],
                Role::Hydraulic(i) => hydraulic[i] = Some(self.data.values[vr]),
                _ => {}
            }
        }
        let mut file = ParamFile::from_array(&flat);
        let l = Limits::from_array(&limits);
        file.limits = LimitSpec {
            leg_length: Some(l.leg_length),
            z: Some(l.z),
            beta: Some(l.beta),
            gamma: Some(l.gamma),
            home: Some(l.home),
            det_ja_ratio: Some(l.det_ja_ratio),
        };
        if let [Some(bore_diameter), Some(rod_diameter), Some(return_pressure), supply_pressure] = hydraulic {
            file.hydraulics = Some(Hydraulics { bore_diameter, rod_diameter, return_pressure, supply_pressure });
        }
        Params::new(file).map_err(|e| {
            let lines: Vec<String> =
                e.0.iter()
                    .map(|p| format!("{} = {}: expected {}", p.key, p.value, p.expected))
                    .collect();
            format!("invalid parameters: {}", lines.join("; "))
        })
    }

    /// The external-wrench inputs (frame B): force (N), then torque (N.m).
    fn wrench(&self) -> [f64; 6] {
        std::array::from_fn(|i| self.value(Role::Wrench(i)))
    }

    /// `params` with the external-wrench inputs added to the platform's external force and
    /// torque: what the dynamics are evaluated with. `Err` (a refusal) when a sum is not
    /// finite.
    fn loaded(&self, params: &Params) -> Result<Params, String> {
        let u = self.wrench();
        if u.iter().all(|&x| x == 0.0) {
            return Ok(params.clone());
        }
        let mut file = params.get().clone();
        let pl = &mut file.platform;
        for k in 0..3 {
            pl.external_force[k] += u[k];
            pl.external_torque[k] += u[3 + k];
        }
        let sums = pl.external_force.iter().chain(&pl.external_torque);
        if let Some(k) = sums.clone().position(|x| !x.is_finite()) {
            let key = ["external_force", "external_torque"][k / 3];
            return Err(format!(
                "the input {} = {:?} added to platform.{key}[{}] = {:?} gives {:?}: expected a finite load",
                crate::variables::WRENCH_NAMES[k],
                u[k],
                k % 3 + 1,
                [params.get().platform.external_force, params.get().platform.external_torque][k / 3][k % 3],
                sums.clone().nth(k).expect("six sums")
            ));
        }
        Params::new(file).map_err(|e| format!("the external-wrench inputs make the parameters invalid: {e}"))
    }

    /// The checks of the non-model parameters; all problems at once.
    fn check_own_parameters(&self) -> Fallible<()> {
        let mut problems = Vec::new();
        for (vr, v) in self.table.iter().enumerate() {
            let x = self.data.values[vr];
            match v.role {
                Role::IntegratorStep if !(x > 0.0 && x.is_finite()) => problems.push(format!(
                    "integrator_step = {x}: expected a finite step > 0 s"
                )),
                Role::Trajectory if x != 0.0 && x != 1.0 => {
                    problems.push(format!("trajectory = {x}: expected 0 or 1"))
                }
                _ => {}
            }
        }
        if problems.is_empty() {
            Ok(())
        } else {
            Err(format!("invalid parameters: {}", problems.join("; ")))
        }
    }

    /// Checks a whole `fmi2SetReal`/`fmi2SetInteger` call before changing anything, so that
    /// a refused call leaves every value as it was.
    fn check_set(&self, vr: u32, value: f64, ty: VarType, func: &str) -> Fallible<usize> {
        let v = self.typed(vr, ty, func)?;
        match v.causality {
            Causality::Output | Causality::Local => return Err(format!("{func}: {} (value reference {vr}) is an output; outputs cannot be set", v.name)),
            Causality::Parameter if !matches!(self.mode, Mode::Instantiated | Mode::InitializationMode) => {
                return Err(format!(
                    "{func}: {} (value reference {vr}) is a fixed parameter; it can only be set before fmi2ExitInitializationMode (state is {})",
                    v.name,
                    self.mode.name()
                ))
            }
            _ => {}
        }
        match v.role {
            Role::Limit(i) if !limit_value_admissible(i, value) => {
                return Err(format!(
                    "{func}: {} = {value}: expected {}",
                    v.name,
                    if value.is_nan() {
                        "a number (-INF or INF for no bound)"
                    } else {
                        "a finite number"
                    }
                ))
            }
            Role::Limit(_) => {}
            _ if !value.is_finite() => {
                return Err(format!(
                    "{func}: {} = {value}: expected a finite number",
                    v.name
                ))
            }
            _ => {}
        }
        if v.role == Role::Trajectory && value != 0.0 && value != 1.0 {
            return Err(format!("{func}: trajectory = {value}: expected 0 (motion from the inputs) or 1 (built-in paper trajectory)"));
        }
        Ok(vr as usize)
    }

    pub fn set_values(
        &mut self,
        vrs: &[u32],
        values: &[f64],
        ty: VarType,
        func: &str,
    ) -> Fallible<()> {
        let slots = vrs
            .iter()
            .zip(values)
            .map(|(&vr, &x)| self.check_set(vr, x, ty, func))
            .collect::<Fallible<Vec<usize>>>()?;
        for (slot, &x) in slots.into_iter().zip(values) {
            self.data.values[slot] = x;
        }
        Ok(())
    }

    /// Checks that `vr` is a String variable that may be set now.
    fn check_set_string(&self, vr: u32, func: &str) -> Fallible<()> {
        let v = self.typed(vr, VarType::String, func)?;
        if !matches!(self.mode, Mode::Instantiated | Mode::InitializationMode) {
            return Err(format!(
                "{func}: {} (value reference {vr}) is a fixed parameter; it can only be set before fmi2ExitInitializationMode (state is {})",
                v.name,
                self.mode.name()
            ));
        }
        Ok(())
    }

    /// `fmi2SetString`: the whole call is checked before anything changes.
    pub fn set_strings(&mut self, vrs: &[u32], values: Vec<String>, func: &str) -> Fallible<()> {
        for &vr in vrs {
            self.check_set_string(vr, func)?;
        }
        // `motion_file` is the only String variable.
        for value in values {
            self.data.motion_file = value;
        }
        Ok(())
    }

    /// `fmi2GetString`: the values, by value reference.
    pub fn get_strings(&self, vrs: &[u32], func: &str) -> Fallible<Vec<String>> {
        vrs.iter()
            .map(|&vr| self.typed(vr, VarType::String, func).map(|_| self.data.motion_file.clone()))
            .collect()
    }

    /// `fmi2GetReal` / `fmi2GetInteger`. Outputs are evaluated at the current time, state and
    /// inputs; when that state is refused, they keep their last valid values and the verdict
    /// says why (`fmi2Discard`).
    pub fn get_values(
        &mut self,
        vrs: &[u32],
        out: &mut [f64],
        ty: VarType,
        func: &str,
    ) -> Fallible<Verdict> {
        let mut vars = Vec::with_capacity(vrs.len());
        for &vr in vrs {
            let v = self.typed(vr, ty, func)?;
            vars.push((vr as usize, v.role, v.causality));
        }
        let mut verdict = Verdict::Done;
        let outputs = if vars.iter().any(|(_, role, _)| matches!(role, Role::Out(_))) {
            match self.outputs()? {
                Ok(values) => {
                    self.data.last_outputs = values;
                    values
                }
                Err(why) => {
                    verdict = Verdict::Discarded(format!(
                        "{func}: {why}; the outputs keep their last valid values"
                    ));
                    self.data.last_outputs
                }
            }
        } else {
            self.data.last_outputs
        };
        for (o, (vr, role, _)) in out.iter_mut().zip(vars) {
            *o = match role {
                Role::Out(which) => outputs[output_slot(which)],
                _ => self.data.values[vr],
            };
        }
        Ok(verdict)
    }

    /// The motion the inverse FMU evaluates at time `t` (the inputs are held).
    fn inverse_state(&self, t: f64) -> State {
        if self.value(Role::Trajectory) == 1.0 {
            if let Some(m) = &self.data.motion {
                return m.motion.state(t);
            }
            let p = |i| self.value(Role::Paper(i));
            model::paper(p(0), p(1), p(2), p(3), t)
        } else {
            State::from_array(&std::array::from_fn(|i| self.value(Role::Motion(i))))
        }
    }

    /// The forward FMU's (q, qd): the start parameters until initialization ends.
    fn forward_state(&self) -> [f64; 6] {
        match self.mode {
            Mode::Instantiated | Mode::InitializationMode => self.start_state(),
            _ => self.data.x,
        }
    }

    fn forces(&self) -> [f64; 3] {
        std::array::from_fn(|i| self.value(Role::Force(i)))
    }

    /// All outputs, by [`output_slot`], consistent with the current time, state and inputs;
    /// `Ok(Err(reason))` when that state is refused (outside the workspace of MODEL.md
    /// section 14, or not evaluable).
    pub fn outputs(&self) -> Evaluated {
        let params = self.params()?;
        self.check_own_parameters()?;
        Ok(self.outputs_at(&params, self.data.time))
    }

    /// The outputs at time `t` with the current state and inputs (the inverse FMU's built-in
    /// trajectory is evaluated at `t`).
    fn outputs_at(&self, params: &Params, t: f64) -> Result<[f64; N_OUTPUT_SLOTS], String> {
        let loaded = self.loaded(params).map_err(|e| format!("at t = {t} s {e}"))?;
        match self.kind {
            FmuKind::Inverse => {
                let s = self.inverse_state(t);
                let source = match (self.value(Role::Trajectory) == 1.0, &self.data.motion) {
                    (true, Some(m)) => format!("the motion file {} (trajectory = 1) gives the motion", m.path),
                    (true, None) => "the built-in trajectory (trajectory = 1) gives the motion".to_string(),
                    (false, _) => "the inputs give the motion".to_string(),
                };
                let out = model::design(&loaded, &s).map_err(|e| {
                    format!(
                        "at t = {t} s {source} (z, beta, gamma, zd, betad, gammad, zdd, betadd, gammadd) = {:?}, which is refused: {e}",
                        s.to_array()
                    )
                })?;
                slots(&self.shown, &self.table, &s, &out, t)
            }
            FmuKind::Forward => {
                let x = self.forward_state();
                let (q, qd) = ([x[0], x[1], x[2]], [x[3], x[4], x[5]]);
                let f = self.forces();
                let out = model::check_state(params, &x).map_err(|e| {
                    format!("at t = {t} s the state (z, beta, gamma, zd, betad, gammad) = {x:?} is refused: {e}")
                })?;
                let qdd = model::accel(&loaded, &q, &qd, &f).map_err(|e| {
                    format!("at t = {t} s the forward dynamics at (q, qd) = {x:?}, F = {f:?}, external wrench {:?} cannot be evaluated: {e}", self.wrench())
                })?;
                slots(&self.shown, &self.table, &State { q, qd, qdd }, &kinematic(out), t)
            }
        }
    }

    /// `fmi2GetDirectionalDerivative`: `out = J seeds`, J the exact Jacobian of the outputs
    /// `unknowns` with respect to the inputs `knowns` at the current time, state and inputs
    /// (see `derivatives.rs` for how each entry is computed). A derivative the FMU does not
    /// provide is an error naming it; a refused state is a discard (`out` is not written).
    pub fn directional_derivative(
        &self,
        unknowns: &[u32],
        knowns: &[u32],
        seeds: &[f64],
        out: &mut [f64],
    ) -> Fallible<Verdict> {
        const F: &str = "fmi2GetDirectionalDerivative";
        let mut directions: Vec<(Known, f64, &str)> = Vec::with_capacity(knowns.len());
        for (&vr, &seed) in knowns.iter().zip(seeds) {
            let v = self.variable(vr)?;
            let state = crate::variables::states(self.kind, &self.table).iter().position(|s| *s == vr as usize);
            let known = match (v.role, state) {
                (Role::Motion(i), _) => Known::Motion(i),
                (Role::Wrench(i), _) => Known::Wrench(i),
                (Role::Force(i), _) => Known::Force(i),
                (_, Some(k)) if self.interface == Interface::ModelExchange => Known::State(k),
                _ => {
                    let knowns = match self.interface {
                        Interface::CoSimulation => "the inputs",
                        Interface::ModelExchange => "the inputs and the continuous states",
                    };
                    return Err(format!(
                        "{F}: {} (value reference {vr}) is not a known: the knowns are {knowns} (derivatives with respect to parameters are not provided)",
                        v.name
                    ));
                }
            };
            if !seed.is_finite() {
                return Err(format!("{F}: dvKnown for {} = {seed}: expected a finite number", v.name));
            }
            match directions.iter_mut().find(|d| d.0 == known) {
                Some(d) => d.1 += seed,
                None => directions.push((known, seed, v.name.as_str())),
            }
        }
        let mut rows = Vec::with_capacity(unknowns.len());
        for &vr in unknowns {
            let v = self.variable(vr)?;
            let Role::Out(o) = v.role else {
                return Err(format!(
                    "{F}: {} (value reference {vr}) is not an output: the unknowns are the outputs",
                    v.name
                ));
            };
            rows.push((output_slot(o), v.name.as_str()));
        }
        let params = self.params()?;
        self.check_own_parameters()?;
        let t = self.data.time;
        if let Err(why) = self.outputs_at(&params, t) {
            return Ok(Verdict::Discarded(format!("{F}: {why}")));
        }
        let loaded = match self.loaded(&params) {
            Ok(l) => l,
            Err(why) => return Ok(Verdict::Discarded(format!("{F}: at t = {t} s {why}"))),
        };
        let mut acc = vec![0.0; rows.len()];
        let state = match self.kind {
            FmuKind::Inverse => {
                let s = self.inverse_state(t);
                let point = model::design(&loaded, &s).map(|d| (s, d));
                Some(point.map_err(|e| e.to_string()))
            }
            FmuKind::Forward => None,
        };
        for (known, seed, name) in directions {
            if seed == 0.0 {
                continue;
            }
            let column = match &state {
                Some(Ok((s, d))) => {
                    let from_inputs = self.value(Role::Trajectory) == 0.0;
                    derivatives::inverse_column(&loaded, s, d, from_inputs, known)
                }
                Some(Err(why)) => Err(why.clone()),
                None => derivatives::forward_column(&loaded, &self.forward_state(), &self.forces(), known),
            };
            let column = match column {
                Ok(c) => c,
                Err(why) => return Ok(Verdict::Discarded(format!("{F}: at t = {t} s the derivatives cannot be evaluated: {why}"))),
            };
            for ((slot, unknown), a) in rows.iter().zip(acc.iter_mut()) {
                match column[*slot] {
                    Some(d) => *a += d * seed,
                    None => {
                        return Err(format!(
                            "{F}: the derivative of {unknown} with respect to {name} is not provided (no exact derivative of it is available; documentation/index.html lists the provided ones)"
                        ))
                    }
                }
            }
        }
        out.copy_from_slice(&acc);
        Ok(Verdict::Done)
    }

    /// The number of continuous states (Model Exchange): the forward FMU's z .. gammad.
    pub fn n_states(&self) -> usize {
        match self.kind {
            FmuKind::Forward => 6,
            FmuKind::Inverse => 0,
        }
    }

    fn check_nx(&self, nx: usize, func: &str) -> Fallible<()> {
        if nx != self.n_states() {
            return Err(format!(
                "{func}: nx = {nx}: {} has {} continuous states{}",
                self.kind.model_identifier(),
                self.n_states(),
                if self.n_states() > 0 { " (z, beta, gamma, zd, betad, gammad)" } else { "" }
            ));
        }
        Ok(())
    }

    /// `fmi2SetTime` (Model Exchange).
    pub fn set_time(&mut self, t: f64) -> Fallible<()> {
        if !t.is_finite() {
            return Err(format!("fmi2SetTime: time = {t}: expected a finite time"));
        }
        self.data.time = t;
        Ok(())
    }

    /// `fmi2SetContinuousStates`: (z, beta, gamma, zd, betad, gammad), any values (a state
    /// the model refuses is refused where it is evaluated).
    pub fn set_states(&mut self, x: &[f64]) -> Fallible<()> {
        self.check_nx(x.len(), "fmi2SetContinuousStates")?;
        for (s, v) in self.data.x.iter_mut().zip(x) {
            *s = *v;
        }
        Ok(())
    }

    /// `fmi2GetContinuousStates`: the start values until initialization ends.
    pub fn get_states(&self, out: &mut [f64]) -> Fallible<()> {
        self.check_nx(out.len(), "fmi2GetContinuousStates")?;
        let x = self.forward_state();
        out.copy_from_slice(&x[..out.len()]);
        Ok(())
    }

    /// `fmi2GetNominalsOfContinuousStates`: 1 (m, rad, m/s, rad/s: the states are of order 1
    /// and below).
    pub fn get_nominals(&self, out: &mut [f64]) -> Fallible<()> {
        self.check_nx(out.len(), "fmi2GetNominalsOfContinuousStates")?;
        out.fill(1.0);
        Ok(())
    }

    /// `fmi2GetEventIndicators`: there are none.
    pub fn get_event_indicators(&self, n: usize) -> Fallible<()> {
        if n != 0 {
            return Err(format!("fmi2GetEventIndicators: ni = {n}: this FMU has no event indicators (numberOfEventIndicators = 0)"));
        }
        Ok(())
    }

    /// `fmi2GetDerivatives`: `(qd, qdd)` at the current time, state and inputs; a state the
    /// model refuses (outside the workspace, or not evaluable) is a discard (FMI 2.0, 2.1.3:
    /// the integrator should retry with a smaller step), and `out` is not written.
    pub fn get_derivatives(&self, out: &mut [f64]) -> Fallible<Verdict> {
        const F: &str = "fmi2GetDerivatives";
        self.check_nx(out.len(), F)?;
        if out.is_empty() {
            return Ok(Verdict::Done);
        }
        let params = self.params()?;
        self.check_own_parameters()?;
        match self.outputs_at(&params, self.data.time) {
            Ok(slots) => {
                out.copy_from_slice(&slots[N_DESIGN_OUT + 3..]);
                Ok(Verdict::Done)
            }
            Err(why) => Ok(Verdict::Discarded(format!("{F}: {why}"))),
        }
    }

    /// `fmi2CompletedIntegratorStep`: whether the simulation must end (the accepted state
    /// or motion is refused: `Some(reason)`).
    pub fn completed_integrator_step(&mut self) -> Fallible<Option<String>> {
        let params = self.params()?;
        match self.outputs_at(&params, self.data.time) {
            Ok(values) => {
                self.data.last_outputs = values;
                Ok(None)
            }
            Err(why) => Ok(Some(format!(
                "fmi2CompletedIntegratorStep: {why}; the simulation must end (terminateSimulation = fmi2True)"
            ))),
        }
    }

    pub fn setup_experiment(&mut self, start: f64, stop: Option<f64>) -> Fallible<()> {
        if !start.is_finite() {
            return Err(format!(
                "fmi2SetupExperiment: startTime = {start}: expected a finite time"
            ));
        }
        if let Some(stop) = stop {
            if stop.is_nan() || stop < start {
                return Err(format!("fmi2SetupExperiment: stopTime = {stop}: expected a time >= startTime = {start}"));
            }
        }
        self.data.start_time = start;
        self.data.time = start;
        self.data.stop_time = stop;
        Ok(())
    }

    /// End of initialization: the parameters are validated, and a start state that the
    /// parameters fix (the forward FMU's start values, the inverse FMU's built-in trajectory at
    /// the start time) must be inside the workspace: otherwise the run cannot start (an
    /// error). The inverse FMU's inputs are not judged here: they can still change, and a
    /// refused motion is an `fmi2Discard` of the call that meets it.
    pub fn exit_initialization(&mut self) -> Fallible<()> {
        let params = self.params();
        let own = self.check_own_parameters();
        let params = match (params, own) {
            (Err(a), Err(b)) => return Err(format!("{a}; {b}")),
            (Err(e), _) | (_, Err(e)) => return Err(e),
            (Ok(p), Ok(())) => p,
        };
        let follows_file = self.kind == FmuKind::Inverse
            && self.value(Role::Trajectory) == 1.0
            && !self.data.motion_file.is_empty();
        self.data.motion = if follows_file {
            Some(LoadedMotion::load(self.resources.as_deref(), &self.data.motion_file, &params)?)
        } else {
            None
        };
        let x = self.start_state();
        if self.kind == FmuKind::Forward {
            model::check_state(&params, &x).map_err(|e| {
                format!("the start state (z_start .. gammad_start) = {x:?} is refused: {e}")
            })?;
        }
        let t = self.data.time;
        let from_inputs = self.kind == FmuKind::Inverse && self.value(Role::Trajectory) == 0.0;
        self.data.x = x;
        self.mode = match self.interface {
            Interface::CoSimulation => Mode::StepComplete,
            Interface::ModelExchange => Mode::EventMode,
        };
        match self.outputs_at(&params, t) {
            Ok(values) => self.data.last_outputs = values,
            Err(_) if from_inputs => {
                self.data.last_outputs = home_outputs(self.kind, &params, &self.shown, &self.table)
            }
            Err(why) => return Err(format!("the run cannot start: {why}")),
        }
        Ok(())
    }

    pub fn set_input_derivatives(
        &mut self,
        vrs: &[u32],
        orders: &[i32],
        values: &[f64],
    ) -> Fallible<()> {
        const F: &str = "fmi2SetRealInputDerivatives";
        if self.kind == FmuKind::Inverse {
            return Err(format!("{F}: not supported by {} (canInterpolateInputs = false): its outputs depend on the inputs at the communication point only", self.kind.model_identifier()));
        }
        let mut slots = Vec::with_capacity(vrs.len());
        for ((&vr, &order), &value) in vrs.iter().zip(orders).zip(values) {
            let v = self.typed(vr, VarType::Real, F)?;
            let Role::Force(i) = v.role else {
                return Err(format!("{F}: {} (value reference {vr}) is not an input; derivatives can be set for F1, F2, F3 only", v.name));
            };
            if !(1..=2).contains(&order) {
                return Err(format!(
                    "{F}: order {order} for {}: expected 1 or 2",
                    v.name
                ));
            }
            if !value.is_finite() {
                return Err(format!(
                    "{F}: derivative of order {order} of {} = {value}: expected a finite number",
                    v.name
                ));
            }
            slots.push((order as usize - 1, i, value));
        }
        for (o, i, value) in slots {
            self.data.input_derivs[o][i] = value;
        }
        Ok(())
    }

    /// `fmi2DoStep`. Bad arguments are errors. A step that meets a refused state (outside
    /// the workspace, or not evaluable) is discarded: the instance keeps the time and state of
    /// the communication point `tc` (`fmi2LastSuccessfulTime`), and the verdict says which
    /// state and which limit.
    // NaN must fail the comparison: written as a negation on purpose.
    #[allow(clippy::neg_cmp_op_on_partial_ord)]
    pub fn do_step(&mut self, tc: f64, h: f64) -> Fallible<Verdict> {
        const F: &str = "fmi2DoStep";
        let t = self.data.time;
        let tol = 1e-9 * (1.0 + t.abs());
        if !tc.is_finite() || (tc - t).abs() > tol {
            return Err(format!("{F}: currentCommunicationPoint = {tc} s does not match the FMU's time {t} s (tolerance {tol:e} s)"));
        }
        if !(h > 0.0 && h.is_finite()) {
            return Err(format!(
                "{F}: communicationStepSize = {h} s: expected a finite step > 0"
            ));
        }
        if !(tc + h).is_finite() {
            return Err(format!(
                "{F}: the step from {tc} s by {h} s ends at {} s: expected a finite end time",
                tc + h
            ));
        }
        if let Some(stop) = self.data.stop_time {
            if tc + h > stop + tol {
                return Err(format!(
                    "{F}: the step from {tc} s by {h} s ends after the stop time {stop} s"
                ));
            }
        }
        let p = self.params()?;
        let discarded = |why: String| {
            Verdict::Discarded(format!(
                "{F}: the step from {tc} s by {h} s is discarded: {why}; the FMU stays at t = {t} s \
                 (fmi2LastSuccessfulTime) with its state unchanged; restore an FMU state saved \
                 with fmi2GetFMUstate (fmi2SetFMUstate) to go on"
            ))
        };
        if self.kind == FmuKind::Forward {
            let max_step = self.value(Role::IntegratorStep);
            // A step of more sub-steps than this would hang the host (or, past 2^64, wrap
            // the count); such a ratio is a mistake in the settings, named in the error.
            let sub_steps = (h / max_step).ceil();
            if !(sub_steps <= model::MAX_SUB_STEPS) {
                return Err(format!(
                    "{F}: communicationStepSize = {h} s with integrator_step = {max_step:e} s needs \
                     {sub_steps:e} RK4 sub-steps: at most {:e}; raise integrator_step or shorten the step",
                    model::MAX_SUB_STEPS
                ));
            }
            let signal = ForceSignal {
                t0: tc,
                value: self.forces(),
                derivs: self.data.input_derivs,
            };
            let loaded = match self.loaded(&p) {
                Ok(l) => l,
                Err(why) => return Ok(discarded(why)),
            };
            let x = match model::rk4(&loaded, &self.data.x, tc, h, max_step, &signal) {
                Ok(x) => x,
                Err(e) => {
                    let which = match e.stage {
                        5 => "the state the step ends in".to_string(),
                        k => format!("RK4 stage {k}"),
                    };
                    return Ok(discarded(format!(
                        "at t = {} s ({which}) the state (z, beta, gamma, zd, betad, gammad) = {:?} is refused: {}",
                        e.t, e.x, e.error
                    )));
                }
            };
            self.data.x = x;
            self.data.input_derivs = [[0.0; 3]; 2];
        } else if let Err(why) = self.outputs_at(&p, tc + h) {
            // The inverse FMU holds its inputs over the step (or follows its trajectory to
            // the end of the step): the motion at the end must be inside the workspace.
            return Ok(discarded(why));
        }
        self.data.time = tc + h;
        if let Ok(values) = self.outputs_at(&p, self.data.time) {
            self.data.last_outputs = values;
        }
        Ok(Verdict::Done)
    }
}

/// The output slots of an evaluated state (see [`output_slot`]): the slots `shown` by some
/// variable, the others 0; a refusal if a shown one is not finite.
fn slots(
    shown: &[bool; N_OUTPUT_SLOTS],
    table: &[Variable],
    s: &State,
    out: &DesignOutput,
    t: f64,
) -> Result<[f64; N_OUTPUT_SLOTS], String> {
    let mut slots = [0.0; N_OUTPUT_SLOTS];
    slots[..N_DESIGN_OUT].copy_from_slice(&out.to_array());
    slots[N_DESIGN_OUT..].copy_from_slice(&s.to_array());
    for (v, on) in slots.iter_mut().zip(shown) {
        if !on {
            *v = 0.0;
        }
    }
    match slots.iter().position(|v| !v.is_finite()) {
        Some(bad) => {
            let name = table
                .iter()
                .find(|v| matches!(v.role, Role::Out(o) if output_slot(o) == bad))
                .map_or("an output", |v| v.name.as_str());
            Err(format!("at t = {t} s {name} = {} is not finite; the state is out of range", slots[bad]))
        }
        None => Ok(slots),
    }
}

/// The design outputs of a state's kinematics (the forward FMU shows no forces, reactions or
/// hydraulic quantities: those slots are 0).
fn kinematic(motion: rps3_model::InverseOutput) -> DesignOutput {
    DesignOutput {
        motion,
        reactions: Reactions::from_array(&[0.0; N_REACTIONS]),
        hydraulics: HydraulicOutput::from_array(&[0.0; N_HYDRAULIC_OUT]),
    }
}

/// The outputs at the home pose at rest (the forward FMU: with the holding forces, so
/// qdd = 0): the "last valid values" before anything was evaluated. The home pose of a
/// valid parameter set is inside its workspace, so this evaluation succeeds; zeros are only
/// a guard that valid parameters never reach.
fn home_outputs(kind: FmuKind, p: &Params, shown: &[bool; N_OUTPUT_SLOTS], table: &[Variable]) -> [f64; N_OUTPUT_SLOTS] {
    let h = p.limits().home;
    let s = State {
        q: h,
        ..State::default()
    };
    let out = match kind {
        FmuKind::Inverse => model::design(p, &s).ok(),
        FmuKind::Forward => model::inverse(p, &s).ok().map(kinematic),
    };
    out.and_then(|out| slots(shown, table, &s, &out, 0.0).ok())
        .unwrap_or([0.0; N_OUTPUT_SLOTS])
}

/// The slots of [`Instance::outputs`]: the evaluated `DesignOutput::to_array` (the registry
/// outputs' values, by their `index`), then the motion `State::to_array` (q, qd, qdd).
pub const N_OUTPUT_SLOTS: usize = N_DESIGN_OUT + N_STATE;
const N_STATE: usize = 9;

pub(crate) fn output_slot(o: Output) -> usize {
    match o {
        Output::Registry(def) => def.index,
        Output::State(i) => N_DESIGN_OUT + i,
    }
}

/// Which slots the variables of `table` show.
fn shown_slots(table: &[Variable]) -> [bool; N_OUTPUT_SLOTS] {
    let mut shown = [false; N_OUTPUT_SLOTS];
    for v in table {
        if let Role::Out(o) = v.role {
            shown[output_slot(o)] = true;
        }
    }
    shown
}
