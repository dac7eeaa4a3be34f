//! The scenario keys of a free base (docs/scenario.md): defaults, the resolved file, and one
//! test per class of mistake (the key named, the reason given, the line located).

use spacearm::scenario::{self, ScenarioError};
use spacearm::{Model, simulate};

const FREE: &str = r#"
name = "free"
duration = 0.5
output_rate = 100.0

[base]
free = true
mass = 400.0
inertia = 60.0
mount = [0.5, 0.0]
velocity = [0.0, 0.0]
rate = 0.0

[base.attitude]
kp = 100.0
kd = 20.0
target = 0.0

[[base.load]]
start = 0.1
duration = 0.2
force = [10.0, 0.0]
moment = 0.0
"#;

fn load(text: &str) -> Result<Model, ScenarioError> {
    scenario::load_str(text, "free.toml")
}

/// `text` is refused with an error about `key` on the line that holds `needle`, whose message
/// contains `why`.
fn refused(text: &str, key: &str, needle: &str, why: &str) {
    let e = load(text).expect_err(key);
    assert_eq!(e.key, key, "{e}");
    assert!(e.message.contains(why), "{key}: `{why}` not in: {e}");
    let line = text
        .lines()
        .position(|l| l.contains(needle))
        .map(|i| i + 1)
        .unwrap();
    assert_eq!(e.line, line, "{e}");
}

#[test]
fn the_issues_example_is_valid_and_resolves_to_itself() {
    let m = load(FREE).unwrap();
    let fb = m.free_base.as_ref().unwrap();
    assert_eq!((fb.mass, fb.inertia, fb.mount), (400.0, 60.0, [0.5, 0.0]));
    assert_eq!(fb.attitude.unwrap().kp, 100.0);
    assert_eq!(fb.loads.len(), 1);
    assert_eq!(m.dof(), m.n() + 3);
    // the resolved scenario gives the same model back, and has no prescribed-motion key
    let text = m.to_toml();
    assert!(
        !text.contains("acceleration") && text.contains("free = true"),
        "{text}"
    );
    assert_eq!(
        Model::new(&scenario::parse(&text, "r.toml").unwrap()).unwrap(),
        m
    );
    // and it runs, with every column finite
    let sim = simulate(&m).unwrap();
    for (name, col) in sim.trajectory.names.iter().zip(&sim.trajectory.columns) {
        assert!(col.iter().all(|x| x.is_finite()), "{name}");
    }
}

#[test]
fn defaults_of_a_free_base() {
    let text =
        "duration = 0.1\noutput_rate = 10.0\n[base]\nfree = true\nmass = 1.0\ninertia = 2.0\n";
    let m = load(text).unwrap();
    let fb = m.free_base.unwrap();
    assert_eq!((fb.mount, fb.rate, fb.attitude), ([0.0; 2], 0.0, None));
    assert!(fb.loads.is_empty());
    // `free = false` is the prescribed base, exactly as without the key
    let a = load("duration = 0.1\noutput_rate = 10.0\n[base]\nfree = false\n").unwrap();
    let b = load("duration = 0.1\noutput_rate = 10.0\n").unwrap();
    assert_eq!(a, b);
    assert!(a.free_base.is_none());
}

#[test]
fn free_base_keys_need_free_true() {
    let base = "duration = 0.5\noutput_rate = 100.0\n[base]\n";
    for (line, key) in [
        ("mass = 400.0", "base.mass"),
        ("inertia = 60.0", "base.inertia"),
        ("mount = [0.5, 0.0]", "base.mount"),
        ("rate = 0.1", "base.rate"),
    ] {
        refused(
            &format!("{base}{line}\n"),
            key,
            line,
            "only to a free-floating base",
        );
    }
    refused(
        &format!("{base}[base.attitude]\nkp = 1.0\nkd = 1.0\n"),
        "base.attitude",
        "[base.attitude]",
        "free = true",
    );
    refused(
        &format!("{base}[[base.load]]\nstart = 0.0\nduration = 0.1\n"),
        "base.load",
        "[[base.load]]",
        "free = true",
    );
}

#[test]
fn prescribed_motion_keys_are_refused_with_a_free_base() {
    let text = FREE.replace("rate = 0.0\n", "rate = 0.0\nacceleration = [5.0, -5.0]\n");
    refused(
        &text,
        "base.acceleration",
        "acceleration =",
        "[[base.load]]",
    );
    let text = format!("{FREE}\n[base.rotation]\nrate_amplitude = 0.5\nfrequency = 1.0\n");
    refused(
        &text,
        "base.rotation",
        "[base.rotation]",
        "does not apply to a free-floating base",
    );
}

#[test]
fn a_free_base_needs_its_mass_and_inertia() {
    let text = FREE.replace("mass = 400.0\n", "");
    let e = load(&text).unwrap_err();
    assert_eq!(e.key, "base.mass", "{e}");
    assert!(e.message.contains("missing"), "{e}");
    let text = FREE.replace("inertia = 60.0\n", "");
    assert_eq!(load(&text).unwrap_err().key, "base.inertia");
    let text = FREE.replace("mass = 400.0", "mass = 0.0");
    refused(&text, "base.mass", "mass = 0.0", "must be positive");
    let text = FREE.replace("inertia = 60.0", "inertia = -1.0");
    refused(&text, "base.inertia", "inertia = -1.0", "must be positive");
    let text = FREE.replace("mount = [0.5, 0.0]", "mount = [0.5]");
    refused(&text, "base.mount", "mount =", "2 components");
}

#[test]
fn attitude_and_base_load_values_are_checked() {
    let text = FREE.replace("kp = 100.0", "kp = -1.0");
    refused(
        &text,
        "base.attitude.kp",
        "kp = -1.0",
        "must not be negative",
    );
    let text = FREE.replace("kd = 20.0", "kd = nan");
    refused(&text, "base.attitude.kd", "kd = nan", "finite");
    let text = FREE.replace("kd = 20.0\n", "");
    assert_eq!(load(&text).unwrap_err().key, "base.attitude.kd");
    let text = FREE.replace("start = 0.1", "start = 0.9");
    refused(
        &text,
        "base.load[0].start",
        "start = 0.9",
        "outside the simulated interval",
    );
    let text = FREE.replace("duration = 0.2", "duration = 0.0");
    refused(
        &text,
        "base.load[0].duration",
        "duration = 0.0",
        "must be positive",
    );
    let text = FREE.replace("moment = 0.0\n", "moment = 0.0\nthrust = 1.0\n");
    let e = load(&text).unwrap_err();
    assert!(e.key.contains("thrust"), "{e}");
}

#[test]
fn disturbance_channels_follow_the_kind_of_base() {
    let dist = |channel: &str| {
        format!(
            "\n[[base.disturbance]]\nchannel = \"{channel}\"\nspectrum = \"band\"\nhigh = 5.0\nrms = 1.0\nseed = 1\n"
        )
    };
    for channel in ["force_x", "force_y", "torque"] {
        assert!(
            load(&format!("{FREE}{}", dist(channel))).is_ok(),
            "{channel}"
        );
        let prescribed = format!(
            "duration = 0.5\noutput_rate = 100.0\n[base]\n{}",
            dist(channel)
        );
        refused(
            &prescribed,
            "base.disturbance[0].channel",
            "channel =",
            "force channels need `free = true`",
        );
    }
    for channel in ["rotation_rate", "acceleration_x", "acceleration_y"] {
        refused(
            &format!("{FREE}{}", dist(channel)),
            "base.disturbance[0].channel",
            "channel =",
            "a free base (`free = true`) takes forces and a torque",
        );
    }
    let e = load(&format!("{FREE}{}", dist("thrust"))).unwrap_err();
    assert!(
        e.message.contains("\"force_x\", \"force_y\", \"torque\""),
        "{e}"
    );
}

#[test]
fn the_builder_makes_the_free_base_of_the_file() {
    let from_file = load(FREE).unwrap();
    let fb = from_file.free_base.clone().expect("a free base");
    let built = Model::builder(0.5, 100.0)
        .name("free")
        // a prescribed acceleration set before is replaced by the free base
        .acceleration([1.0, 0.0])
        .free_base(&fb)
        .build()
        .unwrap();
    assert_eq!(built, from_file);
    // and a variant keeps it
    assert_eq!(built.to_builder().build().unwrap(), from_file);
}

#[test]
fn the_tumbling_capture_example_conserves_momentum() {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../scenarios/examples/free-floating-tumbling-capture.toml"
    );
    let model = scenario::load(std::path::Path::new(path)).unwrap();
    let sim = simulate(&model).unwrap();
    let [c] = &sim.captures[..] else {
        panic!("one capture")
    };
    let target = &model.captures[0];
    let v = target.velocity.unwrap();
    // before the capture nothing moves: the ender is at (l₁ + l₂, 0), the system at rest
    let r = [model.links.iter().map(|l| l.length).sum::<f64>(), 0.0];
    let p_t = [target.mass * v[0], target.mass * v[1]];
    let l_t = r[0] * p_t[1] - r[1] * p_t[0] + target.inertia * target.angular_velocity;
    // the jump of the system's momentum is the target's (to rounding of ~1 N·s sums)
    for k in 0..2 {
        let jump = c.momentum_after.linear[k] - c.momentum_before.linear[k];
        assert!((jump - p_t[k]).abs() < 1e-12, "{k}: {jump} vs {}", p_t[k]);
    }
    let jump = c.momentum_after.angular - c.momentum_before.angular;
    assert!((jump - l_t).abs() < 1e-12, "{jump} vs {l_t}");
    // the spacecraft recoils: its velocity and rate jump
    assert!(c.base_velocity_after[1] < 0.0 && c.base_velocity_after[2] != 0.0);
    // and the attitude loop brings it back near its attitude by the end
    let angle = sim.trajectory.column("base_angle").unwrap();
    let peak = angle.iter().fold(0.0f64, |a, x| a.max(x.abs()));
    assert!(angle.last().unwrap().abs() < 0.1 * peak, "{peak}");
}
