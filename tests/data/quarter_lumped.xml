<!-- Quarter powertrain on the lumped test mount (a parameter file given relative to this scene). -->
<mujoco model="quarter_lumped">
  <include file="../../mjcf/mounts.xml"/>
  <option integrator="RK4" timestep="1e-3" gravity="0 0 -9.81"/>
  <worldbody>
    <body name="base">
      <joint name="base_z" type="slide" axis="0 0 1"/>
      <geom type="box" size="0.2 0.2 0.02" pos="0 0 -0.02" mass="1e5"/>
      <site name="mount_base"/>
    </body>
    <body name="powertrain" pos="0 0 0.1">
      <joint name="pt_z" type="slide" axis="0 0 1"/>
      <geom type="box" size="0.2 0.15 0.12" pos="0 0 0.12" mass="81.54943934760448"/>
      <site name="mount_top" pos="0 0 -0.1"/>
    </body>
  </worldbody>
  <actuator>
    <general name="mount" class="hdm" site="mount_top" refsite="mount_base" gear="0 0 -1 0 0 0" actdim="3"/>
    <general name="shaker" class="drive" joint="base_z"/>
    <general name="engine" class="force" joint="pt_z"/>
  </actuator>
  <custom>
    <text name="hdm:mount" data="lumped_notes.toml"/>
    <text name="drive:shaker" data="X=5e-4 f=9 sign=1 servo_hz=100"/>
    <text name="force:engine" data="amp=50 f=23"/>
  </custom>
</mujoco>
