use contact_rrt::mujoco::*;
fn main() {
    let m = Model::from_xml(std::env::args().nth(1).unwrap()).unwrap();
    println!("{m:?} dt={} customs={:?}", m.timestep_s(), m.custom_names());
    println!(
        "tol={:?} acts={:?}",
        m.numeric("crrt_tolerance"),
        m.text("crrt_actuators")
    );
    let mut d = Data::new(&m).unwrap();
    d.qpos_mut()[0] = 0.6;
    d.qpos_mut()[1] = 1.4;
    d.ctrl_mut()[0] = 0.6;
    d.ctrl_mut()[1] = 1.4;
    let t = std::time::Instant::now();
    for i in 0..2000 {
        let k = (i as f64 / 200.0).min(1.0);
        d.ctrl_mut()[0] = 0.6 + k * (0.3786 - 0.6);
        d.ctrl_mut()[1] = 1.4 + k * (1.183 - 1.4);
        d.step().unwrap();
        if i % 100 == 0 {
            let s = m.id(ObjType::Site, "tip").unwrap();
            println!(
                "{i} q={:?} tip={:?} ncon={}",
                d.qpos(),
                d.site_xpos(s),
                d.ncon()
            );
        }
    }
    println!("{:?}", t.elapsed());
}
