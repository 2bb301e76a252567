<!-- Floor plane: the obstacle is a plane (a half-space, z <= 0) that collides; C is then
     every X_a with z <= 0.5 (the pendulum's reach). The base goes low: X_a(g) = (0.3, 0.35),
     and the pendulum leans right with the tip on the floor at (0.665, 0.006)
     (theta = -0.819). Joint range and ctrlrange of z are 0.2 .. 2.0 (bounds z 0.25 .. 1.5).
     Goal computed with the probe: rest at p = (0.9, 0.65), (1.2, 0.6) or (0.5, 0.7) (just
     above C), drive straight to X_a(g) at 0.1 .. 0.6 m/s, settle: tip (0.664 .. 0.665, 0.006).
       probe floor_plane.xml: path "1.2,0.6;0.3,0.35"
     The straight drive from the start (-0.5, 0.75) arrives moving right: the tip trails and
     ends mirrored at (-0.065, 0.006), 0.73 m off. -->
<mujoco model="floor_plane">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.005" integrator="Euler" gravity="0 0 -9.81"/>
  <size nconmax="20" njmax="60"/>

  <default>
    <geom friction="0.8 0.005 0.0001" solref="0.01 1" solimp="0.95 0.99 0.001"/>
  </default>

  <worldbody>
    <light pos="0.3 -2 3" dir="0 1 -1"/>
    <!-- The floor is the obstacle: it collides. -->
    <geom name="ground" type="plane" size="3 3 0.05" rgba="0.8 0.8 0.8 1"/>

    <body name="base" pos="0 0 0">
      <joint name="x" type="slide" axis="1 0 0" damping="140" range="-1 1.6"/>
      <joint name="z" type="slide" axis="0 0 1" damping="140" range="0.2 2.0"/>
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
    <position name="act_z" joint="z" kp="5000" ctrlrange="0.2 2.0"/>
  </actuator>

  <custom>
    <text name="crrt_actuators" data="act_x act_z"/>
    <text name="crrt_tip_site" data="tip"/>
    <text name="crrt_obstacles" data="ground"/>
    <numeric name="crrt_bounds" data="-0.8 0.25 1.5 1.5"/>
    <numeric name="crrt_start" data="-0.5 0.75"/>
    <numeric name="crrt_goal_tip" data="0.665 0.006"/>
    <numeric name="crrt_goal_base" data="0.3 0.35"/>
    <numeric name="crrt_tolerance" data="0.03"/>
  </custom>
</mujoco>
