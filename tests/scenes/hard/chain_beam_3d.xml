<!-- A two-link chain laid end-first on a narrow beam, in three dimensions: an x-y-z gantry
     (three 5000 N/m position servos on slide joints, the actuated state X_a = (x, y, z), as
     models/gantry_pendulum_3d.xml) carries a chain of two capsules (0.25 m, 0.1 kg, radius
     0.015 m each) on two ball joints (damping 0.04): carrier -> ball -> link1 -> ball ->
     link2, the tip site at link2's free end (0.5 m below the carrier when hanging). The
     goal lays the chain along the beam (in x), its free end resting on the beam's top and
     the carrier above the beam at the chain's other end.

     Geometry (m): the beam is a box x = 0.1 .. 1.1, y = -0.025 .. 0.025 (5 cm wide),
     z = 0.76 .. 0.80 (top at z = 0.8), on two posts (0.04 x 0.04, x = 0.12 .. 0.16 and
     1.04 .. 1.08, up to z = 0.76); beam and posts are obstacles. X_a(g) = (0.450, 0.000,
     0.898), 0.1 m above the top near the beam's -x end; link1 slopes down +x to the middle
     joint (0.686, 0, 0.815), link2 lies flat on the top, and the goal tip (0.936, 0.000,
     0.815) is the link's axis end, one capsule radius above the top.
     The start (-0.6, -0.6, 1.0) is on the -x side, 0.6 m off the beam's line in y.

     Goal computed with the probe: at rest at p = (1.05, 0, 1.33), the chain hanging above
     the beam's +x end with its end 1.5 cm above the top; drive straight to (0.45, 0, 0.9):
     the end touches the top first, then, the carrier moving away from it faster than it
     descends, the chain is drawn back along the beam, taut, and lies down on it:
       probe_motion chain_beam_3d.xml "1.05,0,1.33;0.45,0,0.9"
       t 2.750 s, at rest: tip (0.9359, 0.0000, 0.8150), X_a (0.4501, -0.0000, 0.8979)
       robot contact: none
       part-obstacle peak force 62.5 N at t 0.220 s
     the same tip (within 0.1 mm) at 0.1 and 0.6 m/s, and from p = (1.05, +-0.02, 1.33)
     (tip y within 7 mm of the beam's centre line: a taut chain centres itself; from
     |y| >= 0.03 the end misses the 5 cm top). Drawn over the beam's +x end instead (p
     beyond it: (1.6, y, 1.1), (1.8, y, 0.85) with
     |y| <= 0.04, (1.2, y, 1.4) with |y| <= 0.02) it lands in the same rest state.
     The narrow top makes it easy to lose: lowering straight down onto the beam
     (p = (0.9, 0, 1.35), (1.0, 0, 1.4)) shortens the carrier-to-end distance faster than
     the end slides, the middle joint buckles, and with p off the centre line by 5 .. 10 mm it
     buckles sideways and the chain falls off the beam's side (tip (0.448, +-0.097, 0.417)).

     The straight drive from the start to X_a(g) brings the chain in across the beam's -y
     face; it rests hanging beside it, tip (0.4478, -0.0987, 0.4160) at 0.1, 0.3 and 0.6 m/s:
     0.638 m from the goal tip.
       probe_motion chain_beam_3d.xml "-0.6,-0.6,1.0;0.45,0,0.898" -->
<mujoco model="chain_beam_3d">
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
    <text name="crrt_obstacles" data="beam post_a post_b"/>
    <numeric name="crrt_bounds" data="-1.0 -1.2 0.6 1.9 1.2 2.0"/>
    <numeric name="crrt_start" data="-0.6 -0.6 1.0"/>
    <numeric name="crrt_goal_tip" data="0.936 0.000 0.815"/>
    <numeric name="crrt_goal_base" data="0.450 0.000 0.898"/>
    <numeric name="crrt_tolerance" data="0.03"/>
  </custom>
</mujoco>
