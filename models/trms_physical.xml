<!--
  Twin rotor MIMO system (TRMS), variant "trms-physical": the same rig as a consistent
  rigid-body system.

  Reproduces: thesis section 4.3.2, the rig behind (4.26)-(4.28) with the parameters of
  Table 4.1, but with the rotor couplings from physics instead of the printed terms:
  the main and tail rotors are bodies spinning on hinges along their axes (inertias j_mr,
  j_tr), held at the speeds w_m(x6), w_t(x5) of (4.28) by an explicit motor torque, so the
  gyroscopic and reaction torques on the beam come from MuJoCo's rigid-body dynamics and the
  pitch centrifugal coefficient is the rigid body's (E-D)/2 = 0.023701 (printed: 0.0252).
  Thrusts F_v(w), F_h(w) of (4.28) act along the rotor axes (explicit, from the rotor joint
  speeds). How far it departs from variant "trms": docs/trms-model.md.

  Units: SI throughout - length m, mass kg, inertia kg*m^2, angle rad, time s, torque N*m,
  gravity m/s^2; motor inputs u_h, u_v and motor states x5, x6 in V; rotor speeds rad/s.

  Provenance of every number (Table 4.1 unless stated); as models/trms.xml, plus:
    main_rotor: thin disc, spin hinge about beam -z at (l_m, 0, 0), l_m = 0.236 m,
      spin inertia j_mr = 1.6543e-5 kg*m^2 (transverse j_mr/2). The spin direction (-z) is
      the one for which the rigid-body reaction and gyroscopic torques have the printed
      signs of (j_mr/T_mr)(u_v-x6) w_m' cos x2 and -j_mr w_m x4 sin x2.
    tail_rotor: thin disc, spin hinge about beam +y at (-l_t, 0, 0), l_t = 0.25 m, spin
      inertia j_tr = 2.65e-5 kg*m^2; +y gives the printed sign of (j_tr/T_tr)(u_h-x5) w_t'.
    rotor masses 1e-3 kg each (not from the thesis); the beam's mass, centre of mass and
      inertia below are reduced by the rotors' so that the total mass (1 kg), mass moments
      (0.0099, 0.0168) kg*m and pivot inertia diag(D, E, E) equal those of models/trms.xml.
    yaw/pitch joints, armatures, damping, actuators: as models/trms.xml.
  The thrusts and motor torques are native force actuators q_yaw, q_pitch, q_main, q_tail
  (computed in C at every RK4 stage); the controller commands only u_h, u_v.

  mjsmc.plants.trms.build_model edits these values through MjSpec; keep names in sync.
-->
<mujoco model="trms_physical">
  <compiler angle="radian" inertiafromgeom="false" autolimits="true"/>

  <option gravity="0 0 -9.81" integrator="RK4" timestep="0.001">
    <flag contact="disable"/>
  </option>

  <default>
    <geom contype="0" conaffinity="0" group="1"/>
    <joint type="hinge" limited="false" frictionloss="0"/>
  </default>

  <worldbody>
    <body name="base" pos="0 0 0">
      <geom name="base_plate" type="box" pos="0 0 -0.39" size="0.12 0.12 0.01" rgba="0.3 0.3 0.3 1"/>
      <geom name="tower" type="cylinder" fromto="0 0 -0.38 0 0 -0.03" size="0.015" rgba="0.5 0.5 0.5 1"/>
    </body>

    <body name="beam" pos="0 0 0">
      <joint name="yaw" axis="0 0 1" armature="0.0063306" damping="0.0054"/>
      <joint name="pitch" axis="0 -1 0" armature="0.060880909890109886" damping="0.0095"/>
      <inertial pos="0.009933867735470944 0 -0.016833667334669337" mass="0.998"
                fullinertia="0.0013021728887775553 0.048474942524048104 0.048762726635270544 0 -0.00016688897795591183 0"/>
      <geom name="beam_tube" type="capsule" fromto="-0.25 0 0 0.236 0 0" size="0.008" rgba="0.8 0.6 0.2 1"/>
      <geom name="pivot" type="sphere" size="0.02" rgba="0.4 0.4 0.4 1"/>
      <geom name="counterweight_arm" type="capsule" fromto="0 0 0 0 0 -0.2" size="0.005" rgba="0.6 0.6 0.6 1"/>
      <geom name="counterweight" type="cylinder" fromto="0 0 -0.17 0 0 -0.21" size="0.02" rgba="0.2 0.2 0.2 1"/>

      <body name="main_rotor_mount" pos="0.236 0 0">
        <geom name="main_motor" type="cylinder" fromto="0 0 -0.03 0 0 0.03" size="0.018" rgba="0.2 0.2 0.6 1"/>
        <body name="main_rotor">
          <joint name="main_spin" axis="0 0 -1"/>
          <inertial pos="0 0 0" mass="0.001" diaginertia="8.2715e-06 8.2715e-06 1.6543e-05"/>
          <geom name="main_disc" type="cylinder" pos="0 0 0.04" size="0.12 0.003" rgba="0.9 0.2 0.2 0.5"/>
          <geom name="main_blade" type="box" pos="0 0 0.045" size="0.12 0.012 0.002" rgba="0.5 0.1 0.1 1"/>
        </body>
      </body>
      <body name="tail_rotor_mount" pos="-0.25 0 0">
        <geom name="tail_motor" type="cylinder" fromto="0 -0.025 0 0 0.025 0" size="0.015" rgba="0.2 0.2 0.6 1"/>
        <body name="tail_rotor">
          <joint name="tail_spin" axis="0 1 0"/>
          <inertial pos="0 0 0" mass="0.001" diaginertia="1.325e-05 2.65e-05 1.325e-05"/>
          <geom name="tail_disc" type="cylinder" pos="0 0.035 0" zaxis="0 1 0" size="0.08 0.003" rgba="0.2 0.8 0.2 0.5"/>
          <geom name="tail_blade" type="box" pos="0 0.04 0" size="0.08 0.002 0.01" rgba="0.1 0.5 0.1 1"/>
        </body>
      </body>
    </body>
  </worldbody>

  <actuator>
    <!-- x5: tail motor (u_h), x6: main motor (u_v); gain 0: state filters only -->
    <general name="u_h" joint="yaw" dyntype="filter" dynprm="0.3842" gainprm="0" biastype="none"
             ctrllimited="true" ctrlrange="-0.653 0.699"/>
    <general name="u_v" joint="pitch" dyntype="filter" dynprm="1.432" gainprm="0" biastype="none"
             ctrllimited="true" ctrlrange="-1.219 1.222"/>
    <!-- the explicit forces, in C (mjsmc/native/forces.c kinds 5, 6): the thrusts l S_f F(w_r) on yaw
         (times cos x2) and pitch from the rotor joint speeds, and the motor torques that hold each
         rotor speed at w(x) of (4.28); zero gain, the force is the bias; biasprm = [kind,
         parameters..., joint / actuator ids], filled by build_model -->
    <general name="q_yaw" joint="yaw" gainprm="0" biastype="user" biasprm="5 0.25 8.43318e-4 1 3 1"/>
    <general name="q_pitch" joint="pitch" gainprm="0" biastype="user" biasprm="5 0.236 8.43318e-4 0 2 -1"/>
    <general name="q_main" joint="main_spin" gainprm="0" biastype="user" biasprm="6 1.6543e-5 1.432 0.01 0 1"/>
    <general name="q_tail" joint="tail_spin" gainprm="0" biastype="user" biasprm="6 2.65e-5 0.3842 0.01 1 0"/>
  </actuator>
</mujoco>
