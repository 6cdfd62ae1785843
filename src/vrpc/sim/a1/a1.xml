<!--
  Unitree A1, written for vrpc from Unitree's published numbers. Not a copy of any model file.

  Source of the numbers: Unitree's a1_description URDF in github.com/unitreerobotics/unitree_ros
  (robots/a1_description/urdf/a1.urdf, xacro/const.xacro), and the A1 spec sheet:
    trunk     4.713 kg, CoM (0.012731, 0.002186, 0.000515) m, inertia diag (0.01683993, 0.056579028,
              0.064713601) kg m^2, collision box 0.267 x 0.194 x 0.114 m
    hip       0.696 kg, abduction axes at (+-0.1805, +-0.047, 0) m, cylinder r = 0.046 m, l = 0.04 m
    thigh     1.013 kg, lateral offset 0.0838 m, length 0.2 m, box 0.2 x 0.0245 x 0.034 m
    calf      0.166 kg, length 0.2 m, box 0.2 x 0.016 x 0.016 m
    foot      0.06 kg sphere, r = 0.02 m
    joints    hip +-0.802851 rad, thigh -1.0472 ... 4.18879 rad, calf -2.69653 ... -0.916298 rad
    motors    33.5 N m peak torque, 21 rad/s
  Products of inertia smaller than 1e-4 kg m^2 are dropped. Joint armature 0.01 kg m^2 is this
  project's estimate of the reflected rotor inertia (rotor ~1.1e-4 kg m^2 x gear ratio 9.1^2).

  Leg names follow Unitree (FL, RL, RR, FR); vrpc.control orders them LF, LH, RH, RF.
  Collision: robot geoms have contype 2, conaffinity 1: they collide with the world's default
  geoms (contype 1, conaffinity 1) but not with each other.
-->
<mujoco model="vrpc_a1">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.002" integrator="implicitfast"/>

  <default>
    <default class="a1">
      <joint damping="0.1" armature="0.01" frictionloss="0.0"/>
      <motor ctrlrange="-33.5 33.5"/>
      <geom contype="2" conaffinity="1" condim="3" friction="0.8 0.02 0.01"/>
      <default class="abduction">
        <joint axis="1 0 0" range="-0.802851 0.802851"/>
      </default>
      <default class="hip">
        <joint axis="0 1 0" range="-1.0472 4.18879"/>
      </default>
      <default class="knee">
        <joint axis="0 1 0" range="-2.69653 -0.916298"/>
      </default>
      <default class="body_collision">
        <geom rgba="0.15 0.17 0.2 1"/>
      </default>
      <default class="foot">
        <geom type="sphere" size="0.02" friction="0.9 0.02 0.01" rgba="0.05 0.05 0.05 1"/>
      </default>
    </default>
  </default>

  <worldbody>
    <body name="trunk" pos="0 0 0.3" childclass="a1">
      <freejoint name="root"/>
      <inertial pos="0.012731 0.002186 0.000515" mass="4.713" diaginertia="0.01683993 0.056579028 0.064713601"/>
      <geom name="trunk" type="box" size="0.1335 0.097 0.057" class="body_collision"/>
      <site name="imu" pos="0 0 0" size="0.01"/>
      <camera name="head_camera" pos="0.28 0 0.04" xyaxes="0 -1 0 0 0 1" fovy="70"/>
      <body name="FL_hip" pos="0.1805 0.047 0">
        <inertial pos="-0.003311 0.000635 3.1e-05" mass="0.696" diaginertia="0.000469246 0.00080749 0.000552929"/>
        <joint name="FL_hip_joint" class="abduction"/>
        <geom name="FL_hip" type="cylinder" size="0.046" fromto="0 -0.02 0 0 0.02 0" class="body_collision"/>
        <body name="FL_thigh" pos="0 0.0838 0">
          <inertial pos="-0.003237 -0.022327 -0.027326" mass="1.013" fullinertia="0.005529065 0.005139339 0.001367788 0 0.000343869 0"/>
          <joint name="FL_thigh_joint" class="hip"/>
          <geom name="FL_thigh" type="box" size="0.017 0.01225 0.1" pos="0 0 -0.1" class="body_collision"/>
          <body name="FL_calf" pos="0 0 -0.2">
            <inertial pos="0.006435 0 -0.107388" mass="0.166" fullinertia="0.002997972 0.003014022 3.2426e-05 0 -0.000141163 0"/>
            <joint name="FL_calf_joint" class="knee"/>
            <geom name="FL_calf" type="box" size="0.008 0.008 0.09" pos="0 0 -0.09" class="body_collision"/>
            <body name="FL_foot" pos="0 0 -0.2">
              <inertial pos="0 0 0" mass="0.06" diaginertia="9.6e-06 9.6e-06 9.6e-06"/>
              <geom name="FL_foot" class="foot"/>
              <site name="FL_foot" size="0.025" rgba="1 0.4 0.1 0.3"/>
            </body>
          </body>
        </body>
      </body>
      <body name="RL_hip" pos="-0.1805 0.047 0">
        <inertial pos="0.003311 0.000635 3.1e-05" mass="0.696" diaginertia="0.000469246 0.00080749 0.000552929"/>
        <joint name="RL_hip_joint" class="abduction"/>
        <geom name="RL_hip" type="cylinder" size="0.046" fromto="0 -0.02 0 0 0.02 0" class="body_collision"/>
        <body name="RL_thigh" pos="0 0.0838 0">
          <inertial pos="-0.003237 -0.022327 -0.027326" mass="1.013" fullinertia="0.005529065 0.005139339 0.001367788 0 0.000343869 0"/>
          <joint name="RL_thigh_joint" class="hip"/>
          <geom name="RL_thigh" type="box" size="0.017 0.01225 0.1" pos="0 0 -0.1" class="body_collision"/>
          <body name="RL_calf" pos="0 0 -0.2">
            <inertial pos="0.006435 0 -0.107388" mass="0.166" fullinertia="0.002997972 0.003014022 3.2426e-05 0 -0.000141163 0"/>
            <joint name="RL_calf_joint" class="knee"/>
            <geom name="RL_calf" type="box" size="0.008 0.008 0.09" pos="0 0 -0.09" class="body_collision"/>
            <body name="RL_foot" pos="0 0 -0.2">
              <inertial pos="0 0 0" mass="0.06" diaginertia="9.6e-06 9.6e-06 9.6e-06"/>
              <geom name="RL_foot" class="foot"/>
              <site name="RL_foot" size="0.025" rgba="1 0.4 0.1 0.3"/>
            </body>
          </body>
        </body>
      </body>
      <body name="RR_hip" pos="-0.1805 -0.047 0">
        <inertial pos="0.003311 -0.000635 3.1e-05" mass="0.696" diaginertia="0.000469246 0.00080749 0.000552929"/>
        <joint name="RR_hip_joint" class="abduction"/>
        <geom name="RR_hip" type="cylinder" size="0.046" fromto="0 -0.02 0 0 0.02 0" class="body_collision"/>
        <body name="RR_thigh" pos="0 -0.0838 0">
          <inertial pos="-0.003237 0.022327 -0.027326" mass="1.013" fullinertia="0.005529065 0.005139339 0.001367788 0 0.000343869 0"/>
          <joint name="RR_thigh_joint" class="hip"/>
          <geom name="RR_thigh" type="box" size="0.017 0.01225 0.1" pos="0 0 -0.1" class="body_collision"/>
          <body name="RR_calf" pos="0 0 -0.2">
            <inertial pos="0.006435 0 -0.107388" mass="0.166" fullinertia="0.002997972 0.003014022 3.2426e-05 0 -0.000141163 0"/>
            <joint name="RR_calf_joint" class="knee"/>
            <geom name="RR_calf" type="box" size="0.008 0.008 0.09" pos="0 0 -0.09" class="body_collision"/>
            <body name="RR_foot" pos="0 0 -0.2">
              <inertial pos="0 0 0" mass="0.06" diaginertia="9.6e-06 9.6e-06 9.6e-06"/>
              <geom name="RR_foot" class="foot"/>
              <site name="RR_foot" size="0.025" rgba="1 0.4 0.1 0.3"/>
            </body>
          </body>
        </body>
      </body>
      <body name="FR_hip" pos="0.1805 -0.047 0">
        <inertial pos="-0.003311 -0.000635 3.1e-05" mass="0.696" diaginertia="0.000469246 0.00080749 0.000552929"/>
        <joint name="FR_hip_joint" class="abduction"/>
        <geom name="FR_hip" type="cylinder" size="0.046" fromto="0 -0.02 0 0 0.02 0" class="body_collision"/>
        <body name="FR_thigh" pos="0 -0.0838 0">
          <inertial pos="-0.003237 0.022327 -0.027326" mass="1.013" fullinertia="0.005529065 0.005139339 0.001367788 0 0.000343869 0"/>
          <joint name="FR_thigh_joint" class="hip"/>
          <geom name="FR_thigh" type="box" size="0.017 0.01225 0.1" pos="0 0 -0.1" class="body_collision"/>
          <body name="FR_calf" pos="0 0 -0.2">
            <inertial pos="0.006435 0 -0.107388" mass="0.166" fullinertia="0.002997972 0.003014022 3.2426e-05 0 -0.000141163 0"/>
            <joint name="FR_calf_joint" class="knee"/>
            <geom name="FR_calf" type="box" size="0.008 0.008 0.09" pos="0 0 -0.09" class="body_collision"/>
            <body name="FR_foot" pos="0 0 -0.2">
              <inertial pos="0 0 0" mass="0.06" diaginertia="9.6e-06 9.6e-06 9.6e-06"/>
              <geom name="FR_foot" class="foot"/>
              <site name="FR_foot" size="0.025" rgba="1 0.4 0.1 0.3"/>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <actuator>
    <motor class="a1" name="FL_hip" joint="FL_hip_joint"/>
    <motor class="a1" name="FL_thigh" joint="FL_thigh_joint"/>
    <motor class="a1" name="FL_calf" joint="FL_calf_joint"/>
    <motor class="a1" name="RL_hip" joint="RL_hip_joint"/>
    <motor class="a1" name="RL_thigh" joint="RL_thigh_joint"/>
    <motor class="a1" name="RL_calf" joint="RL_calf_joint"/>
    <motor class="a1" name="RR_hip" joint="RR_hip_joint"/>
    <motor class="a1" name="RR_thigh" joint="RR_thigh_joint"/>
    <motor class="a1" name="RR_calf" joint="RR_calf_joint"/>
    <motor class="a1" name="FR_hip" joint="FR_hip_joint"/>
    <motor class="a1" name="FR_thigh" joint="FR_thigh_joint"/>
    <motor class="a1" name="FR_calf" joint="FR_calf_joint"/>
  </actuator>

  <sensor>
    <framequat name="imu_quat" objtype="site" objname="imu"/>
    <gyro name="imu_gyro" site="imu"/>
    <accelerometer name="imu_acc" site="imu"/>
    <velocimeter name="imu_vel" site="imu"/>
    <touch name="FL_foot_touch" site="FL_foot"/>
    <touch name="RL_foot_touch" site="RL_foot"/>
    <touch name="RR_foot_touch" site="RR_foot"/>
    <touch name="FR_foot_touch" site="FR_foot"/>
    <!-- joint encoders, controller order (LF, LH, RH, RF) x (hip, thigh, calf) -->
    <jointpos name="FL_hip_pos" joint="FL_hip_joint"/>
    <jointpos name="FL_thigh_pos" joint="FL_thigh_joint"/>
    <jointpos name="FL_calf_pos" joint="FL_calf_joint"/>
    <jointpos name="RL_hip_pos" joint="RL_hip_joint"/>
    <jointpos name="RL_thigh_pos" joint="RL_thigh_joint"/>
    <jointpos name="RL_calf_pos" joint="RL_calf_joint"/>
    <jointpos name="RR_hip_pos" joint="RR_hip_joint"/>
    <jointpos name="RR_thigh_pos" joint="RR_thigh_joint"/>
    <jointpos name="RR_calf_pos" joint="RR_calf_joint"/>
    <jointpos name="FR_hip_pos" joint="FR_hip_joint"/>
    <jointpos name="FR_thigh_pos" joint="FR_thigh_joint"/>
    <jointpos name="FR_calf_pos" joint="FR_calf_joint"/>
    <jointvel name="FL_hip_vel" joint="FL_hip_joint"/>
    <jointvel name="FL_thigh_vel" joint="FL_thigh_joint"/>
    <jointvel name="FL_calf_vel" joint="FL_calf_joint"/>
    <jointvel name="RL_hip_vel" joint="RL_hip_joint"/>
    <jointvel name="RL_thigh_vel" joint="RL_thigh_joint"/>
    <jointvel name="RL_calf_vel" joint="RL_calf_joint"/>
    <jointvel name="RR_hip_vel" joint="RR_hip_joint"/>
    <jointvel name="RR_thigh_vel" joint="RR_thigh_joint"/>
    <jointvel name="RR_calf_vel" joint="RR_calf_joint"/>
    <jointvel name="FR_hip_vel" joint="FR_hip_joint"/>
    <jointvel name="FR_thigh_vel" joint="FR_thigh_joint"/>
    <jointvel name="FR_calf_vel" joint="FR_calf_joint"/>
  </sensor>
</mujoco>
