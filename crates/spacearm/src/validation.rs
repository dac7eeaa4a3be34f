//! [`Model::validate`]: every check a model must pass before it is simulated, in one place, with
//! the key paths of the scenario file (so the scenario reader locates its errors), and the
//! limits on what a run may ask for.

use crate::base::BaseMotion;
use crate::capture::attach;
use crate::checks::{
    finite, finite_pair, in_interval, increasing, non_negative, per_link, positive, positive_count,
};
use crate::columns::Selection;
use crate::data::Data;
use crate::disturbance::Channel;
use crate::drive::{Drive, Reference};
use crate::dynamics::{kinematics, mass_matrix};
use crate::error::ModelError;
use crate::friction::Friction;
use crate::linalg;
use crate::loads::{Load, LoadPulse};
use crate::model::{Capture, Joint, Link, Model};
use crate::tables::LinearTable;

/// Largest number of output samples a scenario may ask for (about 1 GB of output per 12 columns).
pub const MAX_SAMPLES: usize = 10_000_000;

/// Most memory (bytes) the output of one run may plan to hold: 4 GiB. A run holds every
/// sample of every column (8 bytes each) and, per event-free piece, the integrated states at its
/// samples; [`Model::validate`] refuses a model whose full output would need more.
pub const MAX_OUTPUT_BYTES: u64 = 4 << 30;

/// Most links an arm may have. One evaluation of the equations of motion costs O(N³) (the
/// Cholesky factorization of M, N³/6 multiply-adds) and a run thousands of evaluations, so 100
/// links already take about a second per simulated second; far beyond, a run would not finish.
pub const MAX_LINKS: usize = 100;

impl Model {
    /// Check every parameter: positive lengths, masses, durations and tolerances, finite
    /// numbers, one joint and one initial angle and rate per link, pulses and captures inside the
    /// simulated interval, each friction law's coefficients, and a mass matrix that is positive
    /// definite (see the `# Errors` section). [`Model::new`] calls it; [`crate::simulate`] calls
    /// it again, so a model changed after it was built is checked before it runs.
    ///
    /// # Errors
    /// The first [`ModelError`] found, in the order of the fields, with the key path of the
    /// scenario file (`link[1].mass`).
    pub fn validate(&self) -> Result<(), ModelError> {
        positive("duration", self.duration)?;
        positive("output_rate", self.output_rate)?;
        self.validate_sample_count()?;
        self.validate_arm()?;
        self.validate_output_memory()?;
        self.validate_solver()?;
        let n = self.n();
        per_link("initial.angles", &self.initial_angles, n)?;
        per_link("initial.rates", &self.initial_rates, n)?;
        for (key, values) in [
            ("initial.motor_angles", &self.initial_motor_angles),
            ("initial.motor_rates", &self.initial_motor_rates),
            ("initial.bristle", &self.initial_bristle),
        ] {
            if let Some(v) = values {
                per_link(key, v, n)?;
            }
        }
        validate_base(&self.base, self.duration)?;
        self.validate_free_base()?;
        self.validate_loads()?;
        self.validate_captures()?;
        self.validate_analysis()?;
        self.validate_output_columns()?;
        self.validate_mass_matrix()
    }

    /// Every name of `[output] columns` is a group or a column of this arm.
    fn validate_output_columns(&self) -> Result<(), ModelError> {
        match &self.output.columns {
            Some(names) => Selection::parse(self.n(), names)
                .map(|_| ())
                .map_err(columns_error),
            None => Ok(()),
        }
    }

    /// At most [`MAX_SAMPLES`] output samples.
    fn validate_sample_count(&self) -> Result<(), ModelError> {
        let samples = self.duration * self.output_rate;
        if samples >= MAX_SAMPLES as f64 {
            return Err(ModelError::invalid(
                "output_rate",
                format!(
                    "duration × output_rate = {samples:.3e} samples; at most {MAX_SAMPLES} are allowed (lower output_rate)"
                ),
            ));
        }
        Ok(())
    }

    /// The output fits in [`MAX_OUTPUT_BYTES`]: samples × (columns + integrated state) × 8.
    fn validate_output_memory(&self) -> Result<(), ModelError> {
        let samples = self.sample_count() as u64;
        let columns = match &self.output.columns {
            Some(names) => Selection::parse(self.n(), names).map_err(columns_error)?,
            None => Selection::full(self),
        };
        let values = (columns.len()
            + 2 * self.dof()
            + crate::joint_states::count(self)
            + crate::energy::WORKS) as u64;
        let bytes = samples.saturating_mul(values).saturating_mul(8);
        if bytes <= MAX_OUTPUT_BYTES {
            return Ok(());
        }
        // the highest rate that fits: ⌊T·rate⌋ + 1 samples of `values` numbers
        let fits = MAX_OUTPUT_BYTES / (values * 8);
        let rate = (fits.saturating_sub(1)) as f64 / self.duration;
        Err(ModelError::invalid(
            "output_rate",
            format!(
                "the output would hold {samples} samples × {values} values of 8 bytes ({:.1} GB), more than the {} GiB a run may use: lower output_rate to at most {} Hz, shorten duration or use fewer links",
                bytes as f64 / 1e9,
                MAX_OUTPUT_BYTES >> 30,
                significant(rate)
            ),
        ))
    }

    /// N ≥ 1 links, one joint each, and each link's and joint's parameters.
    fn validate_arm(&self) -> Result<(), ModelError> {
        if self.links.is_empty() {
            return Err(ModelError::invalid(
                "link",
                "the arm needs at least one link",
            ));
        }
        if self.links.len() > MAX_LINKS {
            return Err(ModelError::invalid(
                "link",
                format!(
                    "{} links; at most {MAX_LINKS} are allowed (each evaluation costs O(N³)): use fewer, longer links",
                    self.links.len()
                ),
            ));
        }
        if self.joints.len() != self.links.len() {
            return Err(ModelError::invalid(
                "joint",
                format!(
                    "{} links but {} joints; expected one joint per link",
                    self.links.len(),
                    self.joints.len()
                ),
            ));
        }
        for (i, l) in self.links.iter().enumerate() {
            validate_link(&format!("link[{i}]"), l)?;
        }
        for (i, j) in self.joints.iter().enumerate() {
            validate_joint(&format!("joint[{i}]"), j)?;
        }
        Ok(())
    }

    /// Tolerances and step > 0, at least one step per piece.
    fn validate_solver(&self) -> Result<(), ModelError> {
        let s = &self.solver;
        positive("solver.rtol", s.rtol)?;
        positive("solver.atol", s.atol)?;
        positive("solver.step", s.step)?;
        positive_count("solver.max_steps", s.max_steps as u64)?;
        Ok(())
    }

    /// Pulses start inside [0, T] (they may end after it); tables have finite values at
    /// strictly increasing times.
    fn validate_loads(&self) -> Result<(), ModelError> {
        for (i, l) in self.loads.iter().enumerate() {
            match l {
                Load::Pulse(p) => validate_pulse(&format!("load[{i}]"), p, self.duration)?,
                Load::Table(t) => {
                    validate_table(&format!("load[{i}].table"), &t.table, &["fx", "fy", "mz"])?;
                }
            }
        }
        Ok(())
    }

    /// A free base: m_B > 0, I_B > 0, finite mount and rate, k_p, k_d ≥ 0, its thrusters as the
    /// ender pulses, no prescribed acceleration, rotation or measured motion; the disturbance
    /// channels of the base's kind (force and torque for a free base, motion for a prescribed
    /// one).
    fn validate_free_base(&self) -> Result<(), ModelError> {
        let free = self.free_base.is_some();
        for (i, d) in self.base.disturbances.iter().enumerate() {
            if d.channel().is_force() != free {
                return Err(channel_of_other_base(
                    &format!("base.disturbance[{i}].channel"),
                    d.channel(),
                    free,
                ));
            }
        }
        let Some(fb) = &self.free_base else {
            return Ok(());
        };
        positive("base.mass", fb.mass)?;
        positive("base.inertia", fb.inertia)?;
        finite_pair("base.mount", fb.mount)?;
        finite("base.rate", fb.rate)?;
        if let Some(a) = fb.attitude {
            non_negative("base.attitude.kp", a.kp)?;
            non_negative("base.attitude.kd", a.kd)?;
            finite("base.attitude.target", a.target)?;
        }
        for (i, p) in fb.loads.iter().enumerate() {
            validate_pulse(&format!("base.load[{i}]"), p, self.duration)?;
        }
        let prescribed = [
            ("base.acceleration", self.base.acceleration != [0.0, 0.0]),
            ("base.rotation", self.base.rotation.is_some()),
            ("base.motion", self.base.motion.is_some()),
        ];
        if let Some((key, _)) = prescribed.iter().find(|(_, given)| *given) {
            return Err(ModelError::invalid(
                *key,
                "does not apply to a free-floating base: its motion follows from the forces on it",
            ));
        }
        Ok(())
    }

    /// Captures inside [0, T], targets with a mass.
    fn validate_captures(&self) -> Result<(), ModelError> {
        for (i, c) in self.captures.iter().enumerate() {
            validate_capture(&format!("capture[{i}]"), c, self.duration)?;
        }
        Ok(())
    }

    /// A tail window inside the run, a band > 0, at least one dominant frequency, a figure
    /// frequency limit > 0.
    fn validate_analysis(&self) -> Result<(), ModelError> {
        let a = &self.analysis;
        let tail = positive("analysis.tail", a.tail)?;
        if tail > self.duration {
            return Err(ModelError::invalid(
                "analysis.tail",
                format!(
                    "the tail window ({tail} s) is longer than the run ({} s)",
                    self.duration
                ),
            ));
        }
        positive("analysis.band", a.band)?;
        positive_count("analysis.dominant_count", a.dominant_count as u64)?;
        if let Some(f) = a.max_frequency {
            positive("analysis.max_frequency", f)?;
        }
        Ok(())
    }

    /// M(θ) positive definite at the rest angles and at the initial angles, for the arm as given
    /// and with every target attached (the configurations the modal analysis and the start of a
    /// run use). Every link has a mass > 0, so M can be singular only when some joint moves no
    /// inertia: a link whose mass centre is on its own joint axis (`com` = 0) with `inertia` = 0
    /// and nothing beyond it.
    fn validate_mass_matrix(&self) -> Result<(), ModelError> {
        let mut captured = self.links.clone();
        let last = captured.len() - 1;
        for c in &self.captures {
            captured[last] = attach(&captured[last], c);
        }
        let rest: Vec<f64> = self.joints.iter().map(|j| j.rest_angle).collect();
        let mut d = Data::new(self);
        for links in [&self.links, &captured] {
            for angles in [&rest, &self.initial_angles] {
                d.bodies.copy_from_slice(links);
                d.q.copy_from_slice(angles);
                if let Some(j) = singular_joint(self, &mut d) {
                    return Err(singular(j, &self.links[j]));
                }
            }
        }
        Ok(())
    }
}

/// `x` rounded down to 3 significant digits (a limit a user can write back without exceeding it).
fn significant(x: f64) -> f64 {
    if x <= 0.0 || !x.is_finite() {
        return 0.0;
    }
    let scale = 10f64.powi(2 - x.log10().floor() as i32);
    (x * scale).floor() / scale
}

/// The first joint whose pivot of the Cholesky factorization of M(θ = `d.q`) vanishes (≤ 1e-12
/// of M's largest diagonal entry: a condition number beyond 1e12 is singular as far as an
/// integration in double precision can tell), if any.
fn singular_joint(model: &Model, d: &mut Data) -> Option<usize> {
    let n = d.n;
    kinematics(model, d);
    mass_matrix(model, d);
    let largest = (0..n).map(|i| d.mass_matrix[i * n + i]).fold(0.0, f64::max);
    linalg::first_small_pivot(&d.mass_matrix, n, 1e-12 * largest)
}

/// The error for a singular mass matrix at joint `j`, naming link `j`.
fn singular(j: usize, link: &Link) -> ModelError {
    let key = format!("link[{j}].inertia");
    if link.com == 0.0 && link.inertia == 0.0 {
        ModelError::invalid(
            key,
            format!(
                "link {} has its mass centre on its own joint axis (com = 0) and no inertia, so joint {} moves no inertia and the mass matrix is singular; give the link an inertia > 0 or a com ≠ 0",
                j + 1,
                j + 1
            ),
        )
    } else {
        ModelError::invalid(
            key,
            format!(
                "the mass matrix is singular at the rest or initial angles: joint {} moves no inertia{}; give link {} (or a link beyond it) an inertia > 0, or its mass centre off the line of the joints",
                j + 1,
                if j == 0 {
                    String::new()
                } else {
                    format!(" that joints 1 to {j} do not move already")
                },
                j + 1
            ),
        )
    }
}

/// l > 0, c finite, m > 0, I ≥ 0.
fn validate_link(key: &str, l: &Link) -> Result<(), ModelError> {
    positive(&format!("{key}.length"), l.length)?;
    finite(&format!("{key}.com"), l.com)?;
    positive(&format!("{key}.mass"), l.mass)?;
    non_negative(&format!("{key}.inertia"), l.inertia)?;
    Ok(())
}

/// k ≥ 0, θ_rest finite, the friction law's coefficients, the drive's and the motor's
/// (J_m > 0 and its friction law).
fn validate_joint(key: &str, j: &Joint) -> Result<(), ModelError> {
    non_negative(&format!("{key}.stiffness"), j.stiffness)?;
    finite(&format!("{key}.rest_angle"), j.rest_angle)?;
    validate_friction(&format!("{key}.friction"), &j.friction)?;
    if let Some(d) = &j.drive {
        validate_drive(&format!("{key}.drive"), d)?;
    }
    if let Some(m) = &j.motor {
        positive(&format!("{key}.motor.inertia"), m.inertia)?;
        validate_friction(&format!("{key}.motor.friction"), &m.friction)?;
    }
    Ok(())
}

/// k_p, k_d ≥ 0, τ_max > 0, a finite reference (a profile with a duration > 0); a table's
/// times strictly increasing, one finite torque each.
fn validate_drive(key: &str, d: &Drive) -> Result<(), ModelError> {
    let k = |f: &str| format!("{key}.{f}");
    match d {
        Drive::Pd {
            kp,
            kd,
            max_torque,
            reference,
        } => {
            non_negative(&k("kp"), *kp)?;
            non_negative(&k("kd"), *kd)?;
            if let Some(m) = max_torque {
                positive(&k("max_torque"), *m)?;
            }
            match *reference {
                Reference::Target(x) => {
                    finite(&k("target"), x)?;
                }
                Reference::Profile {
                    from,
                    to,
                    start,
                    duration,
                    ..
                } => {
                    finite(&k("profile.from"), from)?;
                    finite(&k("profile.to"), to)?;
                    non_negative(&k("profile.start"), start)?;
                    positive(&k("profile.duration"), duration)?;
                }
            }
        }
        Drive::Table(t) => {
            if t.times.len() < 2 {
                return Err(ModelError::invalid(
                    k("times"),
                    format!("{} times; a torque table needs at least 2", t.times.len()),
                ));
            }
            increasing(&k("times"), &t.times)?;
            if t.channels[0].len() != t.times.len() {
                return Err(ModelError::invalid(
                    k("torques"),
                    format!(
                        "{} torques for {} times; expected one per time",
                        t.channels[0].len(),
                        t.times.len()
                    ),
                ));
            }
            for (i, &x) in t.channels[0].iter().enumerate() {
                finite(&format!("{}[{i}]", k("torques")), x)?;
            }
        }
    }
    Ok(())
}

/// A table written out (`key` = `load[0].table`): ≥ 2 strictly increasing finite times `t`,
/// and for each of `names` (its channels, in order) one finite value per time.
fn validate_table(key: &str, t: &LinearTable, names: &[&str]) -> Result<(), ModelError> {
    if t.times.len() < 2 {
        return Err(ModelError::invalid(
            format!("{key}.t"),
            format!("{} times; the table needs at least 2", t.times.len()),
        ));
    }
    increasing(&format!("{key}.t"), &t.times)?;
    for (name, c) in names.iter().zip(&t.channels) {
        if c.len() != t.times.len() {
            return Err(ModelError::invalid(
                format!("{key}.{name}"),
                format!(
                    "{} values for {} times; expected one per time",
                    c.len(),
                    t.times.len()
                ),
            ));
        }
        for (i, &x) in c.iter().enumerate() {
            finite(&format!("{key}.{name}[{i}]"), x)?;
        }
    }
    Ok(())
}

/// Each coefficient ≥ 0 (> 0 where the law says so); a Stribeck curve's and LuGre's static
/// level at least their Coulomb level; LuGre's Coulomb level > 0 (ż divides by g(v), which
/// tends to F_c at high speed).
fn validate_friction(key: &str, f: &Friction) -> Result<(), ModelError> {
    for (c, value) in f.coefficients() {
        let k = format!("{key}.{}", c.key);
        if c.positive {
            positive(&k, value)?;
        } else {
            non_negative(&k, value)?;
        }
    }
    if let Friction::Lugre { coulomb, .. } = *f
        && coulomb <= 0.0
    {
        return Err(ModelError::invalid(
            format!("{key}.coulomb"),
            format!(
                "must be > 0 for LuGre friction (its bristle equation divides by the friction level, which tends to `coulomb` when sliding fast), got {coulomb}"
            ),
        ));
    }
    if let Friction::Stribeck {
        coulomb,
        static_friction,
        ..
    }
    | Friction::Lugre {
        coulomb,
        static_friction,
        ..
    } = *f
        && static_friction < coulomb
    {
        return Err(ModelError::invalid(
            format!("{key}.static_friction"),
            format!(
                "must be at least `coulomb` ({coulomb}) for a Stribeck curve or LuGre, got {static_friction}"
            ),
        ));
    }
    Ok(())
}

/// Finite velocity and acceleration, a rotation with a frequency > 0, a measured motion with
/// finite samples at increasing times over the whole run [0, `duration`] and nothing of the
/// deterministic motion beside it (disturbances are checked when they are drawn, by
/// [`crate::Disturbance::new`]).
fn validate_base(b: &BaseMotion, duration: f64) -> Result<(), ModelError> {
    finite_pair("base.velocity", b.velocity)?;
    finite_pair("base.acceleration", b.acceleration)?;
    if let Some(r) = &b.rotation {
        finite("base.rotation.rate_amplitude", r.rate_amplitude)?;
        positive("base.rotation.frequency", r.frequency)?;
        finite("base.rotation.phase", r.phase)?;
    }
    if let Some(m) = &b.motion {
        let key = "base.motion.table";
        if b.rotation.is_some() || b.velocity != [0.0; 2] || b.acceleration != [0.0; 2] {
            return Err(ModelError::invalid(
                "base.motion",
                "a measured base motion excludes base.velocity, base.acceleration and [base.rotation]",
            ));
        }
        if m.times.len() < crate::base::MotionTable::MIN_ROWS {
            return Err(ModelError::invalid(
                format!("{key}.t"),
                format!(
                    "{} times; a motion table needs at least {}",
                    m.times.len(),
                    crate::base::MotionTable::MIN_ROWS
                ),
            ));
        }
        increasing(&format!("{key}.t"), &m.times)?;
        for (name, c) in [("x", &m.x), ("y", &m.y), ("angle", &m.angle)] {
            if c.len() != m.times.len() {
                return Err(ModelError::invalid(
                    format!("{key}.{name}"),
                    format!(
                        "{} values for {} times; expected one per time",
                        c.len(),
                        m.times.len()
                    ),
                ));
            }
            for (i, &x) in c.iter().enumerate() {
                finite(&format!("{key}.{name}[{i}]"), x)?;
            }
        }
        let (t0, t1) = m.span();
        if t0 > 0.0 || t1 < duration {
            return Err(ModelError::invalid(
                format!("{key}.t"),
                format!(
                    "the table's times cover [{t0}, {t1}] s but the run is [0, {duration}] s: the run must lie inside the table (shorten `duration` or extend the table)"
                ),
            ));
        }
    }
    Ok(())
}

/// A pulse (`[[load]]` or `[[base.load]]` at `key`) that starts inside [0, T] (it may end after
/// it), with a duration > 0 and finite force and moment.
fn validate_pulse(key: &str, l: &LoadPulse, duration: f64) -> Result<(), ModelError> {
    let k = |f: &str| format!("{key}.{f}");
    in_interval(&k("start"), l.start, duration)?;
    positive(&k("duration"), l.duration)?;
    finite_pair(&k("force"), l.force)?;
    finite(&k("moment"), l.moment)?;
    Ok(())
}

/// The error for a disturbance `channel` that belongs to the other kind of base (`free`: the
/// base it was given to is free).
pub(crate) fn channel_of_other_base(key: &str, channel: Channel, free: bool) -> ModelError {
    let why = if free {
        "a free base (`free = true`) takes forces and a torque on its body"
    } else {
        "a prescribed base takes disturbances of its motion (force channels need `free = true`)"
    };
    let names: Vec<String> = Channel::of_base(free)
        .iter()
        .map(|c| format!("\"{}\"", c.name()))
        .collect();
    ModelError::invalid(
        key,
        format!(
            "channel \"{}\" does not apply here: {why}; expected one of {}",
            channel.name(),
            names.join(", ")
        ),
    )
}

/// t_c in [0, T], m_t > 0, I_t ≥ 0, finite offset and velocities.
fn validate_capture(key: &str, c: &Capture, duration: f64) -> Result<(), ModelError> {
    let k = |f: &str| format!("{key}.{f}");
    in_interval(&k("time"), c.time, duration)?;
    positive(&k("mass"), c.mass)?;
    non_negative(&k("inertia"), c.inertia)?;
    finite(&k("offset"), c.offset)?;
    if let Some(v) = c.velocity {
        finite_pair(&k("velocity"), v)?;
    }
    finite(&k("angular_velocity"), c.angular_velocity)?;
    Ok(())
}

/// An unknown name of `[output] columns` as a model error at its key.
pub(crate) fn columns_error(e: crate::columns::UnknownColumn) -> ModelError {
    ModelError::invalid(format!("output.columns[{}]", e.index), e.to_string())
}
