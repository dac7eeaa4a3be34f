//! Reading a parsed [`Scenario`] into a [`Model`]: one small function per table, each filling
//! the defaults and refusing what the file's structure gets wrong (a law's foreign keys, a vector
//! of the wrong size, tables that must come together). The numbers themselves are checked once,
//! by [`Model::validate`], which [`Model::new`] calls last.

use crate::base::{Attitude, FreeBase};
use crate::base::{BaseMotion, BaseRotation, MotionTable};
use crate::checks::{positive, quoted};
use crate::error::ModelError;
use crate::friction::Friction;
use crate::loads::{Load, LoadPulse, LoadTable, PulseShape};
use crate::model::{
    Analysis, Capture, Format, Joint, Link, Method, Model, Motor, OutputSettings, Solver,
};
use crate::tables::LinearTable;

use super::disturbance::disturbance;
use super::drive::drive;
use super::friction::friction;
use super::spec::{BaseSpec, CaptureSpec, LoadSpec, Scenario};

impl Model {
    /// Validate a parsed scenario and fill in its defaults.
    pub fn new(spec: &Scenario) -> Result<Model, ModelError> {
        // first: the defaults and the disturbances' realizations depend on the duration
        let duration = positive("duration", spec.duration)?;
        positive("output_rate", spec.output_rate)?;
        let (links, joints) = links_and_joints(spec)?;
        let n = links.len();
        let init = spec.initial.clone().unwrap_or_default();
        let model = Model {
            name: spec.name.clone().unwrap_or_else(|| "scenario".into()),
            links,
            joints,
            base: base(spec, duration)?,
            free_base: free_base(spec)?,
            loads: loads(spec)?,
            captures: captures(spec)?,
            initial_angles: init.angles.unwrap_or_else(|| vec![0.0; n]),
            initial_rates: init.rates.unwrap_or_else(|| vec![0.0; n]),
            initial_motor_angles: init.motor_angles,
            initial_motor_rates: init.motor_rates,
            initial_bristle: init.bristle,
            duration,
            output_rate: spec.output_rate,
            solver: solver(spec, duration)?,
            analysis: analysis(spec, duration),
            output: output(spec)?,
        };
        model.validate()?;
        Ok(model)
    }
}

/// `[[link]]` and `[[joint]]`: both omitted (the paper's arm) or N of each.
fn links_and_joints(spec: &Scenario) -> Result<(Vec<Link>, Vec<Joint>), ModelError> {
    match (spec.links.is_empty(), spec.joints.is_empty()) {
        (true, true) => return Ok((vec![Link::PAPER; 2], vec![Joint::PAPER; 2])),
        (false, true) | (true, false) => {
            let (given, missing) = if spec.joints.is_empty() {
                ("link", "joint")
            } else {
                ("joint", "link")
            };
            return Err(ModelError::invalid(
                given,
                format!(
                    "[[{given}]] tables are given but no [[{missing}]] tables: give both (one of each per link) or neither (the paper's arm)"
                ),
            ));
        }
        (false, false) => {}
    }
    if spec.links.len() != spec.joints.len() {
        return Err(ModelError::invalid(
            "joint",
            format!(
                "{} [[link]] tables but {} [[joint]] tables; expected one joint per link",
                spec.links.len(),
                spec.joints.len()
            ),
        ));
    }
    let links = spec.links.iter().map(|l| Link {
        length: l.length,
        com: l.com,
        mass: l.mass,
        inertia: l.inertia,
    });
    let joints = spec.joints.iter().enumerate().map(|(i, j)| {
        Ok(Joint {
            stiffness: j.stiffness,
            rest_angle: j.rest_angle.unwrap_or(0.0),
            friction: match &j.friction {
                None => Friction::None,
                Some(f) => friction(&format!("joint[{i}].friction"), f)?,
            },
            drive: match &j.drive {
                None => None,
                Some(d) => Some(drive(&format!("joint[{i}].drive"), d)?),
            },
            motor: match &j.motor {
                None => None,
                Some(m) => Some(Motor {
                    inertia: m.inertia,
                    friction: match &m.friction {
                        None => Friction::None,
                        Some(f) => friction(&format!("joint[{i}].motor.friction"), f)?,
                    },
                }),
            },
        })
    });
    Ok((links.collect(), joints.collect::<Result<_, ModelError>>()?))
}

/// `[solver]`: the method by name, the step's default by method.
fn solver(spec: &Scenario, duration: f64) -> Result<Solver, ModelError> {
    let s = spec.solver.clone().unwrap_or_default();
    let name = s.method.as_deref().unwrap_or(Method::Dop853.name());
    let method = Method::from_name(name).ok_or_else(|| {
        ModelError::invalid(
            "solver.method",
            format!(
                "unknown method \"{name}\"; expected one of {}",
                quoted(Method::ALL.map(Method::name))
            ),
        )
    })?;
    // RK4: 1 ms; adaptive methods: no limit (the whole run)
    let step_default = if method.is_adaptive() { duration } else { 1e-3 };
    Ok(Solver {
        method,
        rtol: s.rtol.unwrap_or(1e-9),
        atol: s.atol.unwrap_or(1e-12),
        step: s.step.unwrap_or(step_default),
        max_steps: usize::try_from(s.max_steps.unwrap_or(1_000_000)).unwrap_or(usize::MAX),
        step_is_default: s.step.is_none(),
    })
}

/// `[base]`, `[base.rotation]`, `[base.motion]` and the `[[base.disturbance]]` tables
/// (realizations drawn here).
fn base(spec: &Scenario, duration: f64) -> Result<BaseMotion, ModelError> {
    let b = spec.base.clone().unwrap_or_default();
    let free = b.free.unwrap_or(false);
    check_base_keys(&b, free)?;
    let motion = match &b.motion {
        None => None,
        Some(m) => {
            // a measured motion replaces the deterministic one
            for (name, given) in [
                ("velocity", b.velocity.is_some()),
                ("acceleration", b.acceleration.is_some()),
                ("rotation", b.rotation.is_some()),
            ] {
                if given {
                    return Err(ModelError::invalid(
                        format!("base.{name}"),
                        "exclusive with [base.motion]: a measured motion gives the base's velocity, acceleration and rotation",
                    ));
                }
            }
            let Some(t) = &m.table else {
                return Err(unread_file("base.motion", m.file.as_deref()));
            };
            if m.file.is_some() {
                return Err(ModelError::invalid(
                    "base.motion.file",
                    "exclusive with [base.motion.table]: give the table in a file or written out, not both",
                ));
            }
            let cols = [("x", &t.x), ("y", &t.y), ("angle", &t.angle)];
            table_columns("base.motion.table", &t.t, &cols, MotionTable::MIN_ROWS)?;
            Some(MotionTable::new(
                t.t.clone(),
                t.x.clone(),
                t.y.clone(),
                t.angle.clone(),
            ))
        }
    };
    Ok(BaseMotion {
        velocity: pair("base.velocity", &b.velocity)?,
        acceleration: pair("base.acceleration", &b.acceleration)?,
        rotation: b.rotation.map(|r| BaseRotation {
            rate_amplitude: r.rate_amplitude,
            frequency: r.frequency,
            phase: r.phase.unwrap_or(0.0),
        }),
        disturbances: b
            .disturbances
            .iter()
            .enumerate()
            .map(|(i, d)| disturbance(&format!("base.disturbance[{i}]"), d, duration, free))
            .collect::<Result<_, _>>()?,
        motion,
    })
}

/// The keys of `[base]` that only one kind of base takes: the free base's body, rate,
/// controller and thrusters need `free = true`; a prescribed acceleration or rotation cannot
/// be given to a free base, whose motion follows from the forces on it.
fn check_base_keys(b: &BaseSpec, free: bool) -> Result<(), ModelError> {
    let only_free = [
        ("mass", b.mass.is_some()),
        ("inertia", b.inertia.is_some()),
        ("mount", b.mount.is_some()),
        ("rate", b.rate.is_some()),
        ("attitude", b.attitude.is_some()),
        ("load", !b.loads.is_empty()),
    ];
    let only_prescribed = [
        ("acceleration", b.acceleration.is_some()),
        ("rotation", b.rotation.is_some()),
        ("motion", b.motion.is_some()),
    ];
    if !free {
        if let Some((key, _)) = only_free.iter().find(|(_, given)| *given) {
            return Err(ModelError::invalid(
                format!("base.{key}"),
                "applies only to a free-floating base (`free = true` in [base]); a prescribed base's motion is given, so its body, attitude control and thrusters do not enter",
            ));
        }
    } else if let Some((key, _)) = only_prescribed.iter().find(|(_, given)| *given) {
        let how = match *key {
            "acceleration" => "push it with [[base.load]] forces (thrusters)",
            "rotation" => "turn it with `rate`, [base.attitude] or [[base.load]] moments",
            _ => "a measured base motion prescribes the base: leave out `free = true` to replay it",
        };
        return Err(ModelError::invalid(
            format!("base.{key}"),
            format!(
                "does not apply to a free-floating base (`free = true`): its motion follows from the forces on it; {how}"
            ),
        ));
    }
    Ok(())
}

/// The error for a table whose file the reader did not read (a scenario given as text, not as
/// a file: [`crate::scenario::load_str`] reads no file).
fn unread_file(key: &str, file: Option<&str>) -> ModelError {
    match file {
        Some(f) => ModelError::invalid(
            format!("{key}.file"),
            format!(
                "the table file \"{f}\" was not read: load the scenario from its file (spacearm run FILE, spacearm.load(path)) so that files are found relative to it"
            ),
        ),
        None => ModelError::invalid(
            format!("{key}.file"),
            format!("missing: [{key}] needs a `file` (or a [{key}.table] written out)"),
        ),
    }
}

/// The columns of a table written out: times strictly increasing and finite, at least
/// `min_rows` of them, every other column as long (values are checked by `Model::validate`).
fn table_columns(
    key: &str,
    t: &[f64],
    columns: &[(&str, &Vec<f64>)],
    min_rows: usize,
) -> Result<(), ModelError> {
    if t.len() < min_rows {
        return Err(ModelError::invalid(
            format!("{key}.t"),
            format!("{} times; the table needs at least {min_rows}", t.len()),
        ));
    }
    crate::checks::increasing(&format!("{key}.t"), t)?;
    for (name, c) in columns {
        if c.len() != t.len() {
            return Err(ModelError::invalid(
                format!("{key}.{name}"),
                format!(
                    "{} values for {} times; expected one per time",
                    c.len(),
                    t.len()
                ),
            ));
        }
    }
    Ok(())
}

/// `[base]` with `free = true`: the body (mass and inertia required), mount, initial rate,
/// `[base.attitude]` and `[[base.load]]`; `None` for a prescribed base.
fn free_base(spec: &Scenario) -> Result<Option<FreeBase>, ModelError> {
    let b = spec.base.clone().unwrap_or_default();
    if !b.free.unwrap_or(false) {
        return Ok(None);
    }
    let missing = |key: &str, what: &str| {
        ModelError::invalid(
            format!("base.{key}"),
            format!("missing: a free base (`free = true`) needs its {what}"),
        )
    };
    Ok(Some(FreeBase {
        mass: b.mass.ok_or_else(|| missing("mass", "mass (kg)"))?,
        inertia: b
            .inertia
            .ok_or_else(|| missing("inertia", "inertia about its centre of mass (kg·m²)"))?,
        mount: pair("base.mount", &b.mount)?,
        rate: b.rate.unwrap_or(0.0),
        attitude: b.attitude.map(|a| Attitude {
            kp: a.kp,
            kd: a.kd,
            target: a.target.unwrap_or(0.0),
        }),
        loads: base_pulses(&b.loads)?,
    }))
}

/// The `[[base.load]]` tables: pulses (rectangle or half-sine) on the base's centre of mass.
fn base_pulses(specs: &[LoadSpec]) -> Result<Vec<LoadPulse>, ModelError> {
    specs
        .iter()
        .enumerate()
        .map(|(i, l)| {
            let key = format!("base.load[{i}]");
            if l.file.is_some() || l.table.is_some() {
                return Err(ModelError::invalid(
                    format!("{key}.file"),
                    "a base load is a pulse (`start`, `duration`, `force`, `moment`, `shape`); load tables act on the ender ([[load]])",
                ));
            }
            pulse(&key, l)
        })
        .collect()
}

/// The `[[load]]` tables.
fn loads(spec: &Scenario) -> Result<Vec<Load>, ModelError> {
    spec.loads
        .iter()
        .enumerate()
        .map(|(i, l)| load(&format!("load[{i}]"), l))
        .collect()
}

/// One `[[load]]`: a pulse, or a table (read from its file, or written out).
fn load(key: &str, l: &LoadSpec) -> Result<Load, ModelError> {
    if l.file.is_some() || l.table.is_some() {
        // a table: none of a pulse's keys
        for (name, given) in [
            ("start", l.start.is_some()),
            ("duration", l.duration.is_some()),
            ("force", l.force.is_some()),
            ("moment", l.moment.is_some()),
            ("shape", l.shape.is_some()),
        ] {
            if given {
                return Err(ModelError::invalid(
                    format!("{key}.{name}"),
                    "exclusive with `file`: a load table gives its own times, forces and moments",
                ));
            }
        }
        let Some(t) = &l.table else {
            return Err(unread_file(key, l.file.as_deref()));
        };
        if l.file.is_some() {
            return Err(ModelError::invalid(
                format!("{key}.file"),
                "exclusive with [load.table]: give the table in a file or written out, not both",
            ));
        }
        let cols = [("fx", &t.fx), ("fy", &t.fy), ("mz", &t.mz)];
        table_columns(&format!("{key}.table"), &t.t, &cols, 2)?;
        return Ok(Load::Table(LoadTable {
            table: LinearTable {
                times: t.t.clone(),
                channels: vec![t.fx.clone(), t.fy.clone(), t.mz.clone()],
            },
        }));
    }
    Ok(Load::Pulse(pulse(key, l)?))
}

/// A pulse table (`[[load]]` without `file`, or `[[base.load]]`); `key` is its path.
fn pulse(key: &str, l: &LoadSpec) -> Result<LoadPulse, ModelError> {
    let required = |name: &str, v: Option<f64>| {
        v.ok_or_else(|| {
            ModelError::invalid(
                format!("{key}.{name}"),
                "missing: a load pulse needs `start` and `duration` (or give a table `file`)",
            )
        })
    };
    let shape = match l.shape.as_deref() {
        None => PulseShape::Rectangle,
        Some(name) => PulseShape::from_name(name).ok_or_else(|| {
            ModelError::invalid(
                format!("{key}.shape"),
                format!(
                    "unknown pulse shape \"{name}\"; expected one of {}",
                    quoted(PulseShape::ALL.map(PulseShape::name))
                ),
            )
        })?,
    };
    Ok(LoadPulse {
        start: required("start", l.start)?,
        duration: required("duration", l.duration)?,
        force: pair(&format!("{key}.force"), &l.force)?,
        moment: l.moment.unwrap_or(0.0),
        shape,
    })
}

/// The `[[capture]]` tables, sorted by time.
fn captures(spec: &Scenario) -> Result<Vec<Capture>, ModelError> {
    let mut captures = spec
        .captures
        .iter()
        .enumerate()
        .map(|(i, c)| capture(&format!("capture[{i}]"), c))
        .collect::<Result<Vec<_>, _>>()?;
    captures.sort_by(|a, b| a.time.total_cmp(&b.time));
    Ok(captures)
}

/// One `[[capture]]` table; `key` is its path.
fn capture(key: &str, c: &CaptureSpec) -> Result<Capture, ModelError> {
    if c.angular_velocity.is_some() && c.velocity.is_none() {
        return Err(ModelError::invalid(
            format!("{key}.angular_velocity"),
            "only used with `velocity` (a plastic capture); give both or neither",
        ));
    }
    Ok(Capture {
        time: c.time,
        mass: c.mass,
        inertia: c.inertia.unwrap_or(0.0),
        offset: c.offset.unwrap_or(0.0),
        velocity: match &c.velocity {
            None => None,
            v => Some(pair(&format!("{key}.velocity"), v)?),
        },
        angular_velocity: c.angular_velocity.unwrap_or(0.0),
    })
}

/// `[analysis]`: the tail window's default is min(1 s, duration).
fn analysis(spec: &Scenario, duration: f64) -> Analysis {
    let a = spec.analysis.clone().unwrap_or_default();
    let d = Analysis::default();
    Analysis {
        tail: a.tail.unwrap_or(d.tail.min(duration)),
        band: a.band.unwrap_or(d.band),
        dominant_count: a.dominant_count.map_or(d.dominant_count, |c| {
            usize::try_from(c).unwrap_or(usize::MAX)
        }),
        tail_is_default: a.tail.is_none(),
        max_frequency: a.max_frequency,
    }
}

/// `[output]`: the columns (checked by [`Model::validate`]) and the format by name.
fn output(spec: &Scenario) -> Result<OutputSettings, ModelError> {
    let o = spec.output.clone().unwrap_or_default();
    let format = match o.format.as_deref() {
        None => Format::default(),
        Some(name) => Format::from_name(name).ok_or_else(|| {
            ModelError::invalid(
                "output.format",
                format!(
                    "unknown format \"{name}\"; expected one of {}",
                    quoted(Format::NAMES)
                ),
            )
        })?,
    };
    Ok(OutputSettings {
        columns: o.columns,
        format,
    })
}

/// A 2-vector `[x, y]` (default zero); its components are checked by [`Model::validate`].
fn pair(key: &str, v: &Option<Vec<f64>>) -> Result<[f64; 2], ModelError> {
    match v.as_deref() {
        None => Ok([0.0; 2]),
        Some(&[x, y]) => Ok([x, y]),
        Some(v) => Err(ModelError::invalid(
            key,
            format!("expected 2 components [x, y], got {}", v.len()),
        )),
    }
}
