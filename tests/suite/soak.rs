//! Concurrency soak: 1,000 plans in one process with 2 rollout threads on the pendulum
//! scene, every reported success re-verified by an independent replay of its trajectory,
//! and the resident memory at the end within 10% of what it was after the first 100.
//!
//! The process is a child of its own: this test binary, re-run on the test below alone, so
//! that the memory measured is the soak's, not that of the suite's other tests.
use crate::common;
use contact_rrt::mujoco::{Data, Model, ObjType};
use contact_rrt::planner::{plan, PlanConfig};

/// Resident set size of this process, in kB (Linux).
fn rss_kb() -> u64 {
    let status = std::fs::read_to_string("/proc/self/status").expect("Linux /proc");
    status
        .lines()
        .find_map(|l| l.strip_prefix("VmRSS:"))
        .and_then(|v| v.trim().trim_end_matches("kB").trim().parse().ok())
        .expect("VmRSS in /proc/self/status")
}

#[test]
fn a_thousand_plans_leak_nothing_and_every_success_replays() {
    let exe = std::env::current_exe().unwrap();
    let out = std::process::Command::new(exe)
        .args([
            "--exact",
            "soak::child_plans_a_thousand_times",
            "--nocapture",
            "--test-threads=1",
        ])
        .env("CRRT_SOAK_CHILD", "1")
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    eprint!("{stderr}");
    assert!(out.status.success(), "the soak failed: {stderr}");
    // It ran: exactly the one test, in the child.
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(stdout.contains("test result: ok. 1 passed"), "{stdout}");
}

#[test]
fn child_plans_a_thousand_times() {
    if std::env::var_os("CRRT_SOAK_CHILD").is_none() {
        return; // only meaningful as the child of the test above
    }
    let scene = common::pendulum();
    // The replay uses a model of its own, loaded separately: independent of the planner's.
    let model = Model::from_xml(common::repo("models/pendulum_shelf.xml")).unwrap();
    let tip = model.id(ObjType::Site, "tip").unwrap();
    let mut replay = Data::new(&model).unwrap();
    let (mut successes, mut rss_100) = (0, 0);
    for seed in 0..1000u64 {
        let p = plan(
            &scene,
            &PlanConfig {
                seed,
                threads: 2,
                ..PlanConfig::default()
            },
        )
        .unwrap();
        if p.success {
            successes += 1;
            replay.reset().unwrap();
            replay.qpos_mut().copy_from_slice(&p.initial_qpos);
            for row in &p.trajectory {
                replay.ctrl_mut().copy_from_slice(&row.ctrl);
                replay.step().unwrap();
            }
            replay.kinematics().unwrap(); // the final state's own poses
            let x = replay.site_xpos(tip);
            let o = p.outcome.as_ref().unwrap();
            assert_eq!(
                [x[0], x[2]],
                o.tip,
                "seed {seed}: the replay disagrees with the plan"
            );
            let err =
                ((x[0] - scene.goal_tip[0]).powi(2) + (x[2] - scene.goal_tip[1]).powi(2)).sqrt();
            assert!(
                err <= scene.tolerance_m,
                "seed {seed}: replayed tip error {err}"
            );
        }
        if seed == 99 {
            rss_100 = rss_kb();
        }
    }
    let rss_end = rss_kb();
    eprintln!("soak: {successes}/1000 verified and replayed; RSS {rss_100} kB after 100 plans, {rss_end} kB after 1000");
    assert!(successes >= 990, "{successes}/1000");
    assert!(
        rss_end as f64 <= 1.1 * rss_100 as f64,
        "RSS grew from {rss_100} to {rss_end} kB"
    );
}
