//! Throughput benchmarks: raw `mj_step` against the safe layer, on the pendulum leaning on
//! the shelf (in contact). Run with `cargo bench --bench throughput`.
use contact_rrt::mujoco::{Data, Model};
use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use std::hint::black_box;

const STEPS: u64 = 1000;

/// A Data with the pendulum pressed against the shelf top, so every step has contact.
fn in_contact(m: &Model) -> Data<'_> {
    let mut d = Data::new(m).unwrap();
    d.qpos_mut()[..2].copy_from_slice(&[0.6, 1.4]);
    for i in 0..1000 {
        let k = (i as f64 / 200.0).min(1.0);
        d.ctrl_mut()[0] = 0.6 - 0.2214 * k;
        d.ctrl_mut()[1] = 1.4 - 0.217 * k;
        d.step().unwrap();
    }
    assert!(d.ncon() > 0, "the bench state must be in contact");
    d
}

fn mj_step(c: &mut Criterion) {
    let m = Model::from_xml(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/models/pendulum_shelf.xml"
    ))
    .unwrap();
    let start = in_contact(&m);
    let mut d = Data::new(&m).unwrap();
    let mut g = c.benchmark_group("mj_step_pendulum_in_contact");
    g.throughput(Throughput::Elements(STEPS));
    g.bench_function("raw", |b| {
        b.iter(|| {
            d.copy_from(&start).unwrap();
            for _ in 0..STEPS {
                d.step_unguarded();
            }
            black_box(d.qpos()[2])
        })
    });
    g.bench_function("safe_step", |b| {
        b.iter(|| {
            d.copy_from(&start).unwrap();
            for _ in 0..STEPS {
                d.step().unwrap();
            }
            black_box(d.qpos()[2])
        })
    });
    g.bench_function("safe_step_n", |b| {
        b.iter(|| {
            d.copy_from(&start).unwrap();
            d.step_n(STEPS as usize).unwrap();
            black_box(d.qpos()[2])
        })
    });
    g.finish();
}

criterion_group!(benches, mj_step);
criterion_main!(benches);
