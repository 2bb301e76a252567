<!-- Cabinet with a DEEP hanging lip: a variant of cabinet_lip.xml whose lip hangs lower, so
     that the opening under it is just tall enough for the hanging pendulum, and whose shelf
     reaches nearer the lip. A cabinet open on its -x side (five boards, all obstacles) with
     a shelf inside:
       cab_bottom  x 0.30 .. 1.55, z 0.25 .. 0.30 (top z = 0.30)
       cab_back    x 1.50 .. 1.55, z 0.25 .. 1.75
       cab_top     x 0.30 .. 1.55, z 1.70 .. 1.75 (underside z = 1.70)
       cab_lip     x 0.30 .. 0.35, z 0.90 .. 1.70 (hangs 0.80 m from the top's front edge)
       cab_shelf   x 0.60 .. 1.50, z 0.96 .. 1.00 (top z = 1.00, on the back wall; its front
                   edge 0.25 m inside the lip's inner face)
     The opening under the lip is z = 0.30 .. 0.90 (0.60 m) for a part 0.54 m tall (base
     radius 0.04 over the 0.5 m pendulum): driven in level at 0.1 and 0.6 m/s it passes
     cleanly with the base commanded at z = 0.82 .. 0.86 (at 0.78 .. 0.80 the tip drags on
     the bottom board, at 0.87 the base strikes the lip). Its top, 0.90, is below the
     shelf's (1.00): no straight line from outside under the lip clears the shelf, so the
     part must go in low, up in the 0.25 m gap x = 0.35 .. 0.60 between lip and shelf to
     z = 1.52 .. 1.66 (where the hanging pendulum clears the shelf's top and the base the
     cabinet's top) and across over the shelf before it comes down onto it.
     The pendulum is models/pendulum_shelf.xml's: x, z slides (kp 5000, damping 140), a
     0.5 m, 0.2 kg rod on a y hinge (damping 0.06), tip site at its end.
     Goal: as cabinet_lip.xml's, base above the shelf at X_a(g) = (0.999, 1.379), 0.379 m
     over its top, the pendulum leaning RIGHT (towards the back wall, about 42 degrees) with
     the tip on the shelf at (1.331, 1.005). Start (-0.4, 0.9), outside the cabinet.
     Probe (in under the lip, up in the gap, across over the shelf, down-left onto it):
       probe cabinet_lip_deep.xml: path "-0.4,0.9;-0.1,0.84;0.475,0.84;0.475,1.58;1.35,1.58;1.0,1.38"
       t 11.770 s, at rest: tip (1.3311, 1.0050), X_a (0.9991, 1.3789)
       robot contact: none; part-obstacle peak force 253.7 N
     the same tip and X_a at 0.1 and 0.6 m/s (237.9 / 84.7 N), at 0.8 m/s tip (1.3326,
     1.0051); via (0.475, 1.6) and then (1.4, 1.6) or (1.2, 1.6) instead: tip (1.3313,
     1.0051) at 0.2, 0.4 and 0.7 m/s. In low and then straight, "...;0.475,0.84;0.999,1.379"
     (or from (0.40, 0.80)), runs the base into the shelf's front edge: no single via point
     works (a leg from under the lip must rise steeper than about 45 degrees to clear the
     shelf's corner, and X_a(g) lies below that); cabinet_lip.xml's diagonal
     "-0.163,0.618;1.392,1.603;1.0,1.38" runs the base into the lip at (0.263, 0.886). Two
     via points, up the gap and then straight to X_a(g), "...;0.475,0.84;0.475,1.58;
     0.999,1.379", or rising steeply to above the shelf's front half, "-0.4,0.9;0.45,0.84;
     0.85,1.6;0.999,1.379" (or via (0.80, 1.64)), leave the rod over the shelf's front edge
     leaning LEFT, tip (0.665 .. 0.667, 1.005), 0.67 m off, at 0.2, 0.4 and 0.7 m/s;
     "-0.4,0.85;0.42,0.84;0.9,1.62;0.999,1.379" lands only at 0.7 m/s (the rod swings over).
     Straight drive from the start, path "-0.4,0.9;0.999,1.379" (0.1, 0.3, 0.6 m/s): the base
     runs into the lip at X_a (0.261, 1.124) (robot contact, 24 - 146 N), tip (0.260,
     0.624): 1.136 m off the goal tip. -->
<mujoco model="cabinet_lip_deep">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.005" integrator="Euler" gravity="0 0 -9.81"/>
  <size nconmax="20" njmax="60"/>

  <default>
    <geom friction="0.8 0.005 0.0001" solref="0.01 1" solimp="0.95 0.99 0.001"/>
  </default>

  <worldbody>
    <light pos="0.3 -2 3" dir="0 1 -1"/>
    <geom name="floor" type="plane" size="3 3 0.05" rgba="0.8 0.8 0.8 1" contype="0" conaffinity="0"/>
    <geom name="cab_bottom" type="box" pos="0.925 0 0.275" size="0.625 0.3 0.025" rgba="0.6 0.45 0.3 1"/>
    <geom name="cab_back" type="box" pos="1.525 0 1.0" size="0.025 0.3 0.75" rgba="0.6 0.45 0.3 1"/>
    <geom name="cab_top" type="box" pos="0.925 0 1.725" size="0.625 0.3 0.025" rgba="0.6 0.45 0.3 1"/>
    <geom name="cab_lip" type="box" pos="0.325 0 1.3" size="0.025 0.3 0.4" rgba="0.6 0.45 0.3 1"/>
    <geom name="cab_shelf" type="box" pos="1.05 0 0.98" size="0.45 0.3 0.02" rgba="0.8 0.3 0.3 1"/>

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
    <text name="crrt_obstacles" data="cab_bottom cab_back cab_top cab_lip cab_shelf"/>
    <numeric name="crrt_bounds" data="-0.8 0.6 1.45 1.8"/>
    <numeric name="crrt_start" data="-0.4 0.9"/>
    <numeric name="crrt_goal_tip" data="1.331 1.005"/>
    <numeric name="crrt_goal_base" data="0.999 1.379"/>
    <numeric name="crrt_tolerance" data="0.03"/>
  </custom>
</mujoco>
