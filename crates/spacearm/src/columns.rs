//! The output columns: one table ([`COLUMNS`]) of every column's name, unit, group, meaning, the
//! stage of the computation it needs and how its value is computed. The names of a
//! [`crate::Trajectory`] (the CSV header), its values, the column table of `docs/scenario.md` (a
//! test checks the page against [`markdown_table`]) and the Python module's column list all come
//! from it.
//!
//! A column whose name holds `{i}` is one column per joint (`theta{i}` → `theta1` … `thetaN`).
//! A [`Selection`] picks columns in table order and knows the most expensive [`Stage`] they
//! need, so a simulation computes at each sample only what its columns read.

use crate::data::Data;
use crate::energy::EnergyBalance;
use crate::momentum::Momentum;

/// The column groups, named as an `[output]` selection may name them.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Group {
    /// `t`, in every output.
    Time,
    /// θ, θ̇, θ̈.
    Joints,
    /// The ender's displacement, velocity and acceleration in the base frame.
    Ender,
    /// The base's rotation and acceleration.
    Base,
    /// The ender load acting.
    Loads,
    /// The generalized forces by source.
    Torques,
    /// The energy balance.
    Energy,
    /// The system's momentum.
    Momentum,
    /// The motors of two-mass joints (`[joint.motor]`): θ_m, θ̇_m and their friction.
    Motors,
    /// The bristle deflections of LuGre friction.
    Bristles,
}

impl Group {
    /// Every group, in the order of the table.
    pub const ALL: [Group; 10] = [
        Group::Time,
        Group::Joints,
        Group::Ender,
        Group::Base,
        Group::Loads,
        Group::Torques,
        Group::Energy,
        Group::Momentum,
        Group::Motors,
        Group::Bristles,
    ];

    /// The group's name.
    pub fn name(self) -> &'static str {
        match self {
            Group::Time => "time",
            Group::Joints => "joints",
            Group::Ender => "ender",
            Group::Base => "base",
            Group::Loads => "loads",
            Group::Torques => "torques",
            Group::Energy => "energy",
            Group::Momentum => "momentum",
            Group::Motors => "motors",
            Group::Bristles => "bristles",
        }
    }

    /// The group called `name`.
    pub fn from_name(name: &str) -> Option<Group> {
        Group::ALL.into_iter().find(|g| g.name() == name)
    }
}

/// What must be computed at a sample before a column can be read, cheapest first; each stage
/// includes the ones before it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Stage {
    /// The integrated state: t, θ, θ̇.
    State,
    /// The ender's position in the base frame (`dynamics::kinematics_base`).
    Displacement,
    /// The whole forward dynamics ([`crate::forward`]): base state (and a prescribed base's
    /// position), θ̈, forces by source.
    Forward,
    /// The system's momentum ([`crate::momentum::momentum`]).
    Momentum,
    /// The ender's velocity and acceleration (`dynamics::ender_motion`).
    EnderMotion,
    /// The energy balance ([`EnergyBalance`]); the works are integrated alongside the motion.
    Energy,
}

/// What a column's value is read from at one sample.
#[derive(Debug, Clone, Copy)]
pub struct Sample<'a> {
    /// The workspace, filled up to the selection's [`Stage`].
    pub data: &'a Data,
    /// The ender's displacement from its rest position in the base frame, p_E − p_E(θ_rest) (m)
    /// (zero below [`Stage::Displacement`]).
    pub displacement: [f64; 2],
    /// The energy balance (zero below [`Stage::Energy`]).
    pub energy: EnergyBalance,
    /// The system's momentum (zero below [`Stage::Momentum`]).
    pub momentum: Momentum,
}

/// One output column (one per joint when `name` holds `{i}`).
#[derive(Debug, Clone, Copy)]
pub struct Column {
    /// The name (`theta{i}` for a per-joint column).
    pub name: &'static str,
    /// The unit.
    pub unit: &'static str,
    /// The group it belongs to.
    pub group: Group,
    /// What it is (a line of `docs/scenario.md`).
    pub meaning: &'static str,
    /// What must be computed before its value can be read.
    pub needs: Stage,
    /// Its value at a sample.
    pub value: Value,
}

impl Column {
    /// True for a column per joint (`name` holds `{i}`).
    pub fn per_joint(&self) -> bool {
        self.name.contains("{i}")
    }

    /// The name of the instance for joint index `i` (from 0): `theta{i}` → `theta{i+1}`.
    pub fn name_for(&self, i: usize) -> String {
        self.name.replace("{i}", &(i + 1).to_string())
    }
}

/// How a column's value is read from a [`Sample`]; the `usize` is the joint index of a
/// per-joint column (0 for the others).
pub type Value = fn(&Sample<'_>, usize) -> f64;

const fn column(
    name: &'static str,
    unit: &'static str,
    group: Group,
    needs: Stage,
    meaning: &'static str,
    value: Value,
) -> Column {
    Column {
        name,
        unit,
        group,
        meaning,
        needs,
        value,
    }
}

use Group as G;
use Stage as S;

/// Every output column, in output order.
///
/// ```
/// use spacearm::columns::{COLUMNS, Group};
///
/// let energy: Vec<&str> = COLUMNS.iter().filter(|c| c.group == Group::Energy).map(|c| c.name).collect();
/// assert_eq!(energy[0], "kinetic_energy");
/// assert_eq!(spacearm::columns::unit_of("tau_spring2"), Some("N·m"));
/// ```
pub const COLUMNS: &[Column] = &[
    column("t", "s", G::Time, S::State, "time", |s, _| s.data.t),
    column(
        "theta{i}",
        "rad",
        G::Joints,
        S::State,
        "joint angle θᵢ",
        |s, i| s.data.q[i],
    ),
    column(
        "theta{i}_dot",
        "rad/s",
        G::Joints,
        S::State,
        "joint rate θ̇ᵢ",
        |s, i| s.data.v[i],
    ),
    column(
        "ender_dx",
        "m",
        G::Ender,
        S::Displacement,
        "ender displacement in the base frame from its rest position, x: p_E − p_E(θ_rest) (p_E − (Σ lᵢ, 0) when every rest angle is 0, as for the paper's arm: its Fig. 2)",
        |s, _| s.displacement[0],
    ),
    column(
        "ender_dy",
        "m",
        G::Ender,
        S::Displacement,
        "ender displacement in the base frame from its rest position, y",
        |s, _| s.displacement[1],
    ),
    column(
        "ender_vx",
        "m/s",
        G::Ender,
        S::EnderMotion,
        "ender velocity relative to the base frame, x",
        |s, _| s.data.ender_vel_b[0],
    ),
    column(
        "ender_vy",
        "m/s",
        G::Ender,
        S::EnderMotion,
        "ender velocity relative to the base frame, y",
        |s, _| s.data.ender_vel_b[1],
    ),
    column(
        "ender_ax",
        "m/s²",
        G::Ender,
        S::EnderMotion,
        "ender acceleration relative to the base frame, x",
        |s, _| s.data.ender_acc_b[0],
    ),
    column(
        "ender_ay",
        "m/s²",
        G::Ender,
        S::EnderMotion,
        "ender acceleration relative to the base frame, y",
        |s, _| s.data.ender_acc_b[1],
    ),
    column(
        "theta{i}_ddot",
        "rad/s²",
        G::Joints,
        S::Forward,
        "joint acceleration θ̈ᵢ",
        |s, i| s.data.a[i],
    ),
    column(
        "base_angle",
        "rad",
        G::Base,
        S::Forward,
        "θ₀, the base's rotation angle (a free base: part of the state)",
        |s, _| s.data.base.angle,
    ),
    column(
        "base_rate",
        "rad/s",
        G::Base,
        S::Forward,
        "ω_z, the base's rotation rate (a free base: part of the state)",
        |s, _| s.data.base.rate,
    ),
    column(
        "base_alpha",
        "rad/s²",
        G::Base,
        S::Forward,
        "α_z, the base's rotational acceleration (a free base: solved for)",
        |s, _| s.data.base.alpha,
    ),
    column(
        "base_ax",
        "m/s²",
        G::Base,
        S::Forward,
        "acceleration of O, world frame, x (a free base: solved for)",
        |s, _| s.data.base.accel_w[0],
    ),
    column(
        "base_ay",
        "m/s²",
        G::Base,
        S::Forward,
        "acceleration of O, world frame, y",
        |s, _| s.data.base.accel_w[1],
    ),
    column(
        "base_x",
        "m",
        G::Base,
        S::Forward,
        "position of O in the world, x (0 at t = 0; a measured motion: its x)",
        |s, _| s.data.base_position_w[0],
    ),
    column(
        "base_y",
        "m",
        G::Base,
        S::Forward,
        "position of O in the world, y",
        |s, _| s.data.base_position_w[1],
    ),
    column(
        "base_vx",
        "m/s",
        G::Base,
        S::Forward,
        "velocity of O, world frame, x",
        |s, _| s.data.base.velocity_w[0],
    ),
    column(
        "base_vy",
        "m/s",
        G::Base,
        S::Forward,
        "velocity of O, world frame, y",
        |s, _| s.data.base.velocity_w[1],
    ),
    column(
        "load_fx",
        "N",
        G::Loads,
        S::Forward,
        "ender force acting, world frame, x",
        |s, _| s.data.force_w[0],
    ),
    column(
        "load_fy",
        "N",
        G::Loads,
        S::Forward,
        "ender force acting, world frame, y",
        |s, _| s.data.force_w[1],
    ),
    column(
        "load_mz",
        "N·m",
        G::Loads,
        S::Forward,
        "ender moment acting",
        |s, _| s.data.moment,
    ),
    column(
        "tau_spring{i}",
        "N·m",
        G::Torques,
        S::Forward,
        "spring torque −kᵢ(θᵢ − θ_rest,i) (with a motor −kᵢ(θᵢ − θ_m,i)); the six sources sum to M θ̈",
        |s, i| s.data.tau_spring[i],
    ),
    column(
        "tau_friction{i}",
        "N·m",
        G::Torques,
        S::Forward,
        "friction torque −f(θ̇ᵢ) (LuGre: −(σ₀z + σ₁ż + σ₂θ̇))",
        |s, i| s.data.tau_friction[i],
    ),
    column(
        "tau_load{i}",
        "N·m",
        G::Torques,
        S::Forward,
        "generalized force of the ender load, J_Eᵀ F + M_z",
        |s, i| s.data.tau_load[i],
    ),
    column(
        "tau_base{i}",
        "N·m",
        G::Torques,
        S::Forward,
        "generalized inertial force of the base motion (a free base: of its solved motion)",
        |s, i| s.data.tau_base[i],
    ),
    column(
        "tau_coriolis{i}",
        "N·m",
        G::Torques,
        S::Forward,
        "Coriolis and centripetal force of the arm on a fixed base",
        |s, i| s.data.tau_coriolis[i],
    ),
    column(
        "tau_drive{i}",
        "N·m",
        G::Torques,
        S::Forward,
        "torque of the joint's drive (`[joint.drive]`; 0 without one); with a motor it acts on the motor, not the link",
        |s, i| s.data.tau_drive[i] + s.data.motor_drive[i],
    ),
    column(
        "kinetic_energy",
        "J",
        G::Energy,
        S::Energy,
        "T_rel = ½ θ̇ᵀMθ̇ (relative to the base); a free base: the whole system's in the inertial frame, ½ q̇ᵀMq̇; with motors plus ½ Σ J_m,i θ̇_m,i²",
        |s, _| s.energy.kinetic,
    ),
    column(
        "spring_energy",
        "J",
        G::Energy,
        S::Energy,
        "V = ½ Σ kᵢ(θᵢ − θ_m,i)² (θ_m = θ_rest at a joint without a motor)",
        |s, _| s.energy.spring,
    ),
    column(
        "work_load",
        "J",
        G::Energy,
        S::Energy,
        "∫ θ̇ᵀτ_load dt since t = 0; a free base: the ender loads' work in the inertial frame, ∫ F·v_E + M_z Ω_N dt",
        |s, _| s.energy.work_load,
    ),
    column(
        "work_base",
        "J",
        G::Energy,
        S::Energy,
        "∫ θ̇ᵀτ_base dt since t = 0; a free base: the work of its loads, force and torque disturbances and attitude control",
        |s, _| s.energy.work_base,
    ),
    column(
        "work_drive",
        "J",
        G::Energy,
        S::Energy,
        "∫ θ̇ᵀτ_drive dt since t = 0 (a drive on a motor: ∫ θ̇_m,i τ_drive,i dt)",
        |s, _| s.energy.work_drive,
    ),
    column(
        "friction_dissipation",
        "J",
        G::Energy,
        S::Energy,
        "−∫ θ̇ᵀτ_friction dt since t = 0, and the motors' −∫ θ̇_mᵀτ_motor_friction dt: ≥ 0 (LuGre's bristles may hand back up to their stored σ₀z²/2)",
        |s, _| s.energy.friction_dissipation,
    ),
    column(
        "capture_energy",
        "J",
        G::Energy,
        S::Energy,
        "sum of the jumps of `kinetic_energy` at captures",
        |s, _| s.energy.capture,
    ),
    column(
        "energy_residual",
        "J",
        G::Energy,
        S::Energy,
        "(T + V) − (T + V)(0) − work_load − work_base − work_drive + friction_dissipation − capture_energy (T: `kinetic_energy`): zero but for integration error (interpolated samples carry the dense output's error)",
        |s, _| s.energy.residual,
    ),
    column(
        "momentum_x",
        "N·s",
        G::Momentum,
        S::Momentum,
        "linear momentum of the system, world frame, x (a prescribed base: of the arm and its captured targets only)",
        |s, _| s.momentum.linear[0],
    ),
    column(
        "momentum_y",
        "N·s",
        G::Momentum,
        S::Momentum,
        "linear momentum of the system, world frame, y",
        |s, _| s.momentum.linear[1],
    ),
    column(
        "angular_momentum",
        "N·m·s",
        G::Momentum,
        S::Momentum,
        "angular momentum of the system about the world origin (a prescribed base: of the arm)",
        |s, _| s.momentum.angular,
    ),
    column(
        "theta_m{i}",
        "rad",
        G::Motors,
        S::State,
        "motor angle θ_m,i of a two-mass joint (`[joint.motor]`; without one the spring's locked end θ_rest,i)",
        |s, i| s.data.motor_q[i],
    ),
    column(
        "theta_m{i}_dot",
        "rad/s",
        G::Motors,
        S::State,
        "motor rate θ̇_m,i (0 without a motor)",
        |s, i| s.data.motor_v[i],
    ),
    column(
        "tau_motor_friction{i}",
        "N·m",
        G::Motors,
        S::Forward,
        "friction torque on the motor, −f_m(θ̇_m,i) (0 without a motor)",
        |s, i| s.data.tau_motor_friction[i],
    ),
    column(
        "bristle{i}",
        "rad",
        G::Bristles,
        S::State,
        "bristle deflection z of the joint's LuGre friction (0 with another law)",
        |s, i| s.data.bristle[i],
    ),
    column(
        "motor_bristle{i}",
        "rad",
        G::Bristles,
        S::State,
        "bristle deflection z_m of the motor's LuGre friction (0 with another law or without a motor)",
        |s, i| s.data.motor_bristle[i],
    ),
];

/// The columns of the lean output ([`crate::Output::Ender`]): time, joint angles and rates and
/// the ender displacement.
pub const ENDER: [&str; 5] = ["t", "theta{i}", "theta{i}_dot", "ender_dx", "ender_dy"];

pub use crate::model::Format;

/// A name of an `[output] columns` list that is neither a group nor a column of this arm.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("unknown column or group {name:?}: expected one of {expected}")]
pub struct UnknownColumn {
    /// Its position in the list (from 0).
    pub index: usize,
    /// The name as given.
    pub name: String,
    /// The groups and the column names of an arm of this many links, comma-separated.
    pub expected: String,
}

/// A choice of columns for an arm of N links: the table's entries in table order, each
/// per-joint entry expanded N times.
#[derive(Debug, Clone)]
pub struct Selection {
    /// The number of links the per-joint columns were expanded for.
    n: usize,
    /// (column, joint index) in output order.
    entries: Vec<(&'static Column, usize)>,
    /// Each entry's value function with its joint index (the hot loop of a row reads only this).
    values: Vec<(Value, usize)>,
    /// The most expensive stage any of them needs.
    needs: Stage,
}

impl Selection {
    /// The columns of [`COLUMNS`] that `keep` accepts, for N links.
    pub fn new(n: usize, keep: impl Fn(&Column) -> bool) -> Selection {
        Selection::of_instances(n, |c, _| keep(c))
    }

    /// The column instances (column, joint index) that `keep` accepts, for N links, in table
    /// order.
    fn of_instances(n: usize, keep: impl Fn(&Column, usize) -> bool) -> Selection {
        let mut entries = Vec::new();
        for c in COLUMNS {
            let count = if c.per_joint() { n } else { 1 };
            entries.extend((0..count).filter(|&i| keep(c, i)).map(|i| (c, i)));
        }
        let needs = entries
            .iter()
            .map(|(c, _)| c.needs)
            .max()
            .unwrap_or(Stage::State);
        let values = entries.iter().map(|(c, i)| (c.value, *i)).collect();
        Selection {
            n,
            entries,
            values,
            needs,
        }
    }

    /// The columns an `[output] columns` list names, for N links: `t` always, then in table
    /// order every column of each named group (`joints`, `ender`, `base`, `loads`, `torques`,
    /// `energy`: [`Group::name`]) and each named column — an instance (`theta2`, `tau_spring1`)
    /// or a per-joint column by its table name (`theta{i}`: every joint). Repeats are ignored.
    ///
    /// # Errors
    /// The first name that is neither, with every name that would do.
    pub fn parse(n: usize, names: &[impl AsRef<str>]) -> Result<Selection, UnknownColumn> {
        // the (column, joint) instances asked for, as table positions
        let mut wanted: Vec<(usize, Option<usize>)> = vec![(0, None)];
        for (index, name) in names.iter().enumerate() {
            let name = name.as_ref();
            if let Some(g) = Group::from_name(name) {
                wanted.extend(
                    COLUMNS
                        .iter()
                        .enumerate()
                        .filter(|(_, c)| c.group == g)
                        .map(|(j, _)| (j, None)),
                );
                continue;
            }
            let found = COLUMNS.iter().enumerate().find_map(|(j, c)| {
                if c.name == name {
                    return Some((j, None));
                }
                instance_of(c, name)
                    .filter(|&i| i < n)
                    .map(|i| (j, Some(i)))
            });
            match found {
                Some(w) => wanted.push(w),
                None => {
                    return Err(UnknownColumn {
                        index,
                        name: name.to_string(),
                        expected: expected_names(n),
                    });
                }
            }
        }
        Ok(Selection::of_instances(n, |c, i| {
            let j = COLUMNS
                .iter()
                .position(|x| std::ptr::eq(x, c))
                .unwrap_or(usize::MAX);
            wanted
                .iter()
                .any(|&(k, inst)| k == j && inst.is_none_or(|x| x == i))
        }))
    }

    /// The number of links the selection is for.
    pub fn links(&self) -> usize {
        self.n
    }

    /// True when the selection holds the column called `name` (an output name: `theta1`).
    pub fn contains(&self, name: &str) -> bool {
        self.entries.iter().any(|(c, i)| {
            if c.per_joint() {
                instance_of(c, name) == Some(*i)
            } else {
                c.name == name
            }
        })
    }

    /// Every column.
    pub fn all(n: usize) -> Selection {
        Selection::new(n, |_| true)
    }

    /// The columns of `model`'s full output ([`crate::Output::Full`]): every column but the
    /// groups that do not apply to it — `motors` without a `[joint.motor]`, `bristles` without
    /// LuGre friction.
    pub fn full(model: &crate::Model) -> Selection {
        use crate::joint_states::JointState;
        // the groups of the joints' own states, from the one list of them
        let layout = crate::joint_states::layout(model);
        let motors = layout
            .iter()
            .any(|s| matches!(s, JointState::MotorAngle(_)));
        let bristles = layout
            .iter()
            .any(|s| matches!(s, JointState::Bristle(_) | JointState::MotorBristle(_)));
        Selection::new(model.n(), |c| match c.group {
            Group::Motors => motors,
            Group::Bristles => bristles,
            _ => true,
        })
    }

    /// The columns named in `names` (table names, `theta{i}` for a per-joint column).
    pub fn named(n: usize, names: &[&str]) -> Selection {
        Selection::new(n, |c| names.contains(&c.name))
    }

    /// The output names, in order (`theta1`, …).
    pub fn names(&self) -> Vec<String> {
        self.entries.iter().map(|(c, i)| c.name_for(*i)).collect()
    }

    /// Number of output columns.
    pub fn len(&self) -> usize {
        self.entries.len()
    }

    /// True when no column is selected.
    pub fn is_empty(&self) -> bool {
        self.entries.is_empty()
    }

    /// The most expensive stage the columns need.
    pub fn needs(&self) -> Stage {
        self.needs
    }

    /// Append the columns' values at `sample` to `columns` (one vector per selected column).
    #[inline]
    pub fn push_values(&self, sample: &Sample<'_>, columns: &mut [Vec<f64>]) {
        for (&(value, i), column) in self.values.iter().zip(columns) {
            column.push(value(sample, i));
        }
    }
}

impl PartialEq for Selection {
    // the same columns in the same order (the value functions follow from the entries)
    fn eq(&self, other: &Selection) -> bool {
        self.n == other.n
            && self.entries.len() == other.entries.len()
            && self
                .entries
                .iter()
                .zip(&other.entries)
                .all(|((a, i), (b, j))| std::ptr::eq(*a, *b) && i == j)
    }
}

/// The joint index (from 0) of `name` as an instance of the per-joint column `c`
/// (`theta2` of `theta{i}` → 1).
fn instance_of(c: &Column, name: &str) -> Option<usize> {
    let (head, tail) = c.name.split_once("{i}")?;
    let digits = name.strip_prefix(head)?.strip_suffix(tail)?;
    if digits.is_empty() || !digits.bytes().all(|b| b.is_ascii_digit()) || digits.starts_with('0') {
        return None;
    }
    digits.parse::<usize>().ok()?.checked_sub(1)
}

/// The names an `[output] columns` list may hold for N links, for messages: the groups, then
/// the columns (a per-joint column as `theta1…thetaN`).
fn expected_names(n: usize) -> String {
    let groups = Group::ALL
        .iter()
        .filter(|g| **g != Group::Time)
        .map(|g| g.name());
    let columns = COLUMNS.iter().map(|c| {
        if !c.per_joint() {
            c.name.to_string()
        } else if n == 1 {
            c.name_for(0)
        } else {
            format!("{}…{}", c.name_for(0), c.name_for(n - 1))
        }
    });
    let g: Vec<&str> = groups.collect();
    let c: Vec<String> = columns.collect();
    format!(
        "the groups {} or the columns {}",
        g.join(", "),
        c.join(", ")
    )
}

/// The unit of the output column called `name` (`theta2` is `theta{i}`'s), if there is one.
pub fn unit_of(name: &str) -> Option<&'static str> {
    COLUMNS.iter().find(|c| matches(c, name)).map(|c| c.unit)
}

/// True when `name` is column `c` or, for a per-joint column, one of its instances.
fn matches(c: &Column, name: &str) -> bool {
    if c.per_joint() {
        instance_of(c, name).is_some()
    } else {
        c.name == name
    }
}

/// The column table of `docs/scenario.md`: one row per entry of [`COLUMNS`].
pub fn markdown_table() -> String {
    let mut out = String::from("| column | unit | group | meaning |\n|---|---|---|---|\n");
    for c in COLUMNS {
        out.push_str(&format!(
            "| `{}` | {} | {} | {} |\n",
            c.name,
            c.unit,
            c.group.name(),
            c.meaning
        ));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_list_names_groups_instances_and_per_joint_columns_in_table_order() {
        let s = Selection::parse(3, &["tau_spring{i}", "ender", "theta2", "ender_dx"]).unwrap();
        let names = s.names();
        assert_eq!(
            names,
            [
                "t",
                "theta2",
                "ender_dx",
                "ender_dy",
                "ender_vx",
                "ender_vy",
                "ender_ax",
                "ender_ay",
                "tau_spring1",
                "tau_spring2",
                "tau_spring3"
            ]
        );
        assert_eq!(s.links(), 3);
        assert_eq!(s.needs(), Stage::EnderMotion);
        assert!(s.contains("theta2") && !s.contains("theta1") && !s.contains("theta4"));
        // t alone, and the cheapest stage that gives a column
        let t = Selection::parse(2, &[] as &[&str]).unwrap();
        assert_eq!(t.names(), ["t"]);
        assert_eq!(t.needs(), Stage::State);
        let d = Selection::parse(2, &["ender_dy"]).unwrap();
        assert_eq!(d.needs(), Stage::Displacement);
        let e = Selection::parse(2, &["capture_energy"]).unwrap();
        assert_eq!(e.needs(), Stage::Energy);
    }

    #[test]
    fn every_group_is_its_columns_and_all_groups_are_every_column() {
        let groups: Vec<&str> = Group::ALL.iter().skip(1).map(|g| g.name()).collect();
        assert_eq!(
            groups,
            [
                "joints", "ender", "base", "loads", "torques", "energy", "momentum", "motors",
                "bristles"
            ]
        );
        assert_eq!(Selection::parse(2, &groups).unwrap(), Selection::all(2));
        for g in Group::ALL.iter().skip(1) {
            let s = Selection::parse(2, &[g.name()]).unwrap();
            let want = Selection::new(2, |c| c.group == *g || c.group == Group::Time);
            assert_eq!(s, want, "{}", g.name());
        }
    }

    #[test]
    fn an_unknown_name_is_reported_with_its_index_and_the_names_that_would_do() {
        for (names, index, bad) in [
            (vec!["ender", "theta3"], 1, "theta3"),
            (vec!["theta0"], 0, "theta0"),
            (vec!["theta01"], 0, "theta01"),
            (vec!["Ender"], 0, "Ender"),
            (vec!["joints", "tau_spring"], 1, "tau_spring"),
        ] {
            let e = Selection::parse(2, &names).unwrap_err();
            assert_eq!((e.index, e.name.as_str()), (index, bad));
            assert!(
                e.expected.contains(
                    "joints, ender, base, loads, torques, energy, momentum, motors, bristles"
                ) && e.expected.contains("theta1…theta2"),
                "{}",
                e.expected
            );
        }
    }

    #[test]
    fn format_names_round_trip() {
        for f in Format::ALL {
            assert_eq!(Format::from_name(f.name()), Some(f));
        }
        assert_eq!(Format::NAMES, Format::ALL.map(Format::name));
        assert_eq!(Format::from_name("CSV"), None);
    }
}
