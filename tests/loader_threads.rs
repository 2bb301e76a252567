//! Loading models while other threads simulate: MuJoCo 2.2.2's `mj_loadXML` holds a C++
//! mutex and compiles under its own thread-local error handler, so the safe layer loads
//! without its guard and without a handler lock. These tests show that this neither
//! deadlocks nor loses an error: 1,000 loads on two threads (a bad file and a model whose
//! compiler hits an engine error among them) while two other threads step Datas, some of
//! them into trapped fatal errors. A watchdog fails the test instead of letting it hang.
use contact_rrt::mujoco::{Data, Error, Model};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc;
use std::time::{Duration, Instant};

const LOADS_PER_THREAD: usize = 500;
const WATCHDOG: Duration = Duration::from_secs(120);

fn path(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(rel)
}

/// Drives the pendulum onto the shelf from a fixed state; returns the final qpos bits.
fn pendulum_cycle(d: &mut Data) -> Vec<u64> {
    d.reset().unwrap();
    d.qpos_mut()[..2].copy_from_slice(&[0.6, 1.4]);
    for i in 0..300 {
        let k = (f64::from(i) / 150.0).min(1.0);
        d.ctrl_mut()[0] = 0.6 - 0.25 * k;
        d.ctrl_mut()[1] = 1.4 - 0.22 * k;
        d.step()
            .expect("the pendulum steps without error while models load");
    }
    d.qpos().iter().map(|x| x.to_bits()).collect()
}

/// Steps the small-stack fixture until MuJoCo's "Stack overflow" comes back trapped.
fn overflow_cycle(d: &mut Data) {
    d.reset().unwrap();
    match (0..2000).find_map(|_| d.step().err()) {
        Some(Error::Fatal { call, message }) => {
            assert_eq!(call, "mj_step");
            assert!(message.contains("Stack overflow"), "{message}");
        }
        other => panic!("expected a trapped stack overflow while models load, got {other:?}"),
    }
}

/// What the run did, for the assertions and the failure messages.
#[derive(Debug)]
struct Summary {
    loads: usize,
    pendulum_cycles: usize,
    overflows: usize,
    elapsed: Duration,
}

fn run() -> Summary {
    let t0 = Instant::now();
    let dir = tempfile::tempdir().unwrap();
    // A model whose compiler raises an engine error (mj_setConst overflows a 10-mjtNum
    // stack): it must come back through mj_loadXML's error buffer, not our guard.
    let small_stack = dir.path().join("small_stack.xml");
    std::fs::write(
        &small_stack,
        r#"<mujoco><size nstack="10"/><worldbody><body><freejoint/>
           <geom type="box" size="0.1 0.1 0.1"/></body></worldbody></mujoco>"#,
    )
    .unwrap();
    let pendulum = Model::from_xml(path("models/pendulum_shelf.xml")).unwrap();
    let overflow = Model::from_xml(path("tests/fixtures/stack_overflow.xml")).unwrap();
    let reference = pendulum_cycle(&mut Data::new(&pendulum).unwrap());
    let loading_done = AtomicBool::new(false);

    let (loads, (pendulum_cycles, overflows)) = std::thread::scope(|s| {
        let loaders: Vec<_> = (0..2)
            .map(|t| {
                let small_stack = &small_stack;
                s.spawn(move || {
                    for i in 0..LOADS_PER_THREAD {
                        if i == LOADS_PER_THREAD / 2 {
                            let bad = if t == 0 {
                                Model::from_xml(path("tests/fixtures/bad_attribute.xml"))
                            } else {
                                Model::from_xml(small_stack)
                            };
                            match bad {
                                Err(Error::Load { message, .. }) => {
                                    let want = if t == 0 { "'size'" } else { "Stack overflow" };
                                    assert!(message.contains(want), "{message}");
                                }
                                other => panic!("expected a load error, got {other:?}"),
                            }
                        }
                        let m = Model::from_xml(path("models/pendulum_shelf.xml"))
                            .expect("the pendulum loads while other threads step");
                        assert_eq!(m.nq(), 3);
                    }
                    LOADS_PER_THREAD
                })
            })
            .collect();
        // Stepper 1: the pendulum, bit-for-bit the reference every time.
        let stepper_a = s.spawn(|| {
            let mut d = Data::new(&pendulum).unwrap();
            let mut cycles = 0;
            while !loading_done.load(Ordering::Acquire) || cycles == 0 {
                assert_eq!(pendulum_cycle(&mut d), reference, "cycle {cycles}");
                cycles += 1;
            }
            cycles
        });
        // Stepper 2: trapped fatal errors (they must reach our guard, whatever handler a
        // load on another thread has installed for itself), then the pendulum again.
        let stepper_b = s.spawn(|| {
            let mut dp = Data::new(&pendulum).unwrap();
            let mut dov = Data::new(&overflow).unwrap();
            let (mut cycles, mut overflows) = (0, 0);
            while !loading_done.load(Ordering::Acquire) || overflows == 0 {
                overflow_cycle(&mut dov);
                overflows += 1;
                assert_eq!(pendulum_cycle(&mut dp), reference, "cycle {cycles}");
                cycles += 1;
            }
            (cycles, overflows)
        });
        let loads: usize = loaders
            .into_iter()
            .map(|l| l.join().unwrap_or_else(|p| std::panic::resume_unwind(p)))
            .sum();
        loading_done.store(true, Ordering::Release);
        let a = stepper_a
            .join()
            .unwrap_or_else(|p| std::panic::resume_unwind(p));
        let (b, overflows) = stepper_b
            .join()
            .unwrap_or_else(|p| std::panic::resume_unwind(p));
        (loads, (a + b, overflows))
    });
    Summary {
        loads,
        pendulum_cycles,
        overflows,
        elapsed: t0.elapsed(),
    }
}

#[test]
fn a_thousand_loads_on_two_threads_while_two_threads_step() {
    let (tx, rx) = mpsc::channel();
    let worker = std::thread::spawn(move || {
        let _ = tx.send(run());
    });
    match rx.recv_timeout(WATCHDOG) {
        Ok(s) => {
            eprintln!("{s:?}");
            assert!(s.elapsed < WATCHDOG);
            assert_eq!(s.loads, 2 * LOADS_PER_THREAD);
            assert!(s.pendulum_cycles > 0 && s.overflows > 0, "{s:?}");
        }
        Err(mpsc::RecvTimeoutError::Disconnected) => {
            // The run panicked: report its message.
            if let Err(p) = worker.join() {
                std::panic::resume_unwind(p);
            }
            unreachable!("the run ended without a summary");
        }
        Err(mpsc::RecvTimeoutError::Timeout) => panic!(
            "deadlock: loads and steps did not finish within {} s",
            WATCHDOG.as_secs()
        ),
    }
}

/// The one MuJoCo error that can reach our handler during a load: an allocation failure
/// in the parser, before the compiler installs its own handler (here a height field of
/// 46341 x 46341 samples, whose size overflows). A jump out of `mj_loadXML` would leave
/// its mutex locked (every later load would hang), so the process aborts with the message
/// instead. Run in a child process (this test binary, re-run on the test below).
#[test]
fn an_allocation_failure_while_parsing_aborts_with_the_message() {
    let exe = std::env::current_exe().unwrap();
    let out = std::process::Command::new(exe)
        .args([
            "--exact",
            "child_loads_an_unallocatable_height_field",
            "--nocapture",
            "--test-threads=1",
        ])
        .env("CRRT_LOADER_CHILD", "1")
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        !out.status.success(),
        "the child must not survive: {stderr}"
    );
    #[cfg(unix)]
    {
        use std::os::unix::process::ExitStatusExt;
        assert_eq!(out.status.signal(), Some(6), "SIGABRT expected: {stderr}");
    }
    assert!(
        stderr.contains("unrecoverable MuJoCo error while parsing a scene")
            && stderr.contains("Could not allocate memory"),
        "{stderr}"
    );
    assert!(!stderr.contains("Press Enter"), "{stderr}");
}

#[test]
fn child_loads_an_unallocatable_height_field() {
    if std::env::var_os("CRRT_LOADER_CHILD").is_none() {
        return; // only meaningful as the child of the test above
    }
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("hfield.xml");
    std::fs::write(
        &file,
        r#"<mujoco><asset><hfield name="h" nrow="46341" ncol="46341" size="1 1 1 1"/></asset>
           <worldbody><geom type="sphere" size="0.1"/></worldbody></mujoco>"#,
    )
    .unwrap();
    let r = Model::from_xml(&file);
    panic!("the load returned instead of aborting: {r:?}");
}
