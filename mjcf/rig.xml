<!-- The component test rig: a fixed base, a heavy ram on a vertical slide joint driven by a
     prescribed-motion actuator, one HDM between them (compression = ram moving down).
     The ram's 1e5 kg and 100 Hz servo keep the mount's reaction from disturbing the motion
     (error below 1e-8 m for a 1 kN force). -->
<mujoco>
  <worldbody>
    <body name="base">
      <geom name="base" type="box" size="0.12 0.12 0.02" pos="0 0 -0.08" rgba="0.4 0.4 0.45 1"/>
    </body>
    <body name="ram">
      <joint name="ram" type="slide" axis="0 0 1"/>
      <geom name="ram" type="cylinder" size="0.05 0.02" pos="0 0 0.04" mass="1e5" rgba="0.7 0.3 0.2 1"/>
    </body>
  </worldbody>
  <actuator>
    <general name="mount" class="hdm" joint="ram" gear="-1" actdim="8"/>
    <general name="ram_drive" class="drive" joint="ram"/>
  </actuator>
</mujoco>
