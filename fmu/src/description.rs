//! `modelDescription.xml`, `documentation/index.html` and `model.png`, all generated from the
//! variable table. The GUID is a hash of the description itself, so any change of a variable,
//! a unit, a bound or a start value gives a new GUID, and the shared library recomputes it at
//! instantiation to know which model (and which start values) the importer loaded.
//!
//! The metadata follows the Modelica Reference-FMUs: every Real variable has a `declaredType`
//! (one `SimpleType` per quantity and unit, with a display unit where one helps), `min` and
//! `max` where the validation has bounds, `nominal` where the magnitudes are far from 1,
//! `trajectory` is an `Enumeration`, both interfaces list their `SourceFiles`, and the
//! header carries author, copyright, license and a reproducible `generationDateAndTime`.
//!
//! The generation date is left out of the GUID: it is hashed as a placeholder like the GUID
//! itself, so two builds of the same model (another `SOURCE_DATE_EPOCH`, another day) give
//! the same GUID, and the shared library, which recomputes the GUID at instantiation without
//! knowing when the archive was made, agrees with every archive of its model.

use std::fmt::Write as _;

use rps3_model::{Params, PARAM_NAMES};
use sha2::{Digest, Sha256};

use crate::variables::{
    derivative_of, output_dependencies, table, Causality, Output, Role, VarType, Variable, UNITS,
};
use crate::FmuKind;

mod icon;
// Called by the packager (package.rs) for the archive's `model.png`.
#[allow(unused_imports)]
pub use icon::model_png;

/// Log categories offered to `fmi2SetDebugLogging`.
pub const LOG_CATEGORIES: [(&str, &str); 4] = [
    (
        "logStatusError",
        "errors (fmi2Error): illegal call sequences, bad arguments, invalid parameters, a refused start state (always reported)",
    ),
    (
        "logStatusDiscard",
        "refused states (fmi2Discard): a state outside the workspace limits (limits.*) or one that cannot be evaluated, with the limit, the value and the bound (always reported)",
    ),
    (
        "logStatusWarning",
        "warnings (fmi2Warning): e.g. unknown log categories in fmi2SetDebugLogging (always reported)",
    ),
    ("logCalls", "a trace of every FMI call with its arguments"),
];

const GUID_PLACEHOLDER: &str = "@GUID@";
const DATE_PLACEHOLDER: &str = "@GENERATION_DATE_AND_TIME@";
const COPYRIGHT_PLACEHOLDER: &str = "@COPYRIGHT@";

/// `author` of the model description (Cargo.toml has no `authors`).
pub const AUTHOR: &str = "the rpsgen developers";
/// `license`: the workspace's license (Cargo.toml `license`).
pub const LICENSE: &str = env!("CARGO_PKG_LICENSE");

/// The release date of every workspace version (the time of the first commit at that
/// version, UTC): `generationDateAndTime` when `SOURCE_DATE_EPOCH` is not set, so that an
/// archive built twice from the same sources is the same file. A version bump adds a row
/// (a test fails until it does).
const RELEASE_DATES: &[(&str, &str)] = &[("0.1.0", "2026-12-13T03:55:26Z")];

/// The release date of this workspace version (xs:dateTime, UTC).
fn release_date() -> &'static str {
    RELEASE_DATES
        .iter()
        .find(|(v, _)| *v == env!("CARGO_PKG_VERSION"))
        .or(RELEASE_DATES.last())
        .map_or("2026-12-13T03:55:26Z", |(_, d)| d)
}

/// `generationDateAndTime`: `SOURCE_DATE_EPOCH` (reproducible-builds.org: seconds since
/// 1970-01-01 UTC) when it is set to such a number, else the release date of this version.
/// Never the clock: the archive must not change from one build to the next.
pub fn generation_date_and_time() -> String {
    date_and_time_from(std::env::var("SOURCE_DATE_EPOCH").ok().as_deref())
}

/// [`generation_date_and_time`] for a given value of `SOURCE_DATE_EPOCH`; a value that is not
/// a number of seconds from 1970 to 9999 is ignored (the release date).
fn date_and_time_from(source_date_epoch: Option<&str>) -> String {
    source_date_epoch
        .and_then(|s| s.trim().parse::<i64>().ok())
        .and_then(utc_date_time)
        .unwrap_or_else(|| release_date().to_string())
}

/// Seconds since the Unix epoch as xs:dateTime in UTC (`2026-12-13T03:55:26Z`); `None`
/// before 1970 or after 9999. The civil date from the day count is H. Hinnant's algorithm
/// ("chrono-Compatible Low-Level Date Algorithms", `civil_from_days`).
fn utc_date_time(secs: i64) -> Option<String> {
    if !(0..=253_402_300_799).contains(&secs) {
        return None;
    }
    let (days, rem) = (secs / 86_400, secs % 86_400);
    let z = days + 719_468;
    let era = z / 146_097;
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let day = doy - (153 * mp + 2) / 5 + 1;
    let month = if mp < 10 { mp + 3 } else { mp - 9 };
    let year = yoe + era * 400 + i64::from(month <= 2);
    Some(format!(
        "{year:04}-{month:02}-{day:02}T{:02}:{:02}:{:02}Z",
        rem / 3600,
        rem / 60 % 60,
        rem % 60
    ))
}

/// `copyright`, for the year of the generation date.
fn copyright(date: &str) -> String {
    format!("Copyright (c) {} {AUTHOR}", &date[..4])
}

/// A `SimpleType` of `TypeDefinitions`: one per quantity and unit the variables use.
#[derive(Debug, PartialEq)]
pub struct RealType {
    /// The `SimpleType` name (no variable has it, as FMI 2.0 requires).
    pub name: &'static str,
    pub quantity: &'static str,
    /// Equal to the `unit` of every variable of this type.
    pub unit: &'static str,
    /// A `DisplayUnit` of `unit` (see [`DISPLAY_UNITS`]).
    pub display_unit: Option<&'static str>,
    /// The magnitude of the paper robot's values, where it is far from 1 (forces of about
    /// 1e4 N, hydraulic pressures of about 1e7 Pa, ...). Not on the quantities of the forward
    /// FMU's continuous states, whose nominal values are 1 (fmi2GetNominalsOfContinuousStates).
    pub nominal: Option<f64>,
    /// Bounds that hold by definition for every variable of the type.
    pub min: Option<f64>,
    pub max: Option<f64>,
    pub description: &'static str,
}

const fn ty(name: &'static str, unit: &'static str, display_unit: Option<&'static str>, description: &'static str) -> RealType {
    RealType { name, quantity: name, unit, display_unit, nominal: None, min: None, max: None, description }
}

const fn with_nominal(mut t: RealType, nominal: f64) -> RealType {
    t.nominal = Some(nominal);
    t
}

/// Every Real type, in the order of `TypeDefinitions` (a description lists the ones it uses).
pub const REAL_TYPES: &[RealType] = &[
    ty("Length", "m", Some("mm"), "lengths, positions and diameters"),
    ty("Angle", "rad", Some("deg"), "the platform angles beta, gamma"),
    ty("Velocity", "m/s", None, "linear velocities and leg rates"),
    ty("AngularVelocity", "rad/s", Some("deg/s"), "angular velocities and frequencies"),
    ty("Acceleration", "m/s2", None, "linear accelerations and gravity"),
    ty("AngularAcceleration", "rad/s2", Some("deg/s2"), "angular accelerations"),
    with_nominal(ty("Force", "N", Some("kN"), "forces: actuators, joint reactions, external loads"), 1e4),
    with_nominal(ty("Torque", "N.m", Some("kN.m"), "moments: joint reactions, external loads"), 1e3),
    ty("Mass", "kg", None, "masses"),
    ty("MomentOfInertia", "kg.m2", None, "moments and products of inertia"),
    with_nominal(ty("Pressure", "Pa", Some("bar"), "hydraulic pressures"), 1e7),
    with_nominal(ty("VolumeFlowRate", "m3/s", Some("l/min"), "hydraulic flows"), 1e-4),
    with_nominal(ty("Power", "W", Some("kW"), "mechanical power of the actuators"), 1e3),
    ty("Time", "s", None, "times and time steps"),
    ty("Area", "m2", None, "det JA (its dimension is an area: m2)"),
    ty("Ratio", "1", None, "dimensionless ratios"),
    RealType {
        min: Some(-1.0),
        max: Some(1.0),
        ..ty("ChamberSide", "1", None, "loaded chamber of a cylinder: +1 cap side, -1 rod side")
    },
];

/// The display units of `UnitDefinitions` (unit, display unit, factor): FMI 2.0 section
/// 2.2.2, `value(display unit) = factor * value(unit)` (no offsets here).
pub const DISPLAY_UNITS: &[(&str, &str, f64)] = &[
    ("m", "mm", 1e3),
    ("rad", "deg", 180.0 / std::f64::consts::PI),
    ("rad/s", "deg/s", 180.0 / std::f64::consts::PI),
    ("rad/s2", "deg/s2", 180.0 / std::f64::consts::PI),
    ("N", "kN", 1e-3),
    ("N.m", "kN.m", 1e-3),
    ("Pa", "bar", 1e-5),
    ("m3/s", "l/min", 6e4),
    ("W", "kW", 1e-3),
];

/// The `SimpleType` of a Real variable, from its unit (and, for the dimensionless ones, its
/// role); `None` for a unit without a type (a test keeps every variable typed).
pub fn real_type(v: &Variable) -> Option<&'static RealType> {
    let unit = v.unit?;
    let name = match (unit, v.role) {
        ("1", Role::Out(Output::Registry(o))) if o.name.starts_with("side") => "ChamberSide",
        ("1", _) => "Ratio",
        _ => return REAL_TYPES.iter().find(|t| t.unit == unit && t.name != "ChamberSide"),
    };
    REAL_TYPES.iter().find(|t| t.name == name)
}

/// The `SimpleType` of `trajectory`.
pub const TRAJECTORY_TYPE: &str = "TrajectorySource";
/// Its items (name, value, description): the values fmi2SetInteger / fmi2GetInteger use.
pub const TRAJECTORY_ITEMS: [(&str, i32, &str); 2] = [
    ("inputs", 0, "the motion from the inputs z .. gammadd"),
    ("builtin", 1, "the built-in trajectory: the motion file motion_file if one is given, else the paper trajectory paper.*"),
];

/// The bounds of a parameter that the validation enforces (rps3_model's validation rules,
/// the FMU's own checks), as FMI's inclusive `min` / `max` and as the rule itself (for the
/// documentation: validation is stricter where it says `> 0`). Relations between
/// parameters (rod < bore, axial inertia <= 2 x transverse, leg_length[1] < leg_length[2])
/// keep only the constant bound they imply.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bounds {
    pub min: Option<f64>,
    pub max: Option<f64>,
    pub rule: &'static str,
}

pub fn bounds(v: &Variable) -> Option<Bounds> {
    let b = |min: Option<f64>, max: Option<f64>, rule| Some(Bounds { min, max, rule });
    let non_negative = |rule| b(Some(0.0), None, rule);
    match v.role {
        Role::Model(i) => {
            let name = PARAM_NAMES[i];
            match name {
                "platform.mass" | "cylinder.mass" | "piston.mass" => non_negative("> 0"),
                "cylinder.com_from_base" | "piston.com_from_tip" => non_negative(">= 0"),
                "cylinder.inertia_transverse" | "piston.inertia_transverse" => non_negative(">= 0 and >= inertia_axial / 2"),
                "cylinder.inertia_axial" | "piston.inertia_axial" => non_negative(">= 0 and <= 2 x inertia_transverse"),
                // A positive definite inertia has positive diagonal elements.
                "platform.inertia[1,1]" | "platform.inertia[2,2]" | "platform.inertia[3,3]" => {
                    non_negative("> 0 (the inertia is positive definite and satisfies the triangle inequality)")
                }
                _ => None,
            }
        }
        Role::Limit(0) => non_negative("> 0"),
        Role::Limit(1) => non_negative("> limits.leg_length[1]"),
        Role::Limit(11) => b(Some(0.0), Some(1.0), "in (0, 1]"),
        Role::Hydraulic(0) => non_negative("> 0"),
        Role::Hydraulic(1) => non_negative("> 0 and < hydraulics.bore_diameter"),
        Role::Hydraulic(_) => non_negative(">= 0"),
        Role::IntegratorStep => non_negative("> 0"),
        _ => None,
    }
}

impl FmuKind {
    pub fn model_identifier(self) -> &'static str {
        match self {
            FmuKind::Inverse => "RPS3InverseDynamics",
            FmuKind::Forward => "RPS3ForwardDynamics",
        }
    }

    fn summary(self) -> &'static str {
        match self {
            FmuKind::Inverse => "3-RPS parallel robot (CFETR divertor maintenance platform): inverse dynamics, platform motion in, actuator forces out",
            FmuKind::Forward => "3-RPS parallel robot (CFETR divertor maintenance platform): forward dynamics, actuator forces in, platform motion out (RK4)",
        }
    }

    fn default_stop_time(self) -> f64 {
        match self {
            FmuKind::Inverse => 20.0,
            FmuKind::Forward => 5.0,
        }
    }
}

fn xml_escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// A start value as written in the XML: the shortest text that reads back as the same f64;
/// infinities (unbounded limits) in the spelling of xs:double, `INF` and `-INF`.
fn number(v: f64) -> String {
    match v {
        f64::INFINITY => "INF".into(),
        f64::NEG_INFINITY => "-INF".into(),
        _ => format!("{v:?}"),
    }
}

fn start_text(v: &Variable) -> Option<String> {
    match v.var_type {
        VarType::Real => v.start.map(number),
        VarType::Integer => v.start.map(|s| format!("{}", s as i64)),
        VarType::String => Some(String::new()),
    }
}

/// ` name="value"` for a present value.
fn attr(name: &str, value: Option<String>) -> String {
    value.map(|v| format!(r#" {name}="{}""#, xml_escape(&v))).unwrap_or_default()
}

/// The element of a variable inside its `ScalarVariable`.
fn type_element(kind: FmuKind, vars: &[Variable], v: &Variable) -> String {
    let start = attr("start", start_text(v));
    match v.var_type {
        VarType::Real => {
            let t = real_type(v);
            let b = bounds(v);
            let derivative = derivative_of(kind, vars, v).map(|s| (s + 1).to_string());
            format!(
                "<Real{}{start}{}{}{}{}/>",
                attr("declaredType", t.map(|t| t.name.to_string())),
                attr("unit", v.unit.map(str::to_string)),
                attr("min", b.and_then(|b| b.min).map(number)),
                attr("max", b.and_then(|b| b.max).map(number)),
                attr("derivative", derivative),
            )
        }
        VarType::Integer if v.role == Role::Trajectory => {
            format!(r#"<Enumeration declaredType="{TRAJECTORY_TYPE}"{start}/>"#)
        }
        VarType::Integer => format!("<Integer{start}/>"),
        VarType::String => format!("<String{start}/>"),
    }
}

/// The `TypeDefinitions` the variables use, in the order of [`REAL_TYPES`] (the trajectory
/// enumeration last).
fn type_definitions(vars: &[Variable]) -> String {
    let mut x = String::new();
    for t in REAL_TYPES {
        if !vars.iter().any(|v| v.var_type == VarType::Real && real_type(v) == Some(t)) {
            continue;
        }
        let _ = writeln!(
            x,
            r#"    <SimpleType name="{}" description="{}"><Real quantity="{}" unit="{}"{}{}{}{}/></SimpleType>"#,
            t.name,
            xml_escape(t.description),
            t.quantity,
            xml_escape(t.unit),
            attr("displayUnit", t.display_unit.map(str::to_string)),
            attr("nominal", t.nominal.map(number)),
            attr("min", t.min.map(number)),
            attr("max", t.max.map(number)),
        );
    }
    if vars.iter().any(|v| v.role == Role::Trajectory) {
        let _ = writeln!(
            x,
            r#"    <SimpleType name="{TRAJECTORY_TYPE}" description="motion source of the inverse FMU"><Enumeration>"#
        );
        for (name, value, what) in TRAJECTORY_ITEMS {
            let _ = writeln!(
                x,
                r#"      <Item name="{name}" value="{value}" description="{}"/>"#,
                xml_escape(what)
            );
        }
        let _ = writeln!(x, "    </Enumeration></SimpleType>");
    }
    x
}

/// `<SourceFiles>` of both interfaces: the C runtime shipped in `sources/`.
fn source_files() -> String {
    let mut x = String::from("    <SourceFiles>\n");
    for f in crate::sources::C_FILES {
        let _ = writeln!(x, r#"      <File name="{f}"/>"#);
    }
    x.push_str("    </SourceFiles>\n");
    x
}

fn description_with_placeholder(kind: FmuKind, vars: &[Variable]) -> String {
    let mut x = String::new();
    let id = kind.model_identifier();
    let can_interpolate = matches!(kind, FmuKind::Forward);
    let version = env!("CARGO_PKG_VERSION");
    let _ = writeln!(x, r#"<?xml version="1.0" encoding="UTF-8"?>"#);
    let _ = writeln!(
        x,
        "<!-- generated by rps3-fmu (rps3_fmu::model_description); do not edit -->"
    );
    let _ = writeln!(
        x,
        r#"<fmiModelDescription fmiVersion="2.0" modelName="{id}" guid="{GUID_PLACEHOLDER}" description="{}" author="{}" version="{version}" copyright="{}" license="{}" generationTool="rpsgen {version} (rps3-fmu)" generationDateAndTime="{DATE_PLACEHOLDER}" variableNamingConvention="structured" numberOfEventIndicators="0">"#,
        xml_escape(kind.summary()),
        xml_escape(AUTHOR),
        // The copyright year is the generation year, a placeholder too (see the module
        // documentation).
        COPYRIGHT_PLACEHOLDER,
        xml_escape(LICENSE),
    );
    let _ = writeln!(
        x,
        r#"  <CoSimulation modelIdentifier="{id}" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="{can_interpolate}" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="true">"#
    );
    x.push_str(&source_files());
    let _ = writeln!(x, "  </CoSimulation>");
    let _ = writeln!(
        x,
        r#"  <ModelExchange modelIdentifier="{id}" needsExecutionTool="false" completedIntegratorStepNotNeeded="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="true">"#
    );
    x.push_str(&source_files());
    let _ = writeln!(x, "  </ModelExchange>");
    let _ = writeln!(x, "  <UnitDefinitions>");
    for (name, [kg, m, s, rad]) in UNITS {
        let mut base = String::new();
        for (label, e) in [("kg", kg), ("m", m), ("s", s), ("rad", rad)] {
            if *e != 0 {
                let _ = write!(base, r#" {label}="{e}""#);
            }
        }
        let display: String = DISPLAY_UNITS
            .iter()
            .filter(|(unit, _, _)| unit == name)
            .map(|(_, d, factor)| format!(r#"<DisplayUnit name="{}" factor="{}"/>"#, xml_escape(d), number(*factor)))
            .collect();
        let _ = writeln!(
            x,
            r#"    <Unit name="{}"><BaseUnit{base}/>{display}</Unit>"#,
            xml_escape(name)
        );
    }
    let _ = writeln!(x, "  </UnitDefinitions>");
    let _ = writeln!(x, "  <TypeDefinitions>");
    x.push_str(&type_definitions(vars));
    let _ = writeln!(x, "  </TypeDefinitions>");
    let _ = writeln!(x, "  <LogCategories>");
    for (name, what) in LOG_CATEGORIES {
        let _ = writeln!(
            x,
            r#"    <Category name="{name}" description="{}"/>"#,
            xml_escape(what)
        );
    }
    let _ = writeln!(x, "  </LogCategories>");
    let _ = writeln!(
        x,
        r#"  <DefaultExperiment startTime="0.0" stopTime="{}" stepSize="0.01"/>"#,
        number(kind.default_stop_time())
    );
    let _ = writeln!(x, "  <ModelVariables>");
    for (index, v) in vars.iter().enumerate() {
        let (causality, variability, initial) = match v.causality {
            Causality::Parameter => ("parameter", "fixed", r#" initial="exact""#),
            Causality::Input => ("input", "continuous", ""),
            Causality::Output => ("output", "continuous", r#" initial="calculated""#),
            Causality::Local => ("local", "continuous", r#" initial="calculated""#),
        };
        let variability = if v.var_type != VarType::Real {
            "fixed"
        } else {
            variability
        };
        let _ = writeln!(x, r#"    <!-- index {} -->"#, index + 1);
        let _ = writeln!(
            x,
            r#"    <ScalarVariable name="{}" valueReference="{}" description="{}" causality="{causality}" variability="{variability}"{initial}>"#,
            xml_escape(&v.name),
            v.vr,
            xml_escape(&v.description)
        );
        let _ = writeln!(x, "      {}", type_element(kind, vars, v));
        let _ = writeln!(x, "    </ScalarVariable>");
    }
    let _ = writeln!(x, "  </ModelVariables>");
    let _ = writeln!(x, "  <ModelStructure>");
    let _ = writeln!(x, "    <Outputs>");
    let unknown = |x: &mut String, index: usize, v: &Variable| {
        if let Role::Out(out) = v.role {
            let deps = output_dependencies(kind, vars, out);
            let idx: Vec<String> = deps.iter().map(|d| (d + 1).to_string()).collect();
            let kinds: Vec<&str> = deps.iter().map(|_| "dependent").collect();
            let _ = writeln!(
                x,
                r#"      <Unknown index="{}" dependencies="{}" dependenciesKind="{}"/>"#,
                index + 1,
                idx.join(" "),
                kinds.join(" ")
            );
        }
    };
    for (index, v) in vars.iter().enumerate() {
        if v.causality == Causality::Output {
            unknown(&mut x, index, v);
        }
    }
    let _ = writeln!(x, "    </Outputs>");
    // Model Exchange: the state derivatives, in the order of the continuous states.
    if vars.iter().any(|v| derivative_of(kind, vars, v).is_some()) {
        let _ = writeln!(x, "    <Derivatives>");
        for (index, v) in vars.iter().enumerate() {
            if derivative_of(kind, vars, v).is_some() {
                unknown(&mut x, index, v);
            }
        }
        let _ = writeln!(x, "    </Derivatives>");
    }
    // Every output is calculated during initialization; without a `dependencies` attribute
    // an initial unknown depends on all inputs and exact parameters, which is the truth.
    let _ = writeln!(x, "    <InitialUnknowns>");
    for (index, v) in vars.iter().enumerate() {
        if matches!(v.causality, Causality::Output | Causality::Local) {
            let _ = writeln!(x, r#"      <Unknown index="{}"/>"#, index + 1);
        }
    }
    let _ = writeln!(x, "    </InitialUnknowns>");
    let _ = writeln!(x, "  </ModelStructure>");
    let _ = writeln!(x, "</fmiModelDescription>");
    x
}

fn guid_of(text: &str) -> String {
    let h = Sha256::digest(text.as_bytes());
    let hex: String = h.iter().take(16).map(|b| format!("{b:02x}")).collect();
    format!(
        "{{{}-{}-{}-{}-{}}}",
        &hex[0..8],
        &hex[8..12],
        &hex[12..16],
        &hex[16..20],
        &hex[20..32]
    )
}

/// The GUID of the FMU of `kind` whose start values come from `params`.
pub fn guid(kind: FmuKind, params: &Params) -> String {
    guid_of(&description_with_placeholder(kind, &table(kind, params)))
}

/// The complete `modelDescription.xml` of the FMU of `kind` with start values from `params`,
/// generated at [`generation_date_and_time`].
pub fn model_description(kind: FmuKind, params: &Params) -> String {
    model_description_at(kind, params, &generation_date_and_time())
}

/// [`model_description`] with the generation date `date` (xs:dateTime); the GUID does not
/// depend on it.
fn model_description_at(kind: FmuKind, params: &Params, date: &str) -> String {
    let text = description_with_placeholder(kind, &table(kind, params));
    let guid = guid_of(&text);
    text.replacen(GUID_PLACEHOLDER, &guid, 1)
        .replacen(DATE_PLACEHOLDER, date, 1)
        .replacen(COPYRIGHT_PLACEHOLDER, &xml_escape(&copyright(date)), 1)
}

/// `documentation/index.html`: what the FMU computes and its variables.
pub fn documentation(kind: FmuKind, params: &Params) -> String {
    let vars = table(kind, params);
    let mut h = String::new();
    let id = kind.model_identifier();
    let _ = writeln!(
        h,
        "<!DOCTYPE html>\n<!-- generated by rps3-fmu (rps3_fmu::documentation); do not edit -->"
    );
    let _ = writeln!(
        h,
        "<html><head><meta charset=\"utf-8\"><title>{id}</title></head><body>"
    );
    let _ = writeln!(h, "<h1>{id}</h1>\n<p>{}.</p>", xml_escape(kind.summary()));
    let _ = writeln!(
        h,
        "<p>GUID {}. FMI 2.0 co-simulation and Model Exchange (one shared library). Generated by rpsgen {}. Author: {}; license: {}.</p>",
        guid(kind, params),
        env!("CARGO_PKG_VERSION"),
        xml_escape(AUTHOR),
        xml_escape(LICENSE)
    );
    let behaviour = match kind {
        FmuKind::Inverse => "With trajectory = 1 (the default) the outputs follow the built-in trajectory at the current time: the motion file motion_file when one is given (a String parameter: a file name in the FMU's resources folder, such as the example lift.toml shipped there, or an absolute path; TOML waypoints t, z, beta, gamma joined by rest-to-rest quintic, cubic or trapezoid moves, the format of rpsgen solve --motion; its times are simulation times, and before the first and after the last waypoint the platform rests there; it is read when initialization ends, and a file that cannot be read or parsed, or a waypoint outside the workspace limits, is an error naming the file and the problem; an FMU state carries the motion read, so it restores without the file), otherwise the paper trajectory z = paper.z0, beta = paper.beta_amplitude sin(paper.omega t), gamma = paper.gamma_amplitude cos(paper.omega t); with trajectory = 0 they are computed from the current inputs (direct feedthrough; the inputs start at rest at the home pose limits.home). Parameters are validated when initialization ends; an invalid set is an error whose log message names the parameter.",
        FmuKind::Forward => "fmi2DoStep integrates (q, qd) with fixed-step RK4 (step integrator_step, the last sub-step shortened to land on the communication point), qdd = M^-1 (F - h). Input derivatives of order 1 and 2 set with fmi2SetRealInputDerivatives extrapolate the forces within the next step (they are cleared after it). The default start state is the home pose limits.home at rest, and the force inputs start at the forces that hold it there (the inverse dynamics of that state, computed for this robot when the FMU was built), so the default experiment (0 to 5 s) stays at rest. Driven by forces alone the robot is open-loop unstable (MODEL.md section 13): the linearization of the force-driven dynamics has eigenvalues with positive real part, up to about +2.2 1/s at the paper pose, so any deviation from a held pose grows by about a factor of 9 per second; for more than a few seconds, close the loop (a controller, a hydraulic model) around this FMU.",
    };
    let workspace = "Workspace limits (MODEL.md section 14), parameters like the others (limits.leg_length[1..2], limits.z[1..2], limits.beta[1..2], limits.gamma[1..2], limits.home[1..3], limits.det_ja_ratio; start values: this robot's [limits] table with its defaults, an unbounded coordinate range is -INF .. INF): every evaluated state is checked, and one outside is refused, naming the limit, the value and the bound in the log (category logStatusDiscard). A leg length outside limits.leg_length, a coordinate outside its range, or det JA / det JA(home) below limits.det_ja_ratio (a near-singular pose; a negative ratio is the other assembly branch) is refused. fmi2DoStep then returns fmi2Discard: the FMU keeps the time and state of the communication point the step started from (fmi2GetRealStatus(fmi2LastSuccessfulTime)), goes to StepFailed and reports fmi2GetBooleanStatus(fmi2Terminated) = fmi2True; a master that saved an FMU state (fmi2GetFMUstate) can restore it with fmi2SetFMUstate and go on with other inputs. The forward FMU checks every RK4 stage state and the state each step ends in (so a sign change of det JA between two checked states is refused too). fmi2GetReal of outputs whose state is refused returns fmi2Discard and delivers the outputs' last valid values, never values of the refused state. fmi2Error is reserved for what breaks the instance: illegal call sequences, bad arguments, invalid parameters, a start state outside the workspace. Unknown log categories in fmi2SetDebugLogging are a warning (fmi2Warning); the known ones are set.";
    let outputs = match kind {
        FmuKind::Inverse => "Outputs (units and frames in the table below): the actuator forces F1..F3 (N, along each leg, positive extends it), the leg lengths L1..L3 (m, pin to pin) with their rates Ld1..Ld3 (m/s) and accelerations Ldd1..Ldd3 (m/s2), the platform position x, y (m) and velocity xd, yd (m/s) in frame A, det JA (m2); traj_z .. traj_gammadd, the motion the outputs were computed for (the built-in trajectory, or the inputs; m, rad and their rates); the joint reactions of MODEL.md section 11, all in frame A: fS1x..fS3z (N), the force of the platform on piston i at its spherical joint b_i (the platform receives the opposite), fR1x..fR3z (N) and nR1x..nR3z (N.m, about the revolute joint a_i, with no component along the joint's axis), the force and moment of the base on cylinder i at its revolute joint; and, only for a robot whose parameter file has a [hydraulics] table, the hydraulic quantities of MODEL.md section 12 (parameters hydraulics.bore_diameter, hydraulics.rod_diameter in m, hydraulics.return_pressure in Pa, and hydraulics.supply_pressure in Pa when the table has one): load pressure p1..p3 (Pa) of the loaded chamber side1..side3 (+1 cap, -1 rod), flow Q1..Q3 (m3/s), mechanical power P1..P3 (W), and with a supply pressure the margins margin1..margin3 (Pa). The reactions and the hydraulic quantities come from the same evaluation as the forces (one kernel) and obey the same workspace checks.",
        FmuKind::Forward => "Outputs: the state z, beta, gamma (m, rad) and its rates, the accelerations zdd, betadd, gammadd of the forward dynamics, and the leg kinematics L1..L3 (m), Ld1..Ld3 (m/s), x, y (m), det JA (m2) of the state.",
    };
    let forces = match kind {
        FmuKind::Inverse => "The driving forces F1..F3 already include the legs' own inertia and weight (cylinder and piston masses and inertias are part of the model, MODEL.md section 5): they are the axial forces the actuators must exert, so a hydraulic model fed with them (or with p1..p3) must not add the legs' inertia or weight again.",
        FmuKind::Forward => "The force inputs F1..F3 are the total axial actuator forces; the model already accounts for the legs' own inertia and weight (cylinder and piston, MODEL.md section 5), so a hydraulic actuator model driving these inputs must deliver the net force of its pressures and must not add the legs' inertia or weight again.",
    };
    let wrench = "External wrench inputs F_ext_x, F_ext_y, F_ext_z (N) and N_ext_x, N_ext_y, N_ext_z (N.m, about the platform's centre of mass), all in frame B (the platform frame), default 0: they are added to the parameters platform.external_force[1..3] and platform.external_torque[1..3], so a disturbance can be injected during a run (setting an input to u is the same as adding u to the parameter). They affect the forces, the reactions and the hydraulic quantities (inverse FMU) and the accelerations (forward FMU), as ModelStructure declares.";
    let _ = writeln!(h, "<p>{}</p>", xml_escape(behaviour));
    let _ = writeln!(h, "<p>{}</p>", xml_escape(outputs));
    let _ = writeln!(h, "<p>{}</p>", xml_escape(forces));
    let _ = writeln!(h, "<p>{}</p>", xml_escape(wrench));
    let derivatives = match kind {
        FmuKind::Inverse => "Directional derivatives (fmi2GetDirectionalDerivative; exact, MODEL.md section 13, no finite differences): the unknowns are outputs and the knowns inputs, at the current time, state and inputs (in initialization mode too; derivatives with respect to parameters are not provided). Every output has a derivative with respect to every input: one call evaluates the generated design tangent kernel, the symbolic directional derivative of the forces, the leg kinematics, x, y and their rates, det JA and the joint reactions along the seed direction of the motion inputs and the external wrench; traj_* is its own input (1); the hydraulic quantities follow by the chain rule on the branch their values use (F >= 0: cap side; Ld >= 0), side1..3: 0. With trajectory = 1 no output depends on the motion inputs: those derivatives are 0. Every pair that ModelStructure does not list is zero. A state outside the workspace is refused with fmi2Discard.",
        FmuKind::Forward => "Directional derivatives (fmi2GetDirectionalDerivative; exact, MODEL.md section 13, no finite differences): the unknowns are outputs and the knowns inputs (in Model Exchange also the continuous states), at the current time, state and inputs (in initialization mode too; derivatives with respect to parameters are not provided). One call evaluates the generated forward tangent kernel, the symbolic directional derivative of qdd = M^-1 (F - h) and of the leg kinematics along the seed direction of the states, the forces F1..F3 and the wrench inputs F_ext_x .. N_ext_z: zdd, betadd, gammadd with respect to the forces is M^-1, with respect to the wrench -M^-1 G; no other output depends on an input (0). A state outside the workspace is refused with fmi2Discard.",
    };
    let exchange = match kind {
        FmuKind::Inverse => "Model Exchange: no continuous states (algebraic): the outputs are those of the current time (fmi2SetTime: the built-in trajectory or motion file at that time) and inputs; no event indicators, no time events. A motion outside the workspace makes fmi2GetReal return fmi2Discard, and fmi2CompletedIntegratorStep return fmi2Warning with terminateSimulation = fmi2True, the reason logged.",
        FmuKind::Forward => "Model Exchange: the continuous states are z, beta, gamma, zd, betad, gammad (the outputs of those names; start values z_start .. gammad_start), their derivatives der(z) .. der(gammad) (local variables) are (zd, betad, gammad, zdd, betadd, gammadd) of the forward dynamics with the current inputs (input derivatives and integrator_step are co-simulation's only); no event indicators, no time events; nominal values 1. A state outside the workspace (or one that cannot be evaluated) makes fmi2GetDerivatives return fmi2Discard naming the limit (FMI 2.0 section 2.1.3: the integrator should retry with a smaller step), and an accepted integrator step in such a state makes fmi2CompletedIntegratorStep return fmi2Warning with terminateSimulation = fmi2True. Directional derivatives with respect to the states: the state outputs and der(z .. gammad) are [0 I; A], and every leg output (L1..L3, Ld1..Ld3, x, y, det JA) has its exact derivative with respect to every state.",
    };
    let _ = writeln!(h, "<p>{}</p>", xml_escape(workspace));
    let _ = writeln!(h, "<p>{}</p>", xml_escape(derivatives));
    let _ = writeln!(h, "<p>{}</p>", xml_escape(exchange));
    h.push_str(&conventions(kind));
    h.push_str(&metadata_notes());
    let _ = writeln!(h, "<h2>Variables</h2>\n<table border=\"1\">\n<tr><th>valueReference</th><th>name</th><th>causality</th><th>type</th><th>quantity</th><th>unit</th><th>display unit</th><th>start</th><th>bounds (validation)</th><th>description</th></tr>");
    for v in &vars {
        let causality = match v.causality {
            Causality::Parameter => "parameter",
            Causality::Input => "input",
            Causality::Output => "output",
            Causality::Local => "local",
        };
        let t = real_type(v).filter(|_| v.var_type == VarType::Real);
        let ty = match v.var_type {
            VarType::Real => "Real",
            VarType::Integer if v.role == Role::Trajectory => "Enumeration",
            VarType::Integer => "Integer",
            VarType::String => "String",
        };
        let quantity = match (t, v.role) {
            (Some(t), _) => t.quantity,
            (None, Role::Trajectory) => TRAJECTORY_TYPE,
            _ => "",
        };
        let start = match (v.role, start_text(v)) {
            (Role::Trajectory, Some(s)) => {
                let item = TRAJECTORY_ITEMS.iter().find(|(_, value, _)| value.to_string() == s);
                item.map_or(s.clone(), |(name, _, _)| format!("{s} ({name})"))
            }
            (_, s) => s.unwrap_or_default(),
        };
        let rule = match (v.role, bounds(v), t.and_then(|t| t.min.zip(t.max))) {
            (Role::Trajectory, _, _) => "0 or 1".to_string(),
            (_, Some(b), _) => b.rule.to_string(),
            (_, None, Some((lo, hi))) => format!("{lo} or {hi}"),
            _ => String::new(),
        };
        let _ = writeln!(
            h,
            "<tr><td>{}</td><td>{}</td><td>{causality}</td><td>{ty}</td><td>{quantity}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>",
            v.vr,
            xml_escape(&v.name),
            xml_escape(v.unit.unwrap_or("")),
            xml_escape(t.and_then(|t| t.display_unit).unwrap_or("")),
            xml_escape(&start),
            xml_escape(&rule),
            xml_escape(&v.description)
        );
    }
    let _ = writeln!(h, "</table>\n</body></html>");
    h
}

/// The frames, angles, units and sign conventions of MODEL.md sections 1 and 2, for
/// `documentation/index.html`.
fn conventions(kind: FmuKind) -> String {
    let mut h = String::from("<h2>Frames, coordinates and sign conventions (MODEL.md sections 1, 2, 6, 11)</h2>\n<ul>\n");
    let mut item = |text: &str| {
        let _ = writeln!(h, "<li>{}</li>", xml_escape(text));
    };
    item("Frame A is fixed at the centre of the base, its z axis up. Frame B is fixed to the moving platform, its origin at the platform's centre of mass. Gravity (parameters gravity[1..3]) is given in frame A; the default is (0, 0, -9.81) m/s2.");
    item("Coordinates q = (z, beta, gamma): z (m) is the height of the origin of B (the platform's centre of mass) along the z axis of A; beta (rad) is the tilt about the y axis, gamma (rad) the tilt about the x axis. zd, betad, gammad and zdd, betadd, gammadd are their first and second time derivatives. The position x, y of the platform follows from q (outputs x, y, in frame A).");
    item("Orientation: Z-Y-X Euler angles, R = Rz(alpha) Ry(beta) Rx(gamma), which maps coordinates in B to coordinates in A (r_A = R r_B): the rotations in this order about the moving axes, first alpha about z, then beta about the new y, then gamma about the newest x (equivalently: gamma about the fixed x axis of A first, then beta about the fixed y axis, then alpha about the fixed z axis). The leg geometry forces alpha = 0 identically, so R = Ry(beta) Rx(gamma) = [[cos beta, sin beta sin gamma, sin beta cos gamma], [0, cos gamma, -sin gamma], [-sin beta, cos beta sin gamma, cos beta cos gamma]]. The platform's angular velocity in A is w_B = (cos beta gammad, betad, -sin beta gammad).");
    item("Leg i (i = 1, 2, 3): a revolute joint at the base point a_i (parameters leg[i].base[1..3], in frame A), a prismatic actuator (a cylinder with its piston), a spherical joint at the platform point b_i (parameters leg[i].platform[1..3], in frame B). The revolute joint of leg 1 turns about the x axis of A, those of legs 2 and 3 about its y axis. L1..L3 are the pin-to-pin lengths |b_i - a_i| (m).");
    item("Units: SI throughout (m, rad, s, kg, N, N.m, Pa, m3/s, W), as the unit of every variable says; the display units (mm, deg, deg/s, kN, bar, l/min, kW) of the TypeDefinitions are for display only: every value set or got through the FMI functions is in the SI unit.");
    item("Actuator forces F1..F3 (N) act along the unit leg direction s_i = (b_i - a_i) / L_i on the piston: positive pushes, that is, extends the leg (the leg carries compression); negative pulls (tension). With F1..F3 the leg rates Ld1..Ld3 are positive when the leg extends, so the power P_i = F_i Ld_i is positive when the actuator drives the load.");
    if kind == FmuKind::Inverse {
        item("Joint reactions (frame A): fS1x..fS3z is the force of the platform on piston i at its spherical joint b_i (the platform receives the opposite); fR1x..fR3z and nR1x..nR3z are the force and the moment (about a_i) of the base on cylinder i at its revolute joint. Hydraulics (only with a [hydraulics] table): side_i = +1 when the cap chamber carries the load (F_i >= 0), -1 the rod chamber; p_i is that chamber's load pressure; flows Q_i into the cylinder are >= 0.");
    }
    item("External loads: platform.external_force and platform.external_torque, and the inputs F_ext_x .. N_ext_z added to them, are given in frame B and act at the platform's centre of mass.");
    h.push_str("</ul>\n");
    h
}

/// What the model description's metadata means, for `documentation/index.html`.
fn metadata_notes() -> String {
    let mut h = String::from("<h2>Model description metadata</h2>\n<ul>\n");
    let mut item = |text: String| {
        let _ = writeln!(h, "<li>{}</li>", xml_escape(&text));
    };
    item("Every Real variable has a declaredType, one SimpleType per quantity and unit (Length m, Angle rad, Force N, Pressure Pa, ...), with a display unit where one helps; the variable's own unit attribute is the same unit.".into());
    item("min and max are the bounds the validation enforces (FMI's bounds are inclusive; the validation is stricter where the table's bounds column says > 0, and relations between parameters, such as rod diameter < bore diameter, are checked when initialization ends). A value inside min and max can still be refused by those rules; one outside them always is.".into());
    item(format!(
        "nominal values: {} (the paper robot's magnitudes), 1 for everything else, the forward FMU's continuous states included.",
        REAL_TYPES
            .iter()
            .filter_map(|t| t.nominal.map(|n| format!("{} {} {}", t.quantity, number(n), t.unit)))
            .collect::<Vec<_>>()
            .join(", ")
    ));
    item("trajectory is an Enumeration (TrajectorySource: 0 inputs, 1 builtin), set and read with fmi2SetInteger and fmi2GetInteger as FMI 2.0 prescribes for enumerations.".into());
    item("generationDateAndTime is SOURCE_DATE_EPOCH when the archive was built with it set, else the release date of this version, never the build's clock, so that the same sources give the same archive. The GUID is a hash of the model description without its generation date (and copyright year): identical models have identical GUIDs whenever they were built.".into());
    item(format!(
        "Source code: the C runtime in sources/ ({}), listed as SourceFiles of both interfaces.",
        crate::sources::C_FILES.join(", ")
    ));
    h.push_str("</ul>\n");
    h
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::variables::Causality;

    fn h2() -> Params {
        Params::parse(
            include_str!("../../params/h2.toml"),
            rps3_model::Format::Toml,
            "h2.toml",
        )
        .unwrap()
    }

    #[test]
    fn the_guid_is_a_hash_of_the_description() {
        let p = Params::paper();
        let (inv, fwd) = (guid(FmuKind::Inverse, &p), guid(FmuKind::Forward, &p));
        assert_ne!(inv, fwd);
        assert_ne!(
            inv,
            guid(FmuKind::Inverse, &h2()),
            "other start values, other GUID"
        );
        assert_eq!(
            inv,
            guid(FmuKind::Inverse, &Params::paper()),
            "deterministic"
        );
        let xml = model_description(FmuKind::Inverse, &p);
        assert!(xml.contains(&format!(r#"guid="{inv}""#)) && !xml.contains(GUID_PLACEHOLDER));
    }

    #[test]
    fn variables_are_unique_and_parameters_carry_the_file_values() {
        for kind in FmuKind::ALL {
            let vars = table(kind, &h2());
            let mut names: Vec<&str> = vars.iter().map(|v| v.name.as_str()).collect();
            names.sort_unstable();
            names.dedup();
            assert_eq!(names.len(), vars.len(), "{kind:?}: duplicate names");
            let flat = h2().to_array();
            for v in &vars {
                if let Role::Model(i) = v.role {
                    assert_eq!(v.name, rps3_model::PARAM_NAMES[i]);
                    assert_eq!(v.start, Some(flat[i]));
                }
                assert_eq!(
                    v.start.is_some(),
                    !matches!(v.causality, Causality::Output | Causality::Local) && v.var_type != VarType::String,
                    "{}",
                    v.name
                );
            }
        }
    }

    #[test]
    fn the_limits_are_parameters_with_infinities_spelled_as_xs_double() {
        let p = Params::paper();
        for kind in FmuKind::ALL {
            let vars = table(kind, &p);
            let limits = p.limits_array();
            for (i, name) in rps3_model::LIMIT_NAMES.iter().enumerate() {
                let v = vars.iter().find(|v| v.name == *name).expect(name);
                assert_eq!(v.role, Role::Limit(i));
                assert_eq!(
                    v.start.map(f64::to_bits),
                    Some(limits[i].to_bits()),
                    "{name}"
                );
            }
            let xml = model_description(kind, &p);
            assert!(
                xml.contains(r#"name="limits.z[1]""#)
                    && xml.contains(r#"<Real declaredType="Length" start="-INF" unit="m"/>"#),
                "{xml}"
            );
            assert!(xml.contains(r#"<Real declaredType="Angle" start="INF" unit="rad"/>"#));
            assert!(
                !xml.contains("inf\""),
                "Rust's spelling of infinity is not xs:double"
            );
            let doc = documentation(kind, &p);
            assert!(doc.contains("fmi2Discard") && doc.contains("limits.det_ja_ratio"));
        }
        assert!(documentation(FmuKind::Forward, &p)
            .contains("open-loop unstable (MODEL.md section 13)"));
    }

    #[test]
    fn forward_force_inputs_start_at_the_forces_that_hold_the_start_state() {
        let p = Params::paper();
        let vars = table(FmuKind::Forward, &p);
        let f: Vec<f64> = (1..=3)
            .map(|i| {
                vars.iter()
                    .find(|v| v.name == format!("F{i}"))
                    .unwrap()
                    .start
                    .unwrap()
            })
            .collect();
        let s = crate::variables::default_start_state(&p);
        let qdd = rps3_generated::forward_dynamics(
            &p,
            &[s[0], s[1], s[2]],
            &[s[3], s[4], s[5]],
            &[f[0], f[1], f[2]],
        )
        .unwrap()
        .qdd;
        assert!(qdd.iter().all(|a| a.abs() < 1e-9), "{qdd:?}");
        // The start state is the home pose at rest, and the forces are the inverse dynamics
        // of exactly that state.
        assert_eq!(s, [0.516, 0.0, 0.0, 0.0, 0.0, 0.0]);
        let want = rps3_generated::inverse_dynamics(&p, &rps3_model::State::nominal()).unwrap();
        assert_eq!(f, want.force.to_vec());
    }

    #[test]
    fn seconds_since_the_epoch_become_xs_date_time_in_utc() {
        for (secs, want) in [
            (0, "1970-01-01T00:00:00Z"),
            (951_782_400, "2000-02-29T00:00:00Z"),
            (1_709_251_199, "2024-02-29T23:59:59Z"),
            (1_798_000_000, "2026-12-23T04:26:40Z"),
            (4_107_542_400, "2100-03-01T00:00:00Z"),
            (253_402_300_799, "9999-12-31T23:59:59Z"),
        ] {
            assert_eq!(utc_date_time(secs).as_deref(), Some(want), "{secs}");
        }
        assert_eq!(utc_date_time(-1), None);
        assert_eq!(utc_date_time(253_402_300_800), None);
        assert_eq!(date_and_time_from(Some("1709251199")), "2024-02-29T23:59:59Z");
        assert_eq!(date_and_time_from(Some(" 0\n")), "1970-01-01T00:00:00Z");
        // Unset or not a number of seconds: the release date, never the clock.
        for bad in [None, Some(""), Some("yesterday"), Some("1.5"), Some("-5")] {
            assert_eq!(date_and_time_from(bad), release_date(), "{bad:?}");
        }
    }

    #[test]
    fn this_version_has_a_release_date() {
        let version = env!("CARGO_PKG_VERSION");
        let row = RELEASE_DATES.iter().find(|(v, _)| *v == version);
        assert!(row.is_some(), "add the release date of {version} to RELEASE_DATES");
        let date = row.unwrap().1;
        let secs = |d: &str| -> i64 {
            // Inverse check through utc_date_time: some second of that day prints as `date`.
            (0..253_402_300_799_i64 / 86_400)
                .find(|day| utc_date_time(day * 86_400).unwrap()[..10] == d[..10])
                .unwrap()
                * 86_400
        };
        let day = secs(date);
        let hms: Vec<i64> = date[11..19].split(':').map(|p| p.parse().unwrap()).collect();
        assert_eq!(utc_date_time(day + hms[0] * 3600 + hms[1] * 60 + hms[2]).as_deref(), Some(date));
    }

    #[test]
    fn the_generation_date_changes_the_description_but_not_the_guid() {
        let p = Params::paper();
        for kind in FmuKind::ALL {
            let a = model_description_at(kind, &p, "2026-12-13T03:55:26Z");
            let b = model_description_at(kind, &p, "2031-05-01T12:00:00Z");
            assert_ne!(a, b);
            let g = guid(kind, &p);
            for x in [&a, &b] {
                assert!(x.contains(&format!(r#"guid="{g}""#)), "{kind:?}");
                assert!(!x.contains('@'), "{kind:?}: a placeholder is left");
            }
            assert!(a.contains(r#"generationDateAndTime="2026-12-13T03:55:26Z""#));
            assert!(a.contains(r#"copyright="Copyright (c) 2026 the rpsgen developers""#));
            assert!(b.contains(r#"copyright="Copyright (c) 2031 the rpsgen developers""#));
            assert!(a.contains(r#"license="MIT OR Apache-2.0""#) && a.contains(r#"author="the rpsgen developers""#));
            assert_eq!(
                model_description(kind, &p),
                model_description_at(kind, &p, &generation_date_and_time())
            );
        }
    }

    /// Every Real variable of every robot has a type of its own unit; the dimensionless
    /// ones are told apart by role; types used are the ones listed.
    #[test]
    fn every_real_variable_has_the_type_of_its_unit() {
        let mut f = Params::paper().into_inner();
        f.hydraulics = Some(rps3_model::Hydraulics {
            bore_diameter: 0.1,
            rod_diameter: 0.05,
            return_pressure: 2e5,
            supply_pressure: Some(2e7),
        });
        let hyd = Params::new(f).unwrap();
        for kind in FmuKind::ALL {
            for p in [Params::paper(), h2(), hyd.clone()] {
                for v in table(kind, &p) {
                    if v.var_type != VarType::Real {
                        continue;
                    }
                    let t = real_type(&v).unwrap_or_else(|| panic!("{} has no type", v.name));
                    assert_eq!(Some(t.unit), v.unit, "{}", v.name);
                    if let Some(d) = t.display_unit {
                        assert!(DISPLAY_UNITS.iter().any(|(u, n, _)| *u == t.unit && *n == d), "{}", t.name);
                    }
                }
            }
        }
        let t = table(FmuKind::Inverse, &hyd);
        let ty = |name: &str| real_type(t.iter().find(|v| v.name == name).unwrap()).unwrap().name;
        assert_eq!(ty("side2"), "ChamberSide");
        assert_eq!(ty("limits.det_ja_ratio"), "Ratio");
        assert_eq!(ty("detJA"), "Area");
        assert_eq!(ty("margin1"), "Pressure");
        assert_eq!(ty("hydraulics.rod_diameter"), "Length");
        assert_eq!(ty("Q3"), "VolumeFlowRate");
        assert_eq!(ty("nR1y"), "Torque");
        // Display units: value(display) = factor * value(unit).
        let factor = |u: &str| DISPLAY_UNITS.iter().find(|(_, d, _)| *d == u).unwrap().2;
        assert!((factor("deg") * std::f64::consts::FRAC_PI_2 - 90.0).abs() < 1e-12);
        assert!((factor("bar") * 1e7 - 100.0).abs() < 1e-12);
        assert!((factor("l/min") * 1e-3 - 60.0).abs() < 1e-12);
    }

    /// The bounds are the validation's: a value just outside is refused by it, the bound
    /// itself is refused where the rule is strict.
    #[test]
    fn the_bounds_are_those_the_validation_enforces() {
        let p = Params::paper();
        let flat = p.to_array();
        let limits = p.limits_array();
        let mut checked = 0;
        for v in table(FmuKind::Inverse, &p) {
            let Some(b) = bounds(&v) else { continue };
            let set = |x: f64| -> bool {
                match v.role {
                    Role::Model(i) => {
                        let mut a = flat;
                        a[i] = x;
                        Params::from_arrays(&a, &limits).is_ok()
                    }
                    Role::Limit(i) => {
                        let mut l = limits;
                        l[i] = x;
                        Params::from_arrays(&flat, &l).is_ok()
                    }
                    _ => unreachable!("{}", v.name),
                }
            };
            if let Some(min) = b.min {
                assert!(!set(min - 1e-3), "{} below min {min} is accepted", v.name);
                // The bound itself: accepted by a plain >= rule, refused by a strict one.
                if b.rule == ">= 0" || b.rule.starts_with("> ") {
                    assert_eq!(set(min), b.rule == ">= 0", "{} = min {min} ({})", v.name, b.rule);
                }
            }
            if let Some(max) = b.max {
                assert!(!set(max + 1e-3), "{} above max {max} is accepted", v.name);
                assert!(set(max), "{} = max {max}", v.name);
            }
            checked += 1;
        }
        assert_eq!(checked, 3 + 2 + 4 + 3 + 2 + 1, "masses, offsets, leg inertias, diagonal of I_B, leg lengths, ratio");
        // The hydraulic parameters (validated by the same rules).
        let hyd = |bore: f64, rod: f64, ret: f64, supply: f64| {
            let mut f = Params::paper().into_inner();
            f.hydraulics = Some(rps3_model::Hydraulics { bore_diameter: bore, rod_diameter: rod, return_pressure: ret, supply_pressure: Some(supply) });
            Params::new(f).is_ok()
        };
        assert!(hyd(0.1, 0.05, 0.0, 0.0), "pressures >= 0: 0 is accepted");
        for (bore, rod, ret, supply) in [(0.0, 0.05, 0.0, 0.0), (0.1, 0.0, 0.0, 0.0), (0.1, 0.05, -1.0, 0.0), (0.1, 0.05, 0.0, -1.0), (0.1, 0.1, 0.0, 0.0)] {
            assert!(!hyd(bore, rod, ret, supply), "{bore} {rod} {ret} {supply}");
        }
        let t = table(FmuKind::Forward, &p);
        let step = t.iter().find(|v| v.role == Role::IntegratorStep).unwrap();
        assert_eq!(bounds(step), Some(Bounds { min: Some(0.0), max: None, rule: "> 0" }));
    }
}
