<!-- A small tendon-driven finger for tgq's MJCF importer tests (tests/test_mjcf.py).
     It holds, on purpose:
     - an upstream joint (wrist) that the finger holds fixed, crossed by the flexor muscle;
     - two intersecting axes (mcp_flex, mcp_abd at one point), skew axes (mcp_abd to pip)
       and parallel axes (pip, dip);
     - a coupling: dip = 0.8 pip (joint equality constraint), both with a nonzero reference
       angle (ref), which MuJoCo measures joint equalities and rotations from;
     - a muscle with force="-1" (MuJoCo: F0 = scale / acc0) and one with an explicit force;
     - a geared fixed tendon (gear 3) driven by a pull-only motor;
     - a bidirectional motor (ctrlrange -2..2) on a joint, an antagonist pair for tgq;
     - a muscle that crosses only the wrist, which the finger must leave out. -->
<mujoco model="tgq-test-finger">
  <compiler angle="radian" autolimits="true"/>
  <option jacobian="dense"/>
  <worldbody>
    <body name="palm" pos="0 0 0.1">
      <joint name="wrist" type="hinge" axis="0 1 0" range="-0.8 0.8"/>
      <geom type="box" size="0.02 0.03 0.005" mass="0.1"/>
      <site name="flx_palm" pos="0 0 -0.012"/>
      <site name="ext_palm" pos="0 0 0.012"/>
      <site name="wr_palm" pos="0.015 0 -0.01"/>
      <body name="prox" pos="0.003 0.04 0">
        <joint name="mcp_flex" type="hinge" axis="-1 0 0" range="-0.2 1.5"/>
        <joint name="mcp_abd" type="hinge" axis="0 0.2 1" range="-0.4 0.4"/>
        <geom type="capsule" fromto="0 0 0 0 0.045 0" size="0.007" mass="0.02"/>
        <site name="flx_prox" pos="0 0.02 -0.009"/>
        <site name="ext_prox" pos="0 0.02 0.009"/>
        <body name="mid" pos="0.002 0.05 0.004">
          <joint name="pip" type="hinge" axis="-1 -0.1 -0.05" range="0 1.6" ref="0.1"/>
          <geom type="capsule" fromto="0 0 0 0 0.028 0" size="0.006" mass="0.01"/>
          <site name="flx_mid" pos="0 0.014 -0.008"/>
          <site name="ext_mid" pos="0 0.014 0.008"/>
          <body name="dist" pos="0 0.032 0">
            <joint name="dip" type="hinge" axis="-1 -0.1 -0.05" range="0 1.4" ref="0.05"/>
            <geom type="capsule" fromto="0 0 0 0 0.02 0" size="0.005" mass="0.005"/>
            <site name="flx_dist" pos="0 0.01 -0.007"/>
            <site name="ext_dist" pos="0 0.01 0.007"/>
            <site name="tip" pos="0.004 0.024 -0.005"/>
          </body>
        </body>
      </body>
    </body>
    <body name="forearm" pos="0 -0.2 0.1">
      <geom type="box" size="0.02 0.1 0.02" mass="1"/>
      <site name="flx_arm" pos="0 0 -0.015"/>
      <site name="ext_arm" pos="0 0 0.015"/>
      <site name="wr_arm" pos="0.015 0.05 -0.015"/>
    </body>
    <geom name="ball" type="sphere" pos="0 0.09 0.06" size="0.02" contype="0" conaffinity="0"/>
  </worldbody>
  <equality>
    <joint name="dip_follows_pip" joint1="dip" joint2="pip" polycoef="0 0.8 0 0 0"/>
  </equality>
  <tendon>
    <spatial name="flexor_t">
      <site site="flx_arm"/><site site="flx_palm"/><site site="flx_prox"/>
      <site site="flx_mid"/><site site="flx_dist"/>
    </spatial>
    <spatial name="extensor_t">
      <site site="ext_arm"/><site site="ext_palm"/><site site="ext_prox"/>
      <site site="ext_mid"/><site site="ext_dist"/>
    </spatial>
    <spatial name="wrist_t">
      <site site="wr_arm"/><site site="wr_palm"/>
    </spatial>
    <fixed name="geared_t">
      <joint joint="mcp_flex" coef="-0.01"/>
      <joint joint="pip" coef="-0.006"/>
    </fixed>
  </tendon>
  <actuator>
    <muscle name="FLX" tendon="flexor_t" force="-1" scale="200000"/>
    <muscle name="EXT" tendon="extensor_t" force="25" lengthrange="0.25 0.29"/>
    <muscle name="WR" tendon="wrist_t" force="40"/>
    <motor name="GEARED" tendon="geared_t" gear="3" ctrlrange="-10 0"/>
    <motor name="ABD" joint="mcp_abd" gear="0.5" ctrlrange="-2 2"/>
  </actuator>
</mujoco>
