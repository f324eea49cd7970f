<mujoco model="mini_cheetah">
  <compiler angle="radian" inertiafromgeom="false"/>

  <option timestep="0.001" integrator="implicitfast"/>

  <size nkey="1"/>

  <worldbody>
    <geom name="floor" size="0 0 0.05" type="plane" contype="0" friction="0.7"/>
    <light name="sun" pos="0 0 3" dir="0 0.287348 -0.957826" type="directional"/>
    <body name="trunk">
      <inertial pos="0 0 0" quat="0 0.707107 0 0.707107" mass="3.3" diaginertia="0.042673 0.036203 0.011253"/>
      <joint name="floating_base" type="free"/>
      <geom size="0.19 0.049 0.05" type="box" conaffinity="0"/>
      <body name="FR_abad_rotor" pos="0.19 -0.049 0">
        <inertial pos="0 0 0" mass="0.055" diaginertia="6.3e-05 3.3e-05 3.3e-05"/>
      </body>
      <body name="FR_hip" pos="0.19 -0.049 0">
        <inertial pos="0 -0.036 0" quat="0.424993 0.421431 0.568689 0.564242" mass="0.54" diaginertia="0.000577158 0.000443992 0.00036385"/>
        <joint name="FR_hip_joint" range="-0.8 0.8" actuatorfrcrange="-17 17" armature="0.00227" axis="1 0 0" limited="true"/>
        <geom size="0.04 0.02" quat="0.707105 0 0.707108 0" type="cylinder" conaffinity="0"/>
        <body name="FR_hip_rotor" pos="0 -0.062 0">
          <inertial pos="0 0 0" quat="0.707107 0 0 0.707107" mass="0.055" diaginertia="6.3e-05 3.3e-05 3.3e-05"/>
        </body>
        <body name="FR_thigh" pos="0 -0.062 0">
          <inertial pos="0 -0.016 -0.02" quat="0.437381 -0.00366407 -0.0019573 0.899267" mass="0.634" diaginertia="0.00229528 0.00179082 0.000514462"/>
          <joint name="FR_thigh_joint" range="-2.6 1.2" actuatorfrcrange="-17 17" armature="0.00227" axis="0 -1 0" limited="true"/>
          <geom size="0.011 0.017 0.1045" pos="0 0 -0.1045" type="box" conaffinity="0"/>
          <body name="FR_knee_rotor">
            <inertial pos="0 0 0" quat="0.707107 0 0 0.707107" mass="0.055" diaginertia="6.3e-05 3.3e-05 3.3e-05"/>
          </body>
          <body name="FR_calf" pos="0 0 -0.209">
            <inertial pos="0 0 -0.061" quat="0.707107 0 0 0.707107" mass="0.064" diaginertia="0.000248 0.000245 6e-06"/>
            <joint name="FR_calf_joint" range="0.5 2.7" actuatorfrcrange="-26 26" armature="0.00548" axis="0 -1 0" limited="true"/>
            <geom size="0.008 0.008 0.088" pos="0 0 -0.088" type="box" conaffinity="0"/>
            <body name="FR_foot" pos="0 0 -0.195">
              <geom size="0.019" conaffinity="0" friction="0.7" rgba="0.9 0.5 0.1 1"/>
            </body>
          </body>
        </body>
      </body>
      <body name="FL_abad_rotor" pos="0.19 0.049 0">
        <inertial pos="0 0 0" mass="0.055" diaginertia="6.3e-05 3.3e-05 3.3e-05"/>
      </body>
      <body name="FL_hip" pos="0.19 0.049 0">
        <inertial pos="0 0.036 0" quat="0.564242 0.568689 0.421431 0.424993" mass="0.54" diaginertia="0.000577158 0.000443992 0.00036385"/>
        <joint name="FL_hip_joint" range="-0.8 0.8" actuatorfrcrange="-17 17" armature="0.00227" axis="1 0 0" limited="true"/>
        <geom size="0.04 0.02" quat="0.707105 0 0.707108 0" type="cylinder" conaffinity="0"/>
        <body name="FL_hip_rotor" pos="0 0.062 0">
          <inertial pos="0 0 0" quat="0.707107 0 0 0.707107" mass="0.055" diaginertia="6.3e-05 3.3e-05 3.3e-05"/>
        </body>
        <body name="FL_thigh" pos="0 0.062 0">
          <inertial pos="0 0.016 -0.02" quat="0.899267 -0.0019573 -0.00366407 0.437381" mass="0.634" diaginertia="0.00229528 0.00179082 0.000514462"/>
          <joint name="FL_thigh_joint" range="-2.6 1.2" actuatorfrcrange="-17 17" armature="0.00227" axis="0 -1 0" limited="true"/>
          <geom size="0.011 0.017 0.1045" pos="0 0 -0.1045" type="box" conaffinity="0"/>
          <body name="FL_knee_rotor">
            <inertial pos="0 0 0" quat="0.707107 0 0 0.707107" mass="0.055" diaginertia="6.3e-05 3.3e-05 3.3e-05"/>
          </body>
          <body name="FL_calf" pos="0 0 -0.209">
            <inertial pos="0 0 -0.061" quat="0.707107 0 0 0.707107" mass="0.064" diaginertia="0.000248 0.000245 6e-06"/>
            <joint name="FL_calf_joint" range="0.5 2.7" actuatorfrcrange="-26 26" armature="0.00548" axis="0 -1 0" limited="true"/>
            <geom size="0.008 0.008 0.088" pos="0 0 -0.088" type="box" conaffinity="0"/>
            <body name="FL_foot" pos="0 0 -0.195">
              <geom size="0.019" conaffinity="0" friction="0.7" rgba="0.9 0.5 0.1 1"/>
            </body>
          </body>
        </body>
      </body>
      <body name="RR_abad_rotor" pos="-0.19 -0.049 0">
        <inertial pos="0 0 0" mass="0.055" diaginertia="6.3e-05 3.3e-05 3.3e-05"/>
      </body>
      <body name="RR_hip" pos="-0.19 -0.049 0">
        <inertial pos="0 -0.036 0" quat="0.424993 0.421431 0.568689 0.564242" mass="0.54" diaginertia="0.000577158 0.000443992 0.00036385"/>
        <joint name="RR_hip_joint" range="-0.8 0.8" actuatorfrcrange="-17 17" armature="0.00227" axis="1 0 0" limited="true"/>
        <geom size="0.04 0.02" quat="0.707105 0 0.707108 0" type="cylinder" conaffinity="0"/>
        <body name="RR_hip_rotor" pos="0 -0.062 0">
          <inertial pos="0 0 0" quat="0.707107 0 0 0.707107" mass="0.055" diaginertia="6.3e-05 3.3e-05 3.3e-05"/>
        </body>
        <body name="RR_thigh" pos="0 -0.062 0">
          <inertial pos="0 -0.016 -0.02" quat="0.437381 -0.00366407 -0.0019573 0.899267" mass="0.634" diaginertia="0.00229528 0.00179082 0.000514462"/>
          <joint name="RR_thigh_joint" range="-2.6 1.2" actuatorfrcrange="-17 17" armature="0.00227" axis="0 -1 0" limited="true"/>
          <geom size="0.011 0.017 0.1045" pos="0 0 -0.1045" type="box" conaffinity="0"/>
          <body name="RR_knee_rotor">
            <inertial pos="0 0 0" quat="0.707107 0 0 0.707107" mass="0.055" diaginertia="6.3e-05 3.3e-05 3.3e-05"/>
          </body>
          <body name="RR_calf" pos="0 0 -0.209">
            <inertial pos="0 0 -0.061" quat="0.707107 0 0 0.707107" mass="0.064" diaginertia="0.000248 0.000245 6e-06"/>
            <joint name="RR_calf_joint" range="0.5 2.7" actuatorfrcrange="-26 26" armature="0.00548" axis="0 -1 0" limited="true"/>
            <geom size="0.008 0.008 0.088" pos="0 0 -0.088" type="box" conaffinity="0"/>
            <body name="RR_foot" pos="0 0 -0.195">
              <geom size="0.019" conaffinity="0" friction="0.7" rgba="0.9 0.5 0.1 1"/>
            </body>
          </body>
        </body>
      </body>
      <body name="RL_abad_rotor" pos="-0.19 0.049 0">
        <inertial pos="0 0 0" mass="0.055" diaginertia="6.3e-05 3.3e-05 3.3e-05"/>
      </body>
      <body name="RL_hip" pos="-0.19 0.049 0">
        <inertial pos="0 0.036 0" quat="0.564242 0.568689 0.421431 0.424993" mass="0.54" diaginertia="0.000577158 0.000443992 0.00036385"/>
        <joint name="RL_hip_joint" range="-0.8 0.8" actuatorfrcrange="-17 17" armature="0.00227" axis="1 0 0" limited="true"/>
        <geom size="0.04 0.02" quat="0.707105 0 0.707108 0" type="cylinder" conaffinity="0"/>
        <body name="RL_hip_rotor" pos="0 0.062 0">
          <inertial pos="0 0 0" quat="0.707107 0 0 0.707107" mass="0.055" diaginertia="6.3e-05 3.3e-05 3.3e-05"/>
        </body>
        <body name="RL_thigh" pos="0 0.062 0">
          <inertial pos="0 0.016 -0.02" quat="0.899267 -0.0019573 -0.00366407 0.437381" mass="0.634" diaginertia="0.00229528 0.00179082 0.000514462"/>
          <joint name="RL_thigh_joint" range="-2.6 1.2" actuatorfrcrange="-17 17" armature="0.00227" axis="0 -1 0" limited="true"/>
          <geom size="0.011 0.017 0.1045" pos="0 0 -0.1045" type="box" conaffinity="0"/>
          <body name="RL_knee_rotor">
            <inertial pos="0 0 0" quat="0.707107 0 0 0.707107" mass="0.055" diaginertia="6.3e-05 3.3e-05 3.3e-05"/>
          </body>
          <body name="RL_calf" pos="0 0 -0.209">
            <inertial pos="0 0 -0.061" quat="0.707107 0 0 0.707107" mass="0.064" diaginertia="0.000248 0.000245 6e-06"/>
            <joint name="RL_calf_joint" range="0.5 2.7" actuatorfrcrange="-26 26" armature="0.00548" axis="0 -1 0" limited="true"/>
            <geom size="0.008 0.008 0.088" pos="0 0 -0.088" type="box" conaffinity="0"/>
            <body name="RL_foot" pos="0 0 -0.195">
              <geom size="0.019" conaffinity="0" friction="0.7" rgba="0.9 0.5 0.1 1"/>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <actuator>
    <general name="FR_hip_joint_motor" joint="FR_hip_joint" ctrlrange="-17 17" ctrllimited="true"/>
    <general name="FR_thigh_joint_motor" joint="FR_thigh_joint" ctrlrange="-17 17" ctrllimited="true"/>
    <general name="FR_calf_joint_motor" joint="FR_calf_joint" ctrlrange="-26 26" ctrllimited="true"/>
    <general name="FL_hip_joint_motor" joint="FL_hip_joint" ctrlrange="-17 17" ctrllimited="true"/>
    <general name="FL_thigh_joint_motor" joint="FL_thigh_joint" ctrlrange="-17 17" ctrllimited="true"/>
    <general name="FL_calf_joint_motor" joint="FL_calf_joint" ctrlrange="-26 26" ctrllimited="true"/>
    <general name="RR_hip_joint_motor" joint="RR_hip_joint" ctrlrange="-17 17" ctrllimited="true"/>
    <general name="RR_thigh_joint_motor" joint="RR_thigh_joint" ctrlrange="-17 17" ctrllimited="true"/>
    <general name="RR_calf_joint_motor" joint="RR_calf_joint" ctrlrange="-26 26" ctrllimited="true"/>
    <general name="RL_hip_joint_motor" joint="RL_hip_joint" ctrlrange="-17 17" ctrllimited="true"/>
    <general name="RL_thigh_joint_motor" joint="RL_thigh_joint" ctrlrange="-17 17" ctrllimited="true"/>
    <general name="RL_calf_joint_motor" joint="RL_calf_joint" ctrlrange="-26 26" ctrllimited="true"/>
  </actuator>

  <keyframe>
    <key name="home" qpos="0 0 0.30047 1 0 0 0 0 -0.8 1.6 0 -0.8 1.6 0 -0.8 1.6 0 -0.8 1.6"/>
  </keyframe>
</mujoco>
