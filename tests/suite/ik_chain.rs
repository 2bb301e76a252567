//! The IK computes its site's pose and Jacobian on the arm's own chain of bodies instead of
//! MuJoCo's whole-model kinematics (issue 14). These tests hold the chain to MuJoCo's own
//! `mj_kinematics` and `mj_jacSite`: on both UR5 scenes, and on an arm built to take every
//! branch (a mocap base, an unactuated ball and hinge on the chain, two joints on one body,
//! a slide, joints with a reference angle, a rotated site, a joint off the chain).
use crate::common;
use common::repo;
use contact_rrt::mujoco::{Data, JointType, Model, ObjType};
use contact_rrt::world::actuation::chain::{Chain, Frames};
use contact_rrt::world::actuation::ActuatedJoint;
use contact_rrt::world::scene::{Overrides, Scene};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Largest difference between the chain's site pose and Jacobian at `q` and MuJoCo's for
/// the same qpos (the IK joints set to `q`).
fn worst_difference(
    chain: &Chain,
    data: &mut Data,
    site: usize,
    joints: &[ActuatedJoint],
    q: &[f64],
) -> f64 {
    let mut frames = Frames::default();
    chain.pose(data, q, &mut frames);
    for (j, &v) in joints.iter().zip(q) {
        data.qpos_mut()[j.qpos] = v;
    }
    data.kinematics().unwrap();
    let (mut jacp, mut jacr) = (Vec::new(), Vec::new());
    data.jac_site(site, &mut jacp, &mut jacr).unwrap();
    let nv = data.model().nv();
    let mut worst: f64 = 0.0;
    for (a, b) in frames.site_pos.iter().zip(data.site_xpos(site)) {
        worst = worst.max((a - b).abs());
    }
    for (a, b) in frames.site_mat.iter().zip(data.site_xmat(site)) {
        worst = worst.max((a - b).abs());
    }
    for (k, j) in joints.iter().enumerate() {
        let col = chain.column(&frames, k);
        for row in 0..3 {
            worst = worst.max((col[row] - jacp[row * nv + j.dof]).abs());
            worst = worst.max((col[row + 3] - jacr[row * nv + j.dof]).abs());
        }
    }
    worst
}

/// Random states of `model`: every joint of the model at a random value, and every mocap
/// body at a random pose (quaternions random and not normalized).
fn random_state(model: &Model, data: &mut Data, rng: &mut ChaCha8Rng) {
    for v in data.mocap_pos_mut() {
        *v = rng.gen_range(-1.0..1.0);
    }
    for v in data.mocap_quat_mut() {
        *v = rng.gen_range(-1.0..1.0);
    }
    for j in 0..model.njnt() {
        let a = model.joint_qpos_adr(j);
        let n = match model.joint_type(j) {
            JointType::Free => 7,
            JointType::Ball => 4,
            _ => 1,
        };
        for k in 0..n {
            data.qpos_mut()[a + k] = rng.gen_range(-1.5..1.5);
        }
    }
}

fn check_scene<const D: usize>(path: &str, states: usize) {
    let scene = Scene::<D>::open(repo(path), &Overrides::default()).unwrap();
    let ik = scene.actuation.as_ik().expect("an arm");
    let mut data = Data::new(&scene.model).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let mut worst: f64 = 0.0;
    for _ in 0..states {
        random_state(&scene.model, &mut data, &mut rng);
        let q: Vec<f64> = ik.joints.iter().map(|_| rng.gen_range(-3.0..3.0)).collect();
        worst = worst.max(worst_difference(
            &ik.chain, &mut data, ik.site, &ik.joints, &q,
        ));
    }
    assert!(
        worst < 1e-12,
        "{path}: the chain differs from MuJoCo by {worst:e}"
    );
}

#[test]
fn the_chain_gives_mujocos_site_pose_and_jacobian_on_both_ur5_scenes() {
    check_scene::<2>("models/ur5_paper_shelf.xml", 200);
    check_scene::<3>("models/ur5_paper_shelf_3d.xml", 200);
}

const ODD_ARM: &str = r#"<mujoco>
  <worldbody>
    <body name="base" mocap="true" pos="0.1 -0.2 0.3" quat="0.9 0.1 0.3 -0.2">
    <body name="mount" pos="0.3 0.1 0.2" euler="10 20 30">
      <joint name="wobble" type="ball"/>
      <geom type="sphere" size="0.05"/>
      <body name="turret" pos="0 0.05 0.1">
        <joint name="yaw" type="hinge" axis="0 0 1" ref="0.4" pos="0.01 0.02 0"/>
        <joint name="lift" type="slide" axis="0.3 0 1"/>
        <geom type="capsule" size="0.02" fromto="0 0 0 0 0 0.2"/>
        <body name="upper" pos="0 0 0.2" quat="0.7 0.7 0 0">
          <joint name="shoulder" type="hinge" axis="0 1 0" pos="0 0 -0.01"/>
          <joint name="flex" type="hinge" axis="1 0 0" ref="-0.3"/>
          <geom type="capsule" size="0.02" fromto="0 0 0 0.3 0 0"/>
          <body name="hand" pos="0.3 0 0">
            <joint name="wrist" type="hinge" axis="0.2 0.5 1" pos="0.02 0 0"/>
            <geom type="box" size="0.02 0.02 0.02"/>
            <site name="grip" pos="0.05 0.01 -0.02" euler="5 -40 15"/>
            <body name="strip" pos="0.06 0 0">
              <joint name="bend" type="hinge" axis="0 1 0"/>
              <geom type="box" size="0.03 0.01 0.002"/>
            </body>
          </body>
        </body>
      </body>
    </body>
    </body>
    <body name="elsewhere" pos="1 0 0">
      <joint name="idle" type="hinge"/>
      <geom type="sphere" size="0.05"/>
    </body>
  </worldbody>
</mujoco>"#;

#[test]
fn the_chain_gives_mujocos_site_pose_and_jacobian_on_an_arm_that_takes_every_branch() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("odd_arm.xml");
    std::fs::write(&path, ODD_ARM).unwrap();
    let model = Model::from_xml(&path).unwrap();
    let site = model.id(ObjType::Site, "grip").unwrap();
    // The IK's joints: four on the chain and one elsewhere (its column is zero).
    let joints: Vec<ActuatedJoint> = ["yaw", "lift", "shoulder", "flex", "wrist", "idle"]
        .iter()
        .map(|n| {
            let j = model.id(ObjType::Joint, n).unwrap();
            ActuatedJoint {
                actuator: 0,
                qpos: model.joint_qpos_adr(j),
                dof: model.joint_dof_adr(j),
            }
        })
        .collect();
    let chain = Chain::new(&model, site, &joints);
    let mut data = Data::new(&model).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let mut worst: f64 = 0.0;
    for _ in 0..300 {
        random_state(&model, &mut data, &mut rng);
        let q: Vec<f64> = joints.iter().map(|_| rng.gen_range(-3.0..3.0)).collect();
        worst = worst.max(worst_difference(&chain, &mut data, site, &joints, &q));
    }
    assert!(worst < 1e-12, "the chain differs from MuJoCo by {worst:e}");
}
