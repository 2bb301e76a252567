<!-- A composite rope's free end as the tip. MuJoCo 2.2's <composite type="rope"> generates
     the rope's bodies (RB0 .. RB7, prefix "R" + "B" + index), joints and geoms, but no
     sites, so the tip is named as a body plus an offset in its frame (crrt_tip_body,
     crrt_tip_offset): the far end of the last element.
     The rope: 8 elements of 6.25 cm (capsules r 1.2 cm, 25 g each, 0.5 m in all) as in
     ../rope_dwell.xml, but generated: the root element RB0 hangs from the base on a y hinge
     at its top; each further element has two hinges (in the plane and out of it) at its
     joint with the one before, damping 0.02 N m s/rad and armature 5e-5 kg m^2. RB0's x axis
     points down (euler 0 90 0), so the rope hangs along -z and the end is RB7's origin +
     0.03125 m along RB7's x. Elliptic friction cones (impratio 20) as in rope_dwell.
     The goal is rope_dwell's (the same rope draped over the shelf's top): X_a(g) = (0.5, 1.15),
     end at (0.755, 0.812).
     Only MuJoCo 2.x: MuJoCo 3.0 removed the rope composite (the cable composite replaced
     it), so this file lives in tests/scenes/mujoco22/, which the suite bench does not read
     and python/tests/test_today_mujoco.py skips. -->
<mujoco model="composite_rope">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.005" integrator="Euler" gravity="0 0 -9.81" cone="elliptic" impratio="20"/>
  <size nconmax="40" njmax="120"/>

  <default>
    <geom friction="0.8 0.005 0.0001" solref="0.01 1" solimp="0.95 0.99 0.001"/>
  </default>

  <worldbody>
    <light pos="0.3 -2 3" dir="0 1 -1"/>
    <!-- Floor for looks only: it collides with nothing. -->
    <geom name="floor" type="plane" size="3 3 0.05" rgba="0.8 0.8 0.8 1" contype="0" conaffinity="0"/>
    <!-- The shelf: top surface at z = 0.8 m, spanning x = 0.4 .. 0.8 m. -->
    <geom name="shelf" type="box" pos="0.6 0 0.4" size="0.2 0.3 0.4" rgba="0.8 0.3 0.3 1"/>

    <body name="base" pos="0 0 0">
      <joint name="x" type="slide" axis="1 0 0" damping="140" range="-1 1.6"/>
      <joint name="z" type="slide" axis="0 0 1" damping="140" range="0.4 2.0"/>
      <geom name="base" type="sphere" size="0.04" mass="1.0" rgba="0.95 0.95 0.95 1"/>
      <!-- The rope's root element: it must be named prefix + "B" + index. -->
      <body name="RB0" pos="0 0 -0.03125" euler="0 1.5708 0">
        <joint name="swing" type="hinge" pos="-0.03125 0 0" axis="0 1 0" damping="0.02" armature="0.00005"/>
        <composite type="rope" count="8 1 1" spacing="0.0625" prefix="R">
          <joint kind="main" damping="0.02" armature="0.00005"/>
          <geom type="capsule" size="0.012 0.03125" mass="0.025" rgba="0.2 0.4 0.9 1"/>
        </composite>
      </body>
    </body>
  </worldbody>

  <actuator>
    <position name="act_x" joint="x" kp="5000" ctrlrange="-1 1.6"/>
    <position name="act_z" joint="z" kp="5000" ctrlrange="0.4 2.0"/>
  </actuator>

  <custom>
    <text name="crrt_actuators" data="act_x act_z"/>
    <text name="crrt_tip_body" data="RB7"/>
    <numeric name="crrt_tip_offset" data="0.03125 0 0"/>
    <text name="crrt_obstacles" data="shelf"/>
    <numeric name="crrt_bounds" data="-0.8 0.6 1.5 1.8"/>
    <numeric name="crrt_start" data="-0.5 0.75"/>
    <numeric name="crrt_goal_tip" data="0.755 0.812"/>
    <numeric name="crrt_goal_base" data="0.5 1.15"/>
    <numeric name="crrt_tolerance" data="0.03"/>
    <numeric name="crrt_max_dwell" data="30"/>
  </custom>
</mujoco>
