<!-- Rope with a long dwell: an 8-segment rope (capsules of 6.25 cm, 25 g each, 0.5 m in all,
     on y hinges with light damping 0.02 N m s/rad and armature 5e-5 kg m^2) hangs from the base;
     its end must rest on the default shelf (top z = 0.8, x = 0.4 .. 0.8). Elliptic friction
     cones (impratio 20) stop the rope creeping on the shelf, so it comes to rest there.
     After the drive to a pseudo goal it swings for 10 - 15 s before it is at rest (every
     |qvel| < 0.01 for 0.1 s), far more than the old 4 s dwell, hence crrt_max_dwell 30.
     Probe: start (-0.5, 0.75), up to (-0.5, 1.4), across to p = (1.0, 1.4), hold:
       probe rope_dwell.xml: path "-0.5,0.75;-0.5,1.4;1.0,1.4", speed 0.6, settle 40
     at 0.6 m/s the rope's largest |qvel| is 1.4 rad/s in the first second after arriving,
     0.24 rad/s 3.5 .. 4.5 s after, and it is at rest after 11.6 s; at 0.8 m/s: 0.70 rad/s at
     4 s, at rest after 15.1 s (11.0 s at 0.4 m/s, 10.4 s at 0.3 m/s).
     Goal: X_a(g) = (0.5, 1.15), the rope draped over the shelf's top with its end at
     (0.755, 0.812). Computed with the probe: rest at p = (1.35, 1.0), (1.2, 1.25), (1.3, 1.15)
     or (1.0, 1.4), drive straight to X_a(g) at 0.1 .. 0.6 m/s, settle: the end rests at
     x = 0.750 .. 0.768, z = 0.812, at rest 1.9 .. 4.5 s after arriving.
       probe rope_dwell.xml: path "1.2,1.25;0.5,1.15"
     The straight drive from the start leaves the rope hanging against the shelf's left face,
     end at (0.384, 0.669): 0.40 m off. -->
<mujoco model="rope_dwell">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.005" integrator="Euler" gravity="0 0 -9.81" cone="elliptic" impratio="20"/>
  <size nconmax="20" njmax="60"/>

  <default>
    <geom friction="0.8 0.005 0.0001" solref="0.01 1" solimp="0.95 0.99 0.001"/>
    <default class="rope">
      <joint type="hinge" axis="0 1 0" damping="0.02" armature="0.00005"/>
      <geom type="capsule" size="0.012" mass="0.025" rgba="0.2 0.4 0.9 1"/>
    </default>
  </default>

  <worldbody>
    <light pos="0.3 -2 3" dir="0 1 -1"/>
    <!-- Floor for looks only: it collides with nothing. -->
    <geom name="floor" type="plane" size="3 3 0.05" rgba="0.8 0.8 0.8 1" contype="0" conaffinity="0"/>
    <!-- The shelf: top surface at z = 0.8 m, spanning x = 0.4 .. 0.8 m. -->
    <geom name="shelf" type="box" pos="0.6 0 0.4" size="0.2 0.3 0.4" rgba="0.8 0.3 0.3 1"/>

    <body name="base" pos="0 0 0">
      <joint name="x" type="slide" axis="1 0 0" damping="140" range="-1 1.6"/>
      <joint name="z" type="slide" axis="0 0 1" damping="140" range="0.4 2.0"/>
      <geom name="base" type="sphere" size="0.04" mass="1.0" rgba="0.95 0.95 0.95 1"/>
      <body name="seg1" pos="0 0 0">
        <joint name="h1" class="rope"/>
        <geom name="seg1" class="rope" fromto="0 0 0 0 0 -0.0625"/>
        <body name="seg2" pos="0 0 -0.0625">
          <joint name="h2" class="rope"/>
          <geom name="seg2" class="rope" fromto="0 0 0 0 0 -0.0625"/>
          <body name="seg3" pos="0 0 -0.0625">
            <joint name="h3" class="rope"/>
            <geom name="seg3" class="rope" fromto="0 0 0 0 0 -0.0625"/>
            <body name="seg4" pos="0 0 -0.0625">
              <joint name="h4" class="rope"/>
              <geom name="seg4" class="rope" fromto="0 0 0 0 0 -0.0625"/>
              <body name="seg5" pos="0 0 -0.0625">
                <joint name="h5" class="rope"/>
                <geom name="seg5" class="rope" fromto="0 0 0 0 0 -0.0625"/>
                <body name="seg6" pos="0 0 -0.0625">
                  <joint name="h6" class="rope"/>
                  <geom name="seg6" class="rope" fromto="0 0 0 0 0 -0.0625"/>
                  <body name="seg7" pos="0 0 -0.0625">
                    <joint name="h7" class="rope"/>
                    <geom name="seg7" class="rope" fromto="0 0 0 0 0 -0.0625"/>
                    <body name="seg8" pos="0 0 -0.0625">
                      <joint name="h8" class="rope"/>
                      <geom name="seg8" class="rope" fromto="0 0 0 0 0 -0.0625"/>
                      <site name="tip" pos="0 0 -0.0625" size="0.012" rgba="1 0.1 0.1 1"/>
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
    <text name="crrt_obstacles" data="shelf"/>
    <numeric name="crrt_bounds" data="-0.8 0.6 1.5 1.8"/>
    <numeric name="crrt_start" data="-0.5 0.75"/>
    <numeric name="crrt_goal_tip" data="0.755 0.812"/>
    <numeric name="crrt_goal_base" data="0.5 1.15"/>
    <numeric name="crrt_tolerance" data="0.03"/>
    <numeric name="crrt_max_dwell" data="30"/>
  </custom>
</mujoco>
