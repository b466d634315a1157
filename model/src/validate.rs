//! The validation rules of a parameter set. Every rule that fails adds one [`ParamError`];
//! all of them are reported together.

use std::fmt;

use crate::layout::{N_PARAMS, PARAM_NAMES};
use crate::limits::{
    home_pose, Limits, Workspace, DEFAULT_DET_JA_RATIO, DEFAULT_HOME, DEFAULT_LEG_LENGTH_FACTORS,
};
use crate::output::DET_JA_MIN;
use crate::params::ParamFile;

/// Relative tolerance for the symmetry of the platform inertia.
pub const SYMMETRY_TOL: f64 = 1e-9;
/// Absolute tolerance (metres) of the geometry requirement of MODEL.md section 1.
pub const GEOMETRY_TOL: f64 = 1e-12;

/// One problem in a parameter set: where (`source`, `key`), what was found, what was expected.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ParamError {
    /// The file name, or `<parameters>` for values that did not come from a file.
    pub source: String,
    /// The key path, e.g. `leg[2].platform[1]` (1-based indices).
    pub key: String,
    pub value: String,
    pub expected: String,
}

impl fmt::Display for ParamError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}: {} = {}: expected {}", self.source, self.key, self.value, self.expected)
    }
}

/// All problems found in one parameter set (never empty).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ParamErrors(pub Vec<ParamError>);

impl fmt::Display for ParamErrors {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for (i, e) in self.0.iter().enumerate() {
            if i > 0 {
                writeln!(f)?;
            }
            write!(f, "{e}")?;
        }
        Ok(())
    }
}

impl std::error::Error for ParamErrors {}

struct Checker {
    source: String,
    errors: Vec<ParamError>,
}

impl Checker {
    fn fail(&mut self, key: &str, value: impl fmt::Display, expected: impl Into<String>) {
        self.errors.push(ParamError {
            source: self.source.clone(),
            key: key.to_string(),
            value: value.to_string(),
            expected: expected.into(),
        });
    }

    fn positive(&mut self, key: &str, v: f64) {
        if v.is_finite() && v <= 0.0 {
            self.fail(key, v, "a mass > 0");
        }
    }

    fn non_negative(&mut self, key: &str, v: f64, what: &str) {
        if v.is_finite() && v < 0.0 {
            self.fail(key, v, format!("{what} >= 0"));
        }
    }
}

/// Validates a parameter file and resolves its limits (MODEL.md section 14).
pub(crate) fn validate(f: &ParamFile, source: Option<&str>) -> Result<Workspace, ParamErrors> {
    let mut c = Checker { source: source.unwrap_or("<parameters>").to_string(), errors: Vec::new() };

    let values = f.to_array();
    for (name, v) in PARAM_NAMES.iter().zip(values) {
        if !v.is_finite() {
            c.fail(name, v, "a finite number");
        }
    }

    c.positive("platform.mass", f.platform.mass);
    for (name, part, com) in
        [("cylinder", &f.cylinder, "com_from_base"), ("piston", &f.piston, "com_from_tip")]
    {
        c.positive(&format!("{name}.mass"), part.mass);
        c.non_negative(&format!("{name}.{com}"), part.com, "a centre-of-mass offset");
        c.non_negative(&format!("{name}.inertia_transverse"), part.inertia_transverse, "an inertia");
        c.non_negative(&format!("{name}.inertia_axial"), part.inertia_axial, "an inertia");
        let (ia, it) = (part.inertia_axial, part.inertia_transverse);
        if ia.is_finite() && it >= 0.0 && it.is_finite() && ia > 2.0 * it {
            c.fail(
                &format!("{name}.inertia_axial"),
                ia,
                format!("<= 2 x {name}.inertia_transverse = {} (a rigid axisymmetric body)", 2.0 * it),
            );
        }
    }
    platform_inertia(&mut c, &f.platform.inertia);
    geometry(&mut c, f);
    if let Some(h) = &f.hydraulics {
        hydraulics(&mut c, h);
    }
    // The home pose's kinematics need a sound geometry; the limits are checked either way.
    let physical_ok = c.errors.is_empty();
    let workspace = limits(&mut c, f, physical_ok.then_some(&values));

    match workspace {
        Some(ws) if c.errors.is_empty() => Ok(ws),
        _ => Err(ParamErrors(c.errors)),
    }
}

/// The rules of the `[hydraulics]` table (MODEL.md section 12).
fn hydraulics(c: &mut Checker, h: &crate::Hydraulics) {
    let (bore, rod) = (h.bore_diameter, h.rod_diameter);
    if !(bore.is_finite() && bore > 0.0) {
        c.fail("hydraulics.bore_diameter", bore, "a finite diameter > 0 (m)");
    }
    if !(rod.is_finite() && rod > 0.0) {
        c.fail("hydraulics.rod_diameter", rod, "a finite diameter > 0 (m)");
    } else if bore.is_finite() && bore > 0.0 && rod >= bore {
        c.fail("hydraulics.rod_diameter", rod, format!("< hydraulics.bore_diameter = {bore} (the rod fits in the bore)"));
    }
    for (key, p) in [("hydraulics.return_pressure", Some(h.return_pressure)), ("hydraulics.supply_pressure", h.supply_pressure)] {
        if let Some(p) = p {
            if !(p.is_finite() && p >= 0.0) {
                c.fail(key, p, "a finite pressure >= 0 (Pa)");
            }
        }
    }
}

/// The rules of the `[limits]` table, and its defaults. Returns the resolved workspace when
/// the limits are sound and the physical parameters (`params`) could be used.
// NaN must fail these comparisons: written as negations on purpose.
#[allow(clippy::neg_cmp_op_on_partial_ord)]
fn limits(c: &mut Checker, f: &ParamFile, params: Option<&[f64; N_PARAMS]>) -> Option<Workspace> {
    let spec = &f.limits;
    let n_before = c.errors.len();
    let finite = |c: &mut Checker, key: &str, v: f64| {
        let ok = v.is_finite();
        if !ok {
            c.fail(key, v, "a finite number");
        }
        ok
    };
    if let Some([lo, hi]) = spec.leg_length {
        let ok = finite(c, "limits.leg_length[1]", lo) & finite(c, "limits.leg_length[2]", hi);
        if ok && lo <= 0.0 {
            c.fail("limits.leg_length[1]", lo, "a length > 0");
        } else if ok && lo >= hi {
            c.fail("limits.leg_length[2]", hi, format!("> limits.leg_length[1] = {lo} (min < max)"));
        }
    }
    let unbounded = [f64::NEG_INFINITY, f64::INFINITY];
    for (name, range) in [("z", spec.z), ("beta", spec.beta), ("gamma", spec.gamma)] {
        let Some([lo, hi]) = range else { continue };
        let (klo, khi) = (format!("limits.{name}[1]"), format!("limits.{name}[2]"));
        if lo.is_nan() || lo == f64::INFINITY {
            c.fail(&klo, lo, "a number or -inf (the lower bound)");
        } else if hi.is_nan() || hi == f64::NEG_INFINITY {
            c.fail(&khi, hi, "a number or +inf (the upper bound)");
        } else if lo >= hi {
            c.fail(&khi, hi, format!("> {klo} = {lo} (min < max)"));
        }
    }
    let ratio = spec.det_ja_ratio.unwrap_or(DEFAULT_DET_JA_RATIO);
    if finite(c, "limits.det_ja_ratio", ratio) && !(ratio > 0.0 && ratio <= 1.0) {
        c.fail(
            "limits.det_ja_ratio",
            ratio,
            "a ratio in (0, 1]: det JA / det JA(home) must stay positive (same assembly branch)",
        );
    }
    let home = spec.home.unwrap_or(DEFAULT_HOME);
    let mut home_ok = true;
    for (k, v) in home.iter().enumerate() {
        home_ok &= finite(c, &format!("limits.home[{}]", k + 1), *v);
    }
    let params = params?;
    if c.errors.len() > n_before || !home_ok {
        return None;
    }
    let kin = home_pose(params, &home);
    let shown = |h: [f64; 3]| format!("[{}, {}, {}]", h[0], h[1], h[2]);
    if !(kin.det_ja.abs() >= DET_JA_MIN) {
        c.fail(
            "limits.home",
            shown(home),
            format!("a pose away from singular poses (det JA(home) = {:e} m^2, below {DET_JA_MIN:e})", kin.det_ja),
        );
        return None;
    }
    let shortest = kin.leg_len.iter().copied().fold(f64::INFINITY, f64::min);
    let longest = kin.leg_len.iter().copied().fold(0.0, f64::max);
    let leg_length = spec.leg_length.unwrap_or([
        DEFAULT_LEG_LENGTH_FACTORS[0] * shortest,
        DEFAULT_LEG_LENGTH_FACTORS[1] * longest,
    ]);
    let limits = Limits {
        leg_length,
        z: spec.z.unwrap_or(unbounded),
        beta: spec.beta.unwrap_or(unbounded),
        gamma: spec.gamma.unwrap_or(unbounded),
        home,
        det_ja_ratio: ratio,
    };
    for (k, (name, r)) in [("z", limits.z), ("beta", limits.beta), ("gamma", limits.gamma)].into_iter().enumerate() {
        if !(home[k] >= r[0] && home[k] <= r[1]) {
            c.fail(
                &format!("limits.home[{}]", k + 1),
                home[k],
                format!("a home {name} inside limits.{name} = [{}, {}]", r[0], r[1]),
            );
        }
    }
    for (i, len) in kin.leg_len.iter().enumerate() {
        if !(*len >= leg_length[0] && *len <= leg_length[1]) {
            c.fail(
                "limits.home",
                format!("{} (leg {} length {len} m)", shown(home), i + 1),
                format!("a home pose whose leg lengths lie inside limits.leg_length = [{}, {}] m", leg_length[0], leg_length[1]),
            );
        }
    }
    (c.errors.len() == n_before).then_some(Workspace { limits, det_ja_home: kin.det_ja })
}

fn platform_inertia(c: &mut Checker, i: &[[f64; 3]; 3]) {
    if i.iter().flatten().any(|v| !v.is_finite()) {
        return; // already reported element by element
    }
    let scale = i.iter().flatten().fold(0.0f64, |m, v| m.max(v.abs()));
    let mut symmetric = true;
    for (r, s) in [(0, 1), (0, 2), (1, 2)] {
        if (i[r][s] - i[s][r]).abs() > SYMMETRY_TOL * scale {
            symmetric = false;
            c.fail(
                &format!("platform.inertia[{},{}]", r + 1, s + 1),
                i[r][s],
                format!(
                    "equal to platform.inertia[{},{}] = {} (the inertia is symmetric, to {SYMMETRY_TOL:e} relative)",
                    s + 1,
                    r + 1,
                    i[s][r]
                ),
            );
        }
    }
    if !symmetric {
        return;
    }
    let e = symmetric_eigenvalues(i);
    let shown = format!("{i:?} (principal moments {:?})", e);
    if e[0] <= 0.0 {
        c.fail("platform.inertia", shown, "a positive definite matrix");
    } else if e[0] + e[1] < e[2] * (1.0 - 1e-12) {
        c.fail(
            "platform.inertia",
            shown,
            "principal moments that satisfy the triangle inequality (I1 + I2 >= I3)",
        );
    }
}

fn geometry(c: &mut Checker, f: &ParamFile) {
    let (l2, l3) = (&f.legs[1], &f.legs[2]);
    let pairs = [
        ("leg[3].base[2]", l3.base[1], "leg[2].base[2]", l2.base[1]),
        ("leg[3].platform[2]", l3.platform[1], "leg[2].platform[2]", l2.platform[1]),
        ("leg[3].platform[3]", l3.platform[2], "leg[2].platform[3]", l2.platform[2]),
    ];
    for (key, v, other, w) in pairs {
        if v.is_finite() && w.is_finite() && (v - w).abs() > GEOMETRY_TOL {
            c.fail(
                key,
                v,
                format!(
                    "equal to {other} = {w} within {GEOMETRY_TOL:e} (MODEL.md section 1: legs 2 and 3 \
                     must be mirror images, or the platform cannot keep alpha = 0)"
                ),
            );
        }
    }
}

/// Eigenvalues of a symmetric 3x3 matrix, ascending (the closed form of O. K. Smith,
/// "Eigenvalues of a symmetric 3x3 matrix", CACM 4(4), 1961). Only the upper triangle is read.
/// No allocation: the C ABI's cheap parameter check uses it too, so that its verdicts on the
/// platform inertia agree with validation to the bit.
pub fn symmetric_eigenvalues(a: &[[f64; 3]; 3]) -> [f64; 3] {
    let off = a[0][1] * a[0][1] + a[0][2] * a[0][2] + a[1][2] * a[1][2];
    let q = (a[0][0] + a[1][1] + a[2][2]) / 3.0;
    let d = [a[0][0] - q, a[1][1] - q, a[2][2] - q];
    let p = ((d[0] * d[0] + d[1] * d[1] + d[2] * d[2] + 2.0 * off) / 6.0).sqrt();
    if p == 0.0 {
        return [q; 3];
    }
    // B = (A - qI) / p; r = det(B) / 2 lies in [-1, 1] up to rounding.
    let b = |r: usize, c: usize| if r == c { d[r] / p } else { a[r.min(c)][r.max(c)] / p };
    let det = b(0, 0) * (b(1, 1) * b(2, 2) - b(1, 2) * b(1, 2))
        - b(0, 1) * (b(0, 1) * b(2, 2) - b(1, 2) * b(0, 2))
        + b(0, 2) * (b(0, 1) * b(1, 2) - b(1, 1) * b(0, 2));
    let phi = (det / 2.0).clamp(-1.0, 1.0).acos() / 3.0;
    let largest = q + 2.0 * p * phi.cos();
    let smallest = q + 2.0 * p * (phi + 2.0 * std::f64::consts::FRAC_PI_3).cos();
    [smallest, 3.0 * q - largest - smallest, largest]
}

#[cfg(test)]
mod tests {
    use super::symmetric_eigenvalues;

    #[test]
    fn eigenvalues_of_known_matrices() {
        let cases: [([[f64; 3]; 3], [f64; 3]); 4] = [
            ([[2.0, 0.0, 0.0], [0.0, 3.0, 0.0], [0.0, 0.0, 1.0]], [1.0, 2.0, 3.0]),
            ([[5.0, 0.0, 0.0], [0.0, 5.0, 0.0], [0.0, 0.0, 5.0]], [5.0, 5.0, 5.0]),
            // [[2,1,0],[1,2,0],[0,0,7]] has eigenvalues 1, 3, 7.
            ([[2.0, 1.0, 0.0], [1.0, 2.0, 0.0], [0.0, 0.0, 7.0]], [1.0, 3.0, 7.0]),
            // [[2,-1,0],[-1,2,-1],[0,-1,2]]: 2 - sqrt 2, 2, 2 + sqrt 2.
            ([[2.0, -1.0, 0.0], [-1.0, 2.0, -1.0], [0.0, -1.0, 2.0]], [2.0 - 2f64.sqrt(), 2.0, 2.0 + 2f64.sqrt()]),
        ];
        for (m, want) in cases {
            let got = symmetric_eigenvalues(&m);
            for k in 0..3 {
                assert!((got[k] - want[k]).abs() <= 1e-13 * want[2], "{m:?}: {got:?} vs {want:?}");
            }
        }
    }
}
