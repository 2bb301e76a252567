<!-- Mesh wedge: the shelf is a convex mesh (a prism along y, defined inline, no file) whose
     x-z section is the trapezoid (0.35, 0) (0.85, 0) (0.85, 0.8) (0.5, 0.8): a flat top at
     z = 0.8 for x = 0.5 .. 0.85 and a left face leaning outwards. Tests a mesh obstacle
     (used as its convex hull). MuJoCo re-centres mesh vertices on the mesh's centroid but
     places the geom so that the mesh sits where its vertices say (checked with the probe:
     the tip rests at z = 0.805 on the 0.8 m top).
     Goal: the pendulum leans right on the top, base at X_a(g) = (0.40, 1.18).
     Goal computed with the probe: rest at p = (1.0, 1.4) (or (1.35, 1.0), (1.2, 1.25)),
     drive straight to X_a(g) at 0.1 .. 0.6 m/s, settle: the tip always rests at
     (0.733, 0.805) (theta = -0.729).
       probe mesh_wedge.xml: path "1.0,1.4;0.40,1.18"
     The straight drive from the start (-0.5, 0.75) leaves the pendulum hanging beside the
     slanted left face, tip at (0.40, 0.678): 0.36 m from the goal tip. -->
<mujoco model="mesh_wedge">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.005" integrator="Euler" gravity="0 0 -9.81"/>
  <size nconmax="20" njmax="60"/>

  <default>
    <geom friction="0.8 0.005 0.0001" solref="0.01 1" solimp="0.95 0.99 0.001"/>
  </default>

  <asset>
    <!-- A prism along y: front face (y = -0.3) then back face (y = +0.3). -->
    <mesh name="wedge" vertex="0.35 -0.3 0   0.85 -0.3 0   0.85 -0.3 0.8   0.5 -0.3 0.8
                               0.35  0.3 0   0.85  0.3 0   0.85  0.3 0.8   0.5  0.3 0.8"/>
  </asset>

  <worldbody>
    <light pos="0.3 -2 3" dir="0 1 -1"/>
    <!-- Floor for looks only: it collides with nothing. -->
    <geom name="floor" type="plane" size="3 3 0.05" rgba="0.8 0.8 0.8 1" contype="0" conaffinity="0"/>
    <geom name="wedge" type="mesh" mesh="wedge" rgba="0.8 0.3 0.3 1"/>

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
    <text name="crrt_obstacles" data="wedge"/>
    <numeric name="crrt_bounds" data="-0.8 0.6 1.5 1.8"/>
    <numeric name="crrt_start" data="-0.5 0.75"/>
    <numeric name="crrt_goal_tip" data="0.733 0.805"/>
    <numeric name="crrt_goal_base" data="0.40 1.18"/>
    <numeric name="crrt_tolerance" data="0.03"/>
  </custom>
</mujoco>
