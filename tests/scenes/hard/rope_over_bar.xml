<!-- Rope over a thin bar: a 10-segment rope (capsules of 6 cm, radius 1.2 cm, 20 g each, 0.6 m
     and 0.2 kg in all, on y hinges with light damping 0.02 N m s/rad and armature 5e-5 kg m^2,
     as rope_dwell.xml; elliptic cones, impratio 20, so it comes to rest) hangs from the base
     (x-z slides, position servos kp 5000, damping 140). Obstacles: a THIN bar, a capsule along
     y of radius 1.2 cm with its axis at (x, z) = (0.3, 1.0) (top z = 1.012), held in the air,
     and a table behind it, a box spanning x = 0.45 .. 0.95 with its top at z = 0.75.
     Start (-0.5, 0.75), low on the near side: the rope hangs free down to z = 0.15.
     Goal: X_a(g) = (0.200, 1.098), on the near side of the bar and 9 cm above it; the rope
     runs from the base down onto the bar's upper-right shoulder (segment 3 lies on it), down
     past the table's near edge, and its last two segments lie flat on the table top, end at
     (0.625, 0.762) (the tip site is on the capsule's axis, 1.2 cm above the top).
     Computed with the probe: rest beyond the table at p = (1.2, 1.2) (the rope hangs clear of
     the table's far face), drive straight to X_a(g), settle:
       probe rope_over_bar.xml: path "1.2,1.2;0.2,1.098"
       t 17.960 s, at rest: tip (0.6249, 0.7620), X_a (0.2003, 1.0958)
       robot contact: none; part-obstacle peak force 7.5 N
     (the servos sag 2.2 mm under the weight). From rest at p = (1.2, 1.2), (1.3, 1.15),
     (1.1, 1.4) or (1.35, 1.0) at 0.1, 0.3 and 0.6 m/s the end rests at x = 0.625 .. 0.634,
     z = 0.762; the whole motion from the start, up, over the bar to above the table, down
     and back, "-0.5,0.75;-0.5,1.4;1.0,1.4;1.0,1.0;0.2,1.098", ends at x = 0.615 .. 0.625.
     Lowering the end too near the table's edge, "...;0.7,1.4;0.7,1.15;0.2,1.098", pulls it
     back to (0.494, 0.762), 0.13 m short.
     The straight drive from the start, "-0.5,0.75;0.2,1.098" (0.1 .. 0.6 m/s), leaves the
     rope hanging free on the near side of the bar, end at (0.194, 0.496): 0.51 m off. -->
<mujoco model="rope_over_bar">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.005" integrator="Euler" gravity="0 0 -9.81" cone="elliptic" impratio="20"/>
  <size nconmax="40" njmax="120"/>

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
  </worldbody>

  <actuator>
    <position name="act_x" joint="x" kp="5000" ctrlrange="-1 1.6"/>
    <position name="act_z" joint="z" kp="5000" ctrlrange="0.4 2.0"/>
  </actuator>

  <custom>
    <text name="crrt_actuators" data="act_x act_z"/>
    <text name="crrt_tip_site" data="tip"/>
    <text name="crrt_obstacles" data="bar table"/>
    <numeric name="crrt_bounds" data="-0.8 0.6 1.5 1.8"/>
    <numeric name="crrt_start" data="-0.5 0.75"/>
    <numeric name="crrt_goal_tip" data="0.625 0.762"/>
    <numeric name="crrt_goal_base" data="0.200 1.098"/>
    <numeric name="crrt_tolerance" data="0.03"/>
    <numeric name="crrt_max_dwell" data="30"/>
  </custom>
</mujoco>
