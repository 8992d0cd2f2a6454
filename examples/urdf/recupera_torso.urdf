<?xml version='1.0' encoding='utf-8'?>
<robot name="recupera-reha-torso">
  <!-- recupera-reha-torso: the open tree of a parallel mechanism, written by seapkm export-urdf; the loops are closed by the closures file (docs/formats.md) -->
  <link name="base"/>
  <link name="leg1_b1">
    <inertial>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
      <mass value="0.04"/>
      <inertia ixx="1.5000000000000002e-05" ixy="0.0" ixz="0.0" iyy="1.5e-05" iyz="0.0" izz="1.5000000000000002e-05"/>
    </inertial>
  </link>
  <link name="leg1_b2">
    <inertial>
      <origin xyz="0.01747067744714272 -0.08828802540287045 0.0" rpy="0.0 -0.0 0.0"/>
      <mass value="0.6"/>
      <inertia ixx="0.0016342908024280177" ixy="0.00029466538616097543" ixz="0.0" iyy="0.00020350919757198207" iyz="0.0" izz="0.0016926"/>
    </inertial>
  </link>
  <link name="leg1_b3">
    <inertial>
      <origin xyz="0.0 0.0 0.2088363162129016" rpy="0.0 -0.0 0.0"/>
      <mass value="0.25"/>
      <inertia ixx="0.0005373333333333333" ixy="0.0" ixz="0.0" iyy="0.0005373333333333333" iyz="0.0" izz="7.999999999999986e-06"/>
    </inertial>
    <visual>
      <geometry>
        <cylinder radius="0.0047" length="0.2888363162129016"/>
      </geometry>
      <origin xyz="0.0 0.0 0.1444181581064508" rpy="0.0 -0.0 0.0"/>
    </visual>
  </link>
  <link name="leg1_b4"/>
  <link name="leg1_b5"/>
  <link name="leg1_b6"/>
  <link name="leg2_b1">
    <inertial>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
      <mass value="0.04"/>
      <inertia ixx="1.5000000000000004e-05" ixy="0.0" ixz="0.0" iyy="1.5000000000000007e-05" iyz="0.0" izz="1.5000000000000004e-05"/>
    </inertial>
  </link>
  <link name="leg2_b2">
    <inertial>
      <origin xyz="-0.017470677447142716 -0.08828802540287044 0.0" rpy="0.0 -0.0 0.0"/>
      <mass value="0.6"/>
      <inertia ixx="0.0016342908024280175" ixy="-0.0002946653861609753" ixz="0.0" iyy="0.00020350919757198185" iyz="0.0" izz="0.0016925999999999998"/>
    </inertial>
  </link>
  <link name="leg2_b3">
    <inertial>
      <origin xyz="0.0 0.0 0.20883631621290163" rpy="0.0 -0.0 0.0"/>
      <mass value="0.25"/>
      <inertia ixx="0.0005373333333333333" ixy="0.0" ixz="0.0" iyy="0.0005373333333333333" iyz="0.0" izz="7.99999999999995e-06"/>
    </inertial>
    <visual>
      <geometry>
        <cylinder radius="0.0047" length="0.2888363162129016"/>
      </geometry>
      <origin xyz="0.0 0.0 0.1444181581064508" rpy="0.0 -0.0 0.0"/>
    </visual>
  </link>
  <link name="leg2_b4"/>
  <link name="leg2_b5"/>
  <link name="leg2_b6"/>
  <link name="leg3_b1">
    <inertial>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
      <mass value="0.04"/>
      <inertia ixx="1.4999999999999999e-05" ixy="0.0" ixz="0.0" iyy="1.5e-05" iyz="0.0" izz="1.5000000000000002e-05"/>
    </inertial>
  </link>
  <link name="leg3_b2">
    <inertial>
      <origin xyz="0.008497262459879607 0.08959797168847028 0.0" rpy="0.0 -0.0 0.0"/>
      <mass value="0.6"/>
      <inertia ixx="0.0016788064631588254" ixy="-0.0001454436566146636" ixz="0.0" iyy="0.00015899353684117415" iyz="0.0" izz="0.0016926000000000003"/>
    </inertial>
  </link>
  <link name="leg3_b3">
    <inertial>
      <origin xyz="0.0 0.0 0.2088363162129016" rpy="0.0 -0.0 0.0"/>
      <mass value="0.25"/>
      <inertia ixx="0.0005373333333333333" ixy="0.0" ixz="0.0" iyy="0.0005373333333333335" iyz="0.0" izz="7.99999999999997e-06"/>
    </inertial>
    <visual>
      <geometry>
        <cylinder radius="0.0047" length="0.2888363162129016"/>
      </geometry>
      <origin xyz="0.0 0.0 0.1444181581064508" rpy="0.0 -0.0 0.0"/>
    </visual>
  </link>
  <link name="leg3_b4"/>
  <link name="leg3_b5"/>
  <link name="leg3_b6"/>
  <link name="leg4_b1">
    <inertial>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
      <mass value="0.04"/>
      <inertia ixx="1.4999999999999999e-05" ixy="0.0" ixz="0.0" iyy="1.5e-05" iyz="0.0" izz="1.5000000000000002e-05"/>
    </inertial>
  </link>
  <link name="leg4_b2">
    <inertial>
      <origin xyz="-0.0034469754532608895 -0.08993396666568543 0.0" rpy="0.0 -0.0 0.0"/>
      <mass value="0.6"/>
      <inertia ixx="0.0016903301667421696" ixy="-5.9221515010582975e-05" ixz="0.0" iyy="0.00014746983325783055" iyz="0.0" izz="0.0016925999999999998"/>
    </inertial>
  </link>
  <link name="leg4_b3">
    <inertial>
      <origin xyz="0.0 0.0 0.2088363162129016" rpy="0.0 -0.0 0.0"/>
      <mass value="0.25"/>
      <inertia ixx="0.0005373333333333333" ixy="0.0" ixz="0.0" iyy="0.0005373333333333333" iyz="0.0" izz="7.99999999999997e-06"/>
    </inertial>
    <visual>
      <geometry>
        <cylinder radius="0.0047" length="0.2888363162129016"/>
      </geometry>
      <origin xyz="0.0 0.0 0.1444181581064508" rpy="0.0 -0.0 0.0"/>
    </visual>
  </link>
  <link name="leg4_b4"/>
  <link name="leg4_b5"/>
  <link name="leg4_b6"/>
  <link name="leg5_b1">
    <inertial>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
      <mass value="0.04"/>
      <inertia ixx="1.4999999999999999e-05" ixy="0.0" ixz="0.0" iyy="1.5e-05" iyz="0.0" izz="1.5e-05"/>
    </inertial>
  </link>
  <link name="leg5_b2">
    <inertial>
      <origin xyz="-0.0034469754532608916 0.08993396666568543 0.0" rpy="0.0 -0.0 0.0"/>
      <mass value="0.6"/>
      <inertia ixx="0.0016903301667421696" ixy="5.922151501058303e-05" ixz="0.0" iyy="0.00014746983325783044" iyz="0.0" izz="0.0016925999999999998"/>
    </inertial>
  </link>
  <link name="leg5_b3">
    <inertial>
      <origin xyz="0.0 0.0 0.20883631621290163" rpy="0.0 -0.0 0.0"/>
      <mass value="0.25"/>
      <inertia ixx="0.0005373333333333333" ixy="0.0" ixz="0.0" iyy="0.0005373333333333333" iyz="0.0" izz="7.999999999999939e-06"/>
    </inertial>
    <visual>
      <geometry>
        <cylinder radius="0.0047" length="0.2888363162129017"/>
      </geometry>
      <origin xyz="0.0 0.0 0.14441815810645084" rpy="0.0 -0.0 0.0"/>
    </visual>
  </link>
  <link name="leg5_b4"/>
  <link name="leg5_b5"/>
  <link name="leg5_b6"/>
  <link name="leg6_b1">
    <inertial>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
      <mass value="0.04"/>
      <inertia ixx="1.5000000000000002e-05" ixy="0.0" ixz="0.0" iyy="1.5e-05" iyz="0.0" izz="1.5000000000000002e-05"/>
    </inertial>
  </link>
  <link name="leg6_b2">
    <inertial>
      <origin xyz="-0.008497262459879609 0.08959797168847027 0.0" rpy="0.0 -0.0 0.0"/>
      <mass value="0.6"/>
      <inertia ixx="0.0016788064631588257" ixy="0.00014544365661466358" ixz="0.0" iyy="0.00015899353684117401" iyz="0.0" izz="0.0016926"/>
    </inertial>
  </link>
  <link name="leg6_b3">
    <inertial>
      <origin xyz="0.0 0.0 0.20883631621290163" rpy="0.0 -0.0 0.0"/>
      <mass value="0.25"/>
      <inertia ixx="0.0005373333333333333" ixy="0.0" ixz="0.0" iyy="0.0005373333333333335" iyz="0.0" izz="7.999999999999935e-06"/>
    </inertial>
    <visual>
      <geometry>
        <cylinder radius="0.0047" length="0.2888363162129017"/>
      </geometry>
      <origin xyz="0.0 0.0 0.14441815810645084" rpy="0.0 -0.0 0.0"/>
    </visual>
  </link>
  <link name="leg6_b4"/>
  <link name="leg6_b5"/>
  <link name="leg6_b6"/>
  <link name="platform">
    <inertial>
      <origin xyz="-0.03 0.0 0.15" rpy="0.0 -0.0 0.0"/>
      <mass value="12.0"/>
      <inertia ixx="0.22250000000000003" ixy="0.0" ixz="0.0" iyy="0.32000000000000006" iyz="0.0" izz="0.22250000000000003"/>
    </inertial>
    <visual>
      <geometry>
        <sphere radius="0.00939"/>
      </geometry>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
    </visual>
  </link>
  <link name="platform_leg1">
    <visual>
      <geometry>
        <cylinder radius="0.0047" length="0.11000000000000003"/>
      </geometry>
      <origin xyz="-0.037580642373049374 -0.04010126533504618 0.0021409898078202784" rpy="1.5318335275014123 -0.036436449170975375 -0.7515414690005594"/>
    </visual>
  </link>
  <link name="platform_leg2">
    <visual>
      <geometry>
        <cylinder radius="0.0047" length="0.11000000000000003"/>
      </geometry>
      <origin xyz="0.037580642373049374 -0.04010126533504618 0.00214098980782028" rpy="1.5318335275014123 0.036436449170975396 0.7515414690005594"/>
    </visual>
  </link>
  <link name="platform_leg3">
    <visual>
      <geometry>
        <cylinder radius="0.0047" length="0.11"/>
      </geometry>
      <origin xyz="0.05381972504473962 -0.011128942391415137 0.0021409898078202844" rpy="1.5318581413898278 -0.008043140342304323 1.3672016818852877"/>
    </visual>
  </link>
  <link name="platform_leg4">
    <visual>
      <geometry>
        <cylinder radius="0.0047" length="0.11"/>
      </geometry>
      <origin xyz="0.016983725801151577 0.052268242944967146 0.0021409898078202814" rpy="-1.5318562900212223 0.012638470098499556 -0.31367976520503144"/>
    </visual>
  </link>
  <link name="platform_leg5">
    <visual>
      <geometry>
        <cylinder radius="0.0047" length="0.11"/>
      </geometry>
      <origin xyz="-0.016983725801151567 0.05226824294496715 0.002140989807820277" rpy="-1.5318562900212223 -0.012638470098499525 0.3136797652050313"/>
    </visual>
  </link>
  <link name="platform_leg6">
    <visual>
      <geometry>
        <cylinder radius="0.0047" length="0.10999999999999999"/>
      </geometry>
      <origin xyz="-0.053819725044739614 -0.011128942391415137 0.0021409898078202792" rpy="-1.531858141389828 -0.008043140342304305 1.7743909717045057"/>
    </visual>
  </link>
  <joint name="leg1_j1" type="continuous">
    <parent link="base"/>
    <child link="leg1_b1"/>
    <origin xyz="0.029107636714486327 0.13694066410273278 0.0" rpy="-1.5707963267948966 -0.0 -0.8923001935658388"/>
    <axis xyz="0.0 0.0 1.0"/>
  </joint>
  <joint name="leg1_j2" type="continuous">
    <parent link="leg1_b1"/>
    <child link="leg1_b2"/>
    <origin xyz="0.0 0.0 0.0" rpy="1.5707963267948961 -1.3754374086318213 -1.3228040377407215"/>
    <axis xyz="0.0 0.0 1.0"/>
  </joint>
  <joint name="leg1_j3" type="prismatic">
    <parent link="leg1_b2"/>
    <child link="leg1_b3"/>
    <origin xyz="0.0 0.0 0.0" rpy="1.5707963267948966 0.6633668314471175 0.19535891816307532"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit effort="0.0" velocity="0.0" lower="-0.045" upper="0.045"/>
  </joint>
  <joint name="leg1_j4" type="continuous">
    <parent link="leg1_b3"/>
    <child link="leg1_b4"/>
    <origin xyz="0.0 0.0 0.2888363162129016" rpy="-1.5707963267948966 -0.24799228905417522 -0.9074294953477793"/>
    <axis xyz="0.0 0.0 1.0"/>
  </joint>
  <joint name="leg1_j5" type="continuous">
    <parent link="leg1_b4"/>
    <child link="leg1_b5"/>
    <origin xyz="0.0 0.0 0.0" rpy="1.5707963267948961 -1.3754374086318213 -1.3228040377407215"/>
    <axis xyz="0.0 0.0 1.0"/>
  </joint>
  <joint name="leg1_j6" type="continuous">
    <parent link="leg1_b5"/>
    <child link="leg1_b6"/>
    <origin xyz="0.0 0.0 0.0" rpy="1.5707963267948966 0.6633668314471175 0.19535891816307532"/>
    <axis xyz="0.0 0.0 1.0"/>
  </joint>
  <joint name="leg2_j1" type="continuous">
    <parent link="base"/>
    <child link="leg2_b1"/>
    <origin xyz="-0.02910763671448631 0.1369406641027328 0.0" rpy="1.5707963267948966 -0.0 0.892300193565839"/>
    <axis xyz="0.0 0.0 1.0"/>
  </joint>
  <joint name="leg2_j2" type="continuous">
    <parent link="leg2_b1"/>
    <child link="leg2_b2"/>
    <origin xyz="0.0 0.0 0.0" rpy="-1.5707963267948972 -1.3754374086318213 -1.3228040377407213"/>
    <axis xyz="0.0 0.0 1.0"/>
  </joint>
  <joint name="leg2_j3" type="prismatic">
    <parent link="leg2_b2"/>
    <child link="leg2_b3"/>
    <origin xyz="0.0 0.0 0.0" rpy="1.5707963267948966 -0.6633668314471174 -0.19535891816307535"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit effort="0.0" velocity="0.0" lower="-0.045" upper="0.045"/>
  </joint>
  <joint name="leg2_j4" type="continuous">
    <parent link="leg2_b3"/>
    <child link="leg2_b4"/>
    <origin xyz="0.0 0.0 0.2888363162129017" rpy="1.5707963267948966 0.24799228905417534 0.9074294953477794"/>
    <axis xyz="0.0 0.0 1.0"/>
  </joint>
  <joint name="leg2_j5" type="continuous">
    <parent link="leg2_b4"/>
    <child link="leg2_b5"/>
    <origin xyz="0.0 0.0 0.0" rpy="-1.5707963267948972 -1.3754374086318213 -1.3228040377407213"/>
    <axis xyz="0.0 0.0 1.0"/>
  </joint>
  <joint name="leg2_j6" type="continuous">
    <parent link="leg2_b5"/>
    <child link="leg2_b6"/>
    <origin xyz="0.0 0.0 0.0" rpy="1.5707963267948966 -0.6633668314471174 -0.19535891816307535"/>
    <axis xyz="0.0 0.0 1.0"/>
  </joint>
  <joint name="leg3_j1" type="continuous">
    <parent link="base"/>
    <child link="leg3_b1"/>
    <origin xyz="-0.13314791228132153 -0.043262379212492624 0.0" rpy="-1.5707963267948966 -0.0 1.2020949088273563"/>
    <axis xyz="0.0 0.0 1.0"/>
  </joint>
  <joint name="leg3_j2" type="continuous">
    <parent link="leg3_b1"/>
    <child link="leg3_b2"/>
    <origin xyz="0.0 0.0 0.0" rpy="1.5707963267948966 1.476241465894112 -1.3228040377407226"/>
    <axis xyz="0.0 0.0 1.0"/>
  </joint>
  <joint name="leg3_j3" type="prismatic">
    <parent link="leg3_b2"/>
    <child link="leg3_b3"/>
    <origin xyz="0.0 0.0 0.0" rpy="-1.5707963267948966 0.3583759418663509 -0.0945548609007845"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit effort="0.0" velocity="0.0" lower="-0.045" upper="0.045"/>
  </joint>
  <joint name="leg3_j4" type="continuous">
    <parent link="leg3_b3"/>
    <child link="leg3_b4"/>
    <origin xyz="0.0 0.0 0.2888363162129017" rpy="-1.5707963267948966 -0.2479922890541752 1.2124203849285458"/>
    <axis xyz="0.0 0.0 1.0"/>
  </joint>
  <joint name="leg3_j5" type="continuous">
    <parent link="leg3_b4"/>
    <child link="leg3_b5"/>
    <origin xyz="0.0 0.0 0.0" rpy="1.5707963267948966 1.476241465894112 -1.3228040377407226"/>
    <axis xyz="0.0 0.0 1.0"/>
  </joint>
  <joint name="leg3_j6" type="continuous">
    <parent link="leg3_b5"/>
    <child link="leg3_b6"/>
    <origin xyz="0.0 0.0 0.0" rpy="-1.5707963267948966 0.3583759418663509 -0.0945548609007845"/>
    <axis xyz="0.0 0.0 1.0"/>
  </joint>
  <joint name="leg4_j1" type="continuous">
    <parent link="base"/>
    <child link="leg4_b1"/>
    <origin xyz="-0.1040402755668352 -0.09367828489024016 0.0" rpy="-1.5707963267948966 -0.0 -0.15489735763075896"/>
    <axis xyz="0.0 0.0 1.0"/>
  </joint>
  <joint name="leg4_j2" type="continuous">
    <parent link="leg4_b1"/>
    <child link="leg4_b2"/>
    <origin xyz="0.0 0.0 0.0" rpy="-1.5707963267948966 -1.532487229902518 1.8187886158490718"/>
    <axis xyz="0.0 0.0 1.0"/>
  </joint>
  <joint name="leg4_j3" type="prismatic">
    <parent link="leg4_b2"/>
    <child link="leg4_b3"/>
    <origin xyz="0.0 0.0 0.0" rpy="1.5707963267948966 1.4110921400245062 -0.03830909689237883"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit effort="0.0" velocity="0.0" lower="-0.045" upper="0.045"/>
  </joint>
  <joint name="leg4_j4" type="continuous">
    <parent link="leg4_b3"/>
    <child link="leg4_b4"/>
    <origin xyz="0.0 0.0 0.2888363162129016" rpy="-1.5707963267948966 -0.24799228905417528 -0.1597041867703903"/>
    <axis xyz="0.0 0.0 1.0"/>
  </joint>
  <joint name="leg4_j5" type="continuous">
    <parent link="leg4_b4"/>
    <child link="leg4_b5"/>
    <origin xyz="0.0 0.0 0.0" rpy="-1.5707963267948966 -1.532487229902518 1.8187886158490718"/>
    <axis xyz="0.0 0.0 1.0"/>
  </joint>
  <joint name="leg4_j6" type="continuous">
    <parent link="leg4_b5"/>
    <child link="leg4_b6"/>
    <origin xyz="0.0 0.0 0.0" rpy="1.5707963267948966 1.4110921400245062 -0.03830909689237883"/>
    <axis xyz="0.0 0.0 1.0"/>
  </joint>
  <joint name="leg5_j1" type="continuous">
    <parent link="base"/>
    <child link="leg5_b1"/>
    <origin xyz="0.1040402755668352 -0.09367828489024015 0.0" rpy="1.5707963267948966 -0.0 0.15489735763075904"/>
    <axis xyz="0.0 0.0 1.0"/>
  </joint>
  <joint name="leg5_j2" type="continuous">
    <parent link="leg5_b1"/>
    <child link="leg5_b2"/>
    <origin xyz="0.0 0.0 0.0" rpy="-1.570796326794897 1.5324872299025178 -1.322804037740721"/>
    <axis xyz="0.0 0.0 1.0"/>
  </joint>
  <joint name="leg5_j3" type="prismatic">
    <parent link="leg5_b2"/>
    <child link="leg5_b3"/>
    <origin xyz="0.0 0.0 0.0" rpy="1.5707963267948966 -1.4110921400245062 -3.1032835566974146"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit effort="0.0" velocity="0.0" lower="-0.045" upper="0.045"/>
  </joint>
  <joint name="leg5_j4" type="continuous">
    <parent link="leg5_b3"/>
    <child link="leg5_b4"/>
    <origin xyz="0.0 0.0 0.2888363162129017" rpy="1.5707963267948966 0.24799228905417542 0.1597041867703904"/>
    <axis xyz="0.0 0.0 1.0"/>
  </joint>
  <joint name="leg5_j5" type="continuous">
    <parent link="leg5_b4"/>
    <child link="leg5_b5"/>
    <origin xyz="0.0 0.0 0.0" rpy="-1.570796326794897 1.5324872299025178 -1.322804037740721"/>
    <axis xyz="0.0 0.0 1.0"/>
  </joint>
  <joint name="leg5_j6" type="continuous">
    <parent link="leg5_b5"/>
    <child link="leg5_b6"/>
    <origin xyz="0.0 0.0 0.0" rpy="1.5707963267948966 -1.4110921400245062 -3.1032835566974146"/>
    <axis xyz="0.0 0.0 1.0"/>
  </joint>
  <joint name="leg6_j1" type="continuous">
    <parent link="base"/>
    <child link="leg6_b1"/>
    <origin xyz="0.1331479122813215 -0.04326237921249267 0.0" rpy="-1.5707963267948966 -0.0 1.9394977447624364"/>
    <axis xyz="0.0 0.0 1.0"/>
  </joint>
  <joint name="leg6_j2" type="continuous">
    <parent link="leg6_b1"/>
    <child link="leg6_b2"/>
    <origin xyz="0.0 0.0 0.0" rpy="-1.5707963267948963 1.476241465894112 1.8187886158490725"/>
    <axis xyz="0.0 0.0 1.0"/>
  </joint>
  <joint name="leg6_j3" type="prismatic">
    <parent link="leg6_b2"/>
    <child link="leg6_b3"/>
    <origin xyz="0.0 0.0 0.0" rpy="-1.5707963267948966 -0.35837594186635047 0.09455486090078447"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit effort="0.0" velocity="0.0" lower="-0.045" upper="0.045"/>
  </joint>
  <joint name="leg6_j4" type="continuous">
    <parent link="leg6_b3"/>
    <child link="leg6_b4"/>
    <origin xyz="0.0 0.0 0.2888363162129017" rpy="-1.5707963267948966 -0.2479922890541754 1.9291722686612471"/>
    <axis xyz="0.0 0.0 1.0"/>
  </joint>
  <joint name="leg6_j5" type="continuous">
    <parent link="leg6_b4"/>
    <child link="leg6_b5"/>
    <origin xyz="0.0 0.0 0.0" rpy="-1.5707963267948963 1.476241465894112 1.8187886158490725"/>
    <axis xyz="0.0 0.0 1.0"/>
  </joint>
  <joint name="leg6_j6" type="continuous">
    <parent link="leg6_b5"/>
    <child link="leg6_b6"/>
    <origin xyz="0.0 0.0 0.0" rpy="-1.5707963267948966 -0.35837594186635047 0.09455486090078447"/>
    <axis xyz="0.0 0.0 1.0"/>
  </joint>
  <joint name="platform_fixed" type="fixed">
    <parent link="leg1_b6"/>
    <child link="platform"/>
    <origin xyz="-0.07516128474609875 -0.08020253067009236 0.00428197961564053" rpy="-0.19462869770271002 -0.15467114414999678 0.0"/>
  </joint>
  <joint name="platform_leg1_fixed" type="fixed">
    <parent link="platform"/>
    <child link="platform_leg1"/>
    <origin xyz="0.07360436669947441 0.08174593080251337 0.0" rpy="0.1969202237478812 0.15172804171670964 0.03014546223291072"/>
  </joint>
  <joint name="platform_leg2_fixed" type="fixed">
    <parent link="platform"/>
    <child link="platform_leg2"/>
    <origin xyz="-0.07360436669947441 0.08174593080251337 0.0" rpy="0.19692022374788135 -0.1517280417167097 -0.030145462232910748"/>
  </joint>
  <joint name="platform_leg3_fixed" type="fixed">
    <parent link="platform"/>
    <child link="platform_leg3"/>
    <origin xyz="-0.10759623608071862 0.022870285989953526 0.0" rpy="-0.23281792414079436 0.08620210778908224 -0.02041190909994117"/>
  </joint>
  <joint name="platform_leg4_fixed" type="fixed">
    <parent link="platform"/>
    <child link="platform_leg4"/>
    <origin xyz="-0.03399186938124423 -0.1046162167924669 0.0" rpy="0.04024438403820632 0.24477141098408767 0.00975756379499203"/>
  </joint>
  <joint name="platform_leg5_fixed" type="fixed">
    <parent link="platform"/>
    <child link="platform_leg5"/>
    <origin xyz="0.0339918693812442 -0.1046162167924669 0.0" rpy="0.04024438403820637 -0.24477141098408783 -0.009757563794992048"/>
  </joint>
  <joint name="platform_leg6_fixed" type="fixed">
    <parent link="platform"/>
    <child link="platform_leg6"/>
    <origin xyz="0.10759623608071861 0.02287028598995353 0.0" rpy="-0.23281792414079455 -0.0862021077890822 0.020411909099941176"/>
  </joint>
</robot>
