<!-- Double pendulum: two hinged links of 0.25 m and 0.1 kg each (hinge damping 0.03) hang
     from the base; the outer link's end must rest on the default shelf (top z = 0.8,
     x = 0.4 .. 0.8). The part has two unactuated joints.
     Goal: X_a(g) = (0.45, 1.15), the chain bent over the shelf's top with its end at
     (0.742, 0.813) (theta1 = -0.243, theta2 = -0.949).
     Goal computed with the probe: rest at p = (1.35, 1.0), (1.2, 1.25), (1.3, 1.15) or
     (1.0, 1.4), drive straight to X_a(g) at 0.1 .. 0.6 m/s, settle: the end rests at
     (0.742, 0.813) in 11 of 12 runs (0.724 once, from (1.0, 1.4) at 0.3 m/s), at rest within
     1.7 s.
       probe double_pendulum.xml: path "1.2,1.25;0.45,1.15"
     The straight drive from the start (-0.5, 0.75) leaves the chain hanging against the
     shelf's left face, end at (0.344, 0.659): 0.43 m off. -->
<mujoco model="double_pendulum">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.005" integrator="Euler" gravity="0 0 -9.81"/>
  <size nconmax="20" njmax="60"/>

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
      <body name="link1" pos="0 0 0">
        <joint name="theta1" type="hinge" axis="0 1 0" damping="0.03"/>
        <geom name="link1" type="capsule" fromto="0 0 0 0 0 -0.25" size="0.02" mass="0.1"
              rgba="0.2 0.4 0.9 1"/>
        <body name="link2" pos="0 0 -0.25">
          <joint name="theta2" type="hinge" axis="0 1 0" damping="0.03"/>
          <geom name="link2" type="capsule" fromto="0 0 0 0 0 -0.23" size="0.02" mass="0.1"
                rgba="0.3 0.5 1 1"/>
          <site name="tip" pos="0 0 -0.25" size="0.012" rgba="1 0.1 0.1 1"/>
        </body>
      </body>
    </body>
  </worldbody>

  <actuator>
    <position name="act_x" joint="x" kp="5000" ctrlrange="-1 1.6"/>
    <position name="act_z" joint="z" kp="5000" ctrlrange="0.4 2.0"/>
  </actuator>

  <custom>
    <text name="crrt_actuators" data="act_x act_z"/>
    <text name="crrt_tip_site" data="tip"/>
    <text name="crrt_obstacles" data="shelf"/>
    <numeric name="crrt_bounds" data="-0.8 0.6 1.5 1.8"/>
    <numeric name="crrt_start" data="-0.5 0.75"/>
    <numeric name="crrt_goal_tip" data="0.742 0.813"/>
    <numeric name="crrt_goal_base" data="0.45 1.15"/>
    <numeric name="crrt_tolerance" data="0.03"/>
  </custom>
</mujoco>
