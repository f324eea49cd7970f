<mujoco model="go2">
  <compiler angle="radian" inertiafromgeom="false"/>

  <option timestep="0.001" integrator="implicitfast"/>

  <size nkey="1"/>

  <worldbody>
    <geom name="floor" size="0 0 0.05" type="plane" contype="0" friction="0.7"/>
    <light name="sun" pos="0 0 3" dir="0 0.287348 -0.957826" type="directional"/>
    <body name="base">
      <inertial pos="0.021112 0 -0.005366" quat="-0.000543471 0.713435 -0.00173769 0.700719" mass="6.921" diaginertia="0.107027 0.0980771 0.0244531"/>
      <joint name="floating_base" type="free"/>
      <geom size="0.237137 0.0970034 0.0979786" pos="0.10914 -0.000222903 -0.0091574" type="box" conaffinity="0" rgba="1 1 1 1"/>
      <body name="FL_hip" pos="0.1934 0.0465 0">
        <inertial pos="-0.0054 0.00194 -0.000105" quat="0.497014 0.499245 0.505462 0.498237" mass="0.678" diaginertia="0.00088403 0.000596003 0.000479967"/>
        <joint name="FL_hip_joint" range="-1.0472 1.0472" actuatorfrcrange="-23.7 23.7" axis="1 0 0" limited="true"/>
        <body name="FL_thigh" pos="0 0.0955 0">
          <inertial pos="-0.00374 -0.0223 -0.0327" quat="0.829533 0.0847635 -0.0200632 0.551623" mass="1.152" diaginertia="0.00594973 0.00584149 0.000878787"/>
          <joint name="FL_thigh_joint" range="-1.5708 3.4907" actuatorfrcrange="-23.7 23.7" axis="0 1 0" limited="true"/>
          <body name="FL_calf" pos="0 0 -0.213">
            <inertial pos="0.00548 -0.000975 -0.115" quat="0.715503 -0.00296114 -0.00858043 0.698551" mass="0.154" diaginertia="0.00110008 0.00108027 3.25534e-05"/>
            <joint name="FL_calf_joint" range="-2.7227 -0.83776" actuatorfrcrange="-45.43 45.43" axis="0 1 0" limited="true"/>
            <body name="FL_foot" pos="0 0 -0.213">
              <inertial pos="0 0 0" mass="0.04" diaginertia="9.6e-06 9.6e-06 9.6e-06"/>
              <geom size="0.0213" conaffinity="0" friction="0.7" rgba="0.9 0.5 0.1 1"/>
            </body>
          </body>
          <body name="FL_calf_rotor" pos="0 -0.03235 0">
            <inertial pos="0 0 0" quat="0.707107 0 0 0.707107" mass="0.089" diaginertia="0.000111842 5.9647e-05 5.9647e-05"/>
          </body>
        </body>
        <body name="FL_thigh_rotor" pos="0 -0.00015 0">
          <inertial pos="0 0 0" quat="0.707107 0 0 0.707107" mass="0.089" diaginertia="0.000111842 5.9647e-05 5.9647e-05"/>
        </body>
      </body>
      <body name="FL_hip_rotor" pos="0.11215 0.04675 0">
        <inertial pos="0 0 0" mass="0.089" diaginertia="0.000111842 5.9647e-05 5.9647e-05"/>
      </body>
      <body name="FR_hip" pos="0.1934 -0.0465 0">
        <inertial pos="-0.0054 -0.00194 -0.000105" quat="0.498237 0.505462 0.499245 0.497014" mass="0.678" diaginertia="0.00088403 0.000596003 0.000479967"/>
        <joint name="FR_hip_joint" range="-1.0472 1.0472" actuatorfrcrange="-23.7 23.7" axis="1 0 0" limited="true"/>
        <body name="FR_thigh" pos="0 -0.0955 0">
          <inertial pos="-0.00374 0.0223 -0.0327" quat="0.551623 -0.0200632 0.0847635 0.829533" mass="1.152" diaginertia="0.00594973 0.00584149 0.000878787"/>
          <joint name="FR_thigh_joint" range="-1.5708 3.4907" actuatorfrcrange="-23.7 23.7" axis="0 1 0" limited="true"/>
          <body name="FR_calf" pos="0 0 -0.213">
            <inertial pos="0.00548 0.000975 -0.115" quat="0.698551 -0.00858043 -0.00296114 0.715503" mass="0.154" diaginertia="0.00110008 0.00108027 3.25534e-05"/>
            <joint name="FR_calf_joint" range="-2.7227 -0.83776" actuatorfrcrange="-45.43 45.43" axis="0 1 0" limited="true"/>
            <body name="FR_foot" pos="0 0 -0.213">
              <inertial pos="0 0 0" mass="0.04" diaginertia="9.6e-06 9.6e-06 9.6e-06"/>
              <geom size="0.0213" conaffinity="0" friction="0.7" rgba="0.9 0.5 0.1 1"/>
            </body>
          </body>
          <body name="FR_calf_rotor" pos="0 0.03235 0">
            <inertial pos="0 0 0" quat="0.707107 0 0 0.707107" mass="0.089" diaginertia="0.000111842 5.9647e-05 5.9647e-05"/>
          </body>
        </body>
        <body name="FR_thigh_rotor" pos="0 0.00015 0">
          <inertial pos="0 0 0" quat="0.707107 0 0 0.707107" mass="0.089" diaginertia="0.000111842 5.9647e-05 5.9647e-05"/>
        </body>
      </body>
      <body name="FR_hip_rotor" pos="0.11215 -0.04675 0">
        <inertial pos="0 0 0" mass="0.089" diaginertia="0.000111842 5.9647e-05 5.9647e-05"/>
      </body>
      <body name="RL_hip" pos="-0.1934 0.0465 0">
        <inertial pos="0.0054 0.00194 -0.000105" quat="0.505462 0.498237 0.497014 0.499245" mass="0.678" diaginertia="0.00088403 0.000596003 0.000479967"/>
        <joint name="RL_hip_joint" range="-1.0472 1.0472" actuatorfrcrange="-23.7 23.7" axis="1 0 0" limited="true"/>
        <body name="RL_thigh" pos="0 0.0955 0">
          <inertial pos="-0.00374 -0.0223 -0.0327" quat="0.829533 0.0847635 -0.0200632 0.551623" mass="1.152" diaginertia="0.00594973 0.00584149 0.000878787"/>
          <joint name="RL_thigh_joint" range="-0.5236 4.5379" actuatorfrcrange="-23.7 23.7" axis="0 1 0" limited="true"/>
          <body name="RL_calf" pos="0 0 -0.213">
            <inertial pos="0.00548 -0.000975 -0.115" quat="0.715503 -0.00296114 -0.00858043 0.698551" mass="0.154" diaginertia="0.00110008 0.00108027 3.25534e-05"/>
            <joint name="RL_calf_joint" range="-2.7227 -0.83776" actuatorfrcrange="-45.43 45.43" axis="0 1 0" limited="true"/>
            <body name="RL_foot" pos="0 0 -0.213">
              <inertial pos="0 0 0" mass="0.04" diaginertia="9.6e-06 9.6e-06 9.6e-06"/>
              <geom size="0.0213" conaffinity="0" friction="0.7" rgba="0.9 0.5 0.1 1"/>
            </body>
          </body>
          <body name="RL_calf_rotor" pos="0 -0.03235 0">
            <inertial pos="0 0 0" quat="0.707107 0 0 0.707107" mass="0.089" diaginertia="0.000111842 5.9647e-05 5.9647e-05"/>
          </body>
        </body>
        <body name="RL_thigh_rotor" pos="0 -0.00015 0">
          <inertial pos="0 0 0" quat="0.707107 0 0 0.707107" mass="0.089" diaginertia="0.000111842 5.9647e-05 5.9647e-05"/>
        </body>
      </body>
      <body name="RL_hip_rotor" pos="-0.11215 0.04675 0">
        <inertial pos="0 0 0" mass="0.089" diaginertia="0.000111842 5.9647e-05 5.9647e-05"/>
      </body>
      <body name="RR_hip" pos="-0.1934 -0.0465 0">
        <inertial pos="0.0054 -0.00194 -0.000105" quat="0.499245 0.497014 0.498237 0.505462" mass="0.678" diaginertia="0.00088403 0.000596003 0.000479967"/>
        <joint name="RR_hip_joint" range="-1.0472 1.0472" actuatorfrcrange="-23.7 23.7" axis="1 0 0" limited="true"/>
        <body name="RR_thigh" pos="0 -0.0955 0">
          <inertial pos="-0.00374 0.0223 -0.0327" quat="0.551623 -0.0200632 0.0847635 0.829533" mass="1.152" diaginertia="0.00594973 0.00584149 0.000878787"/>
          <joint name="RR_thigh_joint" range="-0.5236 4.5379" actuatorfrcrange="-23.7 23.7" axis="0 1 0" limited="true"/>
          <body name="RR_calf" pos="0 0 -0.213">
            <inertial pos="0.00548 0.000975 -0.115" quat="0.698551 -0.00858043 -0.00296114 0.715503" mass="0.154" diaginertia="0.00110008 0.00108027 3.25534e-05"/>
            <joint name="RR_calf_joint" range="-2.7227 -0.83776" actuatorfrcrange="-45.43 45.43" axis="0 1 0" limited="true"/>
            <body name="RR_foot" pos="0 0 -0.213">
              <inertial pos="0 0 0" mass="0.04" diaginertia="9.6e-06 9.6e-06 9.6e-06"/>
              <geom size="0.0213" conaffinity="0" friction="0.7" rgba="0.9 0.5 0.1 1"/>
            </body>
          </body>
          <body name="RR_calf_rotor" pos="0 0.03235 0">
            <inertial pos="0 0 0" quat="0.707107 0 0 0.707107" mass="0.089" diaginertia="0.000111842 5.9647e-05 5.9647e-05"/>
          </body>
        </body>
        <body name="RR_thigh_rotor" pos="0 0.00015 0">
          <inertial pos="0 0 0" quat="0.707107 0 0 0.707107" mass="0.089" diaginertia="0.000111842 5.9647e-05 5.9647e-05"/>
        </body>
      </body>
      <body name="RR_hip_rotor" pos="-0.11215 -0.04675 0">
        <inertial pos="0 0 0" mass="0.089" diaginertia="0.000111842 5.9647e-05 5.9647e-05"/>
      </body>
      <body name="imu" pos="-0.02557 0 0.04232">
        <inertial pos="0 0 0" mass="0" diaginertia="0 0 0"/>
      </body>
      <body name="radar" pos="0.28945 0 -0.046825" quat="0.131316 0 0.991341 0">
        <inertial pos="0 0 0" mass="0" diaginertia="0 0 0"/>
      </body>
    </body>
  </worldbody>

  <actuator>
    <general name="FR_hip_joint_motor" joint="FR_hip_joint" ctrlrange="-23.7 23.7" ctrllimited="true"/>
    <general name="FR_thigh_joint_motor" joint="FR_thigh_joint" ctrlrange="-23.7 23.7" ctrllimited="true"/>
    <general name="FR_calf_joint_motor" joint="FR_calf_joint" ctrlrange="-45.43 45.43" ctrllimited="true"/>
    <general name="FL_hip_joint_motor" joint="FL_hip_joint" ctrlrange="-23.7 23.7" ctrllimited="true"/>
    <general name="FL_thigh_joint_motor" joint="FL_thigh_joint" ctrlrange="-23.7 23.7" ctrllimited="true"/>
    <general name="FL_calf_joint_motor" joint="FL_calf_joint" ctrlrange="-45.43 45.43" ctrllimited="true"/>
    <general name="RR_hip_joint_motor" joint="RR_hip_joint" ctrlrange="-23.7 23.7" ctrllimited="true"/>
    <general name="RR_thigh_joint_motor" joint="RR_thigh_joint" ctrlrange="-23.7 23.7" ctrllimited="true"/>
    <general name="RR_calf_joint_motor" joint="RR_calf_joint" ctrlrange="-45.43 45.43" ctrllimited="true"/>
    <general name="RL_hip_joint_motor" joint="RL_hip_joint" ctrlrange="-23.7 23.7" ctrllimited="true"/>
    <general name="RL_thigh_joint_motor" joint="RL_thigh_joint" ctrlrange="-23.7 23.7" ctrllimited="true"/>
    <general name="RL_calf_joint_motor" joint="RL_calf_joint" ctrlrange="-45.43 45.43" ctrllimited="true"/>
  </actuator>

  <keyframe>
    <key name="home" qpos="0 0 0.319469 1 0 0 0 0 0.795 -1.591 0 0.795 -1.591 0 0.795 -1.591 0 0.795 -1.591"/>
  </keyframe>
</mujoco>
