<!-- A UR-like arm with heavy joint damping (issue 24): models/ur5_paper_shelf.xml (see
     there for the arm, the strip and the shelf) with the joint damping, servo gains and
     force limits of MuJoCo Menagerie's UR5e: damping 200 N*m*s/rad on the base, shoulder and
     elbow and 15 on the wrists, kp 3500 / 3000, forcerange 150 / 28 N*m. 150 N*m against
     200 N*m*s/rad allows at most 0.75 rad/s before gravity, while the joint speed limit is
     pi rad/s: a time law blind to the actuators' force saturates the shoulder and elbow
     servos, and the gripper leaves the path the planner checked. Used by
     tests/suite/force_feasible.rs. -->
<mujoco model="ur_damped">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.002" integrator="Euler" gravity="0 0 -9.81"/>
  <size nconmax="100" njmax="400"/>

  <default>
    <joint armature="0.1" damping="200"/>
    <geom contype="0" conaffinity="0" rgba="0.7 0.7 0.75 1"/>
    <position kp="3500" forcerange="-150 150"/>
    <default class="wrist">
      <joint damping="15"/>
      <position kp="3000" forcerange="-28 28"/>
    </default>
    <default class="paper">
      <joint type="hinge" axis="1 0 0" stiffness="0.000833333" damping="0.0001" armature="1e-7" range="-1.8 1.8"/>
      <geom type="capsule" size="0.002" mass="8e-05" contype="0" conaffinity="0"
            friction="0.5 0.005 0.0001" rgba="0.97 0.97 0.92 1"/>
    </default>
  </default>

  <asset>
    <texture name="grid" type="2d" builtin="checker" rgb1=".85 .85 .85" rgb2=".75 .75 .75"
             width="256" height="256"/>
    <material name="grid" texture="grid" texrepeat="8 8"/>
  </asset>

  <worldbody>
    <light pos="0.4 -1.5 2" dir="0 1 -1"/>
    <geom name="floor" type="plane" size="2 2 0.05" pos="0 0 -0.2" material="grid" contype="0" conaffinity="0"/>
    <!-- The shelf: top at z = 0.2 m, x = 0.45 .. 0.75 m, centred on the arm's plane y = 0. -->
    <geom name="shelf" type="box" pos="0.6 0 0" size="0.15 0.15 0.2" contype="0" conaffinity="0"
          friction="0.5 0.005 0.0001" rgba="0.8 0.3 0.3 1"/>

    <!-- The base stands on a 0.25 m pedestal at y = -d4, so that the arm's working plane is
         y = 0 and the shelf lies in easy reach. -->
    <geom name="pedestal" type="cylinder" size="0.08 0.225" pos="0 -0.10915 0.025" contype="0" conaffinity="0"/>
    <body name="base" pos="0 -0.10915 0.25">
      <geom name="link_base" type="cylinder" size="0.075 0.04" pos="0 0 0.04" mass="4.0"/>
      <body name="shoulder_link" pos="0 0 0.089159">
        <inertial pos="0 0 0" mass="3.7" diaginertia="0.0102675 0.0102675 0.00666"/>
        <joint name="shoulder_pan" axis="0 0 1" range="-6.2832 6.2832"/>
        <geom name="link_shoulder" type="capsule" fromto="0 0 -0.05 0 0 0.05" size="0.06"/>
        <body name="upper_arm_link" pos="0 0.13585 0" quat="0.707107 0 0.707107 0">
          <inertial pos="0 0 0.2125" mass="8.393" diaginertia="0.133886 0.133886 0.0151074"/>
          <joint name="shoulder_lift" axis="0 1 0" range="-6.2832 6.2832"/>
          <geom name="link_upper_arm" type="capsule" fromto="0 0 0 0 0 0.425" size="0.05"/>
          <body name="forearm_link" pos="0 -0.1197 0.425">
            <inertial pos="0 0 0.196125" mass="2.275" diaginertia="0.0311796 0.0311796 0.004095"/>
            <joint name="elbow" axis="0 1 0" range="-3.1416 3.1416"/>
            <geom name="link_forearm" type="capsule" fromto="0 0 0 0 0 0.39225" size="0.038"/>
            <body name="wrist_1_link" pos="0 0 0.39225" quat="0.707107 0 0.707107 0">
              <inertial pos="0 0.093 0" mass="1.219" diaginertia="0.0021942 0.0021942 0.00225"/>
              <joint name="wrist_1" class="wrist" axis="0 1 0" range="-6.2832 6.2832"/>
              <geom name="link_wrist_1" type="capsule" fromto="0 0 0 0 0.093 0" size="0.035"/>
              <body name="wrist_2_link" pos="0 0.093 0">
                <inertial pos="0 0 0.09465" mass="1.219" diaginertia="0.0021942 0.0021942 0.00225"/>
                <joint name="wrist_2" class="wrist" axis="0 0 1" range="-6.2832 6.2832"/>
                <geom name="link_wrist_2" type="capsule" fromto="0 0 0 0 0 0.09465" size="0.035"/>
                <body name="wrist_3_link" pos="0 0 0.09465">
                  <inertial pos="0 0.065 0" mass="0.1879" diaginertia="0.000132134 0.000132134 0.0001792"/>
                  <joint name="wrist_3" class="wrist" axis="0 1 0" range="-6.2832 6.2832"/>
                  <geom name="link_wrist_3" type="cylinder" fromto="0 0 0 0 0.0823 0" size="0.033"/>
                  <!-- Tool frame: z along the flange normal. The gripper clamps the strip
                       between two fingers; the grip site is where the strip leaves them. -->
                  <body name="gripper" pos="0 0.0823 0" quat="0.707107 -0.707107 0 0">
                    <geom name="palm" type="box" size="0.03 0.035 0.015" pos="0 0 0.015" mass="0.25" rgba="0.2 0.2 0.2 1"/>
                    <geom name="finger_a" type="box" size="0.004 0.03 0.035" pos="0.006 0 0.065" mass="0.05" rgba="0.3 0.3 0.3 1"/>
                    <geom name="finger_b" type="box" size="0.004 0.03 0.035" pos="-0.006 0 0.065" mass="0.05" rgba="0.3 0.3 0.3 1"/>
                    <site name="grip" pos="0 0 0.1" size="0.006" rgba="0.1 0.8 0.1 1"/>
                    <body name="strip" pos="0 0 0.1">
                  <body name="seg0" pos="0 0 0">
                    <joint name="bend0" class="paper"/>
                    <geom name="seg0" class="paper" fromto="0 0 0 0 0 0.02"/>
                    <body name="seg1" pos="0 0 0.02">
                      <joint name="bend1" class="paper"/>
                      <geom name="seg1" class="paper" fromto="0 0 0 0 0 0.02"/>
                      <body name="seg2" pos="0 0 0.02">
                        <joint name="bend2" class="paper"/>
                        <geom name="seg2" class="paper" fromto="0 0 0 0 0 0.02"/>
                        <body name="seg3" pos="0 0 0.02">
                          <joint name="bend3" class="paper"/>
                          <geom name="seg3" class="paper" fromto="0 0 0 0 0 0.02"/>
                          <body name="seg4" pos="0 0 0.02">
                            <joint name="bend4" class="paper"/>
                            <geom name="seg4" class="paper" fromto="0 0 0 0 0 0.02"/>
                            <body name="seg5" pos="0 0 0.02">
                              <joint name="bend5" class="paper"/>
                              <geom name="seg5" class="paper" fromto="0 0 0 0 0 0.02"/>
                              <body name="seg6" pos="0 0 0.02">
                                <joint name="bend6" class="paper"/>
                                <geom name="seg6" class="paper" fromto="0 0 0 0 0 0.02"/>
                                <body name="seg7" pos="0 0 0.02">
                                  <joint name="bend7" class="paper"/>
                                  <geom name="seg7" class="paper" fromto="0 0 0 0 0 0.02"/>
                                  <body name="seg8" pos="0 0 0.02">
                                    <joint name="bend8" class="paper"/>
                                    <geom name="seg8" class="paper" fromto="0 0 0 0 0 0.02"/>
                                    <body name="seg9" pos="0 0 0.02">
                                      <joint name="bend9" class="paper"/>
                                      <geom name="seg9" class="paper" fromto="0 0 0 0 0 0.02"/>
                                      <site name="tip" pos="0 0 0.02" size="0.004" rgba="1 0.1 0.1 1"/>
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
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <contact>
    <pair geom1="shelf" geom2="link_base" friction="1 1 0.005 0.0001 0.0001"/>
    <pair geom1="shelf" geom2="link_shoulder" friction="1 1 0.005 0.0001 0.0001"/>
    <pair geom1="shelf" geom2="link_upper_arm" friction="1 1 0.005 0.0001 0.0001"/>
    <pair geom1="shelf" geom2="link_forearm" friction="1 1 0.005 0.0001 0.0001"/>
    <pair geom1="shelf" geom2="link_wrist_1" friction="1 1 0.005 0.0001 0.0001"/>
    <pair geom1="shelf" geom2="link_wrist_2" friction="1 1 0.005 0.0001 0.0001"/>
    <pair geom1="shelf" geom2="link_wrist_3" friction="1 1 0.005 0.0001 0.0001"/>
    <pair geom1="shelf" geom2="palm" friction="1 1 0.005 0.0001 0.0001"/>
    <pair geom1="shelf" geom2="finger_a" friction="1 1 0.005 0.0001 0.0001"/>
    <pair geom1="shelf" geom2="finger_b" friction="1 1 0.005 0.0001 0.0001"/>
    <pair geom1="shelf" geom2="seg0" friction="0.5 0.5 0.005 0.0001 0.0001"/>
    <pair geom1="shelf" geom2="seg1" friction="0.5 0.5 0.005 0.0001 0.0001"/>
    <pair geom1="shelf" geom2="seg2" friction="0.5 0.5 0.005 0.0001 0.0001"/>
    <pair geom1="shelf" geom2="seg3" friction="0.5 0.5 0.005 0.0001 0.0001"/>
    <pair geom1="shelf" geom2="seg4" friction="0.5 0.5 0.005 0.0001 0.0001"/>
    <pair geom1="shelf" geom2="seg5" friction="0.5 0.5 0.005 0.0001 0.0001"/>
    <pair geom1="shelf" geom2="seg6" friction="0.5 0.5 0.005 0.0001 0.0001"/>
    <pair geom1="shelf" geom2="seg7" friction="0.5 0.5 0.005 0.0001 0.0001"/>
    <pair geom1="shelf" geom2="seg8" friction="0.5 0.5 0.005 0.0001 0.0001"/>
    <pair geom1="shelf" geom2="seg9" friction="0.5 0.5 0.005 0.0001 0.0001"/>
  </contact>

  <actuator>
    <position name="shoulder_pan" joint="shoulder_pan" ctrlrange="-6.2832 6.2832"/>
    <position name="shoulder_lift" joint="shoulder_lift" ctrlrange="-6.2832 6.2832"/>
    <position name="elbow" joint="elbow" ctrlrange="-3.1416 3.1416"/>
    <position name="wrist_1" class="wrist" joint="wrist_1" ctrlrange="-6.2832 6.2832"/>
    <position name="wrist_2" class="wrist" joint="wrist_2" ctrlrange="-6.2832 6.2832"/>
    <position name="wrist_3" class="wrist" joint="wrist_3" ctrlrange="-6.2832 6.2832"/>
  </actuator>

  <!-- Planning metadata (README.md, "Scene metadata"). -->
  <custom>
    <text name="crrt_actuators" data="shoulder_pan shoulder_lift elbow wrist_1 wrist_2 wrist_3"/>
    <text name="crrt_ik_site" data="grip"/>
    <numeric name="crrt_home" data="0 -1.2 1.5 -1.8708 -1.5708 0"/>
    <text name="crrt_tip_site" data="tip"/>
    <text name="crrt_obstacles" data="shelf"/>
    <numeric name="crrt_bounds" data="0.1 0.25 0.85 0.75"/>
    <numeric name="crrt_start" data="0.2 0.45"/>
    <numeric name="crrt_goal_tip" data="0.64 0.2"/>
    <numeric name="crrt_goal_base" data="0.47 0.26"/>
    <numeric name="crrt_tolerance" data="0.02"/>
    <numeric name="crrt_max_speed" data="0.5"/>
    <numeric name="crrt_max_accel" data="2.0"/>
    <numeric name="crrt_max_joint_speed" data="3.1416"/>
    <numeric name="crrt_max_joint_accel" data="3.1416"/>
  </custom>
</mujoco>
