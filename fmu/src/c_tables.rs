//! The generated C tables of the C FMU runtime (`generated/c/rps3_fmu_tables.{h,c}`): the
//! variables of both FMUs with their declared value references, roles, presence and how
//! their start values are found; the FMI 2.0 state machines; the log categories; the flat
//! layouts' names and offsets. Everything here is read off the Rust tables
//! ([`crate::variables::full_table`], [`crate::state_machine::ALL_CALLS`],
//! [`crate::LOG_CATEGORIES`], rps3-model's layouts), so the C runtime cannot disagree with the
//! model description. `cargo xtask codegen` writes the files; `--check` fails when they are
//! stale.

use std::fmt::Write as _;

use rps3_model::{
    HydraulicOutput, InverseOutput, Params, LIMIT_NAMES, N_DESIGN_OUT, N_HYDRAULIC_OUT, N_INVERSE_OUT,
    N_LIMITS, N_PARAMS, N_REACTIONS, OUTPUTS, PARAM_NAMES, STATE_NAMES,
};

use crate::state_machine::{Interface, Mode, ALL_CALLS};
use crate::variables::{full_table, Causality, Output, Presence, Role, VarType, HYDRAULIC_PARAM_NAMES};
use crate::{FmuKind, LOG_CATEGORIES};

/// File names of the header and the source, in `generated/c/`.
pub const HEADER: &str = "rps3_fmu_tables.h";
pub const SOURCE: &str = "rps3_fmu_tables.c";

/// The most RK4 sub-steps one `fmi2DoStep` of the forward FMU may take (10 s of work at
/// about 1 µs each): a step that needs more is an error naming the settings.
pub const MAX_SUB_STEPS: f64 = 1e7;

/// The output slots: `DesignOutput::to_array`, then the motion `State::to_array`.
pub const N_OUTPUT_SLOTS: usize = N_DESIGN_OUT + 9;

/// The slot an output shows.
pub fn output_slot(o: Output) -> usize {
    match o {
        Output::Registry(def) => def.index,
        Output::State(i) => N_DESIGN_OUT + i,
    }
}

/// How the C runtime finds a variable's start value (`RPS3_START_*`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum StartKind {
    /// Outputs and locals; the String parameter starts as "".
    None,
    /// The constant in the table.
    Const(f64),
    /// The parameter set's value of the role (model parameter, limit, hydraulic parameter).
    Param,
    /// `limits.home[index]` for index < 3, else 0 (the start state, the motion inputs).
    Home,
    /// The holding force at the start state (the forward FMU's force inputs).
    Hold,
}

/// The start kind of a role.
pub fn start_kind(role: Role, start: Option<f64>) -> StartKind {
    match role {
        Role::Model(_) | Role::Limit(_) | Role::Hydraulic(_) => StartKind::Param,
        Role::StartState(_) | Role::Motion(_) => StartKind::Home,
        Role::Force(_) => StartKind::Hold,
        Role::Out(_) | Role::MotionFile => StartKind::None,
        Role::Trajectory | Role::Paper(_) | Role::IntegratorStep | Role::Wrench(_) => {
            StartKind::Const(start.expect("constant start values are in the table"))
        }
    }
}

/// `(RPS3_ROLE_*, index)` of a role.
fn role_code(role: Role) -> (&'static str, usize) {
    match role {
        Role::Model(i) => ("RPS3_ROLE_MODEL", i),
        Role::Limit(i) => ("RPS3_ROLE_LIMIT", i),
        Role::Trajectory => ("RPS3_ROLE_TRAJECTORY", 0),
        Role::MotionFile => ("RPS3_ROLE_MOTION_FILE", 0),
        Role::Paper(i) => ("RPS3_ROLE_PAPER", i),
        Role::StartState(i) => ("RPS3_ROLE_START_STATE", i),
        Role::IntegratorStep => ("RPS3_ROLE_INTEGRATOR_STEP", 0),
        Role::Motion(i) => ("RPS3_ROLE_MOTION", i),
        Role::Force(i) => ("RPS3_ROLE_FORCE", i),
        Role::Wrench(i) => ("RPS3_ROLE_WRENCH", i),
        Role::Hydraulic(i) => ("RPS3_ROLE_HYDRAULIC", i),
        Role::Out(o) => ("RPS3_ROLE_OUTPUT", output_slot(o)),
    }
}

fn mode_code(m: Mode) -> &'static str {
    match m {
        Mode::Instantiated => "RPS3_MODE_INSTANTIATED",
        Mode::InitializationMode => "RPS3_MODE_INITIALIZATION",
        Mode::StepComplete => "RPS3_MODE_STEP_COMPLETE",
        Mode::StepFailed => "RPS3_MODE_STEP_FAILED",
        Mode::StepCanceled => "RPS3_MODE_STEP_CANCELED",
        Mode::Terminated => "RPS3_MODE_TERMINATED",
        Mode::Error => "RPS3_MODE_ERROR",
        Mode::Fatal => "RPS3_MODE_FATAL",
        Mode::EventMode => "RPS3_MODE_EVENT",
        Mode::ContinuousTimeMode => "RPS3_MODE_CONTINUOUS_TIME",
    }
}

/// A C string literal of `s` (the names and messages are ASCII; anything else is escaped).
fn c_str(s: &str) -> String {
    let mut out = String::from("\"");
    for b in s.bytes() {
        match b {
            b'"' => out.push_str("\\\""),
            b'\\' => out.push_str("\\\\"),
            0x20..=0x7e => out.push(b as char),
            _ => {
                let _ = write!(out, "\\{b:03o}");
            }
        }
    }
    out.push('"');
    out
}

/// A C double literal that reads back to the same bits (shortest round trip, with a decimal
/// point or exponent so that it is a double).
fn c_double(x: f64) -> String {
    assert!(x.is_finite(), "constant start values are finite");
    let s = format!("{x:?}");
    if s.contains(['.', 'e', 'E']) {
        s
    } else {
        format!("{s}.0")
    }
}

const BANNER: &str = "/* Generated by `cargo xtask codegen` from the Rust tables of the rps3-fmu crate
 * (fmu/src/variables.rs, fmu/src/state_machine.rs, fmu/src/description.rs; see
 * fmu/src/c_tables.rs) and rps3-model's layouts. Do not edit: `cargo xtask codegen --check`
 * (and the test generated_fresh) fail when this file is stale. */
";

/// The variables of both kinds (their start values are those of the paper robot; only the
/// constant ones are emitted).
fn tables() -> [(FmuKind, Vec<(crate::variables::Variable, Presence)>); 2] {
    let p = Params::paper();
    FmuKind::ALL.map(|k| (k, full_table(k, &p)))
}

/// The header `generated/c/rps3_fmu_tables.h`.
pub fn header() -> String {
    let pos = InverseOutput::from_array(&std::array::from_fn(|i| i));
    let hyd = HydraulicOutput::from_array(&std::array::from_fn(|i| i));
    let vr_limit = tables().iter().map(|(_, t)| t.len()).max().expect("two tables");
    let mut h = String::new();
    h.push_str(BANNER);
    h.push_str("#ifndef RPS3_FMU_TABLES_H\n#define RPS3_FMU_TABLES_H\n\n#include <stddef.h>\n\n");
    h.push_str("/* Sizes of rps3-model's flat layouts. */\n");
    for (name, n) in [
        ("RPS3_N_PARAMS", N_PARAMS),
        ("RPS3_N_LIMITS", N_LIMITS),
        ("RPS3_N_HYDRAULIC_PARAMS", HYDRAULIC_PARAM_NAMES.len()),
        ("RPS3_N_INVERSE_OUT", N_INVERSE_OUT),
        ("RPS3_N_REACTIONS", N_REACTIONS),
        ("RPS3_N_HYDRAULIC_OUT", N_HYDRAULIC_OUT),
    ] {
        let _ = writeln!(h, "#define {name} {n}");
    }
    let _ = writeln!(
        h,
        "/* DesignOutput::to_array: InverseOutput, then Reactions, then HydraulicOutput. */\n#define RPS3_N_DESIGN_OUT {N_DESIGN_OUT}"
    );
    let _ = writeln!(
        h,
        "/* The output slots of an instance: DesignOutput::to_array, then the motion (q, qd, qdd). */\n#define RPS3_N_OUTPUT_SLOTS {N_OUTPUT_SLOTS}\n#define RPS3_SLOT_MOTION RPS3_N_DESIGN_OUT"
    );
    h.push_str("/* Offsets inside InverseOutput::to_array (slot = offset + component). */\n");
    for (name, i) in [
        ("FORCE", pos.force[0]),
        ("LEG_LEN", pos.leg_len[0]),
        ("LEG_RATE", pos.leg_rate[0]),
        ("LEG_ACC", pos.leg_acc[0]),
        ("X", pos.x),
        ("Y", pos.y),
        ("XD", pos.xd),
        ("YD", pos.yd),
        ("DET_JA", pos.det_ja),
    ] {
        let _ = writeln!(h, "#define RPS3_OUT_{name} {i}");
    }
    let _ = writeln!(
        h,
        "/* Offsets inside DesignOutput::to_array of the reactions and the hydraulic quantities. */\n#define RPS3_SLOT_REACTIONS {N_INVERSE_OUT}\n#define RPS3_SLOT_HYDRAULICS {}",
        N_INVERSE_OUT + N_REACTIONS
    );
    h.push_str("/* Inside HydraulicOutput::to_array. */\n");
    for (name, i) in [
        ("PRESSURE", hyd.pressure[0]),
        ("SIDE", hyd.side[0]),
        ("FLOW", hyd.flow[0]),
        ("POWER", hyd.power[0]),
        ("MARGIN", hyd.margin[0]),
    ] {
        let _ = writeln!(h, "#define RPS3_HYD_{name} {i}");
    }
    h.push_str(
        r#"
/* fmi2 variable types, causalities, roles (fmu/src/variables.rs `Role`), presence. */
enum { RPS3_REAL = 0, RPS3_INTEGER = 1, RPS3_STRING = 2 };
enum { RPS3_PARAMETER = 0, RPS3_INPUT = 1, RPS3_OUTPUT = 2, RPS3_LOCAL = 3 };
enum {
    RPS3_ROLE_MODEL = 0,         /* index: flat parameter (rps3_param_names) */
    RPS3_ROLE_LIMIT = 1,         /* index: flat limit (rps3_limit_names) */
    RPS3_ROLE_TRAJECTORY = 2,
    RPS3_ROLE_MOTION_FILE = 3,
    RPS3_ROLE_PAPER = 4,         /* index: z0, beta_amplitude, gamma_amplitude, omega */
    RPS3_ROLE_START_STATE = 5,   /* index: 0..6, (q, qd) */
    RPS3_ROLE_INTEGRATOR_STEP = 6,
    RPS3_ROLE_MOTION = 7,        /* index: 0..9, State::to_array */
    RPS3_ROLE_FORCE = 8,         /* index: F1..F3 */
    RPS3_ROLE_WRENCH = 9,        /* index: 0..3 force, 3..6 torque, frame B */
    RPS3_ROLE_HYDRAULIC = 10,    /* index: bore, rod, return pressure, supply pressure */
    RPS3_ROLE_OUTPUT = 11        /* index: the output slot (0 .. RPS3_N_OUTPUT_SLOTS) */
};
enum {
    RPS3_ALWAYS = 0,
    RPS3_WITH_HYDRAULICS = 1,    /* only when the robot has a [hydraulics] table */
    RPS3_WITH_SUPPLY = 2         /* only when that table has a supply pressure */
};
/* How a variable's start value is found. */
enum {
    RPS3_START_NONE = 0,         /* outputs and locals; String: "" */
    RPS3_START_CONST = 1,        /* the `start` field */
    RPS3_START_PARAM = 2,        /* the parameter set's value of the role's index */
    RPS3_START_HOME = 3,         /* index < 3: limits.home[index]; else 0 */
    RPS3_START_HOLD = 4          /* the holding force at the start state (forward FMU) */
};

typedef struct {
    unsigned int vr;             /* the declared value reference */
    const char *name;
    unsigned char type;
    unsigned char causality;
    unsigned char role;
    unsigned char presence;
    unsigned char start_kind;
    unsigned short index;
    double start;
} rps3_var;

/* Both tables in modelDescription order, with every variable any robot can have; the
 * variables a robot lacks (presence) are absent from its description. */
extern const rps3_var rps3_inverse_vars[];
extern const size_t rps3_inverse_n_vars;
extern const rps3_var rps3_forward_vars[];
extern const size_t rps3_forward_n_vars;
"#,
    );
    let _ = writeln!(h, "/* One more than the largest value reference of either table. */\n#define RPS3_VR_LIMIT {vr_limit}\n");
    h.push_str("/* Names of the output slots: the registry's, then the motion's (z .. gammadd). */\nextern const char *const rps3_slot_names[RPS3_N_OUTPUT_SLOTS];\n\n");
    h.push_str("/* The FMI 2.0 state machines (fmu/src/state_machine.rs): modes, and for every entry point\n * the modes that allow it (bit 1 << mode) and the interface it belongs to. */\nenum {\n");
    for m in Mode::ALL {
        let _ = writeln!(h, "    {} = {},", mode_code(m), m as u8);
    }
    let _ = writeln!(h, "    RPS3_N_MODES = {}\n}};", Mode::ALL.len());
    h.push_str("extern const char *const rps3_mode_names[RPS3_N_MODES];\n");
    h.push_str("enum { RPS3_BOTH = 0, RPS3_ONLY_CS = 1, RPS3_ONLY_ME = 2 };\n");
    h.push_str("typedef struct {\n    const char *name;            /* \"fmi2DoStep\" */\n    unsigned short allowed;      /* bit (1 << mode) */\n    unsigned char only;\n} rps3_call;\n");
    h.push_str("/* One entry per entry point. */\nenum {\n");
    for (id, _) in ALL_CALLS {
        let _ = writeln!(h, "    RPS3_CALL_{id},");
    }
    h.push_str("    RPS3_N_CALLS\n};\nextern const rps3_call rps3_calls[RPS3_N_CALLS];\n\n");
    h.push_str("/* Log categories (fmu/src/description.rs LOG_CATEGORIES), in this order. */\nenum { RPS3_LOG_ERROR = 0, RPS3_LOG_DISCARD = 1, RPS3_LOG_WARNING = 2, RPS3_LOG_CALLS = 3 };\n");
    let _ = writeln!(h, "#define RPS3_N_LOG_CATEGORIES {}", LOG_CATEGORIES.len());
    h.push_str("extern const char *const rps3_log_categories[RPS3_N_LOG_CATEGORIES];\n\n");
    h.push_str("/* The models, by kind. */\nenum { RPS3_KIND_INVERSE = 0, RPS3_KIND_FORWARD = 1 };\nextern const char *const rps3_model_identifiers[2];\n");
    h.push_str("/* The GUIDs of the paper robot's FMUs (rps3_fmu::guid(kind, &Params::paper())), by kind:\n * fmi2Instantiate without resources/model.txt tells the models apart by them (a GUID is a\n * hash of the model description, which the C runtime does not compute). */\nextern const char *const rps3_paper_guids[2];\n\n");
    h.push_str("/* Names of the flat layouts, for messages and the resource file. */\nextern const char *const rps3_param_names[RPS3_N_PARAMS];\nextern const char *const rps3_limit_names[RPS3_N_LIMITS];\nextern const char *const rps3_hydraulic_param_names[RPS3_N_HYDRAULIC_PARAMS];\n\n");
    let _ = writeln!(
        h,
        "/* The RK4 sub-step budget of one fmi2DoStep (10 s of work at about 1 us each). */\n#define RPS3_MAX_SUB_STEPS {}\n\n#endif",
        c_double(MAX_SUB_STEPS)
    );
    h
}

fn string_array(out: &mut String, decl: &str, items: impl IntoIterator<Item = String>) {
    let _ = writeln!(out, "{decl} = {{");
    for s in items {
        let _ = writeln!(out, "    {},", c_str(&s));
    }
    out.push_str("};\n\n");
}

/// The source `generated/c/rps3_fmu_tables.c`.
pub fn source() -> String {
    let mut c = String::new();
    c.push_str(BANNER);
    c.push_str("#include \"rps3_fmu_tables.h\"\n\n");
    for (kind, table) in tables() {
        let id = match kind {
            FmuKind::Inverse => "inverse",
            FmuKind::Forward => "forward",
        };
        let _ = writeln!(c, "/* {} */\nconst rps3_var rps3_{id}_vars[] = {{", kind.model_identifier());
        for (v, presence) in &table {
            let ty = match v.var_type {
                VarType::Real => "RPS3_REAL",
                VarType::Integer => "RPS3_INTEGER",
                VarType::String => "RPS3_STRING",
            };
            let causality = match v.causality {
                Causality::Parameter => "RPS3_PARAMETER",
                Causality::Input => "RPS3_INPUT",
                Causality::Output => "RPS3_OUTPUT",
                Causality::Local => "RPS3_LOCAL",
            };
            let presence = match presence {
                Presence::Always => "RPS3_ALWAYS",
                Presence::WithHydraulics => "RPS3_WITH_HYDRAULICS",
                Presence::WithSupply => "RPS3_WITH_SUPPLY",
            };
            let (kind_code, start) = match start_kind(v.role, v.start) {
                StartKind::None => ("RPS3_START_NONE", 0.0),
                StartKind::Const(x) => ("RPS3_START_CONST", x),
                StartKind::Param => ("RPS3_START_PARAM", 0.0),
                StartKind::Home => ("RPS3_START_HOME", 0.0),
                StartKind::Hold => ("RPS3_START_HOLD", 0.0),
            };
            let (role, index) = role_code(v.role);
            let _ = writeln!(
                c,
                "    {{{}, {}, {ty}, {causality}, {role}, {presence}, {kind_code}, {index}, {}}},",
                v.vr,
                c_str(&v.name),
                c_double(start)
            );
        }
        let _ = writeln!(c, "}};\nconst size_t rps3_{id}_n_vars = {};\n", table.len());
    }
    let mut slots: Vec<String> = vec![String::new(); N_OUTPUT_SLOTS];
    for o in OUTPUTS {
        slots[o.index] = o.name.to_string();
    }
    for (i, n) in STATE_NAMES.iter().enumerate() {
        slots[N_DESIGN_OUT + i] = n.to_string();
    }
    assert!(slots.iter().all(|s| !s.is_empty()), "every slot has a name");
    string_array(&mut c, "const char *const rps3_slot_names[RPS3_N_OUTPUT_SLOTS]", slots);
    string_array(&mut c, "const char *const rps3_mode_names[RPS3_N_MODES]", Mode::ALL.map(|m| m.name().to_string()));
    c.push_str("const rps3_call rps3_calls[RPS3_N_CALLS] = {\n");
    for (id, call) in ALL_CALLS {
        let only = match call.only {
            None => "RPS3_BOTH",
            Some(Interface::CoSimulation) => "RPS3_ONLY_CS",
            Some(Interface::ModelExchange) => "RPS3_ONLY_ME",
        };
        let _ = writeln!(c, "    /* RPS3_CALL_{id} */ {{{}, 0x{:04x}u, {only}}},", c_str(call.name), call.allowed_mask());
    }
    c.push_str("};\n\n");
    string_array(
        &mut c,
        "const char *const rps3_log_categories[RPS3_N_LOG_CATEGORIES]",
        LOG_CATEGORIES.map(|(n, _)| n.to_string()),
    );
    string_array(&mut c, "const char *const rps3_model_identifiers[2]", FmuKind::ALL.map(|k| k.model_identifier().to_string()));
    string_array(&mut c, "const char *const rps3_paper_guids[2]", FmuKind::ALL.map(|k| crate::guid(k, &Params::paper())));
    string_array(&mut c, "const char *const rps3_param_names[RPS3_N_PARAMS]", PARAM_NAMES.map(String::from));
    string_array(&mut c, "const char *const rps3_limit_names[RPS3_N_LIMITS]", LIMIT_NAMES.map(String::from));
    string_array(
        &mut c,
        "const char *const rps3_hydraulic_param_names[RPS3_N_HYDRAULIC_PARAMS]",
        HYDRAULIC_PARAM_NAMES.map(String::from),
    );
    c.truncate(c.trim_end().len());
    c.push('\n');
    c
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::variables::table;

    /// The start kinds give back the start values of the Rust table for several robots: the
    /// C runtime, which resolves them from its parameter set, starts where the model
    /// description says.
    #[test]
    fn start_kinds_resolve_to_the_tables_start_values() {
        let h2 = Params::parse(include_str!("../../params/h2.toml"), rps3_model::Format::Toml, "h2").unwrap();
        for p in [Params::paper(), h2] {
            let flat = p.to_array();
            let limits = p.limits_array();
            let home = p.limits().home;
            for kind in FmuKind::ALL {
                let t = table(kind, &p);
                let start = crate::variables::default_start_state(&p);
                let hold = crate::variables::holding_forces(&p, &start);
                for v in &t {
                    let want = v.start;
                    let got = match start_kind(v.role, v.start) {
                        StartKind::None => None,
                        StartKind::Const(x) => Some(x),
                        StartKind::Param => Some(match v.role {
                            Role::Model(i) => flat[i],
                            Role::Limit(i) => limits[i],
                            Role::Hydraulic(i) => {
                                let h = p.hydraulics().expect("present only with the table");
                                [Some(h.bore_diameter), Some(h.rod_diameter), Some(h.return_pressure), h.supply_pressure][i]
                                    .expect("present only with a supply pressure")
                            }
                            r => panic!("{r:?}"),
                        }),
                        StartKind::Home => Some(match v.role {
                            Role::StartState(i) | Role::Motion(i) if i < 3 => home[i],
                            _ => 0.0,
                        }),
                        StartKind::Hold => match v.role {
                            Role::Force(i) => Some(hold[i]),
                            r => panic!("{r:?}"),
                        },
                    };
                    assert_eq!(got.map(f64::to_bits), want.map(f64::to_bits), "{kind:?} {}", v.name);
                }
            }
        }
    }

    #[test]
    fn every_call_is_in_the_table_once() {
        let mut names: Vec<&str> = ALL_CALLS.iter().map(|(_, c)| c.name).collect();
        let n = names.len();
        names.sort();
        names.dedup();
        assert_eq!(names.len(), n);
        assert_eq!(n, 41, "the 44 exported functions less the three that take no instance");
    }

    #[test]
    fn literals_read_back() {
        assert_eq!(c_double(1.0), "1.0");
        assert_eq!(c_double(1e-3), "0.001");
        assert_eq!(c_double(1e7), "10000000.0");
        assert_eq!(c_str("a\"b\\c"), "\"a\\\"b\\\\c\"");
    }
}
