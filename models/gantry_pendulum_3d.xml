<!-- The cart-pendulum task (the paper's Fig. 6) in three dimensions: an x-y-z gantry, three
     position actuators (the actuated state X_a = (x, y, z)), carries a pendulum on a free
     ball joint (X_ua: its orientation) with a tip site. The goal puts the tip on the shelf's
     top with the base closer to that surface than the pendulum is long, so the pendulum
     must lean on the shelf, as in pendulum_shelf.xml, but the lean is along +y (40 degrees
     from vertical, azimuth 90 degrees), across the plane of motion the start lies in.

     Geometry (m): the shelf's top is at z = 0.8, x = 0.4 .. 0.8, y = -0.3 .. 0.3. X_a(g) =
     (0.6, -0.35, 1.183) is 0.05 m outside the shelf's -y face and 0.383 m above its top;
     the goal tip (0.6, -0.0286, 0.8) is 0.3214 m from it in +y. The start (-0.65, -0.35,
     0.75) is at X_a(g)'s y on the -x side: the straight move to X_a(g) runs along y = -0.35,
     beside the -y face, and leaves the pendulum hanging there, 0.34 m from the goal tip
     (the baseline's failure). A lean along +y needs the pendulum brought in from the +y
     side: dragged over the shelf's +y edge (X_a(p) beyond the +y face, y about 0.5 .. 1.0)
     or let down onto the top from above it. The edge, parallel to x, steers such
     approaches into a lean along +y: from pseudo goals spread over x = 0.2 .. 1.0 the
     pendulum comes to rest at azimuths of 86 .. 95 degrees, its end on the top.

     The wall (x = 0 .. 1.2, y = -0.55 .. -0.45, z = 0 .. 1.6; drawn translucent) closes
     the -y side: X_a(g) sits in the 0.15 m gap between it and the shelf, everything within
     0.5 m of it is in C (the gap, and the start's plane y = -0.35 from x = -0.5 to 1.7,
     at every height inside the bounds: C reaches z = 2.1), and nothing passes over it
     inside the bounds. So no pseudo goal lies in or near the start's plane beside the
     shelf; the plan must leave that plane, go round the shelf's -x end to its +y side
     and reach X_a(p) there (or above the shelf), out of the start's plane.
     The planning problem is the <custom> block at the end (keys documented in README.md;
     bounds, start and goals are 3-D here). -->
<mujoco model="gantry_pendulum_3d">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.005" integrator="Euler" gravity="0 0 -9.81"/>
  <size nconmax="50" njmax="200"/>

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
    <light pos="1.5 1.5 3" dir="-0.4 -0.4 -1"/>
    <!-- Seen from +x (the lean is in the y-z plane) and from above the +y side. -->
    <camera name="side" pos="3.4 -0.1 1.5" xyaxes="0 1 0 -0.2 0 1"/>
    <camera name="overview" pos="2.4 2.2 2.4" xyaxes="-0.7071 0.7071 0 -0.35 -0.35 0.87"/>
    <!-- Floor for looks only: it collides with nothing. -->
    <geom name="floor" type="plane" size="3 3 0.05" material="grid" contype="0" conaffinity="0"/>
    <!-- The shelf: top surface at z = 0.8 m, x = 0.4 .. 0.8 m, y = -0.3 .. 0.3 m. -->
    <geom name="shelf" type="box" pos="0.6 0 0.4" size="0.2 0.3 0.4" rgba="0.8 0.3 0.3 1"/>
    <!-- The wall on the shelf's -y side: y = -0.55 .. -0.45 m, x = 0 .. 1.2 m, 1.6 m high. -->
    <geom name="wall" type="box" pos="0.6 -0.5 0.8" size="0.6 0.05 0.8" rgba="0.55 0.55 0.6 0.35"/>

    <body name="base" pos="0 0 0">
      <joint name="x" type="slide" axis="1 0 0" damping="140" range="-1.1 2.0"/>
      <joint name="y" type="slide" axis="0 1 0" damping="140" range="-1.5 1.4"/>
      <joint name="z" type="slide" axis="0 0 1" damping="140" range="0.4 2.1"/>
      <geom name="base" type="sphere" size="0.04" mass="1.0" rgba="0.95 0.95 0.95 1"/>
      <body name="pendulum" pos="0 0 0">
        <joint name="ball" type="ball" damping="0.06"/>
        <geom name="rod" type="capsule" fromto="0 0 0 0 0 -0.48" size="0.02" mass="0.2"
              rgba="0.2 0.4 0.9 1"/>
        <site name="tip" pos="0 0 -0.5" size="0.012" rgba="1 0.1 0.1 1"/>
      </body>
    </body>
  </worldbody>

  <actuator>
    <position name="act_x" joint="x" kp="5000" ctrlrange="-1.1 2.0"/>
    <position name="act_y" joint="y" kp="5000" ctrlrange="-1.5 1.4"/>
    <position name="act_z" joint="z" kp="5000" ctrlrange="0.4 2.1"/>
  </actuator>

  <!-- Planning metadata (README.md, "Scene metadata"; the 3-D keys). -->
  <custom>
    <text name="crrt_actuators" data="act_x act_y act_z"/>
    <text name="crrt_tip_site" data="tip"/>
    <text name="crrt_obstacles" data="shelf wall"/>
    <numeric name="crrt_bounds" data="-1.0 -1.4 0.6 1.9 1.3 2.0"/>
    <numeric name="crrt_start" data="-0.65 -0.35 0.75"/>
    <numeric name="crrt_goal_tip" data="0.60 -0.0286 0.80"/>
    <numeric name="crrt_goal_base" data="0.60 -0.35 1.183"/>
    <numeric name="crrt_tolerance" data="0.03"/>
  </custom>
</mujoco>
