//! The output registry: every value the engines give a user, once, with its unit, its
//! description, its group and what it depends on. The CLI columns, the golden files, the C
//! harnesses and the FMU variables are all read off this table, so an output group is a set
//! of rows here (and its mathematics), not code spread over the exports.

use crate::output::{INVERSE_OUT_NAMES, N_INVERSE_OUT};

/// An output group, as `rpsgen solve --outputs` names them.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Group {
    /// Forces and leg kinematics: the columns of `rpsgen solve` by default.
    Motion,
}

impl Group {
    pub const ALL: [Group; 1] = [Group::Motion];

    /// The name on the command line.
    pub const fn name(self) -> &'static str {
        match self {
            Group::Motion => "motion",
        }
    }
}

/// The highest time derivative of the motion an output depends on (for the FMUs' declared
/// dependencies, and a derivative's sparsity).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum DependsOn {
    /// q only.
    Position,
    /// q and qd.
    Velocity,
    /// q, qd and qdd.
    Acceleration,
}

/// One output.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct OutputDef {
    /// Column and FMU variable name.
    pub name: &'static str,
    /// SI unit as FMI writes it (`N`, `m`, `m/s`, `m/s2`, `m2`).
    pub unit: &'static str,
    pub description: &'static str,
    pub group: Group,
    pub depends_on: DependsOn,
    /// Position in `InverseOutput::to_array` (found by name at compile time).
    pub index: usize,
}

impl OutputDef {
    /// This output's value in an `InverseOutput::to_array`.
    pub fn of(&self, values: &[f64; N_INVERSE_OUT]) -> f64 {
        values[self.index]
    }
}

const fn same(a: &str, b: &str) -> bool {
    let (a, b) = (a.as_bytes(), b.as_bytes());
    if a.len() != b.len() {
        return false;
    }
    let mut i = 0;
    while i < a.len() {
        if a[i] != b[i] {
            return false;
        }
        i += 1;
    }
    true
}

/// The position of `name` in [`INVERSE_OUT_NAMES`]; a name that is not there stops the build.
const fn inverse_index(name: &str) -> usize {
    let mut i = 0;
    while i < N_INVERSE_OUT {
        if same(INVERSE_OUT_NAMES[i], name) {
            return i;
        }
        i += 1;
    }
    panic!("an output of the registry is not an InverseOutput value")
}

const fn motion(name: &'static str, unit: &'static str, depends_on: DependsOn, description: &'static str) -> OutputDef {
    OutputDef { name, unit, description, group: Group::Motion, depends_on, index: inverse_index(name) }
}

use DependsOn::{Acceleration as A, Position as P, Velocity as V};

/// Every output, in the order of `rpsgen solve`'s columns (after `t`).
pub const OUTPUTS: [OutputDef; N_INVERSE_OUT] = [
    motion("F1", "N", A, "driving force of actuator 1 along its leg (positive extends the leg)"),
    motion("F2", "N", A, "driving force of actuator 2 along its leg (positive extends the leg)"),
    motion("F3", "N", A, "driving force of actuator 3 along its leg (positive extends the leg)"),
    motion("L1", "m", P, "length of leg 1, joint centre to joint centre"),
    motion("L2", "m", P, "length of leg 2, joint centre to joint centre"),
    motion("L3", "m", P, "length of leg 3, joint centre to joint centre"),
    motion("Ld1", "m/s", V, "rate of change of the length of leg 1"),
    motion("Ld2", "m/s", V, "rate of change of the length of leg 2"),
    motion("Ld3", "m/s", V, "rate of change of the length of leg 3"),
    motion("x", "m", P, "platform position x (follows from z, beta, gamma)"),
    motion("y", "m", P, "platform position y (follows from z, beta, gamma)"),
    motion("detJA", "m2", P, "det JA; a state with det JA / det JA(home) < limits.det_ja_ratio is refused"),
    motion("Ldd1", "m/s2", A, "second derivative of the length of leg 1"),
    motion("Ldd2", "m/s2", A, "second derivative of the length of leg 2"),
    motion("Ldd3", "m/s2", A, "second derivative of the length of leg 3"),
    motion("xd", "m/s", V, "platform velocity along x"),
    motion("yd", "m/s", V, "platform velocity along y"),
];

/// The outputs of `groups`, in registry order.
pub fn outputs_of(groups: &[Group]) -> impl Iterator<Item = &'static OutputDef> + '_ {
    OUTPUTS.iter().filter(move |o| groups.contains(&o.group))
}

/// The registry entry of an output name.
pub fn output(name: &str) -> Option<&'static OutputDef> {
    OUTPUTS.iter().find(|o| o.name == name)
}

/// The CSV header of `rpsgen solve` for `groups`: `t` and the outputs' names.
pub fn csv_header(groups: &[Group]) -> String {
    std::iter::once("t").chain(outputs_of(groups).map(|o| o.name)).collect::<Vec<_>>().join(",")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_kernel_output_is_registered_once() {
        let mut seen = [0; N_INVERSE_OUT];
        for o in &OUTPUTS {
            seen[o.index] += 1;
            assert_eq!(INVERSE_OUT_NAMES[o.index], o.name);
        }
        assert_eq!(seen, [1; N_INVERSE_OUT]);
        assert_eq!(csv_header(&[Group::Motion]), "t,F1,F2,F3,L1,L2,L3,Ld1,Ld2,Ld3,x,y,detJA,Ldd1,Ldd2,Ldd3,xd,yd");
    }
}
