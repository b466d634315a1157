//! The one table of variables of both FMUs. `modelDescription.xml`, `documentation/index.html`
//! and the value handling of the shared library are all derived from it, so the three can
//! never disagree.
//!
//! Every variable has a declared value reference (`Variable::vr`): the same for a variable
//! in every parameter set, since the variables a robot may lack (the `[hydraulics]` table's,
//! and of those the supply pressure's) come last, in the order they are dropped. The table
//! order is the order of `ModelVariables` in the XML (whose 1-based indices `ModelStructure`
//! uses); `full_table` lists every variable any robot can have, with when it is present, for
//! the generated C tables of the FMU runtime.

use rps3_model::{
    outputs_of, DependsOn, Group, Hydraulics, InverseOutput, OutputDef, PaperTrajectory, Params,
    LIMIT_NAMES, N_LIMITS, N_PARAMS, PARAM_NAMES, STATE_NAMES,
};

use crate::FmuKind;

/// FMI `causality` (with the `variability` it implies here).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Causality {
    /// `parameter`, `fixed`, `initial="exact"`.
    Parameter,
    /// `input`, `continuous`.
    Input,
    /// `output`, `continuous`, `initial="calculated"`.
    Output,
    /// `local`, `continuous`, `initial="calculated"`: the forward FMU's state derivatives
    /// `der(z)` .. `der(gammad)` (Model Exchange).
    Local,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum VarType {
    Real,
    Integer,
    /// Only `motion_file`; its start value is the empty string (`start` is `None`).
    String,
}

/// The meaning of a variable to the model code.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Role {
    /// Index into the flat parameter layout of `rps3_model::PARAM_NAMES`.
    Model(usize),
    /// Index into the flat limits layout of `rps3_model::LIMIT_NAMES` (MODEL.md section 14).
    Limit(usize),
    /// Inverse FMU: 1 = built-in trajectory (the paper's, or the motion file's), 0 = motion
    /// from the inputs.
    Trajectory,
    /// Inverse FMU String parameter: the motion file trajectory mode follows ("" = the paper
    /// trajectory).
    MotionFile,
    /// Inverse FMU: z0, beta_amplitude, gamma_amplitude, omega of the built-in trajectory.
    Paper(usize),
    /// Forward FMU: start value of q (0..3) and qd (3..6).
    StartState(usize),
    /// Forward FMU: RK4 step.
    IntegratorStep,
    /// Inverse FMU input: index into `State::to_array`.
    Motion(usize),
    /// Forward FMU input: actuator force F1..F3.
    Force(usize),
    /// Input of both FMUs: the platform's external force (0..3, N) and torque (3..6, N.m)
    /// in frame B, added to the parameters `platform.external_force[k]` and
    /// `platform.external_torque[k]`.
    Wrench(usize),
    /// Inverse FMU parameter of the `[hydraulics]` table (only when the robot has one):
    /// 0 bore diameter, 1 rod diameter, 2 return pressure, 3 supply pressure (only when the
    /// table has one).
    Hydraulic(usize),
    /// An output.
    Out(Output),
}

/// What an output shows.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Output {
    /// A row of the output registry (`rps3_model::OUTPUTS`): name, unit, description and
    /// dependencies are the row's, the value is the row's entry of `InverseOutput::to_array`.
    Registry(&'static OutputDef),
    /// Index into `State::to_array` (q, qd, qdd): the forward FMU's state and acceleration
    /// (`z` .. `gammadd`), the inverse FMU's evaluated motion (`traj_z` .. `traj_gammadd`).
    State(usize),
}

impl Output {
    /// The highest time derivative of the motion this output depends on.
    pub fn depends_on(self) -> DependsOn {
        match self {
            Output::Registry(o) => o.depends_on,
            Output::State(i) => [DependsOn::Position, DependsOn::Velocity, DependsOn::Acceleration][i / 3],
        }
    }
}

/// The position of every value of `InverseOutput` in its `to_array` (the registry's `index`).
fn positions() -> InverseOutput<usize> {
    InverseOutput::from_array(&std::array::from_fn(|i| i))
}

/// The registry rows of the FMUs' first interface (version 0.1), in registry order: the
/// motion group without the values it gained later (the leg accelerations and the platform
/// velocities). Their value references are fixed; every variable added since comes after
/// the variables of that interface (see [`table`]).
pub fn fmu_outputs() -> impl Iterator<Item = &'static OutputDef> {
    let p = positions();
    outputs_of(&[Group::Motion]).filter(move |o| !later_motion(&p, o))
}

/// The motion rows the inverse FMU shows after its first interface: Ldd1..3, xd, yd.
fn later_motion_outputs() -> impl Iterator<Item = &'static OutputDef> {
    let p = positions();
    outputs_of(&[Group::Motion]).filter(move |o| later_motion(&p, o))
}

fn later_motion(p: &InverseOutput<usize>, o: &OutputDef) -> bool {
    p.leg_acc.contains(&o.index) || o.index == p.xd || o.index == p.yd
}

/// The hydraulic rows a robot's inverse FMU shows: none without a `[hydraulics]` table, the
/// margins only with a supply pressure.
pub fn hydraulic_outputs(h: Option<&Hydraulics>) -> impl Iterator<Item = &'static OutputDef> {
    let (any, supply) = (h.is_some(), h.is_some_and(|h| h.supply_pressure.is_some()));
    outputs_of(&[Group::Hydraulics]).filter(move |o| any && (supply || !o.needs_supply_pressure))
}

/// The actuator force `F1..F3` a registry row is, if it is one (an input of the forward FMU).
fn force_of(o: &OutputDef) -> Option<usize> {
    positions().force.iter().position(|&i| i == o.index)
}

#[derive(Debug, Clone, PartialEq)]
pub struct Variable {
    /// The declared value reference (see the module documentation).
    pub vr: u32,
    pub name: String,
    pub var_type: VarType,
    pub causality: Causality,
    pub unit: Option<&'static str>,
    pub description: String,
    /// The start value for parameters and inputs (Integer values are exact in an f64).
    pub start: Option<f64>,
    pub role: Role,
}

/// The units used by the variables, with their SI base-unit exponents
/// (kg, m, s, rad) for `UnitDefinitions`.
pub const UNITS: &[(&str, [i32; 4])] = &[
    ("1", [0, 0, 0, 0]),
    ("N", [1, 1, -2, 0]),
    ("N.m", [1, 2, -2, 0]),
    ("kg", [1, 0, 0, 0]),
    ("kg.m2", [1, 2, 0, 0]),
    ("m", [0, 1, 0, 0]),
    ("m/s", [0, 1, -1, 0]),
    ("m/s2", [0, 1, -2, 0]),
    ("m2", [0, 2, 0, 0]),
    ("m3/s", [0, 3, -1, 0]),
    ("Pa", [1, -1, -2, 0]),
    ("rad", [0, 0, 0, 1]),
    ("rad/s", [0, 0, -1, 1]),
    ("rad/s2", [0, 0, -2, 1]),
    ("s", [0, 0, 1, 0]),
    ("W", [1, 2, -3, 0]),
];

/// Unit and description of a model parameter, from its key path.
fn param_doc(name: &str) -> (&'static str, String) {
    let head = name.split('[').next().unwrap_or(name);
    let (unit, what) = match head {
        "gravity" => ("m/s2", "gravity in frame A"),
        "platform.mass" => ("kg", "platform mass m_B"),
        "platform.inertia" => (
            "kg.m2",
            "platform inertia I_B about its centre of mass, in frame B",
        ),
        "platform.external_force" => ("N", "external force F_W on the platform, in frame B"),
        "platform.external_torque" => ("N.m", "external torque N_W on the platform, in frame B"),
        "cylinder.mass" | "piston.mass" => ("kg", "mass of one leg part"),
        "cylinder.com_from_base" => ("m", "cylinder centre of mass from the revolute joint (h_c)"),
        "piston.com_from_tip" => ("m", "piston centre of mass from the spherical joint (h_p)"),
        "cylinder.inertia_transverse" | "piston.inertia_transverse" => (
            "kg.m2",
            "transverse inertia of one leg part about its centre of mass",
        ),
        "cylinder.inertia_axial" | "piston.inertia_axial" => (
            "kg.m2",
            "axial inertia of one leg part about its centre of mass",
        ),
        _ if name.contains(".base[") => ("m", "revolute joint a_i of the leg, in frame A"),
        _ if name.contains(".platform[") => ("m", "spherical joint b_i of the leg, in frame B"),
        _ => ("1", "model parameter"),
    };
    (unit, format!("{what} (parameter file key {name})"))
}

const Q_UNITS: [&str; 9] = [
    "m", "rad", "rad", "m/s", "rad/s", "rad/s", "m/s2", "rad/s2", "rad/s2",
];
const Q_WHAT: [&str; 3] = [
    "platform height z",
    "platform tilt beta (about y)",
    "platform tilt gamma (about x)",
];
const Q_ORDER: [&str; 3] = ["", "rate of ", "acceleration of "];

fn state_description(i: usize) -> String {
    format!("{}{}", Q_ORDER[i / 3], Q_WHAT[i % 3])
}

fn real(
    name: impl Into<String>,
    causality: Causality,
    unit: &'static str,
    description: String,
    start: Option<f64>,
    role: Role,
) -> Variable {
    Variable {
        vr: 0,
        name: name.into(),
        var_type: VarType::Real,
        causality,
        unit: Some(unit),
        description,
        start,
        role,
    }
}

fn param_vars(params: &Params) -> Vec<Variable> {
    let values = params.to_array();
    (0..N_PARAMS)
        .map(|i| {
            let (unit, description) = param_doc(PARAM_NAMES[i]);
            real(
                PARAM_NAMES[i],
                Causality::Parameter,
                unit,
                description,
                Some(values[i]),
                Role::Model(i),
            )
        })
        .collect()
}

/// Unit and description of a workspace limit (MODEL.md section 14), by its index in
/// `rps3_model::LIMIT_NAMES`.
fn limit_doc(i: usize) -> (&'static str, String) {
    let end = ["smallest", "largest"][i % 2];
    let (unit, what) = match i {
        0 | 1 => (
            "m",
            format!("{end} admitted pin-to-pin length of every actuator"),
        ),
        2..=7 => {
            let (unit, coord) = [("m", "z"), ("rad", "beta"), ("rad", "gamma")][(i - 2) / 2];
            let side = ["-INF", "INF"][i % 2];
            (
                unit,
                format!("{end} admitted {coord}; {side} = unbounded"),
            )
        }
        8..=10 => (
            ["m", "rad", "rad"][i - 8],
            format!(
                "home pose {}: fixes the assembly branch and det JA(home)",
                ["z", "beta", "gamma"][i - 8]
            ),
        ),
        _ => (
            "1",
            "smallest admitted det JA / det JA(home): near-singular poses and the other assembly branch (negative ratio) are refused".to_string(),
        ),
    };
    (
        unit,
        format!(
            "workspace limit, MODEL.md section 14: {what}; a state outside the limits is refused (fmi2Discard) (parameter file key {})",
            LIMIT_NAMES[i]
        ),
    )
}

fn limit_vars(params: &Params) -> Vec<Variable> {
    let values = params.limits_array();
    (0..N_LIMITS)
        .map(|i| {
            let (unit, description) = limit_doc(i);
            real(
                LIMIT_NAMES[i],
                Causality::Parameter,
                unit,
                description,
                Some(values[i]),
                Role::Limit(i),
            )
        })
        .collect()
}

/// Whether `x` is an admissible value of the limit `i` as a number: every limit is finite,
/// except the coordinate ranges, whose lower bounds may be -INF and upper bounds INF (the
/// rest of the rules is the validation of the parameter set).
pub fn limit_value_admissible(i: usize, x: f64) -> bool {
    match i {
        2..=7 => !x.is_nan(),
        _ => x.is_finite(),
    }
}

/// A registry row as a variable of `causality`.
fn registry_var(o: &'static OutputDef, causality: Causality, start: Option<f64>, role: Role) -> Variable {
    real(o.name, causality, o.unit, o.description.into(), start, role)
}

/// The registry outputs of `kind` of the first interface (the forward FMU's forces are its
/// inputs, not outputs).
fn registry_outputs(kind: FmuKind, v: &mut Vec<Variable>) {
    for o in fmu_outputs() {
        if kind == FmuKind::Inverse || force_of(o).is_none() {
            v.push(output_var(o));
        }
    }
}

fn output_var(o: &'static OutputDef) -> Variable {
    registry_var(o, Causality::Output, None, Role::Out(Output::Registry(o)))
}

/// The names of the external-wrench inputs (frame B), by [`Role::Wrench`] index.
pub const WRENCH_NAMES: [&str; 6] = ["F_ext_x", "F_ext_y", "F_ext_z", "N_ext_x", "N_ext_y", "N_ext_z"];

/// The external force and torque on the platform as inputs of both FMUs.
fn wrench_inputs(v: &mut Vec<Variable>) {
    for (i, name) in WRENCH_NAMES.iter().enumerate() {
        let (unit, what, key) = if i < 3 {
            ("N", "force", "external_force")
        } else {
            ("N.m", "torque", "external_torque")
        };
        let axis = ["x", "y", "z"][i % 3];
        v.push(real(
            *name,
            Causality::Input,
            unit,
            format!(
                "external {what} on the platform, {axis} component in frame B (the torque about the platform's centre of mass), added to the parameter platform.{key}[{}]: a disturbance that can change during a run (default 0)",
                i % 3 + 1
            ),
            Some(0.0),
            Role::Wrench(i),
        ));
    }
}

/// The inverse FMU's evaluated motion `traj_z` .. `traj_gammadd`.
fn trajectory_outputs(v: &mut Vec<Variable>) {
    for i in 0..9 {
        v.push(real(
            format!("traj_{}", STATE_NAMES[i]),
            Causality::Output,
            Q_UNITS[i],
            format!(
                "the motion the outputs are computed for: {} (trajectory = 1: the built-in trajectory at the current time; trajectory = 0: the input {})",
                state_description(i),
                STATE_NAMES[i]
            ),
            None,
            Role::Out(Output::State(i)),
        ));
    }
}

/// The names of the hydraulic parameters, by [`Role::Hydraulic`] index (the parameter file's
/// keys).
pub const HYDRAULIC_PARAM_NAMES: [&str; 4] = [
    "hydraulics.bore_diameter",
    "hydraulics.rod_diameter",
    "hydraulics.return_pressure",
    "hydraulics.supply_pressure",
];

/// The `[hydraulics]` table: its parameters and outputs, nothing without the table. The
/// supply pressure and the margins it gives come last (a table without a supply pressure
/// drops them and keeps every other value reference).
fn hydraulic_vars(params: &Params, v: &mut Vec<Variable>) {
    let Some(h) = params.hydraulics() else { return };
    let values = [Some(h.bore_diameter), Some(h.rod_diameter), Some(h.return_pressure), h.supply_pressure];
    let docs = [
        ("m", "bore diameter D of every actuator cylinder"),
        ("m", "rod diameter d of every actuator cylinder, 0 < d < D"),
        ("Pa", "return (tank) pressure p_T"),
        ("Pa", "supply pressure p_S (the margins margin1..3 are p_S minus the load pressures)"),
    ];
    let param = |i: usize, value: f64| {
        let (unit, what) = docs[i];
        real(
            HYDRAULIC_PARAM_NAMES[i],
            Causality::Parameter,
            unit,
            format!(
                "hydraulic cylinders, MODEL.md section 12: {what}; validated when initialization ends (parameter file key {})",
                HYDRAULIC_PARAM_NAMES[i]
            ),
            Some(value),
            Role::Hydraulic(i),
        )
    };
    for (i, value) in values.into_iter().enumerate().take(3) {
        v.push(param(i, value.expect("the table has these three")));
    }
    let outputs: Vec<&'static OutputDef> = hydraulic_outputs(Some(h)).collect();
    v.extend(outputs.iter().filter(|o| !o.needs_supply_pressure).map(|o| output_var(o)));
    if let Some(supply) = values[3] {
        v.push(param(3, supply));
        v.extend(outputs.iter().filter(|o| o.needs_supply_pressure).map(|o| output_var(o)));
    }
}

/// When a variable of [`full_table`] is present.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Presence {
    Always,
    /// Only when the robot has a `[hydraulics]` table.
    WithHydraulics,
    /// Only when that table has a supply pressure.
    WithSupply,
}

/// Every variable of `kind` that any robot can have (value references and start values as
/// for `params` with a `[hydraulics]` table with a supply pressure added when it has none),
/// each with when it is present.
pub fn full_table(kind: FmuKind, params: &Params) -> Vec<(Variable, Presence)> {
    let mut file = params.get().clone();
    if file.hydraulics.is_none() {
        file.hydraulics = Some(Hydraulics { bore_diameter: 0.1, rod_diameter: 0.05, return_pressure: 0.0, supply_pressure: None });
    }
    let h = file.hydraulics.as_mut().expect("just set");
    if h.supply_pressure.is_none() {
        h.supply_pressure = Some(1e7);
    }
    let full = Params::new(file).expect("adding a valid [hydraulics] table keeps the parameters valid");
    table(kind, &full)
        .into_iter()
        .map(|v| {
            let presence = match v.role {
                Role::Hydraulic(3) => Presence::WithSupply,
                Role::Hydraulic(_) => Presence::WithHydraulics,
                Role::Out(Output::Registry(o)) if o.group == Group::Hydraulics && o.needs_supply_pressure => {
                    Presence::WithSupply
                }
                Role::Out(Output::Registry(o)) if o.group == Group::Hydraulics => Presence::WithHydraulics,
                _ => Presence::Always,
            };
            (v, presence)
        })
        .collect()
}

/// The default start state of the forward FMU (and the default motion of the inverse FMU's
/// inputs): at rest at the home pose `limits.home` of `params`.
pub fn default_start_state(params: &Params) -> [f64; 6] {
    let h = params.limits().home;
    [h[0], h[1], h[2], 0.0, 0.0, 0.0]
}

/// The forces that hold `start = (q, qd)` with zero acceleration, `h(q, qd)` (the forward
/// FMU's force inputs start there); NaN if the start state cannot be evaluated (the
/// description then carries no usable start value and the FMU refuses the start state with a
/// logged reason at initialization).
pub fn holding_forces(params: &Params, start: &[f64; 6]) -> [f64; 3] {
    let s = rps3_model::State { q: [start[0], start[1], start[2]], qd: [start[3], start[4], start[5]], qdd: [0.0; 3] };
    rps3_generated::inverse_dynamics(params, &s).map(|o| o.force).unwrap_or([f64::NAN; 3])
}

/// Forward FMU default RK4 step (s).
pub const DEFAULT_INTEGRATOR_STEP: f64 = 1e-3;

/// The variables of `kind`, start values taken from `params`.
///
/// The forward FMU's force inputs start at the forces that hold the start state (the home
/// pose at rest) with zero acceleration, so that an unconnected FMU stays where it is.
pub fn table(kind: FmuKind, params: &Params) -> Vec<Variable> {
    let mut v = param_vars(params);
    v.extend(limit_vars(params));
    match kind {
        FmuKind::Inverse => {
            v.push(Variable {
                vr: 0,
                name: "trajectory".into(),
                var_type: VarType::Integer,
                causality: Causality::Parameter,
                unit: None,
                description: "motion source: 1 = the built-in trajectory (the motion file motion_file if one is given, else the paper trajectory paper.*; inputs ignored), 0 = the inputs z .. gammadd".into(),
                start: Some(1.0),
                role: Role::Trajectory,
            });
            let d = PaperTrajectory::default();
            let paper = [
                ("paper.z0", "m", "built-in trajectory: z = z0", d.z0),
                (
                    "paper.beta_amplitude",
                    "rad",
                    "built-in trajectory: beta = beta_amplitude sin(omega t)",
                    d.beta_amplitude,
                ),
                (
                    "paper.gamma_amplitude",
                    "rad",
                    "built-in trajectory: gamma = gamma_amplitude cos(omega t)",
                    d.gamma_amplitude,
                ),
                (
                    "paper.omega",
                    "rad/s",
                    "built-in trajectory: angular frequency omega",
                    d.omega,
                ),
            ];
            for (i, (name, unit, what, start)) in paper.into_iter().enumerate() {
                v.push(real(
                    name,
                    Causality::Parameter,
                    unit,
                    what.into(),
                    Some(start),
                    Role::Paper(i),
                ));
            }
            let home = default_start_state(params);
            let nominal: [f64; 9] = std::array::from_fn(|i| if i < 6 { home[i] } else { 0.0 });
            for i in 0..9 {
                v.push(real(
                    STATE_NAMES[i],
                    Causality::Input,
                    Q_UNITS[i],
                    format!("{} (used when trajectory = 0)", state_description(i)),
                    Some(nominal[i]),
                    Role::Motion(i),
                ));
            }
            registry_outputs(kind, &mut v);
            // Added after the first interface (value references 0 to 82 are unchanged).
            v.extend(later_motion_outputs().map(output_var));
            trajectory_outputs(&mut v);
            v.extend(outputs_of(&[Group::Reactions]).map(output_var));
            wrench_inputs(&mut v);
            v.push(Variable {
                vr: 0,
                name: "motion_file".into(),
                var_type: VarType::String,
                causality: Causality::Parameter,
                unit: None,
                description: "motion file (TOML waypoints joined by rest-to-rest moves, as rpsgen solve --motion reads) that trajectory = 1 follows: a file name in the FMU's resources folder (e.g. lift.toml, shipped there) or an absolute path; empty = the paper trajectory paper.*. Its times are the simulation times; before the first and after the last waypoint the platform rests there. Read and checked (every waypoint inside the workspace limits) when initialization ends".into(),
                start: None,
                role: Role::MotionFile,
            });
            hydraulic_vars(params, &mut v);
        }
        FmuKind::Forward => {
            let start = default_start_state(params);
            for i in 0..6 {
                v.push(real(
                    format!("{}_start", STATE_NAMES[i]),
                    Causality::Parameter,
                    Q_UNITS[i],
                    format!("start value of the {}", state_description(i)),
                    Some(start[i]),
                    Role::StartState(i),
                ));
            }
            v.push(real("integrator_step", Causality::Parameter, "s", "largest RK4 step inside fmi2DoStep (the last one is shortened to land on the communication point)".into(), Some(DEFAULT_INTEGRATOR_STEP), Role::IntegratorStep));
            let hold = holding_forces(params, &start);
            for o in fmu_outputs() {
                if let Some(i) = force_of(o) {
                    v.push(registry_var(o, Causality::Input, Some(hold[i]), Role::Force(i)));
                }
            }
            for i in 0..9 {
                v.push(real(
                    STATE_NAMES[i],
                    Causality::Output,
                    Q_UNITS[i],
                    state_description(i),
                    None,
                    Role::Out(Output::State(i)),
                ));
            }
            registry_outputs(kind, &mut v);
            // Added after the first interface (value references 0 to 84 are unchanged).
            wrench_inputs(&mut v);
            // Model Exchange: the derivatives of the continuous states z .. gammad (the
            // outputs of the same names), der(z) = zd, .., der(gammad) = gammadd.
            for i in 0..6 {
                v.push(Variable {
                    vr: 0,
                    name: format!("der({})", STATE_NAMES[i]),
                    var_type: VarType::Real,
                    causality: Causality::Local,
                    unit: Some(Q_UNITS[3 + i]),
                    description: format!(
                        "Model Exchange: the derivative of the continuous state {} (the output {})",
                        STATE_NAMES[i],
                        STATE_NAMES[3 + i]
                    ),
                    start: None,
                    role: Role::Out(Output::State(3 + i)),
                });
            }
        }
    }
    for (i, var) in v.iter_mut().enumerate() {
        var.vr = i as u32;
    }
    v
}

/// The continuous states of Model Exchange (the forward FMU's z .. gammad, in this order;
/// none in the inverse FMU): their value references.
pub fn states(kind: FmuKind, table: &[Variable]) -> Vec<usize> {
    match kind {
        FmuKind::Inverse => Vec::new(),
        FmuKind::Forward => (0..6)
            .map(|i| {
                table
                    .iter()
                    .position(|v| v.causality == Causality::Output && v.role == Role::Out(Output::State(i)))
                    .expect("the forward FMU has the state outputs")
            })
            .collect(),
    }
}

/// The value reference of the state a `der(...)` variable is the derivative of.
pub fn derivative_of(kind: FmuKind, table: &[Variable], v: &Variable) -> Option<usize> {
    match (v.causality, v.role) {
        (Causality::Local, Role::Out(Output::State(j))) => states(kind, table).get(j - 3).copied(),
        _ => None,
    }
}

/// Value references of the knowns an output (or state derivative) depends on directly (its
/// `dependencies`), from the registry's `depends_on` and `depends_on_loads`.
///
/// Inverse FMU: the motion inputs up to that derivative (position: q; velocity: q, qd;
/// acceleration: q, qd, qdd), and the external-wrench inputs for what depends on the loads
/// (forces, reactions, pressures, powers, margins); `traj_*` on its own input. (In trajectory
/// mode the motion inputs are ignored: the declared dependencies are the input mode's, a
/// superset.) Forward FMU: the continuous states (Model Exchange's knowns) up to the
/// derivative the output depends on, and only what depends on the acceleration,
/// `qdd = M^-1 (F - h)`, on inputs: the forces and the wrench. A state output (z .. gammad)
/// is its state, and der(z) = zd depends on the state zd.
pub fn output_dependencies(kind: FmuKind, table: &[Variable], out: Output) -> Vec<usize> {
    let order = match out.depends_on() {
        DependsOn::Position => 1,
        DependsOn::Velocity => 2,
        DependsOn::Acceleration => 3,
    };
    let states = states(kind, table);
    let input = |vr: usize, role: Role| match (kind, out) {
        (FmuKind::Inverse, Output::Registry(o)) => match role {
            Role::Motion(i) => i < 3 * order,
            Role::Wrench(_) => o.depends_on_loads,
            _ => false,
        },
        (FmuKind::Inverse, Output::State(i)) => role == Role::Motion(i),
        (FmuKind::Forward, Output::State(i)) if i < 6 => states.get(i) == Some(&vr),
        (FmuKind::Forward, _) => match states.iter().position(|s| *s == vr) {
            Some(k) => k < 3 * order.min(2),
            None => order == 3 && matches!(role, Role::Force(_) | Role::Wrench(_)),
        },
    };
    table
        .iter()
        .enumerate()
        .filter(|(vr, v)| input(*vr, v.role))
        .map(|(i, _)| i)
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;


    fn names_of(kind: FmuKind, p: &Params, pred: impl Fn(&Variable) -> bool) -> Vec<String> {
        table(kind, p).into_iter().filter(|v| pred(v)).map(|v| v.name).collect()
    }

    fn with_hydraulics(supply: Option<f64>) -> Params {
        let mut f = Params::paper().into_inner();
        f.hydraulics = Some(Hydraulics { bore_diameter: 0.1, rod_diameter: 0.05, return_pressure: 2e5, supply_pressure: supply });
        Params::new(f).unwrap()
    }

    /// The first interface is fixed: its variables keep their names, order and value
    /// references; everything added since comes after them.
    #[test]
    fn the_first_interface_is_unchanged_and_new_variables_come_after_it() {
        let registry = ["L1", "L2", "L3", "Ld1", "Ld2", "Ld3", "x", "y", "detJA"];
        let forces = ["F1", "F2", "F3"];
        for (kind, n_first, first_outputs, first_inputs) in [
            (FmuKind::Inverse, 83, [&forces[..], &registry].concat(), STATE_NAMES.to_vec()),
            (FmuKind::Forward, 85, [&STATE_NAMES[..], &registry].concat(), forces.to_vec()),
        ] {
            let t = table(kind, &Params::paper());
            let first = &t[..n_first];
            let out: Vec<&str> = first.iter().filter(|v| v.causality == Causality::Output).map(|v| v.name.as_str()).collect();
            let inp: Vec<&str> = first.iter().filter(|v| v.causality == Causality::Input).map(|v| v.name.as_str()).collect();
            assert_eq!(out, first_outputs, "{kind:?}");
            assert_eq!(inp, first_inputs, "{kind:?}");
            // The first interface ended with its registry outputs.
            assert!(matches!(first.last().unwrap().role, Role::Out(Output::Registry(_))), "{kind:?}");
            assert!(first.iter().all(|v| !matches!(v.role, Role::Wrench(_) | Role::Hydraulic(_))));
            let added: Vec<&str> = t[n_first..].iter().map(|v| v.name.as_str()).collect();
            match kind {
                FmuKind::Forward => {
                    let der: Vec<String> = STATE_NAMES[..6].iter().map(|n| format!("der({n})")).collect();
                    assert_eq!(added, [&WRENCH_NAMES[..], &der.iter().map(String::as_str).collect::<Vec<_>>()].concat());
                }
                FmuKind::Inverse => {
                    let mut want: Vec<String> = ["Ldd1", "Ldd2", "Ldd3", "xd", "yd"].map(String::from).to_vec();
                    want.extend(STATE_NAMES.iter().map(|n| format!("traj_{n}")));
                    want.extend(rps3_model::REACTION_NAMES.iter().map(|n| n.to_string()));
                    want.extend(WRENCH_NAMES.map(String::from));
                    want.push("motion_file".into());
                    assert_eq!(added, want);
                }
            }
        }
    }

    /// Every registry output is an output of the inverse FMU once the robot has a
    /// `[hydraulics]` table with a supply pressure; the margins need the supply pressure, the
    /// other hydraulic outputs the table. The hydraulic parameters and outputs come last.
    #[test]
    fn the_inverse_fmu_shows_every_registry_output_its_robot_has() {
        let outputs = |p: &Params| names_of(FmuKind::Inverse, p, |v| matches!(v.role, Role::Out(Output::Registry(_))));
        let all: Vec<String> = rps3_model::OUTPUTS.iter().map(|o| o.name.to_string()).collect();
        let mut full = outputs(&with_hydraulics(Some(1e7)));
        full.sort();
        let mut want = all.clone();
        want.sort();
        assert_eq!(full, want);
        let no_supply = outputs(&with_hydraulics(None));
        assert_eq!(no_supply.len(), all.len() - 3);
        assert!(!no_supply.iter().any(|n| n.starts_with("margin")) && no_supply.contains(&"p1".to_string()));
        let paper = outputs(&Params::paper());
        assert_eq!(paper.len(), all.len() - 15);
        let t = table(FmuKind::Inverse, &with_hydraulics(Some(1e7)));
        let tail: Vec<&str> = t[t.len() - 19..].iter().map(|v| v.name.as_str()).collect();
        let h = rps3_model::HYDRAULIC_NAMES;
        assert_eq!(&tail[..3], &HYDRAULIC_PARAM_NAMES[..3]);
        assert_eq!(tail[3..15], h[..12]);
        assert_eq!(tail[15], HYDRAULIC_PARAM_NAMES[3]);
        assert_eq!(tail[16..], h[12..]);
        let t = table(FmuKind::Inverse, &with_hydraulics(None));
        assert_eq!(t.iter().filter(|v| matches!(v.role, Role::Hydraulic(_))).count(), 3);
        assert_eq!(t.iter().find(|v| v.name == "hydraulics.return_pressure").unwrap().start, Some(2e5));
    }

    /// A variable has the same value reference in every parameter set that has it, and the
    /// full table (the generated C tables' source) is every robot's table plus what it lacks.
    #[test]
    fn value_references_are_declared_once_for_every_parameter_set() {
        let sets = [Params::paper(), with_hydraulics(None), with_hydraulics(Some(1e7))];
        for kind in FmuKind::ALL {
            let full = full_table(kind, &Params::paper());
            for (i, (v, _)) in full.iter().enumerate() {
                assert_eq!(v.vr as usize, i, "{}", v.name);
            }
            for p in &sets {
                let t = table(kind, p);
                for v in &t {
                    let (f, presence) = full.iter().find(|(f, _)| f.name == v.name).expect("in the full table");
                    assert_eq!(f.vr, v.vr, "{kind:?} {}", v.name);
                    let has = match presence {
                        Presence::Always => true,
                        Presence::WithHydraulics => p.hydraulics().is_some(),
                        Presence::WithSupply => p.hydraulics().is_some_and(|h| h.supply_pressure.is_some()),
                    };
                    assert!(has, "{kind:?} {} is present without its condition {presence:?}", v.name);
                }
                let present = full
                    .iter()
                    .filter(|(_, pr)| match pr {
                        Presence::Always => true,
                        Presence::WithHydraulics => p.hydraulics().is_some(),
                        Presence::WithSupply => p.hydraulics().is_some_and(|h| h.supply_pressure.is_some()),
                    })
                    .count();
                assert_eq!(present, t.len(), "{kind:?}");
            }
        }
    }

    /// Name, unit and description of every registry variable are its registry row's, and
    /// every unit is declared.
    #[test]
    fn registry_variables_are_the_registry_rows() {
        let mut seen = 0;
        for kind in FmuKind::ALL {
            for v in table(kind, &with_hydraulics(Some(1e7))) {
                assert!(v.unit.is_none_or(|u| UNITS.iter().any(|(n, _)| *n == u)), "{}: unit {:?}", v.name, v.unit);
                let row = rps3_model::output(&v.name);
                let Some(o) = row else { continue };
                seen += 1;
                assert_eq!((v.unit, v.description.as_str()), (Some(o.unit), o.description), "{}", v.name);
                match v.role {
                    Role::Out(Output::Registry(def)) => assert_eq!(def, o),
                    Role::Force(i) => assert_eq!(force_of(o), Some(i)),
                    r => panic!("{} has role {r:?}", v.name),
                }
            }
        }
        assert_eq!(seen, rps3_model::OUTPUTS.len() + 12);
    }

    /// Dependencies follow the registry's `depends_on` and `depends_on_loads`: positions on
    /// q, rates on q and qd, forces on the whole motion and the wrench (inverse); in the
    /// forward FMU only qdd, on the forces and the wrench.
    #[test]
    fn dependencies_follow_depends_on() {
        let p = with_hydraulics(Some(1e7));
        let deps = |kind, name: &str| {
            let t = table(kind, &p);
            let v = t.iter().find(|v| v.name == name).unwrap();
            let Role::Out(out) = v.role else { panic!("{name} is not an output") };
            output_dependencies(kind, &t, out).into_iter().map(|i| t[i].name.clone()).collect::<Vec<_>>()
        };
        let loaded = [&STATE_NAMES[..], &WRENCH_NAMES].concat();
        assert_eq!(deps(FmuKind::Inverse, "L2"), STATE_NAMES[..3]);
        assert_eq!(deps(FmuKind::Inverse, "Ld3"), STATE_NAMES[..6]);
        assert_eq!(deps(FmuKind::Inverse, "Ldd1"), STATE_NAMES);
        assert_eq!(deps(FmuKind::Inverse, "yd"), STATE_NAMES[..6]);
        assert_eq!(deps(FmuKind::Inverse, "F1"), loaded);
        assert_eq!(deps(FmuKind::Inverse, "nR2x"), loaded);
        assert_eq!(deps(FmuKind::Inverse, "margin3"), loaded);
        assert_eq!(deps(FmuKind::Inverse, "Q2"), STATE_NAMES[..6]);
        assert_eq!(deps(FmuKind::Inverse, "detJA"), STATE_NAMES[..3]);
        assert_eq!(deps(FmuKind::Inverse, "traj_betad"), ["betad"]);
        // The forward FMU's knowns are its continuous states and its inputs.
        assert_eq!(deps(FmuKind::Forward, "Ld1"), STATE_NAMES[..6]);
        assert_eq!(deps(FmuKind::Forward, "L3"), STATE_NAMES[..3]);
        assert_eq!(deps(FmuKind::Forward, "betad"), ["betad"]);
        assert_eq!(deps(FmuKind::Forward, "der(beta)"), ["betad"]);
        let accel = [&["F1", "F2", "F3"][..], &STATE_NAMES[..6], &WRENCH_NAMES].concat();
        assert_eq!(deps(FmuKind::Forward, "gammadd"), accel);
        assert_eq!(deps(FmuKind::Forward, "der(zd)"), accel);
    }
}
