<!-- Default classes for hdm-mj actuators. Include from a scene: <include file="../mjcf/mounts.xml"/>.
     hdm:    a hydraulic mount; give actdim = the mount model's state count (8 for wang2005, 3 for a
             lumped mount) and a transmission whose length is the compression (joint gear -1, or
             site + refsite with gear "0 0 -1 0 0 0"). Declare its parameter set in <custom>:
             <text name="hdm:ACTUATOR" data="wang2005"/>.
     drive:  prescribed motion of a heavy body on a slide joint (rig ram, shaker table).
     force:  a harmonic or step force or torque (engine excitation).
     rubber_mount: a linear spring-damper along one local axis: name the three MOUNT_x/_y/_z and declare
             <text name="rubber:MOUNT" data="FILE.toml"/> (kind = "rubber"), or set biasprm="0 -k -c". -->
<mujoco>
  <default>
    <default class="hdm">
      <general dyntype="user" gaintype="fixed" gainprm="0" biastype="user" ctrllimited="false"/>
    </default>
    <default class="drive">
      <general gaintype="fixed" gainprm="0" biastype="user" ctrllimited="false"/>
    </default>
    <default class="force">
      <general gaintype="fixed" gainprm="0" biastype="user" ctrllimited="false"/>
    </default>
    <default class="rubber_mount">
      <general gaintype="fixed" gainprm="0" biastype="affine" ctrllimited="false"/>
    </default>
  </default>
</mujoco>
