<!--
  Single inverted pendulum on a cart (cart-pole), thesis section 3.4.2.

  Reproduces: Table 3.1 and the pole-angle dynamics (3.27) in their standard form (the printed
  parentheses of (3.27) are garbled; docs/thesis-notes.md 3-1):

    x1' = x2
    x2' = [g sin x1 - m l x2^2 cos x1 sin x1/(m_c + m)] / (l [4/3 - m cos^2 x1/(m_c + m)])
          + [cos x1/(m_c + m)] / (l [4/3 - m cos^2 x1/(m_c + m)]) u + Delta,   y = x1,

  which is what this cart-pole gives for the pole angle: the cart (m_c) on a frictionless
  slider, the uniform pole (m, half-length l) on a frictionless hinge, the force u on the cart.
  Delta = 7 sin(10 x1) + cos x2 is the force actuator "delta" on the pole, computed in C at
  every RK4 stage (mjsmc/native/forces.c kind 7; biasprm filled by
  mjsmc.plants.inverted_pendulum.build_model): the torque that changes x2' by exactly Delta and
  leaves the cart force free.

  Units: SI - m, kg, kg*m^2, rad, N (u), s, m/s^2.

  Provenance of every number:
    cart: slider "cart" along +x, mass m_c = 1 kg (Table 3.1); point inertia 1e-6 kg*m^2
      (it has no rotational freedom, so its inertia does not enter).
    pole: hinge "pole" about -y through the cart, so x1 > 0 tips the pole toward -x, the
      direction in which a positive force on the cart swings it back: this is the sign
      convention under which (3.27)'s input gain is +cos x1/(...); x1 = 0 is upright.
      mass m = 0.1 kg, uniform rod of length 2 l = 1 m (l = 0.5 m "effective length": the
      half-length, as the 4/3 of (3.27) implies), centre of mass at l above the hinge,
      inertia m (2l)^2/12 = 0.0083333 kg*m^2 about its centre (transverse), so
      4/3 m l^2 about the hinge as (3.27) has it; 1e-9 about its own axis.
    g = 9.8 m/s^2 (Table 3.1). timestep 1e-4 s RK4 (a default; the scenario sets it).
    actuator "force": motor on the slider, gear 1, unlimited (the thesis states no bound).
    actuator "delta": zero gain, biastype user: the perturbation above (not commanded).
    Visual geoms only (contype=0 conaffinity=0, inertiafromgeom="false"); no contact, no
    joint limits, no damping (the model has none).
-->
<mujoco model="inverted_pendulum">
  <compiler angle="radian" inertiafromgeom="false" autolimits="true"/>
  <option timestep="1e-4" integrator="RK4" gravity="0 0 -9.8"/>
  <default>
    <geom contype="0" conaffinity="0" group="1"/>
  </default>
  <worldbody>
    <geom name="rail" type="box" pos="0 0 -0.05" size="3 0.02 0.01" rgba="0.4 0.4 0.4 1"/>
    <body name="cart">
      <joint name="cart" type="slide" axis="1 0 0"/>
      <inertial pos="0 0 0" mass="1" diaginertia="1e-6 1e-6 1e-6"/>
      <geom name="cart_box" type="box" size="0.12 0.08 0.04" rgba="0.2 0.4 0.8 1"/>
      <body name="pole">
        <joint name="pole" type="hinge" axis="0 -1 0"/>
        <inertial pos="0 0 0.5" mass="0.1" diaginertia="0.00833333333333 0.00833333333333 1e-9"/>
        <geom name="pole_rod" type="capsule" fromto="0 0 0 0 0 1" size="0.012" rgba="0.9 0.5 0.1 1"/>
      </body>
    </body>
  </worldbody>
  <actuator>
    <motor name="force" joint="cart" gear="1"/>
    <general name="delta" joint="pole" gainprm="0" biastype="user" biasprm="7 1.1 1 0.05 0.0333333 7 10"/>
  </actuator>
</mujoco>
