<!-- Lightly damped pendulum (issue 24): models/pendulum_shelf.xml with the hinge damping
     x0.1 (0.006 N m s/rad). The goal is the default task's (the tip leaning on the shelf's
     top, X_a(g) = (0.3786, 1.183)); a pendulum driven to a pseudo goal swings far longer
     than the default 20 s dwell. -->
<mujoco model="pendulum_light">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.005" integrator="Euler" gravity="0 0 -9.81"/>
  <size nconmax="20" njmax="60"/>

  <default>
    <geom friction="0.8 0.005 0.0001" solref="0.01 1" solimp="0.95 0.99 0.001"/>
  </default>

  <visual>
    <global offwidth="1280" offheight="720"/>
  </visual>

  <asset>
    <texture name="grid" type="2d" builtin="checker" rgb1=".85 .85 .85" rgb2=".75 .75 .75"
             width="256" height="256"/>
    <material name="grid" texture="grid" texrepeat="8 8"/>
  </asset>

  <worldbody>
    <light pos="0.3 -2 3" dir="0 1 -1"/>
    <!-- Floor for looks only: it collides with nothing. -->
    <geom name="floor" type="plane" size="3 3 0.05" material="grid" contype="0" conaffinity="0"/>
    <!-- The shelf: top surface at z = 0.8 m, spanning x = 0.4 .. 0.8 m. -->
    <geom name="shelf" type="box" pos="0.6 0 0.4" size="0.2 0.3 0.4" rgba="0.8 0.3 0.3 1"/>

    <body name="base" pos="0 0 0">
      <joint name="x" type="slide" axis="1 0 0" damping="140" range="-1 1.6"/>
      <joint name="z" type="slide" axis="0 0 1" damping="140" range="0.4 2.0"/>
      <geom name="base" type="sphere" size="0.04" mass="1.0" rgba="0.95 0.95 0.95 1"/>
      <body name="pendulum" pos="0 0 0">
        <joint name="theta" type="hinge" axis="0 1 0" damping="0.006"/>
        <geom name="rod" type="capsule" fromto="0 0 0 0 0 -0.48" size="0.02" mass="0.2"
              rgba="0.2 0.4 0.9 1"/>
        <site name="tip" pos="0 0 -0.5" size="0.012" rgba="1 0.1 0.1 1"/>
      </body>
    </body>
  </worldbody>

  <actuator>
    <position name="act_x" joint="x" kp="5000" ctrlrange="-1 1.6"/>
    <position name="act_z" joint="z" kp="5000" ctrlrange="0.4 2.0"/>
  </actuator>

  <!-- Planning metadata (README.md, "Scene metadata"). -->
  <custom>
    <text name="crrt_actuators" data="act_x act_z"/>
    <text name="crrt_tip_site" data="tip"/>
    <text name="crrt_obstacles" data="shelf"/>
    <numeric name="crrt_bounds" data="-0.8 0.6 1.5 1.8"/>
    <numeric name="crrt_start" data="-0.5 0.75"/>
    <numeric name="crrt_goal_tip" data="0.70 0.80"/>
    <numeric name="crrt_goal_base" data="0.3786 1.1830"/>
    <numeric name="crrt_tolerance" data="0.03"/>
  </custom>
</mujoco>
