/* mjsmc's native plant forces: MuJoCo's actuator-bias callback (mjcb_act_bias).
 *
 * MuJoCo calls mjcb_act_bias for every actuator with biastype="user", at every integrator
 * stage (each RK4 stage runs mj_forward), inside mujoco.batch as well (which accepts C
 * callbacks only). Each such actuator is a "force actuator" of zero gain whose bias is the
 * force; actuator_biasprm[0] says which force it is, the rest are its parameters, so batch
 * members compiled with different parameters stay independent and bit-identical to single runs.
 *
 * Kinds (actuator_biasprm[id * mjNBIAS + 0]):
 *   1  TRMS yaw torque of (4.26), the explicit part mjsmc/plants/trms.py:explicit_forces names:
 *        Q_yaw = l_t S_f F_h(w_t(x5)) cos x2 - j_mr w_m(x6) x4 sin x2
 *                + (j_mr / T_mr)(u_v - x6) w_m'(x6) cos x2
 *      biasprm = [1, l_t, S_f, j_mr, T_mr, id(u_h), id(u_v), id(the pitch force actuator)]
 *   2  TRMS pitch torque of (4.26):
 *        Q_pitch = l_m S_f F_v(w_m(x6)) + (j_tr / T_tr)(u_h - x5) w_t'(x5)
 *                  - (c_cf - (E - D)/2) x3^2 sin 2x2
 *      biasprm = [2, l_m, S_f, j_tr, T_tr, c_cf - (E - D)/2, id(u_h), id(u_v), id(the yaw force actuator)]
 *   3  VTOL matched uncertainty (4.141) as a torque on the actuator's own joint:
 *        Q = gain sin(omega theta),  gain = fm_amplitude x (torque per volt of the input)
 *      biasprm = [3, gain, omega]
 *   4  a sum of sinusoids in time on the actuator's joint (the arm's disturbance τ_d, section 5.4.2):
 *        Q = a_1 sin(w_1 t + phi_1) + a_2 sin(w_2 t + phi_2) + a_3 sin(w_3 t + phi_3),
 *        t = d->time, the time of the integrator stage being evaluated
 *      biasprm = [4, a_1, w_1, phi_1, a_2, w_2, phi_2, a_3, w_3, phi_3] (an unused term has a = 0;
 *      more terms on one joint take more actuators)
 *   5  trms-physical thrust on the actuator's joint (the beam's yaw or pitch), from a rotor joint's speed:
 *        Q = l S_f F(w_r) [cos x2],  F = F_v (fit 0) or F_h (fit 1) of (4.28)
 *      biasprm = [5, l, S_f, fit, id(rotor spin joint), id(pitch joint) or -1 (no cos x2)]
 *   6  trms-physical motor torque on the actuator's own rotor spin joint, holding its speed w_r at
 *      w(x) of (4.28):  Q = j (w'(x) (u - x) / T + (w(x) - w_r) / T_track),
 *        w = w_m (fit 0, x = x6, u = u_v) or w_t (fit 1, x = x5, u = u_h)
 *      biasprm = [6, j, T, T_track, fit, id(the motor's filter actuator)]
 *   7  the inverted pendulum's perturbation Delta of (3.27), as the torque on the actuator's own pole
 *      joint that adds exactly Delta to x2' (the cart force free):
 *        Q = scale (a sin(w x1) + cos x2) det M / (m_c + m),  det M = (m_c + m) j_p - (m l cos x1)^2
 *      biasprm = [7, m_c + m, scale, m l, j_p = 4/3 m l^2, a = 7, w = 10]
 *   x5, x6 are the activations of the filter actuators u_h, u_v (4.27); the inputs u_h, u_v are
 *   their ctrl, clamped to ctrlrange when ctrllimited, as MuJoCo clamps them for the filters.
 *   w_m, w_t, F_v, F_h are the (4.28) fits, coefficients below (mjsmc/plants/trms.py).
 *
 * Layout rule: biasprm[1] is a parameter that is never 0. MuJoCo's compiler reads an actuator with
 * gainprm[0] == -biasprm[1] (here 0 == 0) and biasprm[2] > 0 as a position actuator's dampratio and
 * rewrites biasprm[2] (to -0 for a zero gain). Kind 3's biasprm[1] is 0 only when f_m is off (then
 * the rewritten omega multiplies a zero amplitude).
 *
 * Built by setup.py against the installed MuJoCo's headers; mjsmc/native.py checks at load that
 * mjsmc_mujoco_version() equals mujoco.mj_version() (struct layouts change between versions).
 */

#include <math.h>
#include <mujoco/mujoco.h>

#define KIND_TRMS_YAW 1
#define KIND_TRMS_PITCH 2
#define KIND_VTOL_FM 3
#define KIND_SINUSOIDS 4
#define KIND_TRMS_THRUST 5
#define KIND_TRMS_ROTOR_MOTOR 6
#define KIND_PENDULUM_DELTA 7

/* (4.28), highest power first (as _pair_coeffs in trms.py) */
static const mjtNum OMEGA_M[] = {90.99, 599.73, -129.26, -1283.64, 63.45, 1283.41, 0.0};
static const mjtNum OMEGA_T[] = {2020.0, -194.69, -4283.15, 262.27, 3768.83, 0.0};
static const mjtNum F_V[] = {-3.48e-12, 1.09e-9, 4.123e-6, -1.632e-4, 9.544e-2, 0.0};
static const mjtNum F_H[] = {-3e-14, -1.595e-11, 2.511e-7, -1.808e-4, 8.01e-2, 0.0};

int mjsmc_mujoco_version(void) { return mjVERSION_HEADER; }

/* value (and derivative, if dy) of c[0] z^(n-1) + ... + c[n-1], Horner's scheme as _horner2 */
static mjtNum horner(const mjtNum* c, int n, mjtNum z, mjtNum* dy) {
  mjtNum y = c[0] * z + c[1];
  mjtNum d = c[0];
  for (int k = 2; k < n; k++) {
    d = d * z + y;
    y = y * z + c[k];
  }
  if (dy) *dy = d;
  return y;
}

static mjtNum input(const mjModel* m, const mjData* d, int act) {
  mjtNum u = d->ctrl[act];
  if (m->actuator_ctrllimited[act]) {
    mjtNum lo = m->actuator_ctrlrange[2 * act], hi = m->actuator_ctrlrange[2 * act + 1];
    u = u < lo ? lo : (u > hi ? hi : u);
  }
  return u;
}

static mjtNum state(const mjData* d, const mjModel* m, int act) { return d->act[m->actuator_actadr[act]]; }

/* the joint an actuator drives: qpos and dof addresses */
static int qadr(const mjModel* m, int act) { return m->jnt_qposadr[m->actuator_trnid[2 * act]]; }
static int vadr(const mjModel* m, int act) { return m->jnt_dofadr[m->actuator_trnid[2 * act]]; }

static mjtNum trms_yaw(const mjModel* m, const mjData* d, int id, const mjtNum* p) {
  int uh = (int)p[5], uv = (int)p[6], pitch = (int)p[7];
  mjtNum x2 = d->qpos[qadr(m, pitch)], x4 = d->qvel[vadr(m, pitch)];
  mjtNum x5 = state(d, m, uh), x6 = state(d, m, uv), u_v = input(m, d, uv);
  mjtNum s2 = sin(x2), c2 = cos(x2), dwm;
  mjtNum wt = horner(OMEGA_T, 6, x5, NULL);
  mjtNum wm = horner(OMEGA_M, 7, x6, &dwm);
  mjtNum fh = horner(F_H, 6, wt, NULL);
  return p[1] * p[2] * fh * c2 - p[3] * wm * x4 * s2 + p[3] / p[4] * (u_v - x6) * dwm * c2;
}

static mjtNum trms_pitch(const mjModel* m, const mjData* d, int id, const mjtNum* p) {
  int uh = (int)p[6], uv = (int)p[7], yaw = (int)p[8];
  mjtNum x2 = d->qpos[qadr(m, id)], x3 = d->qvel[vadr(m, yaw)];
  mjtNum x5 = state(d, m, uh), x6 = state(d, m, uv), u_h = input(m, d, uh);
  mjtNum s2 = sin(x2), c2 = cos(x2), s22 = 2.0 * s2 * c2, dwt;
  mjtNum wt = horner(OMEGA_T, 6, x5, &dwt);
  mjtNum wm = horner(OMEGA_M, 7, x6, NULL);
  mjtNum fv = horner(F_V, 6, wm, NULL);
  (void)wt;
  return p[1] * p[2] * fv + p[3] / p[4] * (u_h - x5) * dwt - p[5] * x3 * x3 * s22;
}

static mjtNum trms_thrust(const mjModel* m, const mjData* d, const mjtNum* p) {
  int rotor = (int)p[4], pitch = (int)p[5];
  mjtNum w = d->qvel[m->jnt_dofadr[rotor]];
  mjtNum f = (int)p[3] == 0 ? horner(F_V, 6, w, NULL) : horner(F_H, 6, w, NULL);
  mjtNum q = p[1] * p[2] * f;
  return pitch < 0 ? q : q * cos(d->qpos[m->jnt_qposadr[pitch]]);
}

static mjtNum trms_rotor_motor(const mjModel* m, const mjData* d, int id, const mjtNum* p) {
  int filter = (int)p[5];
  mjtNum x = state(d, m, filter), u = input(m, d, filter), dw;
  mjtNum w = (int)p[4] == 0 ? horner(OMEGA_M, 7, x, &dw) : horner(OMEGA_T, 6, x, &dw);
  mjtNum wr = d->qvel[vadr(m, id)];
  return p[1] * (dw * ((u - x) / p[2]) + (w - wr) / p[3]);
}

static mjtNum pendulum_delta(const mjModel* m, const mjData* d, int id, const mjtNum* p) {
  mjtNum x1 = d->qpos[qadr(m, id)], x2 = d->qvel[vadr(m, id)];
  mjtNum mlc = p[3] * cos(x1);
  mjtNum det = p[1] * p[4] - mlc * mlc;
  return p[2] * (p[5] * sin(p[6] * x1) + cos(x2)) * det / p[1];
}

static mjtNum sinusoids(const mjData* d, const mjtNum* p) {
  mjtNum q = 0.0;
  for (int j = 0; j < 3; j++) {
    if (p[1 + 3 * j] != 0.0) q += p[1 + 3 * j] * sin(p[2 + 3 * j] * d->time + p[3 + 3 * j]);
  }
  return q;
}

mjtNum mjsmc_act_bias(const mjModel* m, const mjData* d, int id) {
  const mjtNum* p = m->actuator_biasprm + id * mjNBIAS;
  switch ((int)p[0]) {
    case KIND_TRMS_YAW:
      return trms_yaw(m, d, id, p);
    case KIND_TRMS_PITCH:
      return trms_pitch(m, d, id, p);
    case KIND_VTOL_FM:
      return p[1] * sin(p[2] * d->qpos[qadr(m, id)]);
    case KIND_SINUSOIDS:
      return sinusoids(d, p);
    case KIND_TRMS_THRUST:
      return trms_thrust(m, d, p);
    case KIND_TRMS_ROTOR_MOTOR:
      return trms_rotor_motor(m, d, id, p);
    case KIND_PENDULUM_DELTA:
      return pendulum_delta(m, d, id, p);
    default:
      return 0.0;
  }
}
