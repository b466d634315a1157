//! The parameter file (MODEL.md section 8) and the validated `Params` built from it.

use crate::limits::{LimitSpec, Limits, Workspace, N_LIMITS};
use crate::validate::{validate, ParamErrors};

/// The paper's robot (MODEL.md section 8), as shipped in `params/paper.toml`.
pub const PAPER_TOML: &str = include_str!("../../params/paper.toml");

/// The platform: mass, inertia about its centre of mass in frame B, and the external
/// wrench (in B, applied at the centre of mass).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "files", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "files", serde(deny_unknown_fields))]
pub struct Platform<T = f64> {
    pub mass: T,
    pub inertia: [[T; 3]; 3],
    pub external_force: [T; 3],
    pub external_torque: [T; 3],
}

/// One of the two leg parts (cylinder or piston); both are axisymmetric.
///
/// `com` is the distance of the centre of mass from the revolute joint for the cylinder
/// (`com_from_base`) and from the spherical joint for the piston (`com_from_tip`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LegPart<T = f64> {
    pub mass: T,
    pub com: T,
    pub inertia_transverse: T,
    pub inertia_axial: T,
}

/// Leg attachment points: `base` = a_i in frame A, `platform` = b_i in frame B.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "files", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "files", serde(deny_unknown_fields))]
pub struct LegGeometry<T = f64> {
    pub base: [T; 3],
    pub platform: [T; 3],
}

/// The contents of a parameter file, not yet validated; generic over the element type, so
/// that one declaration serves the values (`ParamFile<f64>`), their key paths
/// (`ParamFile<&str>`, see [`PARAM_NAMES`](crate::PARAM_NAMES)) and the generator's symbols
/// (`ParamFile<NodeId>`). [`to_array`](ParamFile::to_array) is the flat layout every engine
/// shares.
#[derive(Debug, Clone, PartialEq)]
pub struct ParamFile<T = f64> {
    pub gravity: [T; 3],
    pub platform: Platform<T>,
    pub cylinder: LegPart<T>,
    pub piston: LegPart<T>,
    pub legs: [LegGeometry<T>; 3],
    /// The `[limits]` table (MODEL.md section 14), not part of the flat layout. In a
    /// validated [`Params`] every default is filled in (only unbounded coordinate ranges stay
    /// `None`).
    pub limits: LimitSpec,
    /// The optional `[hydraulics]` table (MODEL.md section 12), not part of the flat layout.
    pub hydraulics: Option<crate::Hydraulics>,
}

/// A parameter set that passed every rule of [`validate`](crate::ParamErrors): it cannot be
/// built invalid, so the engines never check it again. It carries its resolved workspace
/// limits and `det JA(home)` (MODEL.md section 14).
#[derive(Debug, Clone, PartialEq)]
pub struct Params {
    file: ParamFile,
    workspace: Workspace,
}

impl Params {
    /// Validates `file`; every problem is reported at once.
    pub fn new(file: ParamFile) -> Result<Params, ParamErrors> {
        Params::validated(file, None)
    }

    /// Like [`Params::new`], with `source` (a file name) named in every message.
    pub fn with_source(file: ParamFile, source: &str) -> Result<Params, ParamErrors> {
        Params::validated(file, Some(source))
    }

    fn validated(mut file: ParamFile, source: Option<&str>) -> Result<Params, ParamErrors> {
        let workspace = validate(&file, source)?;
        file.limits = workspace.limits.to_spec();
        Ok(Params { file, workspace })
    }

    /// The paper's robot, the embedded default (the values of `params/paper.toml`; a test
    /// checks that the two agree).
    pub fn paper() -> Params {
        Params::from_arrays(&PAPER_FLAT, &PAPER_LIMITS).expect("the embedded paper parameters are valid")
    }

    pub fn get(&self) -> &ParamFile {
        &self.file
    }

    pub fn into_inner(self) -> ParamFile {
        self.file
    }

    /// The workspace limits with their defaults filled in, and `det JA(home)`.
    pub fn workspace(&self) -> &Workspace {
        &self.workspace
    }

    /// The cylinder sizes of the `[hydraulics]` table, if the file has one.
    pub fn hydraulics(&self) -> Option<&crate::Hydraulics> {
        self.file.hydraulics.as_ref()
    }

    /// The resolved limits (shorthand for `workspace().limits`).
    pub fn limits(&self) -> &Limits {
        &self.workspace.limits
    }

    /// The flat layout shared by every engine (see [`PARAM_NAMES`](crate::PARAM_NAMES)).
    pub fn to_array(&self) -> [f64; crate::N_PARAMS] {
        self.file.to_array()
    }

    /// The flat layout of the limits (see [`LIMIT_NAMES`](crate::LIMIT_NAMES)).
    pub fn limits_array(&self) -> [f64; N_LIMITS] {
        self.workspace.limits.to_array()
    }

    /// Builds and validates a parameter set from the flat layout, with the default limits
    /// of MODEL.md section 14.
    pub fn from_array(values: &[f64; crate::N_PARAMS]) -> Result<Params, ParamErrors> {
        Params::new(ParamFile::from_array(values))
    }

    /// Builds and validates a parameter set from the flat layouts of the parameters and of
    /// the limits (an unbounded coordinate range is `[-inf, +inf]`).
    pub fn from_arrays(values: &[f64; crate::N_PARAMS], limits: &[f64; N_LIMITS]) -> Result<Params, ParamErrors> {
        let mut file = ParamFile::from_array(values);
        let l = Limits::from_array(limits);
        file.limits = LimitSpec {
            leg_length: Some(l.leg_length),
            z: Some(l.z),
            beta: Some(l.beta),
            gamma: Some(l.gamma),
            home: Some(l.home),
            det_ja_ratio: Some(l.det_ja_ratio),
        };
        Params::new(file)
    }
}

/// The limits of the embedded paper robot (the `[limits]` table of `params/paper.toml`):
/// `leg_length = [0.30, 0.60]` m, no coordinate ranges, the default home and ratio.
#[rustfmt::skip]
pub const PAPER_LIMITS: [f64; N_LIMITS] = [
    0.30, 0.60,
    f64::NEG_INFINITY, f64::INFINITY,
    f64::NEG_INFINITY, f64::INFINITY,
    f64::NEG_INFINITY, f64::INFINITY,
    0.516, 0.0, 0.0,
    0.05,
];

/// The paper's robot (MODEL.md section 8) in the flat layout of
/// [`PARAM_NAMES`](crate::PARAM_NAMES); available without the `files` feature.
#[rustfmt::skip]
pub const PAPER_FLAT: [f64; crate::N_PARAMS] = [
    0.0, 0.0, -9.81,
    1821.55,
    3760.0, 0.0, 0.0, 0.0, 840.0, -1070.0, 0.0, -1070.0, 3027.0,
    0.0, 0.0, 0.0,
    0.0, 0.0, 0.0,
    5.32, 0.17, 0.048, 0.0028,
    2.52, 0.141, 0.02, 0.0004,
    0.0, -2.1, 1.336, 0.0, -2.1, 1.25,
    -0.208, 2.135, 0.03, -0.208, 2.057, -0.056,
    0.208, 2.135, 0.03, 0.208, 2.057, -0.056,
];

#[cfg(feature = "files")]
impl ParamFile {
    /// The file in the TOML format of MODEL.md section 8.
    pub fn to_toml_string(&self) -> String {
        toml::to_string(&crate::load::FileRepr::from(self)).expect("parameters serialise to TOML")
    }

    /// The file in the JSON format (same structure as the TOML).
    pub fn to_json_string(&self) -> String {
        serde_json::to_string_pretty(&crate::load::FileRepr::from(self))
            .expect("parameters serialise to JSON")
    }
}
