//! Loads, steps and drops the pendulum scene (and traps one MuJoCo error) N times: the
//! binary run under valgrind/LeakSanitizer to show the safe layer leaks nothing.
//! `cargo run --release --example load_step_drop -- 1000`
use contact_rrt::mujoco::{Data, Model};

fn main() {
    let n: usize = std::env::args()
        .nth(1)
        .and_then(|a| a.parse().ok())
        .unwrap_or(1000);
    let dir = env!("CARGO_MANIFEST_DIR");
    for i in 0..n {
        let m = Model::from_xml(format!("{dir}/models/pendulum_shelf.xml")).expect("scene loads");
        let mut d = Data::new(&m).expect("data");
        d.ctrl_mut()[1] = 1.2;
        d.step_n(20).expect("steps");
        if i % 100 == 0 {
            // An error path too: the trapped stack overflow must not leak either.
            let bad = Model::from_xml(format!("{dir}/tests/fixtures/stack_overflow.xml")).unwrap();
            let mut bd = Data::new(&bad).unwrap();
            assert!((0..2000).any(|_| bd.step().is_err()));
            assert!(Model::from_xml(format!("{dir}/tests/fixtures/bad_attribute.xml")).is_err());
        }
    }
    println!("{n} load/step/drop cycles done");
}
