<mujoco model="go1">
  <compiler angle="radian" inertiafromgeom="false"/>

  <option timestep="0.001" integrator="implicitfast"/>

  <size nkey="1"/>

  <worldbody>
    <geom name="floor" size="0 0 0.05" type="plane" contype="0" friction="0.7"/>
    <light name="sun" pos="0 0 3" dir="0 0.287348 -0.957826" type="directional"/>
    <body name="base">
      <joint name="floating_base" type="free"/>
      <body name="trunk">
        <inertial pos="0.0223 0.002 -0.0005" quat="-0.00337261 0.705211 0.000139346 0.70899" mass="5.204" diaginertia="0.0716575 0.0630115 0.0168112"/>
        <geom size="0.1881 0.04675 0.057" type="box" conaffinity="0" rgba="0.698 0.7529 0.8392 1"/>
        <body name="imu_link" pos="-0.01592 -0.06659 -0.00617">
          <inertial pos="0 0 0" mass="0.001" diaginertia="0.0001 0.0001 0.0001"/>
          <geom size="0.0005 0.0005 0.0005" type="box" conaffinity="0" rgba="0.2 0.2 0.2 1"/>
        </body>
        <body name="FR_hip" pos="0.1881 -0.04675 0">
          <inertial pos="-0.005657 0.008752 -0.000102" quat="0.50601 0.51272 0.497199 0.483596" mass="0.591" diaginertia="0.000619523 0.000400592 0.000333571"/>
          <joint name="FR_hip_joint" range="-0.863 0.863" actuatorfrcrange="-23.7 23.7" frictionloss="0.2" axis="1 0 0" limited="true"/>
          <geom size="0.046 0.02" pos="0 -0.08 0" quat="0.707107 0.707107 0 0" type="cylinder" conaffinity="0" rgba="0.698 0.7529 0.8392 1"/>
          <body name="FR_thigh" pos="0 -0.08 0">
            <inertial pos="-0.003342 0.018054 -0.033451" quat="0.638086 -0.024661 0.075943 0.765814" mass="0.92" diaginertia="0.0045757 0.00444045 0.000641595"/>
            <joint name="FR_thigh_joint" range="-0.686 4.501" actuatorfrcrange="-23.7 23.7" frictionloss="0.2" axis="0 1 0" limited="true"/>
            <geom size="0.1065 0.01225 0.017" pos="0 0 -0.1065" quat="0.707107 0 0.707107 0" type="box" conaffinity="0" rgba="0.698 0.7529 0.8392 1"/>
            <body name="FR_calf" pos="0 0 -0.213">
              <inertial pos="0.006197 0.001408 -0.116695" quat="0.699692 -0.00171355 -0.00303075 0.714436" mass="0.135862" diaginertia="0.00110044 0.00108884 2.47358e-05"/>
              <joint name="FR_calf_joint" range="-2.818 -0.888" actuatorfrcrange="-35.55 35.55" frictionloss="0.2" axis="0 1 0" limited="true"/>
              <geom size="0.1065 0.008 0.008" pos="0 0 -0.1065" quat="0.707107 0 0.707107 0" type="box" conaffinity="0" rgba="0.698 0.7529 0.8392 1"/>
              <body name="FR_foot" pos="0 0 -0.213">
                <inertial pos="0 0 0" mass="0.06" diaginertia="9.6e-06 9.6e-06 9.6e-06"/>
                <geom size="0.02" conaffinity="0" friction="0.7" rgba="0.9 0.5 0.1 1"/>
              </body>
            </body>
            <body name="FR_calf_rotor" pos="0 0.03235 0">
              <inertial pos="0 0 0" quat="0.707107 0 0 0.707107" mass="0.089" diaginertia="0.000111842 5.9647e-05 5.9647e-05"/>
              <geom size="0.035 0.01" quat="0.707107 0.707107 0 0" type="cylinder" conaffinity="0" rgba="0.698 0.7529 0.8392 1"/>
            </body>
          </body>
          <body name="FR_thigh_rotor" pos="0 0.00015 0">
            <inertial pos="0 0 0" quat="0.707107 0 0 0.707107" mass="0.089" diaginertia="0.000111842 5.9647e-05 5.9647e-05"/>
            <geom size="0.035 0.01" quat="0.707107 0.707107 0 0" type="cylinder" conaffinity="0" rgba="0.698 0.7529 0.8392 1"/>
          </body>
        </body>
        <body name="FR_hip_rotor" pos="0.11215 -0.04675 0">
          <inertial pos="0 0 0" mass="0.089" diaginertia="0.000111842 5.9647e-05 5.9647e-05"/>
          <geom size="0.035 0.01" quat="0.707107 0 0.707107 0" type="cylinder" conaffinity="0" rgba="0.698 0.7529 0.8392 1"/>
        </body>
        <body name="FL_hip" pos="0.1881 0.04675 0">
          <inertial pos="-0.005657 -0.008752 -0.000102" quat="0.483596 0.497199 0.51272 0.50601" mass="0.591" diaginertia="0.000619523 0.000400592 0.000333571"/>
          <joint name="FL_hip_joint" range="-0.863 0.863" actuatorfrcrange="-23.7 23.7" frictionloss="0.2" axis="1 0 0" limited="true"/>
          <geom size="0.046 0.02" pos="0 0.08 0" quat="0.707107 0.707107 0 0" type="cylinder" conaffinity="0" rgba="0.698 0.7529 0.8392 1"/>
          <body name="FL_thigh" pos="0 0.08 0">
            <inertial pos="-0.003342 -0.018054 -0.033451" quat="0.765814 0.075943 -0.024661 0.638086" mass="0.92" diaginertia="0.0045757 0.00444045 0.000641595"/>
            <joint name="FL_thigh_joint" range="-0.686 4.501" actuatorfrcrange="-23.7 23.7" frictionloss="0.2" axis="0 1 0" limited="true"/>
            <geom size="0.1065 0.01225 0.017" pos="0 0 -0.1065" quat="0.707107 0 0.707107 0" type="box" conaffinity="0" rgba="0.698 0.7529 0.8392 1"/>
            <body name="FL_calf" pos="0 0 -0.213">
              <inertial pos="0.006197 0.001408 -0.116695" quat="0.699692 -0.00171355 -0.00303075 0.714436" mass="0.135862" diaginertia="0.00110044 0.00108884 2.47358e-05"/>
              <joint name="FL_calf_joint" range="-2.818 -0.888" actuatorfrcrange="-35.55 35.55" frictionloss="0.2" axis="0 1 0" limited="true"/>
              <geom size="0.1065 0.008 0.008" pos="0 0 -0.1065" quat="0.707107 0 0.707107 0" type="box" conaffinity="0" rgba="0.698 0.7529 0.8392 1"/>
              <body name="FL_foot" pos="0 0 -0.213">
                <inertial pos="0 0 0" mass="0.06" diaginertia="9.6e-06 9.6e-06 9.6e-06"/>
                <geom size="0.02" conaffinity="0" friction="0.7" rgba="0.9 0.5 0.1 1"/>
              </body>
            </body>
            <body name="FL_calf_rotor" pos="0 -0.03235 0">
              <inertial pos="0 0 0" quat="0.707107 0 0 0.707107" mass="0.089" diaginertia="0.000111842 5.9647e-05 5.9647e-05"/>
              <geom size="0.035 0.01" quat="0.707107 0.707107 0 0" type="cylinder" conaffinity="0" rgba="0.698 0.7529 0.8392 1"/>
            </body>
          </body>
          <body name="FL_thigh_rotor" pos="0 -0.00015 0">
            <inertial pos="0 0 0" quat="0.707107 0 0 0.707107" mass="0.089" diaginertia="0.000111842 5.9647e-05 5.9647e-05"/>
            <geom size="0.035 0.01" quat="0.707107 0.707107 0 0" type="cylinder" conaffinity="0" rgba="0.698 0.7529 0.8392 1"/>
          </body>
        </body>
        <body name="FL_hip_rotor" pos="0.11215 0.04675 0">
          <inertial pos="0 0 0" mass="0.089" diaginertia="0.000111842 5.9647e-05 5.9647e-05"/>
          <geom size="0.035 0.01" quat="0.707107 0 0.707107 0" type="cylinder" conaffinity="0" rgba="0.698 0.7529 0.8392 1"/>
        </body>
        <body name="RR_hip" pos="-0.1881 -0.04675 0">
          <inertial pos="0.005657 0.008752 -0.000102" quat="0.497199 0.483596 0.50601 0.51272" mass="0.591" diaginertia="0.000619523 0.000400592 0.000333571"/>
          <joint name="RR_hip_joint" range="-0.863 0.863" actuatorfrcrange="-23.7 23.7" frictionloss="0.2" axis="1 0 0" limited="true"/>
          <geom size="0.046 0.02" pos="0 -0.08 0" quat="0.707107 0.707107 0 0" type="cylinder" conaffinity="0" rgba="0.698 0.7529 0.8392 1"/>
          <body name="RR_thigh" pos="0 -0.08 0">
            <inertial pos="-0.003342 0.018054 -0.033451" quat="0.638086 -0.024661 0.075943 0.765814" mass="0.92" diaginertia="0.0045757 0.00444045 0.000641595"/>
            <joint name="RR_thigh_joint" range="-0.686 4.501" actuatorfrcrange="-23.7 23.7" frictionloss="0.2" axis="0 1 0" limited="true"/>
            <geom size="0.1065 0.01225 0.017" pos="0 0 -0.1065" quat="0.707107 0 0.707107 0" type="box" conaffinity="0" rgba="0.698 0.7529 0.8392 1"/>
            <body name="RR_calf" pos="0 0 -0.213">
              <inertial pos="0.006197 0.001408 -0.116695" quat="0.699692 -0.00171355 -0.00303075 0.714436" mass="0.135862" diaginertia="0.00110044 0.00108884 2.47358e-05"/>
              <joint name="RR_calf_joint" range="-2.818 -0.888" actuatorfrcrange="-35.55 35.55" frictionloss="0.2" axis="0 1 0" limited="true"/>
              <geom size="0.1065 0.008 0.008" pos="0 0 -0.1065" quat="0.707107 0 0.707107 0" type="box" conaffinity="0" rgba="0.698 0.7529 0.8392 1"/>
              <body name="RR_foot" pos="0 0 -0.213">
                <inertial pos="0 0 0" mass="0.06" diaginertia="9.6e-06 9.6e-06 9.6e-06"/>
                <geom size="0.02" conaffinity="0" friction="0.7" rgba="0.9 0.5 0.1 1"/>
              </body>
            </body>
            <body name="RR_calf_rotor" pos="0 0.03235 0">
              <inertial pos="0 0 0" quat="0.707107 0 0 0.707107" mass="0.089" diaginertia="0.000111842 5.9647e-05 5.9647e-05"/>
              <geom size="0.035 0.01" quat="0.707107 0.707107 0 0" type="cylinder" conaffinity="0" rgba="0.698 0.7529 0.8392 1"/>
            </body>
          </body>
          <body name="RR_thigh_rotor" pos="0 0.00015 0">
            <inertial pos="0 0 0" quat="0.707107 0 0 0.707107" mass="0.089" diaginertia="0.000111842 5.9647e-05 5.9647e-05"/>
            <geom size="0.035 0.01" quat="0.707107 0.707107 0 0" type="cylinder" conaffinity="0" rgba="0.698 0.7529 0.8392 1"/>
          </body>
        </body>
        <body name="RR_hip_rotor" pos="-0.11215 -0.04675 0">
          <inertial pos="0 0 0" mass="0.089" diaginertia="0.000111842 5.9647e-05 5.9647e-05"/>
          <geom size="0.035 0.01" quat="0.707107 0 0.707107 0" type="cylinder" conaffinity="0" rgba="0.698 0.7529 0.8392 1"/>
        </body>
        <body name="RL_hip" pos="-0.1881 0.04675 0">
          <inertial pos="0.005657 -0.008752 -0.000102" quat="0.51272 0.50601 0.483596 0.497199" mass="0.591" diaginertia="0.000619523 0.000400592 0.000333571"/>
          <joint name="RL_hip_joint" range="-0.863 0.863" actuatorfrcrange="-23.7 23.7" frictionloss="0.2" axis="1 0 0" limited="true"/>
          <geom size="0.046 0.02" pos="0 0.08 0" quat="0.707107 0.707107 0 0" type="cylinder" conaffinity="0" rgba="0.698 0.7529 0.8392 1"/>
          <body name="RL_thigh" pos="0 0.08 0">
            <inertial pos="-0.003342 -0.018054 -0.033451" quat="0.765814 0.075943 -0.024661 0.638086" mass="0.92" diaginertia="0.0045757 0.00444045 0.000641595"/>
            <joint name="RL_thigh_joint" range="-0.686 4.501" actuatorfrcrange="-23.7 23.7" frictionloss="0.2" axis="0 1 0" limited="true"/>
            <geom size="0.1065 0.01225 0.017" pos="0 0 -0.1065" quat="0.707107 0 0.707107 0" type="box" conaffinity="0" rgba="0.698 0.7529 0.8392 1"/>
            <body name="RL_calf" pos="0 0 -0.213">
              <inertial pos="0.006197 0.001408 -0.116695" quat="0.699692 -0.00171355 -0.00303075 0.714436" mass="0.135862" diaginertia="0.00110044 0.00108884 2.47358e-05"/>
              <joint name="RL_calf_joint" range="-2.818 -0.888" actuatorfrcrange="-35.55 35.55" frictionloss="0.2" axis="0 1 0" limited="true"/>
              <geom size="0.1065 0.008 0.008" pos="0 0 -0.1065" quat="0.707107 0 0.707107 0" type="box" conaffinity="0" rgba="0.698 0.7529 0.8392 1"/>
              <body name="RL_foot" pos="0 0 -0.213">
                <inertial pos="0 0 0" mass="0.06" diaginertia="9.6e-06 9.6e-06 9.6e-06"/>
                <geom size="0.02" conaffinity="0" friction="0.7" rgba="0.9 0.5 0.1 1"/>
              </body>
            </body>
            <body name="RL_calf_rotor" pos="0 -0.03235 0">
              <inertial pos="0 0 0" quat="0.707107 0 0 0.707107" mass="0.089" diaginertia="0.000111842 5.9647e-05 5.9647e-05"/>
              <geom size="0.035 0.01" quat="0.707107 0.707107 0 0" type="cylinder" conaffinity="0" rgba="0.698 0.7529 0.8392 1"/>
            </body>
          </body>
          <body name="RL_thigh_rotor" pos="0 -0.00015 0">
            <inertial pos="0 0 0" quat="0.707107 0 0 0.707107" mass="0.089" diaginertia="0.000111842 5.9647e-05 5.9647e-05"/>
            <geom size="0.035 0.01" quat="0.707107 0.707107 0 0" type="cylinder" conaffinity="0" rgba="0.698 0.7529 0.8392 1"/>
          </body>
        </body>
        <body name="RL_hip_rotor" pos="-0.11215 0.04675 0">
          <inertial pos="0 0 0" mass="0.089" diaginertia="0.000111842 5.9647e-05 5.9647e-05"/>
          <geom size="0.035 0.01" quat="0.707107 0 0.707107 0" type="cylinder" conaffinity="0" rgba="0.698 0.7529 0.8392 1"/>
        </body>
        <body name="camera_face" pos="0.2785 0.0125 0.0167" quat="0 1 0 0">
          <inertial pos="0 0 0" mass="1e-05" diaginertia="1e-06 1e-06 1e-06"/>
          <geom size="0.0005 0.0005 0.0005" type="box" conaffinity="0"/>
          <body name="camera_optical_face" quat="0.5 -0.5 0.5 -0.5">
            <inertial pos="0 0 0" mass="0" diaginertia="0 0 0"/>
          </body>
        </body>
        <body name="camera_chin" pos="0.2522 0.0125 -0.0436" quat="0 0.707107 0 -0.707107">
          <inertial pos="0 0 0" mass="1e-05" diaginertia="1e-06 1e-06 1e-06"/>
          <geom size="0.0005 0.0005 0.0005" type="box" conaffinity="0"/>
          <body name="camera_optical_chin" quat="0.5 -0.5 0.5 -0.5">
            <inertial pos="0 0 0" mass="0" diaginertia="0 0 0"/>
          </body>
        </body>
        <body name="camera_left" pos="-0.066 0.082 -0.0176" quat="0.0922962 0.701057 0.701057 -0.0922962">
          <inertial pos="0 0 0" mass="1e-05" diaginertia="1e-06 1e-06 1e-06"/>
          <geom size="0.0005 0.0005 0.0005" type="box" conaffinity="0"/>
          <body name="camera_optical_left" quat="0.5 -0.5 0.5 -0.5">
            <inertial pos="0 0 0" mass="0" diaginertia="0 0 0"/>
          </body>
          <body name="camera_laserscan_link_left" quat="0.991445 0 0.130526 0">
            <inertial pos="0 0 0" mass="0" diaginertia="0 0 0"/>
          </body>
        </body>
        <body name="camera_right" pos="-0.041 -0.082 -0.0176" quat="-0.0922962 0.701057 -0.701057 -0.0922962">
          <inertial pos="0 0 0" mass="1e-05" diaginertia="1e-06 1e-06 1e-06"/>
          <geom size="0.0005 0.0005 0.0005" type="box" conaffinity="0"/>
          <body name="camera_optical_right" quat="0.5 -0.5 0.5 -0.5">
            <inertial pos="0 0 0" mass="0" diaginertia="0 0 0"/>
          </body>
          <body name="camera_laserscan_link_right" quat="0.991445 0 0.130526 0">
            <inertial pos="0 0 0" mass="0" diaginertia="0 0 0"/>
          </body>
        </body>
        <body name="camera_rearDown" pos="-0.0825 0.0125 -0.04365" quat="0 0.707107 0 -0.707107">
          <inertial pos="0 0 0" mass="1e-05" diaginertia="1e-06 1e-06 1e-06"/>
          <geom size="0.0005 0.0005 0.0005" type="box" conaffinity="0"/>
          <body name="camera_optical_rearDown" quat="0.5 -0.5 0.5 -0.5">
            <inertial pos="0 0 0" mass="0" diaginertia="0 0 0"/>
          </body>
        </body>
        <body name="ultraSound_left" pos="-0.0535 0.0826 0.00868" quat="0.701057 -0.0922962 0.0922962 0.701057">
          <inertial pos="0 0 0" mass="1e-05" diaginertia="1e-06 1e-06 1e-06"/>
          <geom size="0.0005 0.0005 0.0005" type="box" conaffinity="0"/>
        </body>
        <body name="ultraSound_right" pos="-0.0535 -0.0826 0.00868" quat="0.701057 0.0922962 0.0922962 -0.701057">
          <inertial pos="0 0 0" mass="1e-05" diaginertia="1e-06 1e-06 1e-06"/>
          <geom size="0.0005 0.0005 0.0005" type="box" conaffinity="0"/>
        </body>
        <body name="ultraSound_face" pos="0.2747 0 -0.0088">
          <inertial pos="0 0 0" mass="1e-05" diaginertia="1e-06 1e-06 1e-06"/>
          <geom size="0.0005 0.0005 0.0005" type="box" conaffinity="0"/>
        </body>
      </body>
    </body>
  </worldbody>

  <actuator>
    <general name="FR_hip_joint_motor" joint="FR_hip_joint" ctrlrange="-23.7 23.7" ctrllimited="true"/>
    <general name="FR_thigh_joint_motor" joint="FR_thigh_joint" ctrlrange="-23.7 23.7" ctrllimited="true"/>
    <general name="FR_calf_joint_motor" joint="FR_calf_joint" ctrlrange="-35.55 35.55" ctrllimited="true"/>
    <general name="FL_hip_joint_motor" joint="FL_hip_joint" ctrlrange="-23.7 23.7" ctrllimited="true"/>
    <general name="FL_thigh_joint_motor" joint="FL_thigh_joint" ctrlrange="-23.7 23.7" ctrllimited="true"/>
    <general name="FL_calf_joint_motor" joint="FL_calf_joint" ctrlrange="-35.55 35.55" ctrllimited="true"/>
    <general name="RR_hip_joint_motor" joint="RR_hip_joint" ctrlrange="-23.7 23.7" ctrllimited="true"/>
    <general name="RR_thigh_joint_motor" joint="RR_thigh_joint" ctrlrange="-23.7 23.7" ctrllimited="true"/>
    <general name="RR_calf_joint_motor" joint="RR_calf_joint" ctrlrange="-35.55 35.55" ctrllimited="true"/>
    <general name="RL_hip_joint_motor" joint="RL_hip_joint" ctrlrange="-23.7 23.7" ctrllimited="true"/>
    <general name="RL_thigh_joint_motor" joint="RL_thigh_joint" ctrlrange="-23.7 23.7" ctrllimited="true"/>
    <general name="RL_calf_joint_motor" joint="RL_calf_joint" ctrlrange="-35.55 35.55" ctrllimited="true"/>
  </actuator>

  <keyframe>
    <key name="home" qpos="0 0 0.318169 1 0 0 0 0 0.795 -1.591 0 0.795 -1.591 0 0.795 -1.591 0 0.795 -1.591"/>
  </keyframe>
</mujoco>
