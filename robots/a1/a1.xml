<mujoco model="a1">
  <compiler angle="radian" inertiafromgeom="false"/>

  <option timestep="0.001" integrator="implicitfast"/>

  <size nkey="1"/>

  <worldbody>
    <geom name="floor" size="0 0 0.05" type="plane" contype="0" friction="0.7"/>
    <light name="sun" pos="0 0 3" dir="0 0.287348 -0.957826" type="directional"/>
    <body name="base">
      <joint name="floating_base" type="free"/>
      <body name="trunk">
        <inertial pos="0 0.0041 -0.0005" quat="-0.00182565 0.706381 -0.000642083 0.707829" mass="6" diaginertia="0.0456544 0.0377999 0.0158531"/>
        <geom size="0.1335 0.097 0.057" type="box" conaffinity="0" rgba="0.698 0.7529 0.8392 1"/>
        <body name="imu_link">
          <inertial pos="0 0 0" mass="0.001" diaginertia="0.0001 0.0001 0.0001"/>
          <geom size="0.0005 0.0005 0.0005" type="box" conaffinity="0" rgba="0.2 0.2 0.2 1"/>
        </body>
        <body name="FR_hip" pos="0.1805 -0.047 0">
          <inertial pos="-0.003311 -0.000635 3.1e-05" quat="0.507528 0.506268 0.491507 0.494499" mass="0.696" diaginertia="0.000807752 0.00055293 0.000468983"/>
          <joint name="FR_hip_joint" range="-0.802851 0.802851" actuatorfrcrange="-33.5 33.5" axis="1 0 0" limited="true"/>
          <geom size="0.046 0.02" quat="0.707107 0.707107 0 0" type="cylinder" conaffinity="0" rgba="0.698 0.7529 0.8392 1"/>
          <body name="FR_thigh_shoulder" pos="0 -0.081 0">
            <inertial pos="0 0 0" mass="0" diaginertia="0 0 0"/>
            <geom size="0.041 0.016" quat="0.707107 0.707107 0 0" type="cylinder" conaffinity="0"/>
          </body>
          <body name="FR_thigh" pos="0 -0.0838 0">
            <inertial pos="-0.003237 0.022327 -0.027326" quat="0.999125 -0.00256401 -0.0409531 -0.00806092" mass="1.013" diaginertia="0.00555739 0.00513936 0.00133944"/>
            <joint name="FR_thigh_joint" range="-1.0472 4.18879" actuatorfrcrange="-33.5 33.5" axis="0 1 0" limited="true"/>
            <geom size="0.1 0.01225 0.017" pos="0 0 -0.1" quat="0.707107 0 0.707107 0" type="box" conaffinity="0" rgba="0.698 0.7529 0.8392 1"/>
            <body name="FR_calf" pos="0 0 -0.2">
              <inertial pos="0.006435 0 -0.107388" quat="0.706908 0.0167774 0.0167774 0.706908" mass="0.166" diaginertia="0.00301402 0.00300468 2.57217e-05"/>
              <joint name="FR_calf_joint" range="-2.69653 -0.916298" actuatorfrcrange="-33.5 33.5" axis="0 1 0" limited="true"/>
              <geom size="0.1 0.008 0.008" pos="0 0 -0.1" quat="0.707107 0 0.707107 0" type="box" conaffinity="0" rgba="0.2 0.2 0.2 1"/>
              <body name="FR_foot" pos="0 0 -0.2">
                <inertial pos="0 0 0" mass="0.06" diaginertia="9.6e-06 9.6e-06 9.6e-06"/>
                <geom size="0.02" conaffinity="0" friction="0.7" rgba="0.9 0.5 0.1 1"/>
              </body>
            </body>
          </body>
        </body>
        <body name="FL_hip" pos="0.1805 0.047 0">
          <inertial pos="-0.003311 0.000635 3.1e-05" quat="0.494499 0.491507 0.506268 0.507528" mass="0.696" diaginertia="0.000807752 0.00055293 0.000468983"/>
          <joint name="FL_hip_joint" range="-0.802851 0.802851" actuatorfrcrange="-33.5 33.5" axis="1 0 0" limited="true"/>
          <geom size="0.046 0.02" quat="0.707107 0.707107 0 0" type="cylinder" conaffinity="0" rgba="0.698 0.7529 0.8392 1"/>
          <body name="FL_thigh_shoulder" pos="0 0.081 0">
            <inertial pos="0 0 0" mass="0" diaginertia="0 0 0"/>
            <geom size="0.041 0.016" quat="0.707107 0.707107 0 0" type="cylinder" conaffinity="0"/>
          </body>
          <body name="FL_thigh" pos="0 0.0838 0">
            <inertial pos="-0.003237 -0.022327 -0.027326" quat="0.999125 0.00256401 -0.0409531 0.00806092" mass="1.013" diaginertia="0.00555739 0.00513936 0.00133944"/>
            <joint name="FL_thigh_joint" range="-1.0472 4.18879" actuatorfrcrange="-33.5 33.5" axis="0 1 0" limited="true"/>
            <geom size="0.1 0.01225 0.017" pos="0 0 -0.1" quat="0.707107 0 0.707107 0" type="box" conaffinity="0" rgba="0.698 0.7529 0.8392 1"/>
            <body name="FL_calf" pos="0 0 -0.2">
              <inertial pos="0.006435 0 -0.107388" quat="0.706908 0.0167774 0.0167774 0.706908" mass="0.166" diaginertia="0.00301402 0.00300468 2.57217e-05"/>
              <joint name="FL_calf_joint" range="-2.69653 -0.916298" actuatorfrcrange="-33.5 33.5" axis="0 1 0" limited="true"/>
              <geom size="0.1 0.008 0.008" pos="0 0 -0.1" quat="0.707107 0 0.707107 0" type="box" conaffinity="0" rgba="0.2 0.2 0.2 1"/>
              <body name="FL_foot" pos="0 0 -0.2">
                <inertial pos="0 0 0" mass="0.06" diaginertia="9.6e-06 9.6e-06 9.6e-06"/>
                <geom size="0.02" conaffinity="0" friction="0.7" rgba="0.9 0.5 0.1 1"/>
              </body>
            </body>
          </body>
        </body>
        <body name="RR_hip" pos="-0.1805 -0.047 0">
          <inertial pos="0.003311 -0.000635 3.1e-05" quat="0.491507 0.494499 0.507528 0.506268" mass="0.696" diaginertia="0.000807752 0.00055293 0.000468983"/>
          <joint name="RR_hip_joint" range="-0.802851 0.802851" actuatorfrcrange="-33.5 33.5" axis="1 0 0" limited="true"/>
          <geom size="0.046 0.02" quat="0.707107 0.707107 0 0" type="cylinder" conaffinity="0" rgba="0.698 0.7529 0.8392 1"/>
          <body name="RR_thigh_shoulder" pos="0 -0.081 0">
            <inertial pos="0 0 0" mass="0" diaginertia="0 0 0"/>
            <geom size="0.041 0.016" quat="0.707107 0.707107 0 0" type="cylinder" conaffinity="0"/>
          </body>
          <body name="RR_thigh" pos="0 -0.0838 0">
            <inertial pos="-0.003237 0.022327 -0.027326" quat="0.999125 -0.00256401 -0.0409531 -0.00806092" mass="1.013" diaginertia="0.00555739 0.00513936 0.00133944"/>
            <joint name="RR_thigh_joint" range="-1.0472 4.18879" actuatorfrcrange="-33.5 33.5" axis="0 1 0" limited="true"/>
            <geom size="0.1 0.01225 0.017" pos="0 0 -0.1" quat="0.707107 0 0.707107 0" type="box" conaffinity="0" rgba="0.698 0.7529 0.8392 1"/>
            <body name="RR_calf" pos="0 0 -0.2">
              <inertial pos="0.006435 0 -0.107388" quat="0.706908 0.0167774 0.0167774 0.706908" mass="0.166" diaginertia="0.00301402 0.00300468 2.57217e-05"/>
              <joint name="RR_calf_joint" range="-2.69653 -0.916298" actuatorfrcrange="-33.5 33.5" axis="0 1 0" limited="true"/>
              <geom size="0.1 0.008 0.008" pos="0 0 -0.1" quat="0.707107 0 0.707107 0" type="box" conaffinity="0" rgba="0.2 0.2 0.2 1"/>
              <body name="RR_foot" pos="0 0 -0.2">
                <inertial pos="0 0 0" mass="0.06" diaginertia="9.6e-06 9.6e-06 9.6e-06"/>
                <geom size="0.02" conaffinity="0" friction="0.7" rgba="0.9 0.5 0.1 1"/>
              </body>
            </body>
          </body>
        </body>
        <body name="RL_hip" pos="-0.1805 0.047 0">
          <inertial pos="0.003311 0.000635 3.1e-05" quat="0.506268 0.507528 0.494499 0.491507" mass="0.696" diaginertia="0.000807752 0.00055293 0.000468983"/>
          <joint name="RL_hip_joint" range="-0.802851 0.802851" actuatorfrcrange="-33.5 33.5" axis="1 0 0" limited="true"/>
          <geom size="0.046 0.02" quat="0.707107 0.707107 0 0" type="cylinder" conaffinity="0" rgba="0.698 0.7529 0.8392 1"/>
          <body name="RL_thigh_shoulder" pos="0 0.081 0">
            <inertial pos="0 0 0" mass="0" diaginertia="0 0 0"/>
            <geom size="0.041 0.016" quat="0.707107 0.707107 0 0" type="cylinder" conaffinity="0"/>
          </body>
          <body name="RL_thigh" pos="0 0.0838 0">
            <inertial pos="-0.003237 -0.022327 -0.027326" quat="0.999125 0.00256401 -0.0409531 0.00806092" mass="1.013" diaginertia="0.00555739 0.00513936 0.00133944"/>
            <joint name="RL_thigh_joint" range="-1.0472 4.18879" actuatorfrcrange="-33.5 33.5" axis="0 1 0" limited="true"/>
            <geom size="0.1 0.01225 0.017" pos="0 0 -0.1" quat="0.707107 0 0.707107 0" type="box" conaffinity="0" rgba="0.698 0.7529 0.8392 1"/>
            <body name="RL_calf" pos="0 0 -0.2">
              <inertial pos="0.006435 0 -0.107388" quat="0.706908 0.0167774 0.0167774 0.706908" mass="0.166" diaginertia="0.00301402 0.00300468 2.57217e-05"/>
              <joint name="RL_calf_joint" range="-2.69653 -0.916298" actuatorfrcrange="-33.5 33.5" axis="0 1 0" limited="true"/>
              <geom size="0.1 0.008 0.008" pos="0 0 -0.1" quat="0.707107 0 0.707107 0" type="box" conaffinity="0" rgba="0.2 0.2 0.2 1"/>
              <body name="RL_foot" pos="0 0 -0.2">
                <inertial pos="0 0 0" mass="0.06" diaginertia="9.6e-06 9.6e-06 9.6e-06"/>
                <geom size="0.02" conaffinity="0" friction="0.7" rgba="0.9 0.5 0.1 1"/>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <actuator>
    <general name="FR_hip_joint_motor" joint="FR_hip_joint" ctrlrange="-33.5 33.5" ctrllimited="true"/>
    <general name="FR_thigh_joint_motor" joint="FR_thigh_joint" ctrlrange="-33.5 33.5" ctrllimited="true"/>
    <general name="FR_calf_joint_motor" joint="FR_calf_joint" ctrlrange="-33.5 33.5" ctrllimited="true"/>
    <general name="FL_hip_joint_motor" joint="FL_hip_joint" ctrlrange="-33.5 33.5" ctrllimited="true"/>
    <general name="FL_thigh_joint_motor" joint="FL_thigh_joint" ctrlrange="-33.5 33.5" ctrllimited="true"/>
    <general name="FL_calf_joint_motor" joint="FL_calf_joint" ctrlrange="-33.5 33.5" ctrllimited="true"/>
    <general name="RR_hip_joint_motor" joint="RR_hip_joint" ctrlrange="-33.5 33.5" ctrllimited="true"/>
    <general name="RR_thigh_joint_motor" joint="RR_thigh_joint" ctrlrange="-33.5 33.5" ctrllimited="true"/>
    <general name="RR_calf_joint_motor" joint="RR_calf_joint" ctrlrange="-33.5 33.5" ctrllimited="true"/>
    <general name="RL_hip_joint_motor" joint="RL_hip_joint" ctrlrange="-33.5 33.5" ctrllimited="true"/>
    <general name="RL_thigh_joint_motor" joint="RL_thigh_joint" ctrlrange="-33.5 33.5" ctrllimited="true"/>
    <general name="RL_calf_joint_motor" joint="RL_calf_joint" ctrlrange="-33.5 33.5" ctrllimited="true"/>
  </actuator>

  <keyframe>
    <key name="home" qpos="0 0 0.265713 1 0 0 0 0 0.8 -1.81 0 0.8 -1.81 0 0.8 -1.81 0 0.8 -1.81"/>
  </keyframe>
</mujoco>
