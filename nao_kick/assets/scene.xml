<mujoco model="nao_v5_kick_scene">
  <!-- The kick scene: the NAO V5 (nao_v5.xml, the only description of the robot), an SPL field patch and
       the SPL ball. Friction: feet-turf 0.7 (SPL teams' sole friction); ball-turf 0.4 sliding and a rolling
       friction of 0.0025 m, which decelerates a rolling solid 44 g, 100 mm ball by
       g * 0.0025 / (0.05 * 1.4) = 0.35 m/s^2 (teams measure 0.3-0.4 m/s^2 on carpet). -->
  <include file="nao_v5.xml"/>

  <visual>
    <headlight diffuse="0.6 0.6 0.6" ambient="0.3 0.3 0.3" specular="0 0 0"/>
    <global offwidth="640" offheight="480"/>
  </visual>

  <asset>
    <texture name="turf" type="2d" builtin="checker" rgb1="0.18 0.45 0.18" rgb2="0.2 0.5 0.2" width="300" height="300"/>
    <material name="turf" texture="turf" texrepeat="10 10" reflectance="0"/>
    <texture name="sky" type="skybox" builtin="gradient" rgb1="0.7 0.8 0.9" rgb2="0.2 0.3 0.4" width="256" height="256"/>
  </asset>

  <worldbody>
    <light name="sun" pos="0 0 3" dir="0 0 -1" directional="true"/>
    <geom name="floor" type="plane" size="5.2 3.7 0.05" material="turf" contype="1" conaffinity="2"
          condim="3" friction="0.7 0.005 0.0001"/>
    <camera name="side" mode="targetbody" target="torso" pos="0.35 -1.0 0.45"/>
    <camera name="front" mode="targetbody" target="torso" pos="1.0 0.0 0.35"/>
    <body name="ball" pos="0.2 -0.055 0.05">
      <freejoint name="ball"/>
      <inertial pos="0 0 0" mass="0.044" diaginertia="4.4e-5 4.4e-5 4.4e-5"/>
      <geom name="ball" type="sphere" size="0.05" contype="1" conaffinity="3" condim="6" priority="1"
            friction="0.4 0.005 0.0025" solref="0.005 0.4" rgba="1 1 1 1"/>
    </body>
  </worldbody>

  <sensor>
    <framequat name="imu_quat" objtype="site" objname="ImuTorsoGyrometer_frame"/>
    <gyro name="imu_gyro" site="ImuTorsoGyrometer_frame"/>
    <accelerometer name="imu_accel" site="ImuTorsoAccelerometer_frame"/>
  </sensor>

  <keyframe>
    <!-- Both feet flat at hip width, knees bent (HipPitch -0.45, KneePitch 0.9, AnklePitch -0.45), arms
         down; the mid-point of the soles at the origin. ctrl = the same joint targets (23 servos). -->
    <key name="stand"
         qpos="0.0012614 0 0.3129 1 0 0 0
               0 0 1.45 0.15 -1.2 -0.45 0 1.45 -0.15 1.2 0.45 0
               0 0 -0.45 0.9 -0.45 0 0 0 -0.45 0.9 -0.45 0
               0.2 -0.055 0.05 1 0 0 0"
         ctrl="0 0 1.45 0.15 -1.2 -0.45 0 1.45 -0.15 1.2 0.45 0
               0 0 -0.45 0.9 -0.45 0 0 -0.45 0.9 -0.45 0"/>
  </keyframe>
</mujoco>
