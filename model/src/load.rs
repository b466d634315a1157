//! Reading parameter files: TOML or JSON (by extension), parsed into a generic tree and then
//! walked against the schema so that every missing key, unknown key and wrong type is
//! reported at once, each with its key path.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::limits::LimitSpec;
use crate::params::{LegGeometry, LegPart, ParamFile, Params, Platform};
use crate::validate::{ParamError, ParamErrors};

/// The two accepted file formats.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    Toml,
    Json,
}

impl Format {
    /// The format named by a file's extension (`.toml` or `.json`, any case).
    pub fn from_path(path: &Path) -> Option<Format> {
        match path.extension()?.to_str()?.to_ascii_lowercase().as_str() {
            "toml" => Some(Format::Toml),
            "json" => Some(Format::Json),
            _ => None,
        }
    }
}

/// Why a parameter file could not be turned into [`Params`].
#[derive(Debug, thiserror::Error)]
pub enum LoadError {
    #[error("{}: cannot read the parameter file: {source}", path.display())]
    Io { path: PathBuf, source: std::io::Error },
    #[error("{}: unsupported extension: expected a .toml or .json parameter file", path.display())]
    Extension { path: PathBuf },
    #[error("{file}:{line}:{column}: malformed {format}: {message}")]
    Syntax { file: String, line: usize, column: usize, format: &'static str, message: String },
    #[error("{0}")]
    Invalid(ParamErrors),
}

impl Params {
    /// Reads and validates a parameter file, TOML or JSON by extension.
    pub fn load(path: impl AsRef<Path>) -> Result<Params, LoadError> {
        let path = path.as_ref();
        let format =
            Format::from_path(path).ok_or_else(|| LoadError::Extension { path: path.into() })?;
        let text = std::fs::read_to_string(path)
            .map_err(|source| LoadError::Io { path: path.into(), source })?;
        parse_str(&text, format, &path.display().to_string())
    }

    /// Parses and validates parameter text; `source` names it in messages.
    pub fn parse(text: &str, format: Format, source: &str) -> Result<Params, LoadError> {
        parse_str(text, format, source)
    }
}

pub(crate) fn parse_str(text: &str, format: Format, source: &str) -> Result<Params, LoadError> {
    let file = parse_file(text, format, source)?;
    Params::with_source(file, source).map_err(LoadError::Invalid)
}

/// The syntax and the schema walk, without the validation rules (for the tests that hand a
/// file's values to another implementation of the rules: `testing::parse_unvalidated`).
pub(crate) fn parse_file(text: &str, format: Format, source: &str) -> Result<ParamFile, LoadError> {
    let tree = match format {
        Format::Toml => match text.parse::<toml::Table>() {
            Ok(t) => Node::from_toml(&toml::Value::Table(t)),
            Err(e) => {
                let (line, column) = e.span().map_or((0, 0), |s| line_col(text, s.start));
                return Err(LoadError::Syntax {
                    file: source.into(),
                    line,
                    column,
                    format: "TOML",
                    message: e.message().trim().to_string(),
                });
            }
        },
        Format::Json => match serde_json::from_str::<serde_json::Value>(text) {
            Ok(v) => Node::from_json(&v),
            Err(e) => {
                return Err(LoadError::Syntax {
                    file: source.into(),
                    line: e.line(),
                    column: e.column(),
                    format: "JSON",
                    message: strip_position(&e.to_string()),
                })
            }
        },
    };
    let mut walker = Walker { source, errors: Vec::new() };
    let file = walker.file(&tree);
    if !walker.errors.is_empty() {
        return Err(LoadError::Invalid(ParamErrors(walker.errors)));
    }
    Ok(file)
}

fn line_col(text: &str, offset: usize) -> (usize, usize) {
    let before = &text[..offset.min(text.len())];
    let line = before.matches('\n').count() + 1;
    let column = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (line, column)
}

fn strip_position(msg: &str) -> String {
    match msg.rfind(" at line ") {
        Some(i) => msg[..i].to_string(),
        None => msg.to_string(),
    }
}

/// A format-independent view of a parsed file.
enum Node {
    Number(f64),
    Array(Vec<Node>),
    Table(Vec<(String, Node)>),
    /// Any other value; the string names its type for messages.
    Other(&'static str, String),
}

impl Node {
    fn from_toml(v: &toml::Value) -> Node {
        match v {
            toml::Value::Float(x) => Node::Number(*x),
            toml::Value::Integer(i) => Node::Number(*i as f64),
            toml::Value::Array(a) => Node::Array(a.iter().map(Node::from_toml).collect()),
            toml::Value::Table(t) => {
                Node::Table(t.iter().map(|(k, v)| (k.clone(), Node::from_toml(v))).collect())
            }
            toml::Value::String(s) => Node::Other("a string", format!("{s:?}")),
            toml::Value::Boolean(b) => Node::Other("a boolean", b.to_string()),
            toml::Value::Datetime(d) => Node::Other("a datetime", d.to_string()),
        }
    }

    fn from_json(v: &serde_json::Value) -> Node {
        match v {
            serde_json::Value::Number(n) => Node::Number(n.as_f64().unwrap_or(f64::NAN)),
            serde_json::Value::Array(a) => Node::Array(a.iter().map(Node::from_json).collect()),
            serde_json::Value::Object(o) => {
                Node::Table(o.iter().map(|(k, v)| (k.clone(), Node::from_json(v))).collect())
            }
            serde_json::Value::String(s) => Node::Other("a string", format!("{s:?}")),
            serde_json::Value::Bool(b) => Node::Other("a boolean", b.to_string()),
            serde_json::Value::Null => Node::Other("null", "null".into()),
        }
    }

    fn describe(&self) -> (String, &'static str) {
        match self {
            Node::Number(x) => (x.to_string(), "a number"),
            Node::Array(a) => (format!("an array of {}", a.len()), "an array"),
            Node::Table(_) => ("a table".into(), "a table"),
            Node::Other(kind, v) => (v.clone(), kind),
        }
    }
}

struct Walker<'a> {
    source: &'a str,
    errors: Vec<ParamError>,
}

impl Walker<'_> {
    fn error(&mut self, key: &str, value: impl Into<String>, expected: impl Into<String>) {
        self.errors.push(ParamError {
            source: self.source.to_string(),
            key: key.to_string(),
            value: value.into(),
            expected: expected.into(),
        });
    }

    /// Looks up `keys` in a table, reporting missing and unknown keys.
    fn table<'n>(&mut self, node: &'n Node, path: &str, keys: &[&str]) -> Vec<Option<&'n Node>> {
        self.lookup(node, path, keys, &[])
    }

    /// Looks up `keys` in a table whose keys are all optional, reporting unknown keys.
    fn optional_table<'n>(&mut self, node: &'n Node, path: &str, keys: &[&str]) -> Vec<Option<&'n Node>> {
        self.lookup(node, path, keys, keys)
    }

    /// Looks up `keys` in a table: unknown keys and missing keys not in `optional` are errors.
    fn lookup<'n>(&mut self, node: &'n Node, path: &str, keys: &[&str], optional: &[&str]) -> Vec<Option<&'n Node>> {
        let Node::Table(entries) = node else {
            let (value, kind) = node.describe();
            self.error(path, value, format!("a table, found {kind}"));
            return vec![None; keys.len()];
        };
        for (k, _) in entries {
            if !keys.contains(&k.as_str()) {
                self.error(&join(path, k), "present", format!("no such key (known keys: {})", keys.join(", ")));
            }
        }
        keys.iter()
            .map(|k| {
                let found = entries.iter().find(|(name, _)| name == k).map(|(_, v)| v);
                if found.is_none() && !optional.contains(k) {
                    self.error(&join(path, k), "missing", "a value (the key is required)");
                }
                found
            })
            .collect()
    }

    fn number(&mut self, node: Option<&Node>, path: &str) -> f64 {
        match node {
            Some(Node::Number(x)) => *x,
            Some(other) => {
                let (value, kind) = other.describe();
                self.error(path, value, format!("a number, found {kind}"));
                f64::NAN
            }
            None => f64::NAN,
        }
    }

    fn vec3(&mut self, node: Option<&Node>, path: &str) -> [f64; 3] {
        self.vector(node, path, "an array of 3 numbers")
    }

    fn vector<const N: usize>(&mut self, node: Option<&Node>, path: &str, expected: &str) -> [f64; N] {
        let mut out = [f64::NAN; N];
        match node {
            Some(Node::Array(items)) if items.len() == N => {
                for (i, item) in items.iter().enumerate() {
                    out[i] = self.number(Some(item), &format!("{path}[{}]", i + 1));
                }
            }
            Some(other) => {
                let (value, _) = other.describe();
                self.error(path, value, expected);
            }
            None => {}
        }
        out
    }

    /// The optional `[hydraulics]` table (MODEL.md section 12).
    fn hydraulics(&mut self, node: Option<&Node>) -> Option<crate::Hydraulics> {
        let node = node?;
        let keys = ["bore_diameter", "rod_diameter", "return_pressure", "supply_pressure"];
        let v = self.lookup(node, "hydraulics", &keys, &["return_pressure", "supply_pressure"]);
        Some(crate::Hydraulics {
            bore_diameter: self.number(v[0], "hydraulics.bore_diameter"),
            rod_diameter: self.number(v[1], "hydraulics.rod_diameter"),
            return_pressure: v[2].map_or(0.0, |n| self.number(Some(n), "hydraulics.return_pressure")),
            supply_pressure: v[3].map(|n| self.number(Some(n), "hydraulics.supply_pressure")),
        })
    }

    /// The optional `[limits]` table (MODEL.md section 14); absent keys keep their defaults.
    fn limits(&mut self, node: Option<&Node>) -> LimitSpec {
        let Some(node) = node else { return LimitSpec::default() };
        let keys = ["leg_length", "z", "beta", "gamma", "home", "det_ja_ratio"];
        let v = self.optional_table(node, "limits", &keys);
        let range = "an array [min, max] of 2 numbers";
        let pair = |w: &mut Self, i: usize| v[i].map(|n| w.vector::<2>(Some(n), &format!("limits.{}", keys[i]), range));
        LimitSpec {
            leg_length: pair(self, 0),
            z: pair(self, 1),
            beta: pair(self, 2),
            gamma: pair(self, 3),
            home: v[4].map(|n| self.vector::<3>(Some(n), "limits.home", "an array [z, beta, gamma] of 3 numbers")),
            det_ja_ratio: v[5].map(|n| self.number(Some(n), "limits.det_ja_ratio")),
        }
    }

    fn mat3(&mut self, node: Option<&Node>, path: &str) -> [[f64; 3]; 3] {
        let mut out = [[f64::NAN; 3]; 3];
        match node {
            Some(Node::Array(rows)) if rows.len() == 3 => {
                for (i, row) in rows.iter().enumerate() {
                    match row {
                        Node::Array(items) if items.len() == 3 => {
                            for (j, item) in items.iter().enumerate() {
                                out[i][j] =
                                    self.number(Some(item), &format!("{path}[{},{}]", i + 1, j + 1));
                            }
                        }
                        other => {
                            let (value, _) = other.describe();
                            self.error(&format!("{path}[{}]", i + 1), value, "a row of 3 numbers");
                        }
                    }
                }
            }
            Some(other) => {
                let (value, _) = other.describe();
                self.error(path, value, "a 3x3 array of numbers (3 rows of 3)");
            }
            None => {}
        }
        out
    }

    fn part(&mut self, node: Option<&Node>, name: &str, com_key: &str) -> LegPart {
        let keys = ["mass", com_key, "inertia_transverse", "inertia_axial"];
        let v = match node {
            Some(n) => self.table(n, name, &keys),
            None => vec![None; 4],
        };
        LegPart {
            mass: self.number(v[0], &join(name, "mass")),
            com: self.number(v[1], &join(name, com_key)),
            inertia_transverse: self.number(v[2], &join(name, "inertia_transverse")),
            inertia_axial: self.number(v[3], &join(name, "inertia_axial")),
        }
    }

    fn file(&mut self, root: &Node) -> ParamFile {
        let keys = ["gravity", "platform", "cylinder", "piston", "leg", "limits", "hydraulics"];
        let top = self.lookup(root, "", &keys, &["limits", "hydraulics"]);
        let gravity = self.vec3(top[0], "gravity");
        let p = match top[1] {
            Some(n) => self.table(n, "platform", &["mass", "inertia", "external_force", "external_torque"]),
            None => vec![None; 4],
        };
        let platform = Platform {
            mass: self.number(p[0], "platform.mass"),
            inertia: self.mat3(p[1], "platform.inertia"),
            external_force: self.vec3(p[2], "platform.external_force"),
            external_torque: self.vec3(p[3], "platform.external_torque"),
        };
        let cylinder = self.part(top[2], "cylinder", "com_from_base");
        let piston = self.part(top[3], "piston", "com_from_tip");
        let mut legs = Vec::new();
        match top[4] {
            Some(Node::Array(items)) => {
                if items.len() != 3 {
                    self.error("leg", format!("{} [[leg]] entries", items.len()), "exactly 3 [[leg]] entries");
                }
                for (i, item) in items.iter().enumerate() {
                    let path = format!("leg[{}]", i + 1);
                    let v = self.table(item, &path, &["base", "platform"]);
                    legs.push(LegGeometry {
                        base: self.vec3(v[0], &format!("{path}.base")),
                        platform: self.vec3(v[1], &format!("{path}.platform")),
                    });
                }
            }
            Some(other) => {
                let (value, _) = other.describe();
                self.error("leg", value, "an array of 3 [[leg]] tables");
            }
            None => {}
        }
        let limits = self.limits(top[5]);
        // A count other than 3 was reported above; the missing legs are NaN (never used).
        let nan = LegGeometry { base: [f64::NAN; 3], platform: [f64::NAN; 3] };
        let legs = [0, 1, 2].map(|i| legs.get(i).copied().unwrap_or(nan));
        let hydraulics = self.hydraulics(top[6]);
        ParamFile { gravity, platform, cylinder, piston, legs, limits, hydraulics }
    }
}

fn join(path: &str, key: &str) -> String {
    if path.is_empty() {
        key.to_string()
    } else {
        format!("{path}.{key}")
    }
}

/// The serialised shape of a parameter file (field names as in MODEL.md section 8).
#[derive(Serialize, Deserialize)]
pub(crate) struct FileRepr {
    gravity: [f64; 3],
    platform: Platform,
    cylinder: CylinderRepr,
    piston: PistonRepr,
    leg: Vec<LegGeometry>,
    #[serde(skip_serializing_if = "LimitsRepr::is_empty", default)]
    limits: LimitsRepr,
    #[serde(skip_serializing_if = "Option::is_none", default)]
    hydraulics: Option<HydraulicsRepr>,
}

#[derive(Serialize, Deserialize)]
struct HydraulicsRepr {
    bore_diameter: f64,
    rod_diameter: f64,
    return_pressure: f64,
    #[serde(skip_serializing_if = "Option::is_none")]
    supply_pressure: Option<f64>,
}

#[derive(Serialize, Deserialize, Default)]
struct LimitsRepr {
    #[serde(skip_serializing_if = "Option::is_none")]
    leg_length: Option<[f64; 2]>,
    #[serde(skip_serializing_if = "Option::is_none")]
    z: Option<[f64; 2]>,
    #[serde(skip_serializing_if = "Option::is_none")]
    beta: Option<[f64; 2]>,
    #[serde(skip_serializing_if = "Option::is_none")]
    gamma: Option<[f64; 2]>,
    #[serde(skip_serializing_if = "Option::is_none")]
    home: Option<[f64; 3]>,
    #[serde(skip_serializing_if = "Option::is_none")]
    det_ja_ratio: Option<f64>,
}

impl LimitsRepr {
    fn is_empty(&self) -> bool {
        self.leg_length.is_none()
            && self.z.is_none()
            && self.beta.is_none()
            && self.gamma.is_none()
            && self.home.is_none()
            && self.det_ja_ratio.is_none()
    }
}

#[derive(Serialize, Deserialize)]
struct CylinderRepr {
    mass: f64,
    com_from_base: f64,
    inertia_transverse: f64,
    inertia_axial: f64,
}

#[derive(Serialize, Deserialize)]
struct PistonRepr {
    mass: f64,
    com_from_tip: f64,
    inertia_transverse: f64,
    inertia_axial: f64,
}

impl From<&ParamFile> for FileRepr {
    fn from(f: &ParamFile) -> FileRepr {
        let c = &f.cylinder;
        let p = &f.piston;
        FileRepr {
            gravity: f.gravity,
            platform: f.platform,
            cylinder: CylinderRepr {
                mass: c.mass,
                com_from_base: c.com,
                inertia_transverse: c.inertia_transverse,
                inertia_axial: c.inertia_axial,
            },
            piston: PistonRepr {
                mass: p.mass,
                com_from_tip: p.com,
                inertia_transverse: p.inertia_transverse,
                inertia_axial: p.inertia_axial,
            },
            leg: f.legs.to_vec(),
            limits: LimitsRepr {
                leg_length: f.limits.leg_length,
                z: f.limits.z,
                beta: f.limits.beta,
                gamma: f.limits.gamma,
                home: f.limits.home,
                det_ja_ratio: f.limits.det_ja_ratio,
            },
            hydraulics: f.hydraulics.map(|h| HydraulicsRepr {
                bore_diameter: h.bore_diameter,
                rod_diameter: h.rod_diameter,
                return_pressure: h.return_pressure,
                supply_pressure: h.supply_pressure,
            }),
        }
    }
}
