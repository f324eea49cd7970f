<?xml version="1.0" ?>
<!--
  MIT Mini Cheetah, primitive-geometry URDF (hand-written; no meshes, no visuals).

  SOURCE OF THE NUMBERS: MIT Cheetah-Software, common/include/Dynamics/MiniCheetah.h (the Mini Cheetah
  model of Katz, Di Carlo and Kim, ICRA 2019): body 3.3 kg, CoM at origin, I = diag(0.011253,
  0.036203, 0.042673), size 0.38 x 0.098 x 0.1; abad link 0.54 kg; hip (thigh) link 0.634 kg; knee (shank)
  link 0.064 kg; rotors 0.055 kg each (spin inertia 63e-6); abad joints at (+-0.19, +-0.049, 0); hip joint
  (0, +-0.062, 0) from abad; knee (0, 0, -0.209) from hip; foot (0, 0, -0.195) from knee (newer
  Cheetah-Software; older versions used 0.175). Link inertias are the published LEFT-leg values.

  ASSUMPTIONS / FIXES:
  1. Root link is "trunk" itself (no floating-base joint and no dummy "base" link); add a free-flyer when loading.
  2. Leg order in the file: FR, FL, RR, RL (MIT order 0 FR, 1 FL, 2 HR, 3 HL; HR/HL are named RR/RL here).
     side = -1 for right legs (FR, RR), +1 for left; front = +1 for FR/FL, -1 for RR/RL.
  3. Joint axes: abad +X; hip (thigh) and knee -Y (MIT's hip frame is rotated pi about z, so the axes are
     effectively -Y). With this convention the standing pose is (abad, hip, knee) = (0, -0.8, 1.6) and the
     fold pose (0, -1.4, 2.7), as in Cheetah-Software.
  4. Right legs mirror the left-leg inertias in y: CoM y negated, Ixy and Iyz negated. Rear legs are NOT
     mirrored in x (Cheetah-Software likewise only flips right-leg inertias along Y).
  5. All joint and inertial origins have rpy = 0 (inertia tensors are expressed in the link frame).
     Only collision origins carry a rotation (abad cylinder along x).
  6. THIGH INERTIA FIX: the published thigh tensor [[1983, 245, 13],[245, 2103, 1.5],[13, 1.5, 408]]e-6 is not
     physically valid: principal moments (407.89, 1790.82, 2295.28)e-6 violate the triangle inequality
     (407.89 + 1790.82 < 2295.28). Fixed by eigen-decomposing I = V diag(l) V^T, raising the smallest
     principal moment to l_big - l_mid + 10e-6 and recomposing with the same V. Fixed principal moments
     (514.46, 1790.82, 2295.28)e-6; fixed tensor (e-6): ixx 1983.0073, ixy 244.9997, ixz 12.1153,
     iyy 2103.0000, iyz 1.5336, izz 514.5624. Mass and CoM unchanged.
  7. Abad link CoM taken as (0, +-0.036, 0) (x = 0).
  8. Rotors (12 x 0.055 kg) are massive fixed child links with only an inertial, riding on the parent body of
     the joint they drive (as in Cheetah-Software): L_abad_rotor on trunk, L_hip_rotor on L_hip,
     L_knee_rotor on L_thigh. Rotor inertia: 63e-6 about the spin axis (x for abad rotors, y for hip/knee
     rotors) and 33e-6 about the two other axes (Cheetah-Software uses diag(33, 33, 63)e-6 rotated onto the
     spin axis). Rotor positions simplified to the joint positions: abad rotor at the abad joint (front*0.19,
     side*0.049, 0), hip rotor at the thigh joint (0, side*0.062, 0) of L_hip, knee rotor at (0, 0, 0) of L_thigh.
     (Cheetah-Software itself places the abad rotor at (+-0.125, +-0.049, 0) and the hip rotor at (0, +-0.04, 0).)
     Reflected rotor inertia (gear^2 * 63e-6 = 0.00227 abad/hip, 0.00548 knee) is NOT modelled here
     (URDF has no field for it; set joint armature in the simulator if wanted).
  9. Joint limits are ASSUMPTIONS (MIT publishes none): abad [-0.8, 0.8], hip [-2.6, 1.2], knee [0.5, 2.7] rad.
     Effort limits are the hardware torque clamps 17 / 17 / 26 Nm (nominal 18 / 18 / 28 Nm).
     Velocity limit 40 rad/s for all joints is an ASSUMPTION. No damping or friction.
  10. Foot: link L_foot fixed at (0, 0, -0.195) of L_calf, sphere collision radius 0.019, and NO inertial
     element (massless frame). A <mujoco><compiler inertiafromgeom="false"/></mujoco> block is added so that
     MuJoCo's URDF importer does not invent a mass for the foot spheres (urdfdom ignores it). Total mass = 3.3 + 4*(0.54 + 0.634 + 0.064) + 12*0.055 = 8.912 kg.
  11. Collision primitives (approximate, chosen here): trunk box 0.38 x 0.098 x 0.1; abad cylinder r 0.04,
     length 0.04 along x; thigh box 0.022 x 0.034 x 0.209 centred at (0, 0, -0.1045); calf box
     0.016 x 0.016 x 0.176 centred at (0, 0, -0.088), ending one foot radius short of the foot sphere's centre (the
     full 0.195 m box touched the floor in 38-44 % of the ticks of a nominal trot); foot sphere r 0.019.
-->
<robot name="mini_cheetah">
  <!-- MuJoCo-only extension (ignored by urdfdom/Pinocchio): without it MuJoCo gives the inertial-less foot
       links a geom-derived mass (sphere r 0.019 at density 1000 = 28.7 g each). -->
  <mujoco>
    <compiler inertiafromgeom="false"/>
  </mujoco>
  <link name="trunk">
    <inertial>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <mass value="3.3"/>
      <inertia ixx="0.011253" ixy="0" ixz="0" iyy="0.036203" iyz="0" izz="0.042673"/>
    </inertial>
    <collision>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <geometry>
        <box size="0.38 0.098 0.1"/>
      </geometry>
    </collision>
  </link>
  <!-- ===================== FR leg ===================== -->
  <joint name="FR_abad_rotor_fixed" type="fixed">
    <origin rpy="0 0 0" xyz="0.19 -0.049 0"/>
    <parent link="trunk"/>
    <child link="FR_abad_rotor"/>
  </joint>
  <link name="FR_abad_rotor">
    <inertial>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <mass value="0.055"/>
      <inertia ixx="6.3e-05" ixy="0" ixz="0" iyy="3.3e-05" iyz="0" izz="3.3e-05"/>
    </inertial>
  </link>
  <joint name="FR_hip_joint" type="revolute">
    <origin rpy="0 0 0" xyz="0.19 -0.049 0"/>
    <parent link="trunk"/>
    <child link="FR_hip"/>
    <axis xyz="1 0 0"/>
    <dynamics damping="0" friction="0"/>
    <limit effort="17" lower="-0.8" upper="0.8" velocity="40"/>
  </joint>
  <link name="FR_hip">
    <collision>
      <origin rpy="0 1.5708 0" xyz="0 0 0"/>
      <geometry>
        <cylinder length="0.04" radius="0.04"/>
      </geometry>
    </collision>
    <inertial>
      <origin rpy="0 0 0" xyz="0 -0.036 0"/>
      <mass value="0.54"/>
      <inertia ixx="0.000381" ixy="-5.8e-05" ixz="4.5e-07" iyy="0.00056" iyz="-9.5e-07" izz="0.000444"/>
    </inertial>
  </link>
  <joint name="FR_hip_rotor_fixed" type="fixed">
    <origin rpy="0 0 0" xyz="0 -0.062 0"/>
    <parent link="FR_hip"/>
    <child link="FR_hip_rotor"/>
  </joint>
  <link name="FR_hip_rotor">
    <inertial>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <mass value="0.055"/>
      <inertia ixx="3.3e-05" ixy="0" ixz="0" iyy="6.3e-05" iyz="0" izz="3.3e-05"/>
    </inertial>
  </link>
  <joint name="FR_thigh_joint" type="revolute">
    <origin rpy="0 0 0" xyz="0 -0.062 0"/>
    <parent link="FR_hip"/>
    <child link="FR_thigh"/>
    <axis xyz="0 -1 0"/>
    <dynamics damping="0" friction="0"/>
    <limit effort="17" lower="-2.6" upper="1.2" velocity="40"/>
  </joint>
  <link name="FR_thigh">
    <collision>
      <origin rpy="0 0 0" xyz="0 0 -0.1045"/>
      <geometry>
        <box size="0.022 0.034 0.209"/>
      </geometry>
    </collision>
    <inertial>
      <origin rpy="0 0 0" xyz="0 -0.016 -0.02"/>
      <mass value="0.634"/>
      <inertia ixx="0.00198300735" ixy="-0.000244999721" ixz="1.2115275e-05" iyy="0.00210300001" iyz="-1.53357548e-06" izz="0.000514562376"/>
    </inertial>
  </link>
  <joint name="FR_knee_rotor_fixed" type="fixed">
    <origin rpy="0 0 0" xyz="0 0 0"/>
    <parent link="FR_thigh"/>
    <child link="FR_knee_rotor"/>
  </joint>
  <link name="FR_knee_rotor">
    <inertial>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <mass value="0.055"/>
      <inertia ixx="3.3e-05" ixy="0" ixz="0" iyy="6.3e-05" iyz="0" izz="3.3e-05"/>
    </inertial>
  </link>
  <joint name="FR_calf_joint" type="revolute">
    <origin rpy="0 0 0" xyz="0 0 -0.209"/>
    <parent link="FR_thigh"/>
    <child link="FR_calf"/>
    <axis xyz="0 -1 0"/>
    <dynamics damping="0" friction="0"/>
    <limit effort="26" lower="0.5" upper="2.7" velocity="40"/>
  </joint>
  <link name="FR_calf">
    <collision>
      <origin rpy="0 0 0" xyz="0 0 -0.088"/>
      <geometry>
        <box size="0.016 0.016 0.176"/>
      </geometry>
    </collision>
    <inertial>
      <origin rpy="0 0 0" xyz="0 0 -0.061"/>
      <mass value="0.064"/>
      <inertia ixx="0.000245" ixy="0" ixz="0" iyy="0.000248" iyz="0" izz="6e-06"/>
    </inertial>
  </link>
  <joint name="FR_foot_fixed" type="fixed">
    <origin rpy="0 0 0" xyz="0 0 -0.195"/>
    <parent link="FR_calf"/>
    <child link="FR_foot"/>
  </joint>
  <link name="FR_foot">
    <collision>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <geometry>
        <sphere radius="0.019"/>
      </geometry>
    </collision>
  </link>
  <!-- ===================== FL leg ===================== -->
  <joint name="FL_abad_rotor_fixed" type="fixed">
    <origin rpy="0 0 0" xyz="0.19 0.049 0"/>
    <parent link="trunk"/>
    <child link="FL_abad_rotor"/>
  </joint>
  <link name="FL_abad_rotor">
    <inertial>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <mass value="0.055"/>
      <inertia ixx="6.3e-05" ixy="0" ixz="0" iyy="3.3e-05" iyz="0" izz="3.3e-05"/>
    </inertial>
  </link>
  <joint name="FL_hip_joint" type="revolute">
    <origin rpy="0 0 0" xyz="0.19 0.049 0"/>
    <parent link="trunk"/>
    <child link="FL_hip"/>
    <axis xyz="1 0 0"/>
    <dynamics damping="0" friction="0"/>
    <limit effort="17" lower="-0.8" upper="0.8" velocity="40"/>
  </joint>
  <link name="FL_hip">
    <collision>
      <origin rpy="0 1.5708 0" xyz="0 0 0"/>
      <geometry>
        <cylinder length="0.04" radius="0.04"/>
      </geometry>
    </collision>
    <inertial>
      <origin rpy="0 0 0" xyz="0 0.036 0"/>
      <mass value="0.54"/>
      <inertia ixx="0.000381" ixy="5.8e-05" ixz="4.5e-07" iyy="0.00056" iyz="9.5e-07" izz="0.000444"/>
    </inertial>
  </link>
  <joint name="FL_hip_rotor_fixed" type="fixed">
    <origin rpy="0 0 0" xyz="0 0.062 0"/>
    <parent link="FL_hip"/>
    <child link="FL_hip_rotor"/>
  </joint>
  <link name="FL_hip_rotor">
    <inertial>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <mass value="0.055"/>
      <inertia ixx="3.3e-05" ixy="0" ixz="0" iyy="6.3e-05" iyz="0" izz="3.3e-05"/>
    </inertial>
  </link>
  <joint name="FL_thigh_joint" type="revolute">
    <origin rpy="0 0 0" xyz="0 0.062 0"/>
    <parent link="FL_hip"/>
    <child link="FL_thigh"/>
    <axis xyz="0 -1 0"/>
    <dynamics damping="0" friction="0"/>
    <limit effort="17" lower="-2.6" upper="1.2" velocity="40"/>
  </joint>
  <link name="FL_thigh">
    <collision>
      <origin rpy="0 0 0" xyz="0 0 -0.1045"/>
      <geometry>
        <box size="0.022 0.034 0.209"/>
      </geometry>
    </collision>
    <inertial>
      <origin rpy="0 0 0" xyz="0 0.016 -0.02"/>
      <mass value="0.634"/>
      <inertia ixx="0.00198300735" ixy="0.000244999721" ixz="1.2115275e-05" iyy="0.00210300001" iyz="1.53357548e-06" izz="0.000514562376"/>
    </inertial>
  </link>
  <joint name="FL_knee_rotor_fixed" type="fixed">
    <origin rpy="0 0 0" xyz="0 0 0"/>
    <parent link="FL_thigh"/>
    <child link="FL_knee_rotor"/>
  </joint>
  <link name="FL_knee_rotor">
    <inertial>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <mass value="0.055"/>
      <inertia ixx="3.3e-05" ixy="0" ixz="0" iyy="6.3e-05" iyz="0" izz="3.3e-05"/>
    </inertial>
  </link>
  <joint name="FL_calf_joint" type="revolute">
    <origin rpy="0 0 0" xyz="0 0 -0.209"/>
    <parent link="FL_thigh"/>
    <child link="FL_calf"/>
    <axis xyz="0 -1 0"/>
    <dynamics damping="0" friction="0"/>
    <limit effort="26" lower="0.5" upper="2.7" velocity="40"/>
  </joint>
  <link name="FL_calf">
    <collision>
      <origin rpy="0 0 0" xyz="0 0 -0.088"/>
      <geometry>
        <box size="0.016 0.016 0.176"/>
      </geometry>
    </collision>
    <inertial>
      <origin rpy="0 0 0" xyz="0 0 -0.061"/>
      <mass value="0.064"/>
      <inertia ixx="0.000245" ixy="0" ixz="0" iyy="0.000248" iyz="0" izz="6e-06"/>
    </inertial>
  </link>
  <joint name="FL_foot_fixed" type="fixed">
    <origin rpy="0 0 0" xyz="0 0 -0.195"/>
    <parent link="FL_calf"/>
    <child link="FL_foot"/>
  </joint>
  <link name="FL_foot">
    <collision>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <geometry>
        <sphere radius="0.019"/>
      </geometry>
    </collision>
  </link>
  <!-- ===================== RR leg ===================== -->
  <joint name="RR_abad_rotor_fixed" type="fixed">
    <origin rpy="0 0 0" xyz="-0.19 -0.049 0"/>
    <parent link="trunk"/>
    <child link="RR_abad_rotor"/>
  </joint>
  <link name="RR_abad_rotor">
    <inertial>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <mass value="0.055"/>
      <inertia ixx="6.3e-05" ixy="0" ixz="0" iyy="3.3e-05" iyz="0" izz="3.3e-05"/>
    </inertial>
  </link>
  <joint name="RR_hip_joint" type="revolute">
    <origin rpy="0 0 0" xyz="-0.19 -0.049 0"/>
    <parent link="trunk"/>
    <child link="RR_hip"/>
    <axis xyz="1 0 0"/>
    <dynamics damping="0" friction="0"/>
    <limit effort="17" lower="-0.8" upper="0.8" velocity="40"/>
  </joint>
  <link name="RR_hip">
    <collision>
      <origin rpy="0 1.5708 0" xyz="0 0 0"/>
      <geometry>
        <cylinder length="0.04" radius="0.04"/>
      </geometry>
    </collision>
    <inertial>
      <origin rpy="0 0 0" xyz="0 -0.036 0"/>
      <mass value="0.54"/>
      <inertia ixx="0.000381" ixy="-5.8e-05" ixz="4.5e-07" iyy="0.00056" iyz="-9.5e-07" izz="0.000444"/>
    </inertial>
  </link>
  <joint name="RR_hip_rotor_fixed" type="fixed">
    <origin rpy="0 0 0" xyz="0 -0.062 0"/>
    <parent link="RR_hip"/>
    <child link="RR_hip_rotor"/>
  </joint>
  <link name="RR_hip_rotor">
    <inertial>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <mass value="0.055"/>
      <inertia ixx="3.3e-05" ixy="0" ixz="0" iyy="6.3e-05" iyz="0" izz="3.3e-05"/>
    </inertial>
  </link>
  <joint name="RR_thigh_joint" type="revolute">
    <origin rpy="0 0 0" xyz="0 -0.062 0"/>
    <parent link="RR_hip"/>
    <child link="RR_thigh"/>
    <axis xyz="0 -1 0"/>
    <dynamics damping="0" friction="0"/>
    <limit effort="17" lower="-2.6" upper="1.2" velocity="40"/>
  </joint>
  <link name="RR_thigh">
    <collision>
      <origin rpy="0 0 0" xyz="0 0 -0.1045"/>
      <geometry>
        <box size="0.022 0.034 0.209"/>
      </geometry>
    </collision>
    <inertial>
      <origin rpy="0 0 0" xyz="0 -0.016 -0.02"/>
      <mass value="0.634"/>
      <inertia ixx="0.00198300735" ixy="-0.000244999721" ixz="1.2115275e-05" iyy="0.00210300001" iyz="-1.53357548e-06" izz="0.000514562376"/>
    </inertial>
  </link>
  <joint name="RR_knee_rotor_fixed" type="fixed">
    <origin rpy="0 0 0" xyz="0 0 0"/>
    <parent link="RR_thigh"/>
    <child link="RR_knee_rotor"/>
  </joint>
  <link name="RR_knee_rotor">
    <inertial>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <mass value="0.055"/>
      <inertia ixx="3.3e-05" ixy="0" ixz="0" iyy="6.3e-05" iyz="0" izz="3.3e-05"/>
    </inertial>
  </link>
  <joint name="RR_calf_joint" type="revolute">
    <origin rpy="0 0 0" xyz="0 0 -0.209"/>
    <parent link="RR_thigh"/>
    <child link="RR_calf"/>
    <axis xyz="0 -1 0"/>
    <dynamics damping="0" friction="0"/>
    <limit effort="26" lower="0.5" upper="2.7" velocity="40"/>
  </joint>
  <link name="RR_calf">
    <collision>
      <origin rpy="0 0 0" xyz="0 0 -0.088"/>
      <geometry>
        <box size="0.016 0.016 0.176"/>
      </geometry>
    </collision>
    <inertial>
      <origin rpy="0 0 0" xyz="0 0 -0.061"/>
      <mass value="0.064"/>
      <inertia ixx="0.000245" ixy="0" ixz="0" iyy="0.000248" iyz="0" izz="6e-06"/>
    </inertial>
  </link>
  <joint name="RR_foot_fixed" type="fixed">
    <origin rpy="0 0 0" xyz="0 0 -0.195"/>
    <parent link="RR_calf"/>
    <child link="RR_foot"/>
  </joint>
  <link name="RR_foot">
    <collision>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <geometry>
        <sphere radius="0.019"/>
      </geometry>
    </collision>
  </link>
  <!-- ===================== RL leg ===================== -->
  <joint name="RL_abad_rotor_fixed" type="fixed">
    <origin rpy="0 0 0" xyz="-0.19 0.049 0"/>
    <parent link="trunk"/>
    <child link="RL_abad_rotor"/>
  </joint>
  <link name="RL_abad_rotor">
    <inertial>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <mass value="0.055"/>
      <inertia ixx="6.3e-05" ixy="0" ixz="0" iyy="3.3e-05" iyz="0" izz="3.3e-05"/>
    </inertial>
  </link>
  <joint name="RL_hip_joint" type="revolute">
    <origin rpy="0 0 0" xyz="-0.19 0.049 0"/>
    <parent link="trunk"/>
    <child link="RL_hip"/>
    <axis xyz="1 0 0"/>
    <dynamics damping="0" friction="0"/>
    <limit effort="17" lower="-0.8" upper="0.8" velocity="40"/>
  </joint>
  <link name="RL_hip">
    <collision>
      <origin rpy="0 1.5708 0" xyz="0 0 0"/>
      <geometry>
        <cylinder length="0.04" radius="0.04"/>
      </geometry>
    </collision>
    <inertial>
      <origin rpy="0 0 0" xyz="0 0.036 0"/>
      <mass value="0.54"/>
      <inertia ixx="0.000381" ixy="5.8e-05" ixz="4.5e-07" iyy="0.00056" iyz="9.5e-07" izz="0.000444"/>
    </inertial>
  </link>
  <joint name="RL_hip_rotor_fixed" type="fixed">
    <origin rpy="0 0 0" xyz="0 0.062 0"/>
    <parent link="RL_hip"/>
    <child link="RL_hip_rotor"/>
  </joint>
  <link name="RL_hip_rotor">
    <inertial>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <mass value="0.055"/>
      <inertia ixx="3.3e-05" ixy="0" ixz="0" iyy="6.3e-05" iyz="0" izz="3.3e-05"/>
    </inertial>
  </link>
  <joint name="RL_thigh_joint" type="revolute">
    <origin rpy="0 0 0" xyz="0 0.062 0"/>
    <parent link="RL_hip"/>
    <child link="RL_thigh"/>
    <axis xyz="0 -1 0"/>
    <dynamics damping="0" friction="0"/>
    <limit effort="17" lower="-2.6" upper="1.2" velocity="40"/>
  </joint>
  <link name="RL_thigh">
    <collision>
      <origin rpy="0 0 0" xyz="0 0 -0.1045"/>
      <geometry>
        <box size="0.022 0.034 0.209"/>
      </geometry>
    </collision>
    <inertial>
      <origin rpy="0 0 0" xyz="0 0.016 -0.02"/>
      <mass value="0.634"/>
      <inertia ixx="0.00198300735" ixy="0.000244999721" ixz="1.2115275e-05" iyy="0.00210300001" iyz="1.53357548e-06" izz="0.000514562376"/>
    </inertial>
  </link>
  <joint name="RL_knee_rotor_fixed" type="fixed">
    <origin rpy="0 0 0" xyz="0 0 0"/>
    <parent link="RL_thigh"/>
    <child link="RL_knee_rotor"/>
  </joint>
  <link name="RL_knee_rotor">
    <inertial>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <mass value="0.055"/>
      <inertia ixx="3.3e-05" ixy="0" ixz="0" iyy="6.3e-05" iyz="0" izz="3.3e-05"/>
    </inertial>
  </link>
  <joint name="RL_calf_joint" type="revolute">
    <origin rpy="0 0 0" xyz="0 0 -0.209"/>
    <parent link="RL_thigh"/>
    <child link="RL_calf"/>
    <axis xyz="0 -1 0"/>
    <dynamics damping="0" friction="0"/>
    <limit effort="26" lower="0.5" upper="2.7" velocity="40"/>
  </joint>
  <link name="RL_calf">
    <collision>
      <origin rpy="0 0 0" xyz="0 0 -0.088"/>
      <geometry>
        <box size="0.016 0.016 0.176"/>
      </geometry>
    </collision>
    <inertial>
      <origin rpy="0 0 0" xyz="0 0 -0.061"/>
      <mass value="0.064"/>
      <inertia ixx="0.000245" ixy="0" ixz="0" iyy="0.000248" iyz="0" izz="6e-06"/>
    </inertial>
  </link>
  <joint name="RL_foot_fixed" type="fixed">
    <origin rpy="0 0 0" xyz="0 0 -0.195"/>
    <parent link="RL_calf"/>
    <child link="RL_foot"/>
  </joint>
  <link name="RL_foot">
    <collision>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <geometry>
        <sphere radius="0.019"/>
      </geometry>
    </collision>
  </link>
</robot>
