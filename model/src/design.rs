//! The design outputs of MODEL.md sections 11 and 12: the joint reactions (from the generated
//! kernels and, independently, the reference solver) and the hydraulic quantities (computed
//! here, once, from the forces and leg rates).

use std::f64::consts::PI;

use crate::output::InverseOutput;

/// Number of values in [`Reactions::to_array`].
pub const N_REACTIONS: usize = 27;

/// The joint reactions of MODEL.md section 11, in frame A, per leg (index 0..3 = leg 1..3).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Reactions<T = f64> {
    /// `f_S,i`: force of the platform on the piston at the spherical joint b_i (N).
    pub f_s: [[T; 3]; 3],
    /// `f_R,i`: force of the base on the cylinder at the revolute joint a_i (N).
    pub f_r: [[T; 3]; 3],
    /// `n_R,i`: moment of the base on the cylinder about a_i (N m); `n_R,i . u_i = 0`.
    pub n_r: [[T; 3]; 3],
}

impl<T: Copy> Reactions<T> {
    /// Flat layout: fS1x, fS1y, fS1z, fS2x, ..., fS3z, fR1x, ..., fR3z, nR1x, ..., nR3z.
    #[rustfmt::skip]
    pub const fn to_array(&self) -> [T; N_REACTIONS] {
        let (s, r, n) = (&self.f_s, &self.f_r, &self.n_r);
        [s[0][0], s[0][1], s[0][2], s[1][0], s[1][1], s[1][2], s[2][0], s[2][1], s[2][2],
         r[0][0], r[0][1], r[0][2], r[1][0], r[1][1], r[1][2], r[2][0], r[2][1], r[2][2],
         n[0][0], n[0][1], n[0][2], n[1][0], n[1][1], n[1][2], n[2][0], n[2][1], n[2][2]]
    }

    pub fn from_array(a: &[T; N_REACTIONS]) -> Reactions<T> {
        let v3 = |i: usize| [a[i], a[i + 1], a[i + 2]];
        Reactions { f_s: [v3(0), v3(3), v3(6)], f_r: [v3(9), v3(12), v3(15)], n_r: [v3(18), v3(21), v3(24)] }
    }
}

const REACTIONS_NAMED: Reactions<&str> = Reactions {
    f_s: [["fS1x", "fS1y", "fS1z"], ["fS2x", "fS2y", "fS2z"], ["fS3x", "fS3y", "fS3z"]],
    f_r: [["fR1x", "fR1y", "fR1z"], ["fR2x", "fR2y", "fR2z"], ["fR3x", "fR3y", "fR3z"]],
    n_r: [["nR1x", "nR1y", "nR1z"], ["nR2x", "nR2y", "nR2z"], ["nR3x", "nR3y", "nR3z"]],
};

/// Names of [`Reactions::to_array`].
pub const REACTION_NAMES: [&str; N_REACTIONS] = REACTIONS_NAMED.to_array();

/// The `[hydraulics]` table of MODEL.md section 12: every actuator is a double-acting
/// cylinder of these sizes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Hydraulics {
    /// Bore diameter D (m).
    pub bore_diameter: f64,
    /// Rod diameter d (m), `0 < d < D`.
    pub rod_diameter: f64,
    /// Return (tank) pressure p_T (Pa), default 0.
    pub return_pressure: f64,
    /// Supply pressure p_S (Pa), optional: with it, the margin `p_S - p` is an output.
    pub supply_pressure: Option<f64>,
}

/// Number of values in [`HydraulicOutput::to_array`].
pub const N_HYDRAULIC_OUT: usize = 15;

/// The hydraulic quantities of one state (MODEL.md section 12), per actuator.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct HydraulicOutput<T = f64> {
    /// Load pressure of the loaded chamber (Pa).
    pub pressure: [T; 3],
    /// +1: the cap side carries the load (F >= 0); -1: the rod side (F < 0).
    pub side: [T; 3],
    /// Flow into the cylinder (m^3/s).
    pub flow: [T; 3],
    /// Mechanical power `F Ld` (W; negative: the load drives the cylinder).
    pub power: [T; 3],
    /// `p_S - p` (Pa), NaN without a supply pressure (and then not an output).
    pub margin: [T; 3],
}

impl<T: Copy> HydraulicOutput<T> {
    /// Flat layout: p1..3, side1..3, Q1..3, P1..3, margin1..3.
    #[rustfmt::skip]
    pub const fn to_array(&self) -> [T; N_HYDRAULIC_OUT] {
        let (p, s, q, w, m) = (&self.pressure, &self.side, &self.flow, &self.power, &self.margin);
        [p[0], p[1], p[2], s[0], s[1], s[2], q[0], q[1], q[2], w[0], w[1], w[2], m[0], m[1], m[2]]
    }
    pub fn from_array(a: &[T; N_HYDRAULIC_OUT]) -> HydraulicOutput<T> {
        let v3 = |i: usize| [a[i], a[i + 1], a[i + 2]];
        HydraulicOutput { pressure: v3(0), side: v3(3), flow: v3(6), power: v3(9), margin: v3(12) }
    }
}

const HYDRAULICS_NAMED: HydraulicOutput<&str> = HydraulicOutput {
    pressure: ["p1", "p2", "p3"],
    side: ["side1", "side2", "side3"],
    flow: ["Q1", "Q2", "Q3"],
    power: ["P1", "P2", "P3"],
    margin: ["margin1", "margin2", "margin3"],
};

/// Names of [`HydraulicOutput::to_array`].
pub const HYDRAULIC_NAMES: [&str; N_HYDRAULIC_OUT] = HYDRAULICS_NAMED.to_array();

impl Hydraulics {
    /// Cap and annulus areas (m^2).
    pub fn areas(&self) -> (f64, f64) {
        let (d_b, d_r) = (self.bore_diameter, self.rod_diameter);
        (PI * d_b * d_b / 4.0, PI * (d_b * d_b - d_r * d_r) / 4.0)
    }

    /// The hydraulic quantities of forces `f` (N) and leg rates `ld` (m/s).
    pub fn evaluate(&self, f: &[f64; 3], ld: &[f64; 3]) -> HydraulicOutput {
        let (a_cap, a_ann) = self.areas();
        let p_t = self.return_pressure;
        let mut out = HydraulicOutput::default();
        for i in 0..3 {
            let (p, side) = if f[i] >= 0.0 {
                ((f[i] + p_t * a_ann) / a_cap, 1.0)
            } else {
                ((-f[i] + p_t * a_cap) / a_ann, -1.0)
            };
            out.pressure[i] = p;
            out.side[i] = side;
            out.flow[i] = if ld[i] >= 0.0 { a_cap * ld[i] } else { a_ann * -ld[i] };
            out.power[i] = f[i] * ld[i];
            out.margin[i] = self.supply_pressure.map_or(f64::NAN, |p_s| p_s - p);
        }
        out
    }
}

/// Number of values in [`DesignOutput::to_array`].
pub const N_DESIGN_OUT: usize = crate::output::N_INVERSE_OUT + N_REACTIONS + N_HYDRAULIC_OUT;

/// Everything `rpsgen solve --outputs all` writes for one state: the motion outputs, the
/// joint reactions and the hydraulic quantities. The output registry indexes its flat form.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct DesignOutput<T = f64> {
    pub motion: InverseOutput<T>,
    pub reactions: Reactions<T>,
    pub hydraulics: HydraulicOutput<T>,
}

impl<T: Copy> DesignOutput<T> {
    /// Flat layout: [`InverseOutput::to_array`], [`Reactions::to_array`],
    /// [`HydraulicOutput::to_array`].
    pub const fn to_array(&self) -> [T; N_DESIGN_OUT] {
        let (m, r, h) = (self.motion.to_array(), self.reactions.to_array(), self.hydraulics.to_array());
        let mut out = [m[0]; N_DESIGN_OUT];
        let mut i = 0;
        while i < N_DESIGN_OUT {
            out[i] = if i < m.len() {
                m[i]
            } else if i < m.len() + r.len() {
                r[i - m.len()]
            } else {
                h[i - m.len() - r.len()]
            };
            i += 1;
        }
        out
    }
}

/// Names of [`DesignOutput::to_array`].
pub const DESIGN_OUT_NAMES: [&str; N_DESIGN_OUT] =
    DesignOutput { motion: crate::output::INVERSE_NAMES, reactions: REACTIONS_NAMED, hydraulics: HYDRAULICS_NAMED }
        .to_array();
