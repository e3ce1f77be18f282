<!--
  pih_gym 6-axis industrial arm (paper Table I). Kinematics, torque and velocity limits are the
  paper's; masses, inertias, armature and joint damping are estimates (see assets/README.md).
  Zero configuration: every link vertical. Joint axes: 1 z, 2 y, 3 y, 4 z, 5 y, 6 z.
  The peg, its pads and the tip site are added by pih_gym.sim.scene (they depend on the peg).
-->
<mujoco model="pih_arm">
  <compiler angle="radian" autolimits="true"/>

  <default>
    <default class="arm">
      <joint damping="0.5" frictionloss="0.05"/>
      <geom type="capsule" contype="0" conaffinity="0" group="2" rgba="0.92 0.92 0.90 1"/>
      <motor gear="1"/>
    </default>
  </default>

  <worldbody>
    <body name="base" pos="0 0 0">
      <geom class="arm" type="cylinder" size="0.08 0.1" pos="0 0 0.1" rgba="0.3 0.3 0.32 1"/>
      <body name="link1" pos="0 0 0.200">
        <joint name="joint1" class="arm" axis="0 0 1" range="-2.967 2.967" armature="1.27"/>
        <inertial pos="0 0 0.06" mass="4.0" diaginertia="0.020 0.020 0.012"/>
        <geom class="arm" size="0.065" fromto="0 0 0 0 0 0.13"/>
        <body name="link2" pos="0 0 0.130">
          <joint name="joint2" class="arm" axis="0 1 0" range="-1.745 2.356" armature="0.10"/>
          <inertial pos="0 0 0.17" mass="3.5" diaginertia="0.040 0.040 0.006"/>
          <geom class="arm" size="0.055" fromto="0 0 0 0 0 0.345"/>
          <body name="link3" pos="0 0 0.345">
            <joint name="joint3" class="arm" axis="0 1 0" range="-2.094 2.618" armature="0.49"/>
            <inertial pos="0 0 0.05" mass="2.0" diaginertia="0.006 0.006 0.003"/>
            <geom class="arm" size="0.05" fromto="0 0 0 0 0 0.10"/>
            <body name="link4" pos="0 0 0.100">
              <joint name="joint4" class="arm" axis="0 0 1" range="-3.142 3.142" armature="0.24"/>
              <inertial pos="0 0 0.12" mass="1.5" diaginertia="0.010 0.010 0.0015"/>
              <geom class="arm" size="0.04" fromto="0 0 0 0 0 0.24"/>
              <body name="link5" pos="0 0 0.240">
                <joint name="joint5" class="arm" axis="0 1 0" range="-2.094 2.094" armature="0.14"/>
                <inertial pos="0 0 0.03" mass="0.8" diaginertia="0.0012 0.0012 0.0006"/>
                <geom class="arm" size="0.035" fromto="0 0 0 0 0 0.08"/>
                <body name="link6" pos="0 0 0.080">
                  <joint name="joint6" class="arm" axis="0 0 1" range="-6.283 6.283" armature="0.05"/>
                  <inertial pos="0 0 0.005" mass="0.2" diaginertia="0.0001 0.0001 0.00015"/>
                  <geom class="arm" type="cylinder" size="0.032 0.005" pos="0 0 0.005"
                        rgba="0.25 0.25 0.28 1"/>
                  <!-- Tool: 6-axis F/T sensor (site ft_sensor at the flange face) and peg holder.
                       The sensor reads the wrench between link6 (parent) and this body. -->
                  <body name="tool" pos="0 0 0.010">
                    <site name="ft_sensor" size="0.004" rgba="1 0.2 0.2 1"/>
                    <inertial pos="0 0 0.025" mass="0.40" diaginertia="0.00025 0.00025 0.00022"/>
                    <geom class="arm" type="cylinder" size="0.035 0.015" pos="0 0 0.015"
                          rgba="0.15 0.15 0.15 1"/>
                    <geom class="arm" type="cylinder" size="0.022 0.015" pos="0 0 0.045"
                          rgba="0.55 0.55 0.6 1"/>
                  </body>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <keyframe>
    <!-- Peg vertical (tool z pointing down), tip 10 mm above a plate at z = 0.10 m, x = 0.45 m,
         for the default 60 mm peg. Solved by planar inverse kinematics. -->
    <key name="home" qpos="0 0.7475223530 1.7077328404 0 0.6863374601 0"/>
  </keyframe>

  <actuator>
    <motor name="motor1" class="arm" joint="joint1" ctrlrange="-68.5 68.5"/>
    <motor name="motor2" class="arm" joint="joint2" ctrlrange="-73.0 73.0"/>
    <motor name="motor3" class="arm" joint="joint3" ctrlrange="-27.5 27.5"/>
    <motor name="motor4" class="arm" joint="joint4" ctrlrange="-12.9 12.9"/>
    <motor name="motor5" class="arm" joint="joint5" ctrlrange="-11.0 11.0"/>
    <motor name="motor6" class="arm" joint="joint6" ctrlrange="-7.4 7.4"/>
  </actuator>

  <sensor>
    <force name="ft_force" site="ft_sensor"/>
    <torque name="ft_torque" site="ft_sensor"/>
  </sensor>
</mujoco>
