<!-- Quarter powertrain on the default HDM. Excitations: 'road' (base motion, 0.2 mm at 12 Hz),
     'engine' (100 N at 30 Hz on the mass). Transmissibility: hdm_mj.mj.transmissibility. -->
<mujoco model="quarter_powertrain">
  <include file="../mjcf/mounts.xml"/>
  <option integrator="RK4" timestep="2e-4" gravity="0 0 -9.81"/>
  <include file="../mjcf/powertrain_quarter.xml"/>
  <custom>
    <text name="hdm:mount" data="wang2005"/>
    <text name="drive:shaker" data="X=0 f=12 sign=1 servo_hz=100"/>
    <text name="force:engine" data="amp=0 f=30"/>
    <text name="excitation:road" data="shaker.X=2e-4 shaker.f=12"/>
    <text name="excitation:engine" data="engine.amp=100 engine.f=30"/>
  </custom>
  <keyframe>
    <key name="equilibrium"/>
  </keyframe>
</mujoco>
