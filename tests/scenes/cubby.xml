<!-- Cubby: three boxes form a pigeonhole open to the left: a floor (top z = 0.6), a ceiling
     (underside z = 1.25), both spanning x = 0.3 .. 1.5, and a back wall at x = 1.5 .. 1.6.
     The opening is 0.65 m high; the pendulum (0.5 m) hangs clear of the floor only while the
     base is at z = 1.12 .. 1.21, which also keeps the base (radius 0.04) 4.5 cm under the
     ceiling's front corner (0.3, 1.25) at z = 1.165.
     Goal: base inside at X_a(g) = (0.8, 0.95), the pendulum leaning RIGHT (towards the back
     wall) with the tip on the cubby floor at (1.165, 0.606) (theta = -0.819).
     Every start of a straight motion to X_a(g) outside C is on the left of the opening
     (C covers the cubby and 0.5 m around it), so the base arrives moving right and the tip,
     touching the floor, trails on the LEFT: same X_a(g), mirrored lean.
     Probe, straight (all at 0.1, 0.3 and 0.6 m/s; tip always (0.435, 0.606), 0.73 m off):
       path "-0.25,1.165;0.8,0.95", "-0.3,0.9;0.8,0.95", "-0.35,1.3;0.8,0.95", "-0.3,0.7;0.8,0.95"
     Probe, via a point deep inside: p = (-0.25, 1.165) (outside C, 0.557 m from the ceiling's
     corner), w = (1.25, 1.165), then g: the pendulum passes the opening hanging freely, and
     on the way back down-left the tip lands on the floor and trails to the right:
       probe cubby.xml: path "-0.25,1.165;1.25,1.165;0.8,0.95"
     tip (1.1652, 0.6063) at 0.1 and 0.3 m/s, (1.1650, 0.6063) at 0.6 m/s: within 0.4 mm of
     the goal tip; no robot-obstacle contact. Any w at x = 1.0 .. 1.35, z = 1.14 .. 1.19 does
     as well (within 1 mm). -->
<mujoco model="cubby">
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
    <geom name="cubby_floor" type="box" pos="0.9 0 0.45" size="0.6 0.3 0.15" rgba="0.8 0.3 0.3 1"/>
    <geom name="cubby_ceiling" type="box" pos="0.9 0 1.3" size="0.6 0.3 0.05" rgba="0.8 0.3 0.3 1"/>
    <geom name="cubby_back" type="box" pos="1.55 0 0.825" size="0.05 0.3 0.525" rgba="0.8 0.3 0.3 1"/>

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
    <text name="crrt_obstacles" data="cubby_floor cubby_ceiling cubby_back"/>
    <numeric name="crrt_bounds" data="-0.8 0.6 1.45 1.8"/>
    <numeric name="crrt_start" data="-0.5 0.75"/>
    <numeric name="crrt_goal_tip" data="1.165 0.606"/>
    <numeric name="crrt_goal_base" data="0.8 0.95"/>
    <numeric name="crrt_tolerance" data="0.03"/>
  </custom>
</mujoco>
