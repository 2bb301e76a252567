<!-- Lightly damped rope (issue 24): rope_dwell.xml with hinge damping 0.002 N m s/rad, not
     0.02, and the default crrt_max_dwell (20 s). After the drive to a pseudo goal the rope
     is still swinging when the longest dwell ends, so a plan that waits for rest at p never
     starts its contact phase. Goal as rope_dwell's: X_a(g) = (0.5, 1.15), the rope draped
     over the shelf's top with its end at (0.755, 0.812) (friction holds it there however
     lightly the hinges are damped). -->
<mujoco model="rope_light">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.005" integrator="Euler" gravity="0 0 -9.81" cone="elliptic" impratio="20"/>
  <size nconmax="20" njmax="60"/>

  <default>
    <geom friction="0.8 0.005 0.0001" solref="0.01 1" solimp="0.95 0.99 0.001"/>
    <default class="rope">
      <joint type="hinge" axis="0 1 0" damping="0.002" armature="0.00005"/>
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
  </custom>
</mujoco>
