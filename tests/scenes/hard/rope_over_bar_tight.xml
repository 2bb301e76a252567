<!-- Rope over a thin bar under a LOW ceiling of the workspace: a variant of
     rope_over_bar_low.xml whose crrt_bounds end at z = 1.5 instead of 1.9 (a gantry whose z
     travel stops 0.49 m above the bar's top): the carrier can still pass over the bar and
     the table, but no longer high above them. A 13-segment rope (capsules of 6 cm, radius
     1.2 cm, 20 g each, 0.78 m and 0.26 kg in all, on y hinges with light damping
     0.02 N m s/rad and armature 5e-5 kg m^2, as rope_dwell.xml; elliptic cones, impratio 20,
     so it comes to rest) hangs from the base (x-z slides, position servos kp 5000, damping
     140). Obstacles: a THIN bar, a capsule along y of radius 1.2 cm with its axis at
     (x, z) = (0.3, 1.0) (top z = 1.012), held in the air, and a table behind it, a box
     spanning x = 0.45 .. 0.95 with its top at z = 0.75. Bounds x -0.8 .. 1.5, z 0.6 .. 1.5.
     The planner's reach is 0.792 m, so the contact region C (X_a within the reach of an
     obstacle) now covers everything above the table (up to z = 1.54) and over the bar (up
     to 1.80): outside C, the start's side (x < -0.5 at the bar's height) is cut off from the
     pocket beyond the table (x > 1.2, z > 1.3); the rope must be carried over the bar and
     the table inside the contact phase, with the carrier at most 1.5 m high, its lower part
     dragged across the bar.
     Start (-0.6, 0.9), low on the near side: the rope hangs free down to z = 0.118.
     Goal: as rope_over_bar_low.xml's, X_a(g) = (0.150, 0.978), 15 cm to the near (-x) side
     of the bar and 3.4 cm below its top; the rope rises from the base onto the bar, falls
     past the table's near edge and its last segments lie flat on the table top, end at
     (0.777, 0.762) (the tip site is on the capsule's axis, 1.2 cm above the top).
     Computed with the probe, from the start and inside the bounds: up, over the bar and the
     table at z = 1.45 to beyond the table, down to (1.2, 1.2) (the rope slides off the
     table's far edge and hangs free), at rest there, then as rope_over_bar_low.xml's goal:
     over the table to a via point above the bar, (0.3, 1.2), down and back to X_a(g):
       probe rope_over_bar_tight.xml: path "-0.6,0.9;-0.6,1.45;1.2,1.45;1.2,1.2" (0.3 m/s)
       t 34.065 s, at rest: tip (1.2093, 0.4176), X_a (1.2000, 1.1975); no robot contact
       probe rope_over_bar_tight.xml: path "1.2,1.2;0.3,1.2;0.15,0.98" (0.3 m/s)
       t 8.475 s, at rest: tip (0.7769, 0.7620), X_a (0.1502, 0.9781)
       robot contact: none; part-obstacle peak force 17.0 N
     and the two in one, "-0.6,0.9;-0.6,1.45;1.2,1.45;1.2,1.2;0.3,1.2;0.15,0.98": tip
     (0.7783, 0.7620) at 0.3 m/s (0.789 at 0.1, 0.742 at 0.6). From the start's side
     without the rest beyond the table, one via point does it:
     "-0.5,1.5;0.9,1.5;0.15,0.978" (or via (0.95, 1.5), (0.95, 1.47), (1.0, 1.5)) ends at
     x = 0.787 .. 0.789 at 0.2, 0.4, 0.6 and 0.8 m/s, also from the start,
     "-0.6,0.9;-0.5,1.5;0.9,1.5;0.15,0.978"; the via point must be high and far: (0.8, 1.5)
     or (0.9, 1.4) leave the end on the table's near half or the rope hanging into the gap
     (0.21 m and more off), and via (1.0 .. 1.5, 1.2 .. 1.4) or (1.1 .. 1.5, 1.5) the last
     leg runs the base into the bar (a 0.1 m grid from p = (-0.5, 1.5), (-0.55, 1.35),
     (-0.6, 1.2) and (-0.65, 1.0) at 0.4 m/s: only via (0.9, 1.5) and (1.0, 1.5) land).
     The straight drive from the start, "-0.6,0.9;0.150,0.978" (0.1 .. 0.6 m/s), leaves the
     rope hanging free on the near side of the bar, end at (0.140 .. 0.159, 0.196): 0.84 m
     off. -->
<mujoco model="rope_over_bar_tight">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.005" integrator="Euler" gravity="0 0 -9.81" cone="elliptic" impratio="20"/>
  <size nconmax="50" njmax="150"/>

  <default>
    <geom friction="0.8 0.005 0.0001" solref="0.01 1" solimp="0.95 0.99 0.001"/>
    <default class="rope">
      <joint type="hinge" axis="0 1 0" damping="0.02" armature="0.00005"/>
      <geom type="capsule" size="0.012" mass="0.02" rgba="0.2 0.4 0.9 1"/>
    </default>
  </default>

  <worldbody>
    <light pos="0.3 -2 3" dir="0 1 -1"/>
    <!-- Floor for looks only: it collides with nothing. -->
    <geom name="floor" type="plane" size="3 3 0.05" rgba="0.8 0.8 0.8 1" contype="0" conaffinity="0"/>
    <!-- The bar: a capsule along y, radius 1.2 cm, axis at (x, z) = (0.3, 1.0). -->
    <geom name="bar" type="capsule" fromto="0.3 -0.3 1.0 0.3 0.3 1.0" size="0.012" rgba="0.8 0.3 0.3 1"/>
    <!-- The table: top at z = 0.75 m, spanning x = 0.45 .. 0.95 m. -->
    <geom name="table" type="box" pos="0.7 0 0.375" size="0.25 0.3 0.375" rgba="0.8 0.3 0.3 1"/>

    <body name="base" pos="0 0 0">
      <joint name="x" type="slide" axis="1 0 0" damping="140" range="-1 1.6"/>
      <joint name="z" type="slide" axis="0 0 1" damping="140" range="0.4 2.0"/>
      <geom name="base" type="sphere" size="0.04" mass="1.0" rgba="0.95 0.95 0.95 1"/>
      <body name="seg1" pos="0 0 0">
        <joint name="h1" class="rope"/>
        <geom name="seg1" class="rope" fromto="0 0 0 0 0 -0.06"/>
        <body name="seg2" pos="0 0 -0.06">
          <joint name="h2" class="rope"/>
          <geom name="seg2" class="rope" fromto="0 0 0 0 0 -0.06"/>
          <body name="seg3" pos="0 0 -0.06">
            <joint name="h3" class="rope"/>
            <geom name="seg3" class="rope" fromto="0 0 0 0 0 -0.06"/>
            <body name="seg4" pos="0 0 -0.06">
              <joint name="h4" class="rope"/>
              <geom name="seg4" class="rope" fromto="0 0 0 0 0 -0.06"/>
              <body name="seg5" pos="0 0 -0.06">
                <joint name="h5" class="rope"/>
                <geom name="seg5" class="rope" fromto="0 0 0 0 0 -0.06"/>
                <body name="seg6" pos="0 0 -0.06">
                  <joint name="h6" class="rope"/>
                  <geom name="seg6" class="rope" fromto="0 0 0 0 0 -0.06"/>
                  <body name="seg7" pos="0 0 -0.06">
                    <joint name="h7" class="rope"/>
                    <geom name="seg7" class="rope" fromto="0 0 0 0 0 -0.06"/>
                    <body name="seg8" pos="0 0 -0.06">
                      <joint name="h8" class="rope"/>
                      <geom name="seg8" class="rope" fromto="0 0 0 0 0 -0.06"/>
                      <body name="seg9" pos="0 0 -0.06">
                        <joint name="h9" class="rope"/>
                        <geom name="seg9" class="rope" fromto="0 0 0 0 0 -0.06"/>
                        <body name="seg10" pos="0 0 -0.06">
                          <joint name="h10" class="rope"/>
                          <geom name="seg10" class="rope" fromto="0 0 0 0 0 -0.06"/>
                          <body name="seg11" pos="0 0 -0.06">
                            <joint name="h11" class="rope"/>
                            <geom name="seg11" class="rope" fromto="0 0 0 0 0 -0.06"/>
                            <body name="seg12" pos="0 0 -0.06">
                              <joint name="h12" class="rope"/>
                              <geom name="seg12" class="rope" fromto="0 0 0 0 0 -0.06"/>
                              <body name="seg13" pos="0 0 -0.06">
                                <joint name="h13" class="rope"/>
                                <geom name="seg13" class="rope" fromto="0 0 0 0 0 -0.06"/>
                                <site name="tip" pos="0 0 -0.06" size="0.012" rgba="1 0.1 0.1 1"/>
                              </body>
                            </body>
                          </body>
                        </body>
                      </body>
                    </body>
                  </body>
                </body>
              </body>
            </body>
          </body>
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
    <text name="crrt_obstacles" data="bar table"/>
    <numeric name="crrt_bounds" data="-0.8 0.6 1.5 1.5"/>
    <numeric name="crrt_start" data="-0.6 0.9"/>
    <numeric name="crrt_goal_tip" data="0.777 0.762"/>
    <numeric name="crrt_goal_base" data="0.150 0.978"/>
    <numeric name="crrt_tolerance" data="0.03"/>
    <numeric name="crrt_max_dwell" data="30"/>
  </custom>
</mujoco>
