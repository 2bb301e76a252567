<!-- Ellipsoid mound: an ellipsoid with semi-axes 0.35 (x), 0.3 (y), 0.2 (z) centred at
     (0.6, 0.3): in the x-z plane an ellipse from x = 0.25 to 0.95, top at z = 0.5.
     Goal: the tip on the upper surface right of the crown, the pendulum leaning right, base
     at X_a(g) = (0.35, 0.90).
     Goal computed with the probe: rest at p = (1.4, 0.9), (1.2, 1.1) or (1.5, 0.6), drive
     straight to X_a(g) at 0.1 .. 0.6 m/s, settle: the tip always rests at (0.656, 0.503)
     (theta = -0.659).
       probe ellipsoid_mound.xml: path "1.4,0.9;0.35,0.90"
     The straight drive from the start (-0.5, 0.75) leaves the tip against the mound's left
     flank at (0.288, 0.402): 0.38 m off. -->
<mujoco model="ellipsoid_mound">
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
    <geom name="mound" type="ellipsoid" pos="0.6 0 0.3" size="0.35 0.3 0.2" rgba="0.8 0.3 0.3 1"/>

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
    <text name="crrt_obstacles" data="mound"/>
    <numeric name="crrt_bounds" data="-0.8 0.6 1.5 1.8"/>
    <numeric name="crrt_start" data="-0.5 0.75"/>
    <numeric name="crrt_goal_tip" data="0.656 0.503"/>
    <numeric name="crrt_goal_base" data="0.35 0.90"/>
    <numeric name="crrt_tolerance" data="0.03"/>
  </custom>
</mujoco>
