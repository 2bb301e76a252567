<!-- A two-link chain laid end-first on a narrow beam with END STOPS, in three dimensions: a
     variant of chain_beam_3d.xml with an upright plate at each end of the beam, so that the
     chain cannot be drawn onto the beam over its ends at beam height; it is laid on it from
     above, between the stops. The gantry and chain are chain_beam_3d.xml's: an x-y-z gantry
     (three 5000 N/m position servos on slide joints, X_a = (x, y, z)) carries two capsules
     (0.25 m, 0.1 kg, radius 0.015 m each) on two ball joints (damping 0.04), the tip site at
     link2's free end (0.5 m below the carrier when hanging).

     Geometry (m): the beam is a box x = 0.1 .. 1.1, y = -0.025 .. 0.025 (5 cm wide),
     z = 0.76 .. 0.80 (top at z = 0.8), on two posts (x = 0.12 .. 0.16 and 1.04 .. 1.08, up
     to z = 0.76). The stops are plates 2 cm thick and 20 cm wide against the beam's ends,
     x = 0.08 .. 0.10 and 1.10 .. 1.12, y = -0.1 .. 0.1, z = 0.74 .. 1.15 (0.35 m above the
     top); beam, posts and stops are obstacles. X_a(g) = (0.450, 0.000, 0.898), 0.1 m above
     the top near the -x end; link1 slopes down +x to the middle joint, link2 lies flat on the
     top, and the goal tip (0.936, 0.000, 0.815) is the link's axis end, one capsule radius
     above the top, 16 cm inside the +x stop. Start (-0.6, -0.6, 1.0), as chain_beam_3d.xml.

     Goal computed with the probe (the same rest state as chain_beam_3d.xml's): at rest at
     p = (1.05, 0, 1.33), the chain hanging between the stops above the beam's +x end, its
     end 1.5 cm above the top; drive straight to (0.45, 0, 0.9): the end touches the top
     first and the chain is drawn back along the beam and lies down on it:
       probe_motion chain_beam_3d_stops.xml "1.05,0,1.33;0.45,0,0.9"
       t 2.740 s, at rest: tip (0.9359, 0.0000, 0.8150), X_a (0.4501, -0.0000, 0.8979)
       robot contact: none
       part-obstacle peak force 73.6 N at t 0.455 s
     the same tip at 0.1 and 0.6 m/s (24.5 / 160.9 N). The stops narrow the lowering: from
     p = (1.05, 0.01, 1.33) at 0.3 m/s (and from y = +-0.02) the chain now buckles sideways
     and falls off the beam (tip (0.448, +-0.097, 0.417)), which it did not without them.
     Lowered over the +x stop from higher up it lands too: "1.5,0,1.46;0.45,0,0.898",
     "1.35,0,1.7;...", "1.2,0,1.4;..." and "1.0,0,1.4;..." end at tip (0.9366, 0, 0.8150)
     at 0.3 m/s; "1.0,0,1.5;0.45,0,0.9" at 0.3 m/s leaves the end short, at x = 0.805.
     Drawn in at beam height over the end is now impossible: "1.6,0,1.1;0.45,0,0.898" runs
     the carrier into stop_b.

     The straight drive from the start to X_a(g) brings the chain in across the beam's -y
     face; it rests hanging beside it, tip (0.4478, -0.0987, 0.4160) at 0.1, 0.3 and
     0.6 m/s: 0.638 m from the goal tip.
       probe_motion chain_beam_3d_stops.xml "-0.6,-0.6,1.0;0.45,0,0.898" -->
<mujoco model="chain_beam_3d_stops">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.005" integrator="Euler" gravity="0 0 -9.81"/>
  <size nconmax="50" njmax="200"/>

  <default>
    <geom friction="0.8 0.005 0.0001" solref="0.01 1" solimp="0.95 0.99 0.001"/>
    <default class="link">
      <joint type="ball" damping="0.04"/>
      <geom type="capsule" size="0.015" mass="0.1" rgba="0.2 0.4 0.9 1"/>
    </default>
  </default>

  <visual>
    <global offwidth="1280" offheight="720"/>
  </visual>

  <worldbody>
    <light pos="1.5 1.5 3" dir="-0.4 -0.4 -1"/>
    <!-- Seen from -y (the chain along the beam) and from the beam's +x end. -->
    <camera name="side" pos="0.6 -2.6 1.3" xyaxes="1 0 0 0 0.2 1"/>
    <camera name="end" pos="3.0 0 1.4" xyaxes="0 1 0 -0.2 0 1"/>
    <!-- Floor for looks only: it collides with nothing. -->
    <geom name="floor" type="plane" size="3 3 0.05" rgba="0.8 0.8 0.8 1" contype="0" conaffinity="0"/>
    <!-- The beam: x = 0.1 .. 1.1, y = -0.025 .. 0.025, z = 0.76 .. 0.80 (top at z = 0.8). -->
    <geom name="beam" type="box" pos="0.6 0 0.78" size="0.5 0.025 0.02" rgba="0.8 0.3 0.3 1"/>
    <!-- Its posts: x = 0.12 .. 0.16 and 1.04 .. 1.08, y = -0.02 .. 0.02, z = 0 .. 0.76. -->
    <geom name="post_a" type="box" pos="0.14 0 0.38" size="0.02 0.02 0.38" rgba="0.6 0.6 0.6 1"/>
    <geom name="post_b" type="box" pos="1.06 0 0.38" size="0.02 0.02 0.38" rgba="0.6 0.6 0.6 1"/>
    <!-- End stops: upright plates against the beam's ends, x = 0.08 .. 0.10 and 1.10 .. 1.12,
         y = -0.1 .. 0.1, z = 0.74 .. 1.15 (0.35 m above the beam's top). -->
    <geom name="stop_a" type="box" pos="0.09 0 0.945" size="0.01 0.1 0.205" rgba="0.6 0.6 0.6 1"/>
    <geom name="stop_b" type="box" pos="1.11 0 0.945" size="0.01 0.1 0.205" rgba="0.6 0.6 0.6 1"/>

    <body name="base" pos="0 0 0">
      <joint name="x" type="slide" axis="1 0 0" damping="140" range="-1.1 2.0"/>
      <joint name="y" type="slide" axis="0 1 0" damping="140" range="-1.5 1.5"/>
      <joint name="z" type="slide" axis="0 0 1" damping="140" range="0.4 2.1"/>
      <geom name="base" type="sphere" size="0.04" mass="1.0" rgba="0.95 0.95 0.95 1"/>
      <body name="link1" pos="0 0 0">
        <joint name="ball1" class="link"/>
        <geom name="link1" class="link" fromto="0 0 0 0 0 -0.25"/>
        <body name="link2" pos="0 0 -0.25">
          <joint name="ball2" class="link"/>
          <geom name="link2" class="link" fromto="0 0 0 0 0 -0.25"/>
          <site name="tip" pos="0 0 -0.25" size="0.012" rgba="1 0.1 0.1 1"/>
        </body>
      </body>
    </body>
  </worldbody>

  <actuator>
    <position name="act_x" joint="x" kp="5000" ctrlrange="-1.1 2.0"/>
    <position name="act_y" joint="y" kp="5000" ctrlrange="-1.5 1.5"/>
    <position name="act_z" joint="z" kp="5000" ctrlrange="0.4 2.1"/>
  </actuator>

  <!-- Planning metadata (docs/scene-format.md; the 3-D keys). -->
  <custom>
    <text name="crrt_actuators" data="act_x act_y act_z"/>
    <text name="crrt_tip_site" data="tip"/>
    <text name="crrt_obstacles" data="beam post_a post_b stop_a stop_b"/>
    <numeric name="crrt_bounds" data="-1.0 -1.2 0.6 1.9 1.2 2.0"/>
    <numeric name="crrt_start" data="-0.6 -0.6 1.0"/>
    <numeric name="crrt_goal_tip" data="0.936 0.000 0.815"/>
    <numeric name="crrt_goal_base" data="0.450 0.000 0.898"/>
    <numeric name="crrt_tolerance" data="0.03"/>
  </custom>
</mujoco>
