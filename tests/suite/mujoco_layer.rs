//! The safe MuJoCo layer against the real MuJoCo 2.2: loading, the error guard,
//! instability and wrong-physics warnings, and thread independence.
use contact_rrt::mujoco::{Data, Error, Model, ObjType, Warning};
use std::path::{Path, PathBuf};

fn path(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(rel)
}

fn pendulum() -> Model {
    Model::from_xml(path("models/pendulum_shelf.xml")).expect("the pendulum scene loads")
}

fn load_err(rel: &str) -> String {
    match Model::from_xml(path(rel)) {
        Err(Error::Load { message, .. }) => message,
        other => panic!("{rel}: expected a load error, got {other:?}"),
    }
}

#[test]
fn loads_the_pendulum_scene_with_its_names() {
    let m = pendulum();
    assert_eq!((m.nq(), m.nv(), m.nu()), (3, 3, 2));
    assert!(m.id(ObjType::Site, "tip").is_some());
    assert!(m.id(ObjType::Geom, "shelf").is_some());
    assert_eq!(m.id(ObjType::Geom, "no_such_geom"), None);
    let act = m.id(ObjType::Actuator, "act_x").unwrap();
    assert_eq!(m.name(ObjType::Actuator, act), Some("act_x"));
    assert_eq!(m.text("crrt_tip_site"), Some("tip"));
    assert_eq!(m.numeric("crrt_tolerance"), Some(&[0.03][..]));
    assert_eq!(m.numeric("crrt_missing"), None);
    assert!(m.timestep_s() > 0.0);
}

#[test]
fn missing_file_is_an_error_with_mujocos_message() {
    let msg = load_err("models/does_not_exist.xml");
    assert!(msg.contains("FILE_NOT_FOUND"), "{msg}");
}

#[test]
fn non_xml_file_is_an_error_with_mujocos_message() {
    let msg = load_err("tests/fixtures/not_xml.txt");
    assert!(msg.contains("XML parse error"), "{msg}");
}

#[test]
fn invalid_attribute_is_an_error_naming_it_and_its_line() {
    let msg = load_err("tests/fixtures/bad_attribute.xml");
    assert!(msg.contains("'size'") && msg.contains("line 3"), "{msg}");
}

#[test]
fn xml_that_is_not_mjcf_is_an_error() {
    let msg = load_err("tests/fixtures/not_mjcf.xml");
    assert!(msg.contains("html"), "{msg}");
}

#[test]
fn fatal_error_in_step_is_trapped_and_the_process_goes_on() {
    let m = Model::from_xml(path("tests/fixtures/stack_overflow.xml")).unwrap();
    let mut d = Data::new(&m).unwrap();
    let err = (0..2000).find_map(|_| d.step().err());
    match err {
        Some(Error::Fatal { call, message }) => {
            assert_eq!(call, "mj_step");
            assert!(message.contains("Stack overflow"), "{message}");
        }
        other => panic!("expected a trapped stack overflow, got {other:?}"),
    }
    // The Data was reset and can be used again; so can everything else.
    assert_eq!(d.time_s(), 0.0);
    d.step().unwrap();
    let p = pendulum();
    let mut dp = Data::new(&p).unwrap();
    for _ in 0..100 {
        dp.step().unwrap();
    }
    assert!(dp.time_s() > 0.49);
}

#[test]
fn copy_from_refuses_a_data_of_another_model() {
    let a = pendulum();
    let b = Model::from_xml(path("tests/fixtures/stack_overflow.xml")).unwrap();
    let mut da = Data::new(&a).unwrap();
    let db = Data::new(&b).unwrap();
    assert!(matches!(da.copy_from(&db), Err(Error::Mismatch(_))));
    da.step().unwrap();
    // (MuJoCo's own size check behind it is trapped too: a unit test in src/mujoco/data.rs.)
}

/// Drives the pendulum into the shelf and back, returning every qpos.
fn trajectory(m: &Model) -> Vec<f64> {
    let mut d = Data::new(m).unwrap();
    d.qpos_mut()[..2].copy_from_slice(&[0.6, 1.4]);
    let mut out = Vec::new();
    for i in 0..1500 {
        let k = (i as f64 / 300.0).min(1.0);
        d.ctrl_mut()[0] = 0.6 - 0.25 * k;
        d.ctrl_mut()[1] = 1.4 - 0.22 * k;
        d.step().unwrap();
        out.extend_from_slice(d.qpos());
    }
    out
}

#[test]
fn two_threads_on_one_model_match_sequential_runs_bit_for_bit() {
    let m = pendulum();
    let seq = (trajectory(&m), trajectory(&m));
    let par = std::thread::scope(|s| {
        let a = s.spawn(|| trajectory(&m));
        let b = s.spawn(|| trajectory(&m));
        (a.join().unwrap(), b.join().unwrap())
    });
    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    assert_eq!(bits(&seq.0), bits(&par.0));
    assert_eq!(bits(&seq.1), bits(&par.1));
    // It did touch the shelf: the pendulum leans.
    assert!(seq.0[seq.0.len() - 1].abs() > 0.3);
}

#[test]
fn absurd_timestep_is_reported_unstable() {
    let mut m = pendulum();
    m.set_timestep_s(5.0);
    let mut d = Data::new(&m).unwrap();
    d.qpos_mut()[..3].copy_from_slice(&[0.0, 1.0, 1.0]);
    d.ctrl_mut().copy_from_slice(&[1.5, 0.5]);
    let err = (0..200).find_map(|_| d.step().err());
    assert!(matches!(err, Some(Error::Unstable { .. })), "{err:?}");
}

#[test]
fn step_n_stops_at_the_first_instability() {
    let mut m = pendulum();
    m.set_timestep_s(5.0);
    let mut d = Data::new(&m).unwrap();
    d.qpos_mut()[..3].copy_from_slice(&[0.0, 1.0, 1.0]);
    d.ctrl_mut().copy_from_slice(&[1.5, 0.5]);
    assert!(matches!(d.step_n(1000), Err(Error::Unstable { .. })));
}

/// The pendulum scene with `njmax="3"`: one pyramidal contact needs 4 rows, so MuJoCo drops
/// the pendulum's contact with the shelf (and says so with mjWARN_CNSTRFULL).
fn small_njmax(dir: &Path) -> PathBuf {
    let xml = std::fs::read_to_string(path("models/pendulum_shelf.xml")).unwrap();
    let from = r#"<size nconmax="20" njmax="60"/>"#;
    assert!(xml.contains(from));
    let file = dir.join("pendulum_njmax3.xml");
    std::fs::write(
        &file,
        xml.replace(from, r#"<size nconmax="20" njmax="3"/>"#),
    )
    .unwrap();
    file
}

/// Drives the pendulum onto the shelf (as `trajectory` does); the first error, if any.
fn onto_the_shelf(d: &mut Data) -> Option<Error> {
    d.reset().unwrap();
    d.qpos_mut()[..2].copy_from_slice(&[0.6, 1.4]);
    (0..1500).find_map(|i| {
        let k = (i as f64 / 300.0).min(1.0);
        d.ctrl_mut()[0] = 0.6 - 0.25 * k;
        d.ctrl_mut()[1] = 1.4 - 0.22 * k;
        d.step().err()
    })
}

/// Swings the pendulum freely, far from the shelf: no contact, no constraint.
fn free_swing(d: &mut Data) -> contact_rrt::mujoco::Result<()> {
    d.qpos_mut()[..3].copy_from_slice(&[-0.5, 1.5, 0.8]);
    d.qvel_mut().fill(0.0);
    d.ctrl_mut().copy_from_slice(&[-0.5, 1.5]);
    (0..200).try_for_each(|_| d.step())
}

#[test]
fn a_full_constraint_buffer_is_an_error_naming_njmax() {
    let dir = tempfile::tempdir().unwrap();
    let m = Model::from_xml(small_njmax(dir.path())).unwrap();
    assert_eq!(m.njmax(), 3);
    let mut d = Data::new(&m).unwrap();
    match onto_the_shelf(&mut d) {
        Some(Error::Degraded {
            warning: Warning::ConstraintFull,
            time_s,
            message,
        }) => {
            assert!(time_s > 0.0);
            assert!(message.contains(r#"<size njmax="...">"#), "{message}");
            assert!(message.contains("njmax = 3"), "{message}");
        }
        other => panic!("expected a full constraint buffer, got {other:?}"),
    }
    assert!(d.warnings().constraint_full > 0);
    // Only the current call's warnings count: the same Data goes on without the contact,
    // with or without a reset in between, and a reset clears the counters.
    free_swing(&mut d).unwrap();
    assert_eq!(d.warnings(), Default::default());
    d.reset().unwrap();
    assert_eq!(d.warnings(), Default::default());
    free_swing(&mut d).unwrap();
    // step_n stops at the first such step, with the same error.
    d.reset().unwrap();
    d.qpos_mut()[..2].copy_from_slice(&[0.45, 1.0]);
    d.ctrl_mut().copy_from_slice(&[0.45, 1.0]);
    let err = d.step_n(2000).unwrap_err();
    assert!(
        matches!(
            err,
            Error::Degraded {
                warning: Warning::ConstraintFull,
                ..
            }
        ),
        "{err:?}"
    );
    // With the scene's own njmax the same motion is clean.
    let scene_njmax = pendulum();
    let mut ok = Data::new(&scene_njmax).unwrap();
    assert_eq!(onto_the_shelf(&mut ok), None);
}

#[test]
fn an_unstable_reason_describes_its_own_data_and_call_only() {
    let dir = tempfile::tempdir().unwrap();
    let full = Model::from_xml(small_njmax(dir.path())).unwrap();
    let mut d_full = Data::new(&full).unwrap();
    let mut m = pendulum();
    m.set_timestep_s(5.0);
    let mut d = Data::new(&m).unwrap();
    let diverge = |d: &mut Data| {
        d.qpos_mut()[..3].copy_from_slice(&[0.0, 1.0, 1.0]);
        d.ctrl_mut().copy_from_slice(&[1.5, 0.5]);
        match (0..200).find_map(|_| d.step().err()) {
            Some(Error::Unstable { reason, .. }) => reason,
            other => panic!("expected instability, got {other:?}"),
        }
    };
    let first = diverge(&mut d);
    assert!(first.contains("mjWARN_BADQ"), "{first}");
    // Another Data on this thread warns about something else in between...
    assert!(matches!(
        onto_the_shelf(&mut d_full),
        Some(Error::Degraded { .. })
    ));
    // ...and the second divergence (MuJoCo reset the Data after the first, so it prints no
    // new text) still describes itself, not the other Data's warning.
    let second = diverge(&mut d);
    assert!(second.contains("mjWARN_BADQ"), "{second}");
    assert!(
        !second.contains("njmax") && !second.contains("constraint"),
        "{second}"
    );
}

#[test]
fn plan_on_a_scene_whose_njmax_is_too_small_fails_naming_njmax() {
    let dir = tempfile::tempdir().unwrap();
    let scene = small_njmax(dir.path());
    let out = assert_cmd::Command::cargo_bin("contact-rrt")
        .unwrap()
        .arg("plan")
        .arg(&scene)
        .arg("--out")
        .arg(dir.path().join("out"))
        .timeout(std::time::Duration::from_secs(120))
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(
        stderr.contains("failed inside MuJoCo")
            && stderr.contains("mjWARN_CNSTRFULL")
            && stderr.contains(r#"raise <size njmax="...">"#),
        "{stderr}"
    );
}
