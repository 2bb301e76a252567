//! Property-based fuzzing (proptest) of the scene-metadata parser and the CLI value
//! parsers: whatever they are given, they never panic, and what they accept is valid.
//!
//! A normal test run does a few hundred cases. A long run:
//! `FUZZ_SECONDS=600 cargo test --release --test suite -- fuzz_inputs:: --nocapture`
//! keeps drawing new cases for that long and prints how many it ran.
use crate::common;
use contact_rrt::app::args;
use contact_rrt::world::scene::{Custom, Overrides, Scene, SceneSpec};
use proptest::prelude::*;
use proptest::test_runner::{Config, TestCaseError, TestRunner};
use std::time::{Duration, Instant};

/// Runs `test` on cases of `strategy`: `cases` of them, or for FUZZ_SECONDS if set.
fn fuzz<S: Strategy>(
    name: &str,
    cases: u32,
    strategy: S,
    test: impl Fn(S::Value) -> Result<(), TestCaseError>,
) where
    S::Value: std::fmt::Debug,
{
    let budget = std::env::var("FUZZ_SECONDS")
        .ok()
        .and_then(|s| s.parse::<u64>().ok());
    let start = Instant::now();
    let mut total = 0u64;
    loop {
        let mut runner = TestRunner::new(Config {
            cases,
            failure_persistence: None,
            ..Config::default()
        });
        if let Err(e) = runner.run(&strategy, &test) {
            panic!("{name}: {e}");
        }
        total += u64::from(cases);
        match budget {
            Some(s) if start.elapsed() < Duration::from_secs(s) => continue,
            _ => break,
        }
    }
    eprintln!(
        "{name}: {total} cases in {:.1} s, no failure",
        start.elapsed().as_secs_f64()
    );
}

/// Text that may or may not be a number: numbers of every kind, and junk.
fn number_text() -> impl Strategy<Value = String> {
    prop_oneof![
        any::<f64>().prop_map(|v| v.to_string()),
        (-5.0f64..5.0).prop_map(|v| format!("{v:.3}")),
        Just("nan".to_string()),
        Just("-inf".to_string()),
        Just("1e999".to_string()),
        "[ -~]{0,8}",
    ]
}

#[test]
fn cli_value_parsers_accept_only_what_they_promise() {
    fuzz(
        "cli values",
        2000,
        (number_text(), number_text(), "[ -~]{0,12}"),
        |(a, b, junk)| {
            if let Ok(v) = args::finite(&a) {
                prop_assert!(v.is_finite());
            }
            if let Ok(v) = args::positive(&a) {
                prop_assert!(v.is_finite() && v > 0.0);
            }
            if let Ok(n) = args::at_least_one(&a) {
                prop_assert!(n >= 1);
            }
            let joined = format!("{a},{b}");
            match args::point(&joined) {
                Ok(p) => prop_assert!(p.iter().all(|v| v.is_finite())),
                Err(e) => prop_assert!(!e.is_empty() && !e.contains('\n')),
            }
            for parse in [args::finite, args::positive] {
                let _ = parse(&junk);
            }
            let _ = args::point(&junk);
            Ok(())
        },
    );
}

/// One metadata entry: a known key (or a stray one) with numeric or text data.
fn entry() -> impl Strategy<Value = String> {
    let numeric_keys = prop::sample::select(vec![
        "crrt_bounds",
        "crrt_start",
        "crrt_goal_tip",
        "crrt_goal_base",
        "crrt_tolerance",
        "crrt_max_speed",
        "crrt_max_accel",
        "crrt_home",
        "crrt_tip_offset",
        "crrt_stray",
    ]);
    let text_keys = prop::sample::select(vec![
        "crrt_actuators",
        "crrt_tip_site",
        "crrt_tip_body",
        "crrt_tip_geom",
        "crrt_tip_geom_end",
        "crrt_obstacles",
        "crrt_ik_site",
        "crrt_note",
    ]);
    let names = prop::sample::select(vec![
        "act_x",
        "act_z",
        "tip",
        "shelf",
        "rod",
        "base",
        "pendulum",
        "world",
        "+",
        "-",
        "center",
        "floor",
        "nope",
        "x",
        "",
        "act_x act_z",
    ]);
    prop_oneof![
        (numeric_keys, prop::collection::vec(number_text(), 0..6)).prop_map(|(k, v)| {
            let data: Vec<String> = v
                .into_iter()
                .map(|s| s.replace(['"', '<', '>', '&'], ""))
                .collect();
            format!(r#"<numeric name="{k}" data="{}"/>"#, data.join(" "))
        }),
        (text_keys, prop::collection::vec(names, 0..4))
            .prop_map(|(k, v)| format!(r#"<text name="{k}" data="{}"/>"#, v.join(" "))),
    ]
}

#[test]
fn the_metadata_parser_never_panics_and_accepts_only_valid_scenes() {
    let template = std::fs::read_to_string(common::repo("models/pendulum_shelf.xml")).unwrap();
    let at = template.find("\n  <custom>").unwrap() + 1;
    let head = &template[..at];
    let dir = tempfile::tempdir().unwrap();
    // Start from the real metadata, then drop, duplicate-free replace or add entries.
    let real: Vec<String> = template[at + 10..template.find("</custom>").unwrap()]
        .lines()
        .map(str::trim)
        .filter(|l| l.starts_with('<'))
        .map(String::from)
        .collect();
    let strategy = (
        prop::collection::vec(prop::bool::weighted(0.9), real.len()),
        prop::collection::vec(entry(), 0..4),
    );
    let counter = std::cell::Cell::new(0u64);
    fuzz("scene metadata", 64, strategy, |(keep, extra)| {
        let mut names = std::collections::HashSet::new();
        let mut items = Vec::new();
        for e in extra
            .iter()
            .chain(real.iter().zip(&keep).filter(|(_, k)| **k).map(|(e, _)| e))
        {
            let name = e.split('"').nth(1).unwrap_or("").to_string();
            if names.insert(name) {
                items.push(e.clone());
            }
        }
        let xml = format!(
            "{head}<custom>\n{}\n</custom>\n</mujoco>\n",
            items.join("\n")
        );
        counter.set(counter.get() + 1);
        let path = dir.path().join(format!("case{}.xml", counter.get() % 8));
        std::fs::write(&path, &xml).unwrap();
        match Scene::load(&path, &Overrides::default()) {
            Ok(s) => {
                if std::env::var("FUZZ_SHOW").is_ok() {
                    eprintln!("OK");
                }
                prop_assert!(
                    s.bounds().min[0] < s.bounds().max[0] && s.bounds().min[1] < s.bounds().max[1]
                );
                prop_assert!(s.tolerance_m > 0.0 && s.reach_m() > 0.0);
                prop_assert!(s
                    .start
                    .iter()
                    .chain(&s.goal_tip)
                    .chain(&s.goal_base)
                    .all(|v| v.is_finite()));
            }
            Err(e) => {
                let msg = e.to_string();
                if std::env::var("FUZZ_SHOW").is_ok() {
                    eprintln!("{msg}");
                }
                prop_assert!(!msg.is_empty() && !msg.contains('\n'), "{msg:?}");
            }
        }
        Ok(())
    });
}

#[test]
fn the_pure_spec_parser_never_panics_and_what_it_accepts_is_consistent() {
    let num_keys = prop::sample::select(vec![
        "crrt_bounds",
        "crrt_start",
        "crrt_goal_tip",
        "crrt_goal_base",
        "crrt_tolerance",
        "crrt_max_speed",
        "crrt_max_accel",
        "crrt_max_dwell",
        "crrt_max_settle",
        "crrt_home",
        "crrt_tip_offset",
    ]);
    let text_keys = prop::sample::select(vec![
        "crrt_actuators",
        "crrt_tip_site",
        "crrt_tip_body",
        "crrt_tip_geom_end",
        "crrt_obstacles",
        "crrt_ik_site",
        "crrt_task_dims",
    ]);
    let value = prop_oneof![
        any::<f64>(),
        -5.0f64..5.0,
        Just(f64::NAN),
        Just(f64::INFINITY),
        Just(0.0)
    ];
    let strategy = (
        prop::collection::vec((num_keys, prop::collection::vec(value, 0..7)), 0..12),
        prop::collection::vec((text_keys, "[a-z_ ]{0,12}"), 0..6),
    );
    // No MuJoCo here: tens of thousands of cases a second.
    fuzz("scene spec", 3000, strategy, |(nums, texts)| {
        let mut c = Custom::default();
        for (k, v) in nums {
            c.numerics.insert(k.to_string(), v);
        }
        for (k, v) in texts {
            c.texts.insert(k.to_string(), v);
        }
        // Whatever the metadata, at most the dimension it asks for parses.
        let two = spec_holds::<2>(&c)?;
        let three = spec_holds::<3>(&c)?;
        prop_assert!(!(two && three), "parsed as both 2-D and 3-D");
        Ok(())
    });
}

/// Parses `c` as a D-dimensional spec: Ok(true) if it parsed and is sane, Ok(false) if it
/// was refused with a one-line message.
fn spec_holds<const D: usize>(c: &Custom) -> Result<bool, TestCaseError> {
    match SceneSpec::<D>::parse(c, &Overrides::default()) {
        Ok(s) => {
            prop_assert!((0..D).all(|i| s.bounds.min[i] < s.bounds.max[i]));
            prop_assert!(
                s.tolerance_m > 0.0 && s.limits.max_dwell_s > 0.0 && s.limits.max_settle_s > 0.0
            );
            prop_assert!(s.limits.max_speed_mps > 0.0 && s.limits.max_accel_mps2 > 0.0);
            prop_assert!(s.arm.is_some() || s.actuators.len() == D);
            prop_assert!(!s.obstacles.is_empty());
            prop_assert!(s
                .start
                .iter()
                .chain(&s.goal_tip)
                .chain(&s.goal_base)
                .all(|v| v.is_finite()));
            Ok(true)
        }
        Err(e) => {
            let msg = e.to_string();
            prop_assert!(!msg.is_empty() && !msg.contains('\n'), "{msg:?}");
            Ok(false)
        }
    }
}
