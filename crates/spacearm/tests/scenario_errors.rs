//! Bad scenarios: one test per class of mistake, asserting the located message (the CLI's exit
//! code 2 for them is tested in spacearm-cli).

use spacearm::{Model, SimError, scenario, simulate};

const HEAD: &str = "duration = 1.0\noutput_rate = 10.0\n";

fn error(body: &str) -> scenario::ScenarioError {
    scenario::load_str(&format!("{HEAD}{body}"), "x.toml").unwrap_err()
}

#[test]
fn a_link_whose_mass_sits_on_its_own_joint_axis_is_refused_by_name() {
    // com = 0 and inertia = 0 on the last link: joint 2 moves nothing, M is singular
    let e = error(
        "[[link]]\nlength = 0.1\ncom = 0.05\nmass = 1.0\ninertia = 0.0\n\
         [[link]]\nlength = 0.1\ncom = 0.0\nmass = 1.0\ninertia = 0.0\n\
         [[joint]]\nstiffness = 1.0\n[[joint]]\nstiffness = 1.0\n",
    );
    assert_eq!((e.key.as_str(), e.line), ("link[1].inertia", 12), "{e}");
    assert!(
        e.message.contains("link 2") && e.message.contains("singular"),
        "{e}"
    );
    // one link alone, the same
    let e = error(
        "[[link]]\nlength = 0.1\ncom = 0.0\nmass = 1.0\ninertia = 0.0\n[[joint]]\nstiffness = 1.0\n",
    );
    assert_eq!(e.key, "link[0].inertia", "{e}");
    // a point mass on the axis of an inner joint is fine when the outer link has inertia
    // (a point mass alone would not do: two joints moving one point mass are singular when the
    // arm is straight, the mass and both joints in line)
    let ok = format!(
        "{HEAD}[[link]]\nlength = 0.1\ncom = 0.0\nmass = 1.0\ninertia = 0.0\n\
         [[link]]\nlength = 0.1\ncom = 0.05\nmass = 1.0\ninertia = 0.001\n\
         [[joint]]\nstiffness = 1.0\n[[joint]]\nstiffness = 1.0\n"
    );
    let m = scenario::load_str(&ok, "ok.toml").unwrap();
    assert!(spacearm::modes::modes(&m).is_ok());
    let straight_point_masses = ok.replace("inertia = 0.001", "inertia = 0.0");
    let e = scenario::load_str(&straight_point_masses, "pm.toml").unwrap_err();
    assert!(e.message.contains("singular"), "{e}");
}

#[test]
fn a_model_changed_after_it_was_built_is_validated_before_it_runs() {
    let mut m = Model::paper_arm(1.0);
    m.links[1].com = 0.0;
    m.links[1].inertia = 0.0;
    match simulate(&m) {
        Err(SimError::InvalidModel(e)) => assert_eq!(e.key, "link[1].inertia", "{e}"),
        other => panic!("expected an invalid model, got {other:?}"),
    }
    let mut m = Model::paper_arm(1.0);
    m.links[0].mass = -1.0;
    assert!(matches!(simulate(&m), Err(SimError::InvalidModel(_))));
}

#[test]
fn too_many_links_are_refused() {
    let mut body = String::new();
    for _ in 0..101 {
        body += "[[link]]\nlength = 0.1\ncom = 0.05\nmass = 1.0\ninertia = 0.01\n";
    }
    for _ in 0..101 {
        body += "[[joint]]\nstiffness = 1.0\n";
    }
    let e = error(&body);
    assert_eq!(e.key, "link", "{e}");
    assert!(e.message.contains("at most 100"), "{e}");
}

#[test]
fn type_errors_use_toml_words() {
    // an array where a table is expected
    let e = error("base = [1, 2]\n");
    assert_eq!(e.key, "base", "{e}");
    assert!(
        e.message.contains("expected a table") && e.message.contains("[base]"),
        "{e}"
    );
    // a single table where an array of tables is expected
    let e = error("[load]\nstart = 0.0\nduration = 0.1\n");
    assert_eq!(e.key, "load", "{e}");
    assert!(e.message.contains("[[load]]"), "{e}");
    // a number where an array is expected
    let e = error("[initial]\nangles = 3.0\n");
    assert_eq!((e.key.as_str(), e.line), ("initial.angles", 4), "{e}");
    assert!(e.message.contains("expected an array"), "{e}");
    for e in [error("base = [1, 2]\n"), error("load = 3\n")] {
        assert!(
            !e.message.contains("sequence") && !e.message.contains("map"),
            "{e}"
        );
    }
}

#[test]
fn syntax_errors_name_only_keys_the_parser_read() {
    // a key the parser read before the error on its line
    let e = error("[solver]\nrtol = 1e-3x\n");
    assert_eq!((e.key.as_str(), e.line), ("solver.rtol", 4), "{e}");
    // no key from a comment or a broken header
    let e = scenario::load_str(
        &format!("{HEAD}# Impact 2: an impact force F\n[[load]\nstart = 0\n"),
        "y.toml",
    )
    .unwrap_err();
    assert_eq!((e.key.as_str(), e.line), ("", 4), "{e}");
    let e = error("load]\\[0] = 3\n");
    assert_eq!(e.key, "", "{e}");
}

#[test]
fn names_are_listed_from_one_list_per_enum() {
    let e = error("[solver]\nmethod = \"euler\"\n");
    assert!(
        e.message
            .ends_with("expected one of \"dop853\", \"dopri5\", \"rk4\", \"radau5\""),
        "{e}"
    );
    let e = error(
        "[[link]]\nlength = 0.1\ncom = 0.05\nmass = 1.0\ninertia = 0.01\n\
         [[joint]]\nstiffness = 1.0\n[joint.friction]\nmodel = \"dahl\"\n",
    );
    assert!(
        e.message.ends_with(
            "expected one of \"stribeck-tanh\", \"viscous-coulomb\", \"stribeck\", \"lugre\", \"none\""
        ),
        "{e}"
    );
    for law in spacearm::FrictionLaw::ALL {
        assert_eq!(spacearm::FrictionLaw::from_name(law.name()), Some(law));
    }
    for m in spacearm::Method::ALL {
        assert_eq!(spacearm::Method::from_name(m.name()), Some(m));
    }
}

#[test]
fn rk4_pieces_that_end_off_the_step_grid_reach_their_end() {
    // regression: the crate's RK4 adds len/steps step by step and stops within 10ε of the piece's
    // end, below it; the piece's last sample was then never taken and the run failed with
    // "the integrator did not reach the end of the piece" (19 of 40 random pulse timings)
    for (start, duration, step) in [
        (0.13436424411240122, 0.4237321250949226, 1e-3),
        (0.2550690257394217, 0.24776800003726127, 0.0123),
        (0.5528595762929651, 0.17291563731290535, 3e-3),
        (0.1859062658947177, 0.49627245174681495, 7e-4),
    ] {
        let src = format!(
            "duration = 1.3\noutput_rate = 50.0\n[solver]\nmethod = \"rk4\"\nstep = {step}\n\
             [[load]]\nstart = {start}\nduration = {duration}\nforce = [1.0, 2.0]\n"
        );
        let m = scenario::load_str(&src, "rk4.toml").unwrap();
        let s = simulate(&m).unwrap_or_else(|e| panic!("pulse at {start}: {e}"));
        assert_eq!(s.trajectory.len(), m.sample_count());
    }
}

#[test]
fn rk4s_step_limit_says_to_lengthen_the_step() {
    let src = format!("{HEAD}[solver]\nmethod = \"rk4\"\nstep = 0.001\nmax_steps = 10\n");
    let m = scenario::load_str(&src, "rk4.toml").unwrap();
    let e = simulate(&m).unwrap_err();
    assert!(e.to_string().contains("lengthen solver.step"), "{e}");
}

#[test]
fn the_memory_a_run_plans_is_bounded_and_the_message_says_what_to_change() {
    // 12 links at 9 kHz for 1000 s: 9e6 samples × 145 values × 8 bytes ≈ 10 GB
    let mut body = String::from("duration = 1000.0\noutput_rate = 9000.0\n");
    for _ in 0..12 {
        body += "[[link]]\nlength = 0.1\ncom = 0.05\nmass = 1.0\ninertia = 0.01\n";
    }
    for _ in 0..12 {
        body += "[[joint]]\nstiffness = 1.0\n";
    }
    let e = scenario::load_str(&body, "big.toml").unwrap_err();
    assert_eq!((e.key.as_str(), e.line), ("output_rate", 2), "{e}");
    assert!(
        e.message.contains("4 GiB") && e.message.contains("lower output_rate to at most"),
        "{e}"
    );
    // the rate it names fits
    let rate: f64 = e
        .message
        .split("at most ")
        .nth(1)
        .unwrap()
        .split(' ')
        .next()
        .unwrap()
        .parse()
        .unwrap();
    let fits = body.replace("output_rate = 9000.0", &format!("output_rate = {rate}"));
    assert!(scenario::load_str(&fits, "fits.toml").is_ok(), "{rate} Hz");
    let over = body.replace(
        "output_rate = 9000.0",
        &format!("output_rate = {}", rate * 1.01),
    );
    assert!(scenario::load_str(&over, "over.toml").is_err());
}

#[test]
fn an_output_computes_only_the_stages_its_columns_need() {
    use spacearm::columns::Stage;
    assert_eq!(
        spacearm::Output::Ender
            .selection(&spacearm::Model::paper_arm(1.0))
            .needs(),
        Stage::Displacement
    );
    assert_eq!(
        spacearm::Output::Full
            .selection(&spacearm::Model::paper_arm(1.0))
            .needs(),
        Stage::Energy
    );
    let angles = spacearm::columns::Selection::named(3, &["t", "theta{i}"]);
    assert_eq!(
        (angles.needs(), angles.names()),
        (
            Stage::State,
            vec![
                "t".to_string(),
                "theta1".into(),
                "theta2".into(),
                "theta3".into()
            ]
        )
    );
}
