<mujoco model="solo12">
  <compiler angle="radian" inertiafromgeom="false"/>

  <option timestep="0.001" integrator="implicitfast"/>

  <size nkey="1"/>

  <worldbody>
    <geom name="floor" size="0 0 0.05" type="plane" contype="0" friction="0.7"/>
    <light name="sun" pos="0 0 3" dir="0 0.287348 -0.957826" type="directional"/>
    <body name="base_link">
      <inertial pos="0 0 0" quat="0 0.707107 0 0.707107" mass="1.16115" diaginertia="0.0247612 0.0193811 0.00578574"/>
      <joint name="floating_base" type="free"/>
      <geom size="0.2241 0.109474 0.0265" pos="0 0 0.0015" type="box" conaffinity="0" rgba="0.8 0.8 0.8 1"/>
      <body name="FL_SHOULDER" pos="0.1946 0.0875 0">
        <inertial pos="-0.078707 0.01 0" quat="0.529086 0.529086 0.469114 0.469114" mass="0.148538" diaginertia="0.000417563 0.00041107 2.46069e-05"/>
        <joint name="FL_HAA" range="-3.14159 3.14159" actuatorfrcrange="-1000 1000" axis="1 0 0" limited="true"/>
        <body name="FL_UPPER_LEG" pos="0 0.014 0">
          <inertial pos="1.377e-05 0.0193585 -0.078707" quat="0.705834 0.0424071 -0.0424071 0.705834" mass="0.148538" diaginertia="0.000417563 0.00041107 2.46069e-05"/>
          <joint name="FL_HFE" range="-3.14159 3.14159" actuatorfrcrange="-1000 1000" axis="0 1 0" limited="true"/>
          <body name="FL_LOWER_LEG" pos="0 0.03745 -0.16">
            <inertial pos="0 0.00787644 -0.0892822" quat="0.707048 0.00912005 -0.00912005 0.707048" mass="0.0307" diaginertia="0.000120369 0.00012024 2.0813e-06"/>
            <joint name="FL_KFE" range="-3.14159 3.14159" actuatorfrcrange="-1000 1000" axis="0 1 0" limited="true"/>
            <body name="FL_FOOT" pos="0 0.008 -0.16">
              <inertial pos="0 0 0.00035767" quat="0.707107 0 0 0.707107" mass="0.00693606" diaginertia="8.4e-07 5.7e-07 5.3e-07"/>
              <geom size="0.0162" conaffinity="0" friction="0.7" rgba="0.9 0.5 0.1 1"/>
            </body>
          </body>
        </body>
      </body>
      <body name="FR_SHOULDER" pos="0.1946 -0.0875 0">
        <inertial pos="-0.078707 -0.01 0" quat="0.469114 0.469114 0.529086 0.529086" mass="0.148538" diaginertia="0.000417563 0.00041107 2.46069e-05"/>
        <joint name="FR_HAA" range="-3.14159 3.14159" actuatorfrcrange="-1000 1000" axis="1 0 0" limited="true"/>
        <body name="FR_UPPER_LEG" pos="0 -0.014 0">
          <inertial pos="-1.377e-05 -0.0193585 -0.078707" quat="0.705834 -0.0424071 0.0424071 0.705834" mass="0.148538" diaginertia="0.000417563 0.00041107 2.46069e-05"/>
          <joint name="FR_HFE" range="-3.14159 3.14159" actuatorfrcrange="-1000 1000" axis="0 1 0" limited="true"/>
          <body name="FR_LOWER_LEG" pos="0 -0.03745 -0.16">
            <inertial pos="0 -0.00787644 -0.0892822" quat="0.707048 -0.00912005 0.00912005 0.707048" mass="0.0307" diaginertia="0.000120369 0.00012024 2.0813e-06"/>
            <joint name="FR_KFE" range="-3.14159 3.14159" actuatorfrcrange="-1000 1000" axis="0 1 0" limited="true"/>
            <body name="FR_FOOT" pos="0 -0.008 -0.16">
              <inertial pos="0 0 0.00035767" quat="0.707107 0 0 0.707107" mass="0.00693606" diaginertia="8.4e-07 5.7e-07 5.3e-07"/>
              <geom size="0.0162" conaffinity="0" friction="0.7" rgba="0.9 0.5 0.1 1"/>
            </body>
          </body>
        </body>
      </body>
      <body name="HL_SHOULDER" pos="-0.1946 0.0875 0">
        <inertial pos="0.078707 0.01 0" quat="0.529086 0.529086 0.469114 0.469114" mass="0.148538" diaginertia="0.000417563 0.00041107 2.46069e-05"/>
        <joint name="HL_HAA" range="-3.14159 3.14159" actuatorfrcrange="-1000 1000" axis="1 0 0" limited="true"/>
        <body name="HL_UPPER_LEG" pos="0 0.014 0">
          <inertial pos="1.377e-05 0.0193585 -0.078707" quat="0.705834 0.0424071 -0.0424071 0.705834" mass="0.148538" diaginertia="0.000417563 0.00041107 2.46069e-05"/>
          <joint name="HL_HFE" range="-3.14159 3.14159" actuatorfrcrange="-1000 1000" axis="0 1 0" limited="true"/>
          <body name="HL_LOWER_LEG" pos="0 0.03745 -0.16">
            <inertial pos="0 0.00787644 -0.0892822" quat="0.707048 0.00912005 -0.00912005 0.707048" mass="0.0307" diaginertia="0.000120369 0.00012024 2.0813e-06"/>
            <joint name="HL_KFE" range="-3.14159 3.14159" actuatorfrcrange="-1000 1000" axis="0 1 0" limited="true"/>
            <body name="HL_FOOT" pos="0 0.008 -0.16">
              <inertial pos="0 0 0.00035767" quat="0.707107 0 0 0.707107" mass="0.00693606" diaginertia="8.4e-07 5.7e-07 5.3e-07"/>
              <geom size="0.0162" conaffinity="0" friction="0.7" rgba="0.9 0.5 0.1 1"/>
            </body>
          </body>
        </body>
      </body>
      <body name="HR_SHOULDER" pos="-0.1946 -0.0875 0">
        <inertial pos="0.078707 -0.01 0" quat="0.469114 0.469114 0.529086 0.529086" mass="0.148538" diaginertia="0.000417563 0.00041107 2.46069e-05"/>
        <joint name="HR_HAA" range="-3.14159 3.14159" actuatorfrcrange="-1000 1000" axis="1 0 0" limited="true"/>
        <body name="HR_UPPER_LEG" pos="0 -0.014 0">
          <inertial pos="-1.377e-05 -0.0193585 -0.078707" quat="0.705834 -0.0424071 0.0424071 0.705834" mass="0.148538" diaginertia="0.000417563 0.00041107 2.46069e-05"/>
          <joint name="HR_HFE" range="-3.14159 3.14159" actuatorfrcrange="-1000 1000" axis="0 1 0" limited="true"/>
          <body name="HR_LOWER_LEG" pos="0 -0.03745 -0.16">
            <inertial pos="0 -0.00787644 -0.0892822" quat="0.707048 -0.00912005 0.00912005 0.707048" mass="0.0307" diaginertia="0.000120369 0.00012024 2.0813e-06"/>
            <joint name="HR_KFE" range="-3.14159 3.14159" actuatorfrcrange="-1000 1000" axis="0 1 0" limited="true"/>
            <body name="HR_FOOT" pos="0 -0.008 -0.16">
              <inertial pos="0 0 0.00035767" quat="0.707107 0 0 0.707107" mass="0.00693606" diaginertia="8.4e-07 5.7e-07 5.3e-07"/>
              <geom size="0.0162" conaffinity="0" friction="0.7" rgba="0.9 0.5 0.1 1"/>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <actuator>
    <general name="FR_HAA_motor" joint="FR_HAA" ctrlrange="-2.7 2.7" ctrllimited="true"/>
    <general name="FR_HFE_motor" joint="FR_HFE" ctrlrange="-2.7 2.7" ctrllimited="true"/>
    <general name="FR_KFE_motor" joint="FR_KFE" ctrlrange="-2.7 2.7" ctrllimited="true"/>
    <general name="FL_HAA_motor" joint="FL_HAA" ctrlrange="-2.7 2.7" ctrllimited="true"/>
    <general name="FL_HFE_motor" joint="FL_HFE" ctrlrange="-2.7 2.7" ctrllimited="true"/>
    <general name="FL_KFE_motor" joint="FL_KFE" ctrlrange="-2.7 2.7" ctrllimited="true"/>
    <general name="HR_HAA_motor" joint="HR_HAA" ctrlrange="-2.7 2.7" ctrllimited="true"/>
    <general name="HR_HFE_motor" joint="HR_HFE" ctrlrange="-2.7 2.7" ctrllimited="true"/>
    <general name="HR_KFE_motor" joint="HR_KFE" ctrlrange="-2.7 2.7" ctrllimited="true"/>
    <general name="HL_HAA_motor" joint="HL_HAA" ctrlrange="-2.7 2.7" ctrllimited="true"/>
    <general name="HL_HFE_motor" joint="HL_HFE" ctrlrange="-2.7 2.7" ctrllimited="true"/>
    <general name="HL_KFE_motor" joint="HL_KFE" ctrlrange="-2.7 2.7" ctrllimited="true"/>
  </actuator>

  <keyframe>
    <key name="home" qpos="0 0 0.240177 1 0 0 0 0 0.795 -1.591 0 0.795 -1.591 0 0.795 -1.591 0 0.795 -1.591"/>
  </keyframe>
</mujoco>
