<!-- Tilted ramp: a box rotated 0.35 rad (20 degrees) about y, so its top face slopes down
     towards +x (normal (0.343, 0, 0.940)); the top face runs from (0.345, 0.678) to
     (0.909, 0.472). Tests a box obstacle in an arbitrary orientation.
     Goal: the tip mid-slope, the pendulum leaning right (downhill), base at X_a(g) = (0.31, 0.96).
     Goal computed with the probe: rest at p = (1.3, 1.1) (or (1.2, 1.3), (1.4, 0.8)), drive
     straight to X_a(g) at 0.1 .. 0.6 m/s, settle: the tip always rests at (0.640, 0.582)
     (theta = -0.720), 1.1 cm above the slope.
       probe tilted_ramp.xml: path "1.3,1.1;0.31,0.96"
     The straight drive from the start (-0.5, 0.75) pins the tip against the ramp's lower-left
     face at (0.264, 0.460): 0.40 m from the goal tip. -->
<mujoco model="tilted_ramp">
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
    <!-- The ramp: 0.6 x 0.16 m in x-z, centre (0.6, 0.5), tilted 20 degrees about y. -->
    <geom name="ramp" type="box" pos="0.6 0 0.5" euler="0 0.35 0" size="0.3 0.3 0.08"
          rgba="0.8 0.3 0.3 1"/>

    <body name="base" pos="0 0 0">
      <joint name="x" type="slide" axis="1 0 0" damping="140" range="-1 1.6"/>
      <joint name="z" type="slide" axis="0 0 1" damping="140" range="0.4 2.0"/>
      <geom name="base" type="sphere" size="0.04" mass="1.0" rgba="0.95 0.95 0.95 1"/>
      <body name="pendulum" pos="0 0 0">
        <joint name="theta" type="hinge" axis="0 1 0" damping="0.06"/>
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

  <custom>
    <text name="crrt_actuators" data="act_x act_z"/>
    <text name="crrt_tip_site" data="tip"/>
    <text name="crrt_obstacles" data="ramp"/>
    <numeric name="crrt_bounds" data="-0.8 0.6 1.5 1.8"/>
    <numeric name="crrt_start" data="-0.5 0.75"/>
    <numeric name="crrt_goal_tip" data="0.640 0.582"/>
    <numeric name="crrt_goal_base" data="0.31 0.96"/>
    <numeric name="crrt_tolerance" data="0.03"/>
  </custom>
</mujoco>
