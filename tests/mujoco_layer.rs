//! The safe MuJoCo layer against the real MuJoCo 2.2: loading, the error guard,
//! instability detection and thread independence.
use contact_rrt::mujoco::{Data, Error, Model, ObjType};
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
fn copy_data_size_mismatch_is_trapped() {
    let a = pendulum();
    let b = Model::from_xml(path("tests/fixtures/stack_overflow.xml")).unwrap();
    let mut da = Data::new(&a).unwrap();
    let db = Data::new(&b).unwrap();
    assert!(matches!(da.copy_from(&db), Err(Error::Mismatch(_))));
    match da.copy_from_unchecked(&db) {
        Err(Error::Fatal { call, message }) => {
            assert_eq!(call, "mj_copyData");
            assert!(!message.is_empty());
        }
        other => panic!("expected a trapped mj_copyData error, got {other:?}"),
    }
    da.step().unwrap();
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
