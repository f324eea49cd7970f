<mujoco model="b1">
  <compiler angle="radian" inertiafromgeom="false"/>

  <option timestep="0.001" integrator="implicitfast"/>

  <size nkey="1"/>

  <worldbody>
    <geom name="floor" size="0 0 0.05" type="plane" contype="0" friction="0.7"/>
    <light name="sun" pos="0 0 3" dir="0 0.287348 -0.957826" type="directional"/>
    <body name="base">
      <joint name="floating_base" type="free"/>
      <body name="trunk">
        <inertial pos="0.008987 0.002243 0.003013" quat="0.00243011 0.690499 0.00396528 0.723318" mass="25" diaginertia="0.785079 0.75633 0.181842"/>
        <geom size="0.3235 0.15 0.075" type="box" conaffinity="0" rgba="0.698 0.7529 0.8392 1"/>
        <body name="imu_link">
          <inertial pos="0 0 0" quat="0.707107 0.707107 0 0" mass="0.001" diaginertia="0.0001 0.0001 1e-06"/>
          <geom size="0.0005 0.0005 0.0005" type="box" conaffinity="0" rgba="0.2 0.2 0.2 1"/>
        </body>
        <body name="FR_hip" pos="0.3455 -0.072 0">
          <inertial pos="-0.020298 -0.009758 0.000109" quat="0.515711 0.514255 0.484236 0.48487" mass="2.1" diaginertia="0.00879282 0.00606036 0.00404851"/>
          <joint name="FR_hip_joint" range="-0.75 0.75" actuatorfrcrange="-91.0035 91.0035" axis="1 0 0" limited="true"/>
          <geom size="0.09 0.02" pos="0 -0.12675 0" quat="0.707107 0.707107 0 0" type="cylinder" conaffinity="0" rgba="0.698 0.7529 0.8392 1"/>
          <body name="FR_thigh" pos="0 -0.12675 0">
            <inertial pos="-0.000235 0.028704 -0.054169" quat="0.740241 -0.0365363 0.0756343 0.667074" mass="3.934" diaginertia="0.0469979 0.0445835 0.00759726"/>
            <joint name="FR_thigh_joint" range="-1 3.5" actuatorfrcrange="-93.33 93.33" axis="0 1 0" limited="true"/>
            <geom size="0.175 0.025 0.04" pos="0 0 -0.175" quat="0.707107 0 0.707107 0" type="box" conaffinity="0" rgba="0.698 0.7529 0.8392 1"/>
            <body name="FR_calf" pos="0 0 -0.35">
              <inertial pos="0.005237 0 -0.202805" quat="0.707228 -0.00602575 -0.00605025 0.706934" mass="0.857" diaginertia="0.0151595 0.0150153 0.000371478"/>
              <joint name="FR_calf_joint" range="-2.6 -0.6" actuatorfrcrange="-140 140" axis="0 1 0" limited="true"/>
              <geom size="0.175 0.02 0.025" pos="0 0 -0.175" quat="0.707107 0 0.707107 0" type="box" conaffinity="0" rgba="0.2 0.2 0.2 1"/>
              <body name="FR_foot" pos="0 0 -0.35">
                <inertial pos="0 0 0" mass="0.05" diaginertia="3.2e-05 3.2e-05 3.2e-05"/>
                <geom size="0.04" conaffinity="0" friction="0.7" rgba="0.9 0.5 0.1 1"/>
              </body>
            </body>
            <body name="FR_calf_rotor" pos="0 0.0519 0">
              <inertial pos="0 0 0" quat="0.707107 0 0 0.707107" mass="0.266" diaginertia="0.00091885 0.000485657 0.000485657"/>
              <geom size="0.05 0.01" quat="0.707107 0.707107 0 0" type="cylinder" conaffinity="0" rgba="0.2 0.2 0.2 1"/>
            </body>
          </body>
          <body name="FR_thigh_rotor" pos="0 -0.00935 0">
            <inertial pos="0 0 0" quat="0.707107 0 0 0.707107" mass="0.266" diaginertia="0.00091885 0.000485657 0.000485657"/>
            <geom size="0.05 0.01" quat="0.707107 0.707107 0 0" type="cylinder" conaffinity="0" rgba="0.2 0.2 0.2 1"/>
          </body>
        </body>
        <body name="FR_hip_rotor" pos="0.1955 -0.072 0">
          <inertial pos="0 0 0" mass="0.199" diaginertia="0.00039249 0.000219397 0.000219397"/>
          <geom size="0.05 0.01" quat="0.707107 0 0.707107 0" type="cylinder" conaffinity="0" rgba="0.2 0.2 0.2 1"/>
        </body>
        <body name="FL_hip" pos="0.3455 0.072 0">
          <inertial pos="-0.020298 0.009758 0.000109" quat="0.48487 0.484236 0.514255 0.515711" mass="2.1" diaginertia="0.00879282 0.00606036 0.00404851"/>
          <joint name="FL_hip_joint" range="-0.75 0.75" actuatorfrcrange="-91.0035 91.0035" axis="1 0 0" limited="true"/>
          <geom size="0.09 0.02" pos="0 0.12675 0" quat="0.707107 0.707107 0 0" type="cylinder" conaffinity="0" rgba="0.698 0.7529 0.8392 1"/>
          <body name="FL_thigh" pos="0 0.12675 0">
            <inertial pos="-0.000235 -0.028704 -0.054169" quat="0.667074 0.0756343 -0.0365363 0.740241" mass="3.934" diaginertia="0.0469979 0.0445835 0.00759726"/>
            <joint name="FL_thigh_joint" range="-1 3.5" actuatorfrcrange="-93.33 93.33" axis="0 1 0" limited="true"/>
            <geom size="0.175 0.025 0.04" pos="0 0 -0.175" quat="0.707107 0 0.707107 0" type="box" conaffinity="0" rgba="0.698 0.7529 0.8392 1"/>
            <body name="FL_calf" pos="0 0 -0.35">
              <inertial pos="0.005237 0 -0.202805" quat="0.707228 -0.00602575 -0.00605025 0.706934" mass="0.857" diaginertia="0.0151595 0.0150153 0.000371478"/>
              <joint name="FL_calf_joint" range="-2.6 -0.6" actuatorfrcrange="-140 140" axis="0 1 0" limited="true"/>
              <geom size="0.175 0.02 0.025" pos="0 0 -0.175" quat="0.707107 0 0.707107 0" type="box" conaffinity="0" rgba="0.2 0.2 0.2 1"/>
              <body name="FL_foot" pos="0 0 -0.35">
                <inertial pos="0 0 0" mass="0.05" diaginertia="3.2e-05 3.2e-05 3.2e-05"/>
                <geom size="0.04" conaffinity="0" friction="0.7" rgba="0.9 0.5 0.1 1"/>
              </body>
            </body>
            <body name="FL_calf_rotor" pos="0 -0.0519 0">
              <inertial pos="0 0 0" quat="0.707107 0 0 0.707107" mass="0.266" diaginertia="0.00091885 0.000485657 0.000485657"/>
              <geom size="0.05 0.01" quat="0.707107 0.707107 0 0" type="cylinder" conaffinity="0" rgba="0.2 0.2 0.2 1"/>
            </body>
          </body>
          <body name="FL_thigh_rotor" pos="0 0.00935 0">
            <inertial pos="0 0 0" quat="0.707107 0 0 0.707107" mass="0.266" diaginertia="0.00091885 0.000485657 0.000485657"/>
            <geom size="0.05 0.01" quat="0.707107 0.707107 0 0" type="cylinder" conaffinity="0" rgba="0.2 0.2 0.2 1"/>
          </body>
        </body>
        <body name="FL_hip_rotor" pos="0.1955 0.072 0">
          <inertial pos="0 0 0" mass="0.199" diaginertia="0.00039249 0.000219397 0.000219397"/>
          <geom size="0.05 0.01" quat="0.707107 0 0.707107 0" type="cylinder" conaffinity="0" rgba="0.2 0.2 0.2 1"/>
        </body>
        <body name="RR_hip" pos="-0.3455 -0.072 0">
          <inertial pos="0.020298 -0.009758 0.000109" quat="0.484236 0.48487 0.515711 0.514255" mass="2.1" diaginertia="0.00879282 0.00606036 0.00404851"/>
          <joint name="RR_hip_joint" range="-0.75 0.75" actuatorfrcrange="-91.0035 91.0035" axis="1 0 0" limited="true"/>
          <geom size="0.09 0.02" pos="0 -0.12675 0" quat="0.707107 0.707107 0 0" type="cylinder" conaffinity="0" rgba="0.698 0.7529 0.8392 1"/>
          <body name="RR_thigh" pos="0 -0.12675 0">
            <inertial pos="-0.000235 0.028704 -0.054169" quat="0.740241 -0.0365363 0.0756343 0.667074" mass="3.934" diaginertia="0.0469979 0.0445835 0.00759726"/>
            <joint name="RR_thigh_joint" range="-1 3.5" actuatorfrcrange="-93.33 93.33" axis="0 1 0" limited="true"/>
            <geom size="0.175 0.025 0.04" pos="0 0 -0.175" quat="0.707107 0 0.707107 0" type="box" conaffinity="0" rgba="0.698 0.7529 0.8392 1"/>
            <body name="RR_calf" pos="0 0 -0.35">
              <inertial pos="0.005237 0 -0.202805" quat="0.707228 -0.00602575 -0.00605025 0.706934" mass="0.857" diaginertia="0.0151595 0.0150153 0.000371478"/>
              <joint name="RR_calf_joint" range="-2.6 -0.6" actuatorfrcrange="-140 140" axis="0 1 0" limited="true"/>
              <geom size="0.175 0.02 0.025" pos="0 0 -0.175" quat="0.707107 0 0.707107 0" type="box" conaffinity="0" rgba="0.2 0.2 0.2 1"/>
              <body name="RR_foot" pos="0 0 -0.35">
                <inertial pos="0 0 0" mass="0.05" diaginertia="3.2e-05 3.2e-05 3.2e-05"/>
                <geom size="0.04" conaffinity="0" friction="0.7" rgba="0.9 0.5 0.1 1"/>
              </body>
            </body>
            <body name="RR_calf_rotor" pos="0 0.0519 0">
              <inertial pos="0 0 0" quat="0.707107 0 0 0.707107" mass="0.266" diaginertia="0.00091885 0.000485657 0.000485657"/>
              <geom size="0.05 0.01" quat="0.707107 0.707107 0 0" type="cylinder" conaffinity="0" rgba="0.2 0.2 0.2 1"/>
            </body>
          </body>
          <body name="RR_thigh_rotor" pos="0 -0.00935 0">
            <inertial pos="0 0 0" quat="0.707107 0 0 0.707107" mass="0.266" diaginertia="0.00091885 0.000485657 0.000485657"/>
            <geom size="0.05 0.01" quat="0.707107 0.707107 0 0" type="cylinder" conaffinity="0" rgba="0.2 0.2 0.2 1"/>
          </body>
        </body>
        <body name="RR_hip_rotor" pos="-0.1955 -0.072 0">
          <inertial pos="0 0 0" mass="0.199" diaginertia="0.00039249 0.000219397 0.000219397"/>
          <geom size="0.05 0.01" quat="0.707107 0 0.707107 0" type="cylinder" conaffinity="0" rgba="0.2 0.2 0.2 1"/>
        </body>
        <body name="RL_hip" pos="-0.3455 0.072 0">
          <inertial pos="0.020298 0.009758 0.000109" quat="0.514255 0.515711 0.48487 0.484236" mass="2.1" diaginertia="0.00879282 0.00606036 0.00404851"/>
          <joint name="RL_hip_joint" range="-0.75 0.75" actuatorfrcrange="-91.0035 91.0035" axis="1 0 0" limited="true"/>
          <geom size="0.09 0.02" pos="0 0.12675 0" quat="0.707107 0.707107 0 0" type="cylinder" conaffinity="0" rgba="0.698 0.7529 0.8392 1"/>
          <body name="RL_thigh" pos="0 0.12675 0">
            <inertial pos="-0.000235 -0.028704 -0.054169" quat="0.667074 0.0756343 -0.0365363 0.740241" mass="3.934" diaginertia="0.0469979 0.0445835 0.00759726"/>
            <joint name="RL_thigh_joint" range="-1 3.5" actuatorfrcrange="-93.33 93.33" axis="0 1 0" limited="true"/>
            <geom size="0.175 0.025 0.04" pos="0 0 -0.175" quat="0.707107 0 0.707107 0" type="box" conaffinity="0" rgba="0.698 0.7529 0.8392 1"/>
            <body name="RL_calf" pos="0 0 -0.35">
              <inertial pos="0.005237 0 -0.202805" quat="0.707228 -0.00602575 -0.00605025 0.706934" mass="0.857" diaginertia="0.0151595 0.0150153 0.000371478"/>
              <joint name="RL_calf_joint" range="-2.6 -0.6" actuatorfrcrange="-140 140" axis="0 1 0" limited="true"/>
              <geom size="0.175 0.02 0.025" pos="0 0 -0.175" quat="0.707107 0 0.707107 0" type="box" conaffinity="0" rgba="0.2 0.2 0.2 1"/>
              <body name="RL_foot" pos="0 0 -0.35">
                <inertial pos="0 0 0" mass="0.05" diaginertia="3.2e-05 3.2e-05 3.2e-05"/>
                <geom size="0.04" conaffinity="0" friction="0.7" rgba="0.9 0.5 0.1 1"/>
              </body>
            </body>
            <body name="RL_calf_rotor" pos="0 -0.0519 0">
              <inertial pos="0 0 0" quat="0.707107 0 0 0.707107" mass="0.266" diaginertia="0.00091885 0.000485657 0.000485657"/>
              <geom size="0.05 0.01" quat="0.707107 0.707107 0 0" type="cylinder" conaffinity="0" rgba="0.2 0.2 0.2 1"/>
            </body>
          </body>
          <body name="RL_thigh_rotor" pos="0 0.00935 0">
            <inertial pos="0 0 0" quat="0.707107 0 0 0.707107" mass="0.266" diaginertia="0.00091885 0.000485657 0.000485657"/>
            <geom size="0.05 0.01" quat="0.707107 0.707107 0 0" type="cylinder" conaffinity="0" rgba="0.2 0.2 0.2 1"/>
          </body>
        </body>
        <body name="RL_hip_rotor" pos="-0.1955 0.072 0">
          <inertial pos="0 0 0" mass="0.199" diaginertia="0.00039249 0.000219397 0.000219397"/>
          <geom size="0.05 0.01" quat="0.707107 0 0.707107 0" type="cylinder" conaffinity="0" rgba="0.2 0.2 0.2 1"/>
        </body>
      </body>
    </body>
  </worldbody>

  <actuator>
    <general name="FR_hip_joint_motor" joint="FR_hip_joint" ctrlrange="-91.0035 91.0035" ctrllimited="true"/>
    <general name="FR_thigh_joint_motor" joint="FR_thigh_joint" ctrlrange="-93.33 93.33" ctrllimited="true"/>
    <general name="FR_calf_joint_motor" joint="FR_calf_joint" ctrlrange="-140 140" ctrllimited="true"/>
    <general name="FL_hip_joint_motor" joint="FL_hip_joint" ctrlrange="-91.0035 91.0035" ctrllimited="true"/>
    <general name="FL_thigh_joint_motor" joint="FL_thigh_joint" ctrlrange="-93.33 93.33" ctrllimited="true"/>
    <general name="FL_calf_joint_motor" joint="FL_calf_joint" ctrlrange="-140 140" ctrllimited="true"/>
    <general name="RR_hip_joint_motor" joint="RR_hip_joint" ctrlrange="-91.0035 91.0035" ctrllimited="true"/>
    <general name="RR_thigh_joint_motor" joint="RR_thigh_joint" ctrlrange="-93.33 93.33" ctrllimited="true"/>
    <general name="RR_calf_joint_motor" joint="RR_calf_joint" ctrlrange="-140 140" ctrllimited="true"/>
    <general name="RL_hip_joint_motor" joint="RL_hip_joint" ctrlrange="-91.0035 91.0035" ctrllimited="true"/>
    <general name="RL_thigh_joint_motor" joint="RL_thigh_joint" ctrlrange="-93.33 93.33" ctrllimited="true"/>
    <general name="RL_calf_joint_motor" joint="RL_calf_joint" ctrlrange="-140 140" ctrllimited="true"/>
  </actuator>

  <keyframe>
    <key name="home" qpos="0 0 0.529949 1 0 0 0 0 0.795 -1.591 0 0.795 -1.591 0 0.795 -1.591 0 0.795 -1.591"/>
  </keyframe>
</mujoco>
