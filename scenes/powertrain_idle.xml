<!-- 6-DOF powertrain on three mounts (one HDM). Excitations:
     idle  - second-order torque pulsation at 900 rpm (30 Hz), 156 N m about the crank axis;
     road  - road shake at the mount bases, 0.5 mm at 12 Hz;
     tipin - a 150 N m crank-torque step at 0.1 s. -->
<mujoco model="powertrain_idle">
  <include file="../mjcf/mounts.xml"/>
  <option integrator="RK4" timestep="2e-4" gravity="0 0 -9.81"/>
  <include file="../mjcf/powertrain_6dof.xml"/>
  <custom>
    <text name="hdm:m1_hdm" data="wang2005"/>
    <text name="rubber:m1" data="mounts/example_m1.toml"/>
    <text name="rubber:m2" data="mounts/example_m2.toml"/>
    <text name="rubber:m3" data="mounts/example_m3.toml"/>
    <text name="drive:shaker" data="X=0 f=12 sign=1 servo_hz=100"/>
    <text name="force:crank_torque" data="amp=0 f=30"/>
    <text name="excitation:idle" data="crank_torque.amp=156 crank_torque.f=30"/>
    <text name="excitation:road" data="shaker.X=5e-4 shaker.f=12"/>
    <text name="excitation:tipin" data="crank_torque.amp=150 crank_torque.f=0 crank_torque.t0=0.1"/>
  </custom>
  <keyframe>
    <key name="equilibrium"/>
  </keyframe>
</mujoco>
