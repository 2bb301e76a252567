//! `Model::geoms_collide` against MuJoCo itself: in scenes where every geom overlaps every
//! other, the geom pairs MuJoCo reports contacts for must be exactly those the rule says
//! collide. The scenes cover explicit pairs, `collision="predefined"` and `"dynamic"`, pairs
//! with every geom's contype and conaffinity zero,
//! `<exclude>`, contype/conaffinity, parent and child bodies with `filterparent` on and off,
//! bodies welded together, and plane-plane.
use contact_rrt::mujoco::{Data, Model};
use std::collections::BTreeSet;

/// Bodies stacked at the origin, all overlapping: `extra` goes into `<mujoco>` after the
/// worldbody, `option` into `<option>`.
fn scene(option: &str, extra: &str) -> String {
    format!(
        r#"<mujoco>
  <option {option}/>
  <worldbody>
    <geom name="floor" type="plane" size="1 1 0.1"/>
    <geom name="wall" type="box" size="0.3 0.3 0.3"/>
    <geom name="ground2" type="plane" size="1 1 0.1" pos="0 0 0.01"/>
    <body name="a">
      <joint type="slide" axis="0 0 1"/>
      <geom name="a1" type="sphere" size="0.2"/>
      <geom name="a2" type="box" size="0.1 0.1 0.1" contype="2" conaffinity="2"/>
      <body name="b">
        <joint type="hinge" axis="0 1 0"/>
        <geom name="b1" type="capsule" size="0.1" fromto="0 0 -0.1 0 0 0.1"/>
        <body name="c">
          <geom name="c1" type="sphere" size="0.15" contype="0" conaffinity="0"/>
          <geom name="c2" type="ellipsoid" size="0.1 0.12 0.14" contype="2" conaffinity="1"/>
        </body>
      </body>
    </body>
    <body name="d">
      <freejoint/>
      <geom name="d1" type="cylinder" size="0.1 0.1" contype="4" conaffinity="4"/>
      <geom name="d2" type="box" size="0.12 0.1 0.1"/>
    </body>
  </worldbody>
  {extra}
</mujoco>"#
    )
}

/// Geom pairs (lower id first) MuJoCo makes contacts for in the scene's initial state.
fn contacts(model: &Model) -> BTreeSet<(usize, usize)> {
    let mut d = Data::new(model).unwrap();
    d.forward().unwrap();
    d.contacts()
        .map(|c| (c.geom1.min(c.geom2), c.geom1.max(c.geom2)))
        .collect()
}

fn check(name: &str, xml: &str) {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("rules.xml");
    std::fs::write(&path, xml).unwrap();
    let model = Model::from_xml(&path).unwrap();
    let seen = contacts(&model);
    let mut ruled = BTreeSet::new();
    for g1 in 0..model.ngeom() {
        for g2 in g1 + 1..model.ngeom() {
            if model.geom_body(g1) != model.geom_body(g2) && model.geoms_collide(g1, g2) {
                ruled.insert((g1, g2));
            }
        }
    }
    assert_eq!(seen, ruled, "{name}: MuJoCo's contacts against the rule");
    assert!(
        !seen.is_empty(),
        "{name}: a scene with no contacts tests nothing"
    );
}

#[test]
fn the_collision_rule_matches_mujocos_contacts() {
    let pairs = r#"<contact>
    <pair geom1="c1" geom2="wall"/>
    <pair geom1="a1" geom2="d1"/>
    <exclude body1="a" body2="d"/>
    <exclude body1="world" body2="b"/>
  </contact>"#;
    let cases = [
        ("default", scene("", "")),
        ("pairs and excludes", scene("", pairs)),
        ("predefined", scene(r#"collision="predefined""#, pairs)),
        ("dynamic", scene(r#"collision="dynamic""#, pairs)),
        (
            // Pair-only collision as MuJoCo 3 reads it too (its `collision` attribute is
            // gone): every geom's bits zero, so only the explicit pairs collide (the loader
            // then skips 2.2's broadphase).
            "pairs, all bits zero",
            scene("", pairs)
                .replace(
                    "<mujoco>",
                    r#"<mujoco><default><geom contype="0" conaffinity="0"/></default>"#,
                )
                .replace(r#"contype="2" conaffinity="2""#, "")
                .replace(r#"contype="2" conaffinity="1""#, "")
                .replace(r#"contype="4" conaffinity="4""#, ""),
        ),
        (
            "filterparent off",
            scene(r#""#, "").replace(
                "<option />",
                r#"<option><flag filterparent="disable"/></option>"#,
            ),
        ),
        (
            "welded child",
            scene("", "").replace(r#"<joint type="hinge" axis="0 1 0"/>"#, ""),
        ),
    ];
    for (name, xml) in &cases {
        check(name, xml);
    }
}
