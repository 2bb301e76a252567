<!-- A 12-link chain over a board (issue 24): 12 capsules of 4 cm (20 g each, 0.48 m in all)
     on y hinges with light damping 0.002 N m s/rad and armature 5e-5 kg m^2 hang from the
     base; its end must rest on a board (a 4 cm slab, top z = 0.8, x = 0.4 .. 0.8) that
     stands on nothing. Elliptic cones (impratio 20) as in rope_dwell.xml. Driven to a pseudo
     goal the chain swings well past the default 20 s dwell.
     Goal: X_a(g) = (0.5, 1.15), the chain over the board with its end at (0.67, 0.81): the probe
     from rest at p = (1.2, 1.25), (1.3, 1.15) or (1.0, 1.4) straight to X_a(g) at 0.3 m/s puts
     it at x = 0.649 .. 0.678, z = 0.810.
       probe chain_board.xml: path "1.2,1.25;0.5,1.15" -->
<mujoco model="chain_board">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.005" integrator="Euler" gravity="0 0 -9.81" cone="elliptic" impratio="20"/>
  <size nconmax="30" njmax="90"/>

  <default>
    <geom friction="0.8 0.005 0.0001" solref="0.01 1" solimp="0.95 0.99 0.001"/>
    <default class="link">
      <joint type="hinge" axis="0 1 0" damping="0.002" armature="0.00005"/>
      <geom type="capsule" size="0.01" mass="0.02" rgba="0.5 0.5 0.55 1"/>
    </default>
  </default>

  <worldbody>
    <light pos="0.3 -2 3" dir="0 1 -1"/>
    <geom name="floor" type="plane" size="3 3 0.05" rgba="0.8 0.8 0.8 1" contype="0" conaffinity="0"/>
    <geom name="board" type="box" pos="0.6 0 0.78" size="0.2 0.3 0.02" rgba="0.6 0.45 0.3 1"/>

    <body name="base" pos="0 0 0">
      <joint name="x" type="slide" axis="1 0 0" damping="140" range="-1 1.6"/>
      <joint name="z" type="slide" axis="0 0 1" damping="140" range="0.4 2.0"/>
      <geom name="base" type="sphere" size="0.04" mass="1.0" rgba="0.95 0.95 0.95 1"/>
      <body name="link1" pos="0 0 0">
        <joint name="h1" class="link"/>
        <geom name="link1" class="link" fromto="0 0 0 0 0 -0.04"/>
        <body name="link2" pos="0 0 -0.04">
          <joint name="h2" class="link"/>
          <geom name="link2" class="link" fromto="0 0 0 0 0 -0.04"/>
          <body name="link3" pos="0 0 -0.04">
            <joint name="h3" class="link"/>
            <geom name="link3" class="link" fromto="0 0 0 0 0 -0.04"/>
            <body name="link4" pos="0 0 -0.04">
              <joint name="h4" class="link"/>
              <geom name="link4" class="link" fromto="0 0 0 0 0 -0.04"/>
              <body name="link5" pos="0 0 -0.04">
                <joint name="h5" class="link"/>
                <geom name="link5" class="link" fromto="0 0 0 0 0 -0.04"/>
                <body name="link6" pos="0 0 -0.04">
                  <joint name="h6" class="link"/>
                  <geom name="link6" class="link" fromto="0 0 0 0 0 -0.04"/>
                  <body name="link7" pos="0 0 -0.04">
                    <joint name="h7" class="link"/>
                    <geom name="link7" class="link" fromto="0 0 0 0 0 -0.04"/>
                    <body name="link8" pos="0 0 -0.04">
                      <joint name="h8" class="link"/>
                      <geom name="link8" class="link" fromto="0 0 0 0 0 -0.04"/>
                      <body name="link9" pos="0 0 -0.04">
                        <joint name="h9" class="link"/>
                        <geom name="link9" class="link" fromto="0 0 0 0 0 -0.04"/>
                        <body name="link10" pos="0 0 -0.04">
                          <joint name="h10" class="link"/>
                          <geom name="link10" class="link" fromto="0 0 0 0 0 -0.04"/>
                          <body name="link11" pos="0 0 -0.04">
                            <joint name="h11" class="link"/>
                            <geom name="link11" class="link" fromto="0 0 0 0 0 -0.04"/>
                            <body name="link12" pos="0 0 -0.04">
                              <joint name="h12" class="link"/>
                              <geom name="link12" class="link" fromto="0 0 0 0 0 -0.04"/>
                              <site name="tip" pos="0 0 -0.04" size="0.012" rgba="1 0.1 0.1 1"/>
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
    <text name="crrt_obstacles" data="board"/>
    <numeric name="crrt_bounds" data="-0.8 0.6 1.5 1.8"/>
    <numeric name="crrt_start" data="-0.5 0.75"/>
    <numeric name="crrt_goal_tip" data="0.67 0.81"/>
    <numeric name="crrt_goal_base" data="0.5 1.15"/>
    <numeric name="crrt_tolerance" data="0.03"/>
  </custom>
</mujoco>
