<!-- Component test rig with the default mount: static and harmonic tests (hdm_mj.mj.rigtest). -->
<mujoco model="rig">
  <include file="../mjcf/mounts.xml"/>
  <option integrator="RK4" timestep="1e-4" gravity="0 0 -9.81"/>
  <include file="../mjcf/rig.xml"/>
  <custom>
    <text name="hdm:mount" data="wang2005"/>
    <text name="drive:ram_drive" data="X=1e-3 f=10 sign=-1 servo_hz=100"/>
  </custom>
</mujoco>
