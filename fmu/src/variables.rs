//! The one table of variables of both FMUs. `modelDescription.xml`, `documentation/index.html`
//! and the value handling of the shared library are all derived from it, so the three can
//! never disagree.
//!
//! Value references are the positions in the table (0-based), and the table order is the
//! order of `ModelVariables` in the XML (whose 1-based indices `ModelStructure` uses).

use rps3_model::{
    PaperTrajectory, Params, LIMIT_NAMES, N_LIMITS, N_PARAMS, PARAM_NAMES, STATE_NAMES,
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
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum VarType {
    Real,
    Integer,
}

/// The meaning of a variable to the model code.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Role {
    /// Index into the flat parameter layout of `rps3_model::PARAM_NAMES`.
    Model(usize),
    /// Index into the flat limits layout of `rps3_model::LIMIT_NAMES` (MODEL.md section 14).
    Limit(usize),
    /// Inverse FMU: 1 = built-in paper trajectory, 0 = motion from the inputs.
    Trajectory,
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
    /// An output.
    Out(Output),
}

/// What an output shows.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Output {
    Force(usize),
    LegLen(usize),
    LegRate(usize),
    X,
    Y,
    DetJa,
    /// Forward FMU: index into `State::to_array` (q, qd, qdd).
    State(usize),
}

#[derive(Debug, Clone, PartialEq)]
pub struct Variable {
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
    ("rad", [0, 0, 0, 1]),
    ("rad/s", [0, 0, -1, 1]),
    ("rad/s2", [0, 0, -2, 1]),
    ("s", [0, 0, 1, 0]),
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

fn leg_outputs(v: &mut Vec<Variable>) {
    for i in 0..3 {
        v.push(real(
            format!("L{}", i + 1),
            Causality::Output,
            "m",
            format!("length of leg {}, joint centre to joint centre", i + 1),
            None,
            Role::Out(Output::LegLen(i)),
        ));
    }
    for i in 0..3 {
        v.push(real(
            format!("Ld{}", i + 1),
            Causality::Output,
            "m/s",
            format!("rate of change of the length of leg {}", i + 1),
            None,
            Role::Out(Output::LegRate(i)),
        ));
    }
    v.push(real(
        "x",
        Causality::Output,
        "m",
        "platform position x (follows from z, beta, gamma)".into(),
        None,
        Role::Out(Output::X),
    ));
    v.push(real(
        "y",
        Causality::Output,
        "m",
        "platform position y (follows from z, beta, gamma)".into(),
        None,
        Role::Out(Output::Y),
    ));
    v.push(real(
        "detJA",
        Causality::Output,
        "m2",
        "det JA; a state with det JA / det JA(home) < limits.det_ja_ratio is refused".into(),
        None,
        Role::Out(Output::DetJa),
    ));
}

/// The default start state of the forward FMU (and the default motion of the inverse FMU's
/// inputs): at rest at the home pose `limits.home` of `params`.
pub fn default_start_state(params: &Params) -> [f64; 6] {
    let h = params.limits().home;
    [h[0], h[1], h[2], 0.0, 0.0, 0.0]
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
                name: "trajectory".into(),
                var_type: VarType::Integer,
                causality: Causality::Parameter,
                unit: None,
                description: "motion source: 1 = the built-in paper trajectory paper.* (inputs ignored), 0 = the inputs z .. gammadd".into(),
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
            for i in 0..3 {
                v.push(real(
                    format!("F{}", i + 1),
                    Causality::Output,
                    "N",
                    format!(
                        "actuator force of leg {} along the leg, positive extends it",
                        i + 1
                    ),
                    None,
                    Role::Out(Output::Force(i)),
                ));
            }
            leg_outputs(&mut v);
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
            let hold = crate::model::holding_forces(params, &start);
            for (i, f) in hold.into_iter().enumerate() {
                v.push(real(
                    format!("F{}", i + 1),
                    Causality::Input,
                    "N",
                    format!(
                        "actuator force of leg {} along the leg, positive extends it",
                        i + 1
                    ),
                    Some(f),
                    Role::Force(i),
                ));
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
            leg_outputs(&mut v);
        }
    }
    v
}

/// Value references of the inputs an output depends on directly (its `dependencies`).
pub fn output_dependencies(kind: FmuKind, table: &[Variable], out: Output) -> Vec<usize> {
    let inputs = |pred: &dyn Fn(Role) -> bool| -> Vec<usize> {
        table
            .iter()
            .enumerate()
            .filter(|(_, v)| pred(v.role))
            .map(|(i, _)| i)
            .collect()
    };
    match kind {
        FmuKind::Inverse => {
            // Positions depend on q only, rates on q and qd, forces on everything.
            let order = match out {
                Output::LegLen(_) | Output::X | Output::Y | Output::DetJa => 1,
                Output::LegRate(_) => 2,
                Output::Force(_) | Output::State(_) => 3,
            };
            inputs(&|r| matches!(r, Role::Motion(i) if i < 3 * order))
        }
        FmuKind::Forward => match out {
            // qdd = M^-1 (F - h) feeds the forces through; everything else is the state.
            Output::State(i) if i >= 6 => inputs(&|r| matches!(r, Role::Force(_))),
            _ => Vec::new(),
        },
    }
}
