//! The output registry: every value the engines give a user, once, with its unit, its
//! description, its group and what it depends on. The CLI columns, the golden files, the C
//! harnesses and the FMU variables are all read off this table, so an output group is a set
//! of rows here (and its mathematics), not code spread over the exports.

use crate::design::{DESIGN_OUT_NAMES, N_DESIGN_OUT};

/// An output group, as `rpsgen solve --outputs` names them.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Group {
    /// Forces and leg kinematics: the columns of `rpsgen solve` by default.
    Motion,
    /// The joint reactions of MODEL.md section 11.
    Reactions,
    /// The hydraulic quantities of MODEL.md section 12 (needs a `[hydraulics]` table).
    Hydraulics,
}

impl Group {
    pub const ALL: [Group; 3] = [Group::Motion, Group::Reactions, Group::Hydraulics];

    /// The name on the command line.
    pub const fn name(self) -> &'static str {
        match self {
            Group::Motion => "motion",
            Group::Reactions => "reactions",
            Group::Hydraulics => "hydraulics",
        }
    }

    /// The group of a command-line name.
    pub fn from_name(name: &str) -> Option<Group> {
        Group::ALL.into_iter().find(|g| g.name() == name)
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
    /// Position in `DesignOutput::to_array` (found by name at compile time); the motion
    /// outputs come first, at their `InverseOutput::to_array` positions.
    pub index: usize,
    /// Only with a supply pressure (the hydraulic margins).
    pub needs_supply_pressure: bool,
    /// Whether the value depends on the loads (masses, inertias, gravity, the platform's
    /// external wrench): the forces and what follows from them. False for the kinematic
    /// outputs (leg lengths and their derivatives, x, y, det JA, the flows). The FMUs read it
    /// for the dependencies on their external-wrench inputs.
    pub depends_on_loads: bool,
}

impl OutputDef {
    /// This output's value in a `DesignOutput::to_array` (or, for the motion group, an
    /// `InverseOutput::to_array`).
    pub fn of(&self, values: &[f64]) -> f64 {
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

/// The position of `name` in [`DESIGN_OUT_NAMES`]; a name that is not there stops the build.
const fn design_index(name: &str) -> usize {
    let mut i = 0;
    while i < N_DESIGN_OUT {
        if same(DESIGN_OUT_NAMES[i], name) {
            return i;
        }
        i += 1;
    }
    panic!("an output of the registry is not a DesignOutput value")
}

const fn def(group: Group, name: &'static str, unit: &'static str, depends_on: DependsOn, description: &'static str) -> OutputDef {
    OutputDef { name, unit, description, group, depends_on, index: design_index(name), needs_supply_pressure: false, depends_on_loads: false }
}

/// An output that depends on the loads (see [`OutputDef::depends_on_loads`]).
const fn loaded(mut d: OutputDef) -> OutputDef {
    d.depends_on_loads = true;
    d
}

const fn motion(name: &'static str, unit: &'static str, depends_on: DependsOn, description: &'static str) -> OutputDef {
    def(Group::Motion, name, unit, depends_on, description)
}

const fn reaction(name: &'static str, unit: &'static str, description: &'static str) -> OutputDef {
    loaded(def(Group::Reactions, name, unit, DependsOn::Acceleration, description))
}

const fn hydraulic(name: &'static str, unit: &'static str, depends_on: DependsOn, description: &'static str) -> OutputDef {
    def(Group::Hydraulics, name, unit, depends_on, description)
}

/// A hydraulic output that exists only with `hydraulics.supply_pressure`.
const fn margin(name: &'static str, description: &'static str) -> OutputDef {
    let mut d = loaded(def(Group::Hydraulics, name, "Pa", DependsOn::Acceleration, description));
    d.needs_supply_pressure = true;
    d
}

/// Number of registered outputs.
pub const N_OUTPUTS: usize = N_DESIGN_OUT;

use DependsOn::{Acceleration as A, Position as P, Velocity as V};

/// Every output, in the order of `rpsgen solve`'s columns (after `t`).
pub const OUTPUTS: [OutputDef; N_OUTPUTS] = [
    loaded(motion("F1", "N", A, "driving force of actuator 1 along its leg (positive extends the leg)")),
    loaded(motion("F2", "N", A, "driving force of actuator 2 along its leg (positive extends the leg)")),
    loaded(motion("F3", "N", A, "driving force of actuator 3 along its leg (positive extends the leg)")),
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
    reaction("fS1x", "N", "spherical joint 1: force of the platform on piston 1, x (frame A)"),
    reaction("fS1y", "N", "spherical joint 1: force of the platform on piston 1, y (frame A)"),
    reaction("fS1z", "N", "spherical joint 1: force of the platform on piston 1, z (frame A)"),
    reaction("fS2x", "N", "spherical joint 2: force of the platform on piston 2, x (frame A)"),
    reaction("fS2y", "N", "spherical joint 2: force of the platform on piston 2, y (frame A)"),
    reaction("fS2z", "N", "spherical joint 2: force of the platform on piston 2, z (frame A)"),
    reaction("fS3x", "N", "spherical joint 3: force of the platform on piston 3, x (frame A)"),
    reaction("fS3y", "N", "spherical joint 3: force of the platform on piston 3, y (frame A)"),
    reaction("fS3z", "N", "spherical joint 3: force of the platform on piston 3, z (frame A)"),
    reaction("fR1x", "N", "revolute joint 1: force of the base on cylinder 1, x (frame A)"),
    reaction("fR1y", "N", "revolute joint 1: force of the base on cylinder 1, y (frame A)"),
    reaction("fR1z", "N", "revolute joint 1: force of the base on cylinder 1, z (frame A)"),
    reaction("fR2x", "N", "revolute joint 2: force of the base on cylinder 2, x (frame A)"),
    reaction("fR2y", "N", "revolute joint 2: force of the base on cylinder 2, y (frame A)"),
    reaction("fR2z", "N", "revolute joint 2: force of the base on cylinder 2, z (frame A)"),
    reaction("fR3x", "N", "revolute joint 3: force of the base on cylinder 3, x (frame A)"),
    reaction("fR3y", "N", "revolute joint 3: force of the base on cylinder 3, y (frame A)"),
    reaction("fR3z", "N", "revolute joint 3: force of the base on cylinder 3, z (frame A)"),
    reaction("nR1x", "N.m", "revolute joint 1: moment of the base on cylinder 1 about a_1, x (frame A)"),
    reaction("nR1y", "N.m", "revolute joint 1: moment of the base on cylinder 1 about a_1, y (frame A)"),
    reaction("nR1z", "N.m", "revolute joint 1: moment of the base on cylinder 1 about a_1, z (frame A)"),
    reaction("nR2x", "N.m", "revolute joint 2: moment of the base on cylinder 2 about a_2, x (frame A)"),
    reaction("nR2y", "N.m", "revolute joint 2: moment of the base on cylinder 2 about a_2, y (frame A)"),
    reaction("nR2z", "N.m", "revolute joint 2: moment of the base on cylinder 2 about a_2, z (frame A)"),
    reaction("nR3x", "N.m", "revolute joint 3: moment of the base on cylinder 3 about a_3, x (frame A)"),
    reaction("nR3y", "N.m", "revolute joint 3: moment of the base on cylinder 3 about a_3, y (frame A)"),
    reaction("nR3z", "N.m", "revolute joint 3: moment of the base on cylinder 3 about a_3, z (frame A)"),
    loaded(hydraulic("p1", "Pa", A, "load pressure of cylinder 1 (the chamber side1 names)")),
    loaded(hydraulic("p2", "Pa", A, "load pressure of cylinder 2 (the chamber side2 names)")),
    loaded(hydraulic("p3", "Pa", A, "load pressure of cylinder 3 (the chamber side3 names)")),
    loaded(hydraulic("side1", "1", A, "loaded chamber of cylinder 1: +1 cap side (F1 >= 0), -1 rod side")),
    loaded(hydraulic("side2", "1", A, "loaded chamber of cylinder 2: +1 cap side (F2 >= 0), -1 rod side")),
    loaded(hydraulic("side3", "1", A, "loaded chamber of cylinder 3: +1 cap side (F3 >= 0), -1 rod side")),
    hydraulic("Q1", "m3/s", V, "flow into cylinder 1"),
    hydraulic("Q2", "m3/s", V, "flow into cylinder 2"),
    hydraulic("Q3", "m3/s", V, "flow into cylinder 3"),
    loaded(hydraulic("P1", "W", A, "mechanical power F1 Ld1 of cylinder 1 (negative: the load drives it)")),
    loaded(hydraulic("P2", "W", A, "mechanical power F2 Ld2 of cylinder 2 (negative: the load drives it)")),
    loaded(hydraulic("P3", "W", A, "mechanical power F3 Ld3 of cylinder 3 (negative: the load drives it)")),
    margin("margin1", "supply pressure minus p1 (negative: the supply cannot hold the load)"),
    margin("margin2", "supply pressure minus p2 (negative: the supply cannot hold the load)"),
    margin("margin3", "supply pressure minus p3 (negative: the supply cannot hold the load)"),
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
        let mut seen = [0; N_DESIGN_OUT];
        for o in &OUTPUTS {
            seen[o.index] += 1;
            assert_eq!(DESIGN_OUT_NAMES[o.index], o.name);
        }
        assert_eq!(seen, [1; N_DESIGN_OUT]);
        let margins: Vec<&str> = OUTPUTS.iter().filter(|o| o.needs_supply_pressure).map(|o| o.name).collect();
        assert_eq!(margins, ["margin1", "margin2", "margin3"]);
        assert!(outputs_of(&[Group::Motion]).all(|o| o.index < crate::N_INVERSE_OUT));
        let loaded: Vec<&str> = OUTPUTS.iter().filter(|o| o.depends_on_loads).map(|o| o.name).collect();
        let kinematic = ["L1", "L2", "L3", "Ld1", "Ld2", "Ld3", "x", "y", "detJA", "Ldd1", "Ldd2", "Ldd3", "xd", "yd", "Q1", "Q2", "Q3"];
        assert_eq!(loaded.len() + kinematic.len(), N_OUTPUTS);
        assert!(kinematic.iter().all(|k| !loaded.contains(k)) && loaded[..3] == ["F1", "F2", "F3"]);
        assert_eq!(csv_header(&[Group::Motion]), "t,F1,F2,F3,L1,L2,L3,Ld1,Ld2,Ld3,x,y,detJA,Ldd1,Ldd2,Ldd3,xd,yd");
    }
}
