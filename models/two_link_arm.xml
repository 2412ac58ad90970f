<!--
  Two-link rigid robotic manipulator in a vertical plane.

  Reproduces: thesis section 5.4.2, dynamic equation (5.27) with the parameters of
  eq. (5.47) (M(q), C(q,qd)qd, G(q)) and the ACTUAL values of Table 5.1 (Feng et al. [5]).

  Units: SI throughout - length m, mass kg, inertia kg*m^2, angle rad, torque N*m,
  time s, gravity m/s^2.

  Provenance of every number (all from Table 5.1 unless stated):
    m1 = 0.5 kg    "Mass of the link 1"  -> point mass at distance l1 from joint 1
                                            (i.e. at joint 2), as implied by M(q) and
                                            G(q) of (5.47)
    m2 = 1.5 kg    "Mass of link 2"      -> point mass at distance l2 from joint 2
                                            (the tip), as implied by (5.47)
    l1 = 1 m       "Length of the first link"  -> position of body link2 in link1
    l2 = 0.85 m    "Length of the second link" -> position of the tip site / m2
    J1 = J2 = 5 kg*m^2  "Moment of inertia of the D.C. motor 1/2" (the extracted table
                   prints the unit as "kg - m"; kg*m^2 is the only unit consistent with
                   M(q)) -> joint armature, which adds J1 to M11 and J2 to M22 exactly
                   as in (5.47)
    g = 9.81 m/s^2 "Gravitational constant" -> option gravity along -z
    timestep 0.0005 s, RK4: bench defaults (the thesis used ODE4 at 0.005 s); the
                   simulation loop overrides both.
    diaginertia 1e-12 kg*m^2: not from the thesis; MuJoCo rejects an exactly zero
                   inertia, so the point masses get a negligible one (its effect on
                   M(q) is < 1e-12 relative).
    Visual sizes (capsule/sphere/cylinder radii, base plate): cosmetic only, not from
                   the thesis; all geoms are visual-only (contype=0 conaffinity=0) and
                   add no mass (explicit <inertial>, inertiafromgeom="false").

  Angle convention of (5.47): links lie along +x of their body frames, gravity is -z,
  hinge axes are 0 -1 0, so q1 is measured from the horizontal (+x) and a positive q1
  raises the arm against gravity; q2 is relative to link 1.  Then
    G = [(m1+m2) l1 g cos q1 + m2 l2 g cos(q1+q2), m2 l2 g cos(q1+q2)].
  No friction, no joint damping, no joint limits, no contacts.

  mjsmc.plants.two_link.build_model edits masses, lengths, armature, gravity, timestep
  and integrator through MjSpec; keep the element names below in sync with it. It also
  appends the disturbance tau_d(t) of section 5.4.2 [N*m] as force actuators tau_d1, tau_d2
  after tau1, tau2 (biastype="user", computed in C by mjsmc/native/forces.c kind 4 at every
  RK4 stage's time), so the controller commands only the first two actuators.
-->
<mujoco model="two_link_arm">
  <compiler angle="radian" inertiafromgeom="false" autolimits="true"/>

  <option gravity="0 0 -9.81" integrator="RK4" timestep="0.0005">
    <flag contact="disable"/>
  </option>

  <default>
    <geom contype="0" conaffinity="0" group="1"/>
    <joint type="hinge" axis="0 -1 0" limited="false" damping="0" frictionloss="0"/>
  </default>

  <worldbody>
    <!-- Base: static mounting plate behind the plane of motion, and motor 1's stator. -->
    <body name="base" pos="0 0 0">
      <geom name="base_plate" type="box" pos="0 0.16 0" size="0.15 0.02 0.15" rgba="0.3 0.3 0.3 1"/>
      <geom name="motor1" type="cylinder" fromto="0 0.14 0 0 0.03 0" size="0.08" rgba="0.2 0.2 0.6 1"/>
    </body>

    <body name="link1" pos="0 0 0">
      <joint name="q1" armature="5"/>
      <!-- m1 as a point mass at the end of link 1 (distance l1 from joint 1). -->
      <inertial pos="1 0 0" mass="0.5" diaginertia="1e-12 1e-12 1e-12"/>
      <geom name="link1_capsule" type="capsule" fromto="0 0 0 1 0 0" size="0.03" rgba="0.8 0.6 0.2 1"/>
      <geom name="mass1" type="sphere" pos="1 0 0" size="0.07" rgba="0.8 0.2 0.2 1"/>
      <!-- Motor 2's stator sits on the end of link 1, at joint 2. -->
      <geom name="motor2" type="cylinder" fromto="1 0.11 0 1 0.03 0" size="0.06" rgba="0.2 0.2 0.6 1"/>

      <body name="link2" pos="1 0 0">
        <joint name="q2" armature="5"/>
        <!-- m2 as a point mass at the tip (distance l2 from joint 2). -->
        <inertial pos="0.85 0 0" mass="1.5" diaginertia="1e-12 1e-12 1e-12"/>
        <geom name="link2_capsule" type="capsule" fromto="0 0 0 0.85 0 0" size="0.025" rgba="0.8 0.6 0.2 1"/>
        <geom name="mass2" type="sphere" pos="0.85 0 0" size="0.08" rgba="0.8 0.2 0.2 1"/>
        <site name="tip" pos="0.85 0 0" size="0.01"/>
      </body>
    </body>
  </worldbody>

  <actuator>
    <motor name="tau1" joint="q1" gear="1"/>
    <motor name="tau2" joint="q2" gear="1"/>
  </actuator>
</mujoco>
