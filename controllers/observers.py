"""Signal observers: Levant's first-order robust exact differentiator (eqs. 4.86, 4.138), and
the linear extended state observer (section 4.5.1, eqs. 4.132-4.137; ``LinearESO`` below).

The thesis (Remarks 4.3 and 4.7) estimates a sliding variable's derivative with

    ż0 = −λ1 |z0 − f|^{1/2} sign(z0 − f) + z1,
    ż1 = −λ2 sign(z0 − f),                                   ḟ ≈ z1        (4.86), (4.138)

after Levant [25], [64]. If |f̈| ≤ L and the gains are large enough, z0 = f and z1 = ḟ after a
finite time; with sampled input (period h) and measurement noise of magnitude ε the error
after that time is of order L·h and √(ε·L) (Levant 1998; Levant 2003, accuracy theorems):

    |z0 − f| ≤ μ0 L h²,  |z1 − ḟ| ≤ μ1 L h       (sampling),
    |z0 − f| ≤ μ0 ε,     |z1 − ḟ| ≤ μ1 √(ε L)    (noise),

with constants μ0, μ1 fixed by the normalised gains λ1/√L, λ2/L.

Gain parametrisation. (4.86) puts λ1 and λ2 directly on the terms (no √L, no L factored
out). Levant's standard tuning, written for his recursive form
ż0 = −1.5 L^{1/2}|z0 − f|^{1/2} sign(z0 − f) + z1, ż1 = −1.1 L sign(z0 − f) (Levant 2003,
"λ0 = 1.1, λ1 = 1.5" for n = 1; in Levant 1998 the same two gains are called λ and α), is
therefore in (4.86)'s symbols

    λ1 = 1.5 √L,   λ2 = 1.1 L.

λ2 > L is necessary: z1 moves at speed λ2 at most, so it cannot follow a ḟ that changes
faster. The thesis's VTOL values λ1 = 100, λ2 = 200 (4.138) therefore cover |f̈| < 200; they
satisfy Levant's (1998) sufficient convergence condition λ1² ≥ 4L(λ2 + L)/(λ2 − L) for
L ≤ 174.

References: A. Levant, "Robust exact differentiation via sliding mode technique",
Automatica 34(3):379-384, 1998. A. Levant, "Higher-order sliding modes, differentiation
and output-feedback control", Int. J. Control 76(9/10):924-941, 2003.

Equations (one per line)
------------------------
(4.86)   ż0 = −λ1|z0 − f|^{1/2} sign(z0 − f) + z1, ż1 = −λ2 sign(z0 − f): ``LevantDifferentiator._step``
(4.138)  the same differentiator on f = s (VTOL, λ1 = 100, λ2 = 200): ``LevantDifferentiator``
(4.132)  plant x^{(n)} = f(·) + b u, y = x: the model the LESO assumes, not computed
(4.133)  extended chain ẋ_n = x_{n+1} + b0u, ẋ_{n+1} = v: assumed; its matrices are (4.136)
(4.134)  LESO ż_i = z_{i+1} − δ_i e1, ż_n = z_{n+1} − δ_n e1 + b0u, ż_{n+1} = −δ_{n+1}e1: ``LinearESO``
(4.135)  Ẋ = AX + Bu + Ev: A, B in ``LinearESO.__init__`` (E only in the error analysis)
(4.136)  A (chain of integrators), B = b0 e_n, C = e_1ᵀ: ``A``, ``B``, ``C`` in ``LinearESO.__init__``
(4.137)  Ż = AZ + Bu + L(y − CZ): ``A_obs`` = A − LC, ZOH-discretised (``_M``), ``LinearESO.update``
(4.142)  L = [19.5, 126.75, 274.625]ᵀ: ``LinearESO.bandwidth_gains(2, 6.5)``
"""

from __future__ import annotations

import numpy as np

from mjsmc.errors import ConfigError
from mjsmc.sampled_data import discretise

#: Levant's standard first-order tuning, λ1 = LAMBDA1_STD √L and λ2 = LAMBDA2_STD L.
LAMBDA1_STD = 1.5
LAMBDA2_STD = 1.1


def _positive(value, name: str) -> np.ndarray:
    v = np.asarray(value, dtype=float)
    if v.size == 0 or not np.all(np.isfinite(v)) or np.any(v <= 0):
        raise ConfigError(f"{name} must be positive and finite, got {value!r}")
    return v


class LevantDifferentiator:
    """First-order robust exact differentiator (4.86), sampled at period h, batched.

    Signals are arrays of any shape, normally (N, k): N batch members, k channels, one
    independent differentiator per element. λ1 [unit(f)^{1/2}/s] and λ2 [unit(f)/s²] are
    scalars or arrays broadcastable against the signal (e.g. one per channel, shape (k,)).

    Discretisation (explicit, causal). ``update(f_k)`` advances (4.86) over one sample period
    h by ``substeps`` = m forward-Euler steps of δ = h/m, the input at substep j being the
    newest sample extrapolated along the last two, f_k + jδ (f_k − f_{k−1})/h:

        e = z0 − f_j,  z0 ← z0 + δ(−λ1 |e|^{1/2} sign e + z1),  z1 ← z1 − δ λ2 sign e.

    - m = 1 (default): e = z0 − f_k, the plain forward Euler of (4.86) at the sampling period,
      what a digital implementation computes once per tick. After the transient
      |z1 − ḟ| ≤ C L h, C ≈ 2.7 for the standard gains (≈ 17 for the thesis's λ1 = 100,
      λ2 = 200 at L = 150, because λ1/√L is large); tests/test_levant.py derives C from the
      error map, which for f̈ ≡ const is free of h and L once scaled by (L h², L h).
    - m > 1: integrates the continuous differentiator more finely: the z1 kicks shrink from
      λ2 h to λ2 h/m. The extrapolated input is off f by ≤ L h² over the period, so the
      error stays first order in h but with a smaller constant (m = 8: ≈ 0.4 L h against
      2.5 L h on a sine; thesis gains, m = 10: ≈ 1.9 L h against 17 L h), at m times the cost.
      Noise in f is amplified by the extrapolation by at most 3 (so √3 on the error).
      Holding f_k instead (zero-order hold) would be worse than m = 1: the staircase acts
      as a noise of amplitude h|ḟ|, and the error grows like √(h |ḟ| L), i.e. O(√h).

    Only element-wise operations are used, so a batch gives bit for bit the results of its
    members run one at a time.

    Timing: the state after ``update(f_k)`` is the differentiator's state at t_k + h, built
    from f_0 … f_k only. Its z1 estimates ḟ at t_k to within O(L h) (ḟ moves by at most L h
    over one period), the accuracy order of the differentiator itself; the bounds above
    are against ḟ(t_k).
    """

    def __init__(self, lam1, lam2, h: float, substeps: int = 1) -> None:
        self.lam1 = _positive(lam1, "levant.lambda1")
        self.lam2 = _positive(lam2, "levant.lambda2")
        if not (np.isfinite(h) and h > 0):
            raise ConfigError(f"levant.h (sample period) must be positive, got {h!r}")
        if not (isinstance(substeps, (int, np.integer)) and substeps >= 1):
            raise ConfigError(f"levant.substeps must be an integer >= 1, got {substeps!r}")
        self.h = float(h)
        self.substeps = int(substeps)
        self.L: np.ndarray | None = None    # the Lipschitz bound, when built by from_lipschitz
        self.z0: np.ndarray | None = None
        self.z1: np.ndarray | None = None
        self._f_prev: np.ndarray | None = None

    @staticmethod
    def standard_gains(L) -> tuple[np.ndarray, np.ndarray]:
        """Levant's tuning for |f̈| ≤ L [unit(f)/s²]: (λ1, λ2) = (1.5 √L, 1.1 L) in (4.86)'s form."""
        L = _positive(L, "levant.L")
        return LAMBDA1_STD * np.sqrt(L), LAMBDA2_STD * L

    @classmethod
    def from_lipschitz(cls, L, h: float, substeps: int = 1) -> "LevantDifferentiator":
        """A differentiator for signals with |f̈| ≤ L, gains from ``standard_gains(L)``."""
        lam1, lam2 = cls.standard_gains(L)
        d = cls(lam1, lam2, h, substeps)
        d.L = np.asarray(L, dtype=float)
        return d

    def reset(self, f0: np.ndarray, fdot0=0.0) -> None:
        """Start on the first sample f0 with derivative guess fdot0 [unit(f)/s].

        Sets z0 = f0, z1 = fdot0 and consumes f0 (as ``update(f0)`` would): the next call is
        ``update(f_1)``.
        """
        f0 = np.asarray(f0, dtype=float)
        self.z0 = f0.copy()
        self.z1 = np.broadcast_to(np.asarray(fdot0, dtype=float), f0.shape).copy()
        self._f_prev = f0
        self._step(f0, self.z1)

    def update(self, f: np.ndarray) -> np.ndarray:
        """Take the next sample f [unit(f)] (same shape as f0); return the estimate of ḟ."""
        if self.z0 is None:
            raise RuntimeError("LevantDifferentiator.update called before reset")
        f = np.asarray(f, dtype=float)
        if f.shape != self.z0.shape:
            raise ValueError(f"sample shape {f.shape} differs from the reset shape {self.z0.shape}")
        self._step(f, (f - self._f_prev) / self.h if self.substeps > 1 else None)
        self._f_prev = f
        return self.z1.copy()

    @property
    def estimate(self) -> np.ndarray:
        """The current estimate z1 of ḟ [unit(f)/s]."""
        return self.z1.copy()

    def _step(self, f: np.ndarray, slope: np.ndarray | None) -> None:
        """Advance z over one period from sample f; slope [unit(f)/s] extrapolates f (m > 1)."""
        m = self.substeps
        dt = self.h / m
        z0, z1 = self.z0, self.z1
        if m > 1:                       # the extrapolated samples f + j dt slope, all at once
            fs = f + (np.arange(m) * dt).reshape(-1, *([1] * f.ndim)) * slope
            fs[0] = f
        else:
            fs = f[None]
        dlam2 = dt * self.lam2          # dt (λ2 s) = s (dt λ2) exactly: s is -1, 0 or 1
        lam1 = self.lam1
        for j in range(m):
            e = z0 - fs[j]
            s = np.sign(e)
            z0 = z0 + dt * (z1 - lam1 * np.sqrt(np.abs(e)) * s)         # (4.86), first line
            z1 = z1 - s * dlam2                                        # (4.86), second line
        self.z0, self.z1 = z0, z1


class LinearESO:
    """Linear extended state observer (LESO), section 4.5.1, sampled at period h, batched.

    Plant (4.132)-(4.133): ẋ1 = x2, …, ẋ_{n−1} = x_n, ẋ_n = x_{n+1} + b0 u, ẋ_{n+1} = v = ḟ,
    y = x1, where x_{n+1} = f is the lumped disturbance (everything of x^{(n)} that is not
    b0 u). The observer is (4.134), as printed, with e1 = z1 − x1 = z1 − y:

        ż_i     = z_{i+1} − δ_i e1                 (i = 1 … n−1)
        ż_n     = z_{n+1} − δ_n e1 + b0 u
        ż_{n+1} = −δ_{n+1} e1                                                    (4.134)

    i.e. Ż = A Z + B u + L (y − C Z) (4.137), with A the (n+1) chain of integrators, B = b0 e_n,
    C = e_1ᵀ (4.136) and L = [δ1 … δ_{n+1}]ᵀ. (4.134) and (4.137) agree in sign. Gains by the
    bandwidth parametrisation s^{n+1} + δ1 s^n + … + δ_{n+1} = (s + ω0)^{n+1}, i.e.
    δ_i = C(n+1, i) ω0^i (``bandwidth_gains``); for n = 2, ω0 = 6.5 this is
    [19.5, 126.75, 274.625], the L printed in (4.142).

    Error dynamics (continuous). With ε = X − Z (X = [x1 … xn, f]): ε̇ = (A − LC) ε + E ḟ, E =
    e_{n+1}; u cancels exactly. All n+1 eigenvalues of A − LC are −ω0, and the transfer
    functions from f to the errors are, with p(s) = (s + ω0)^{n+1},

        ε_i(s)/F(s) = s (s^{i−1} + δ1 s^{i−2} + … + δ_{i−1}) / p(s),   i = 1 … n+1,

    so a constant f is estimated with zero steady error, and a sinusoid f = A sin ωt leaves
    steady errors of amplitude A |ε_i(jω)/F(jω)| (e.g. for z_{n+1}: A |1 − ω0^{n+1}/p(jω)|,
    ≈ A (n+1) ω/ω0 for ω ≪ ω0). Scaling t by ω0 maps the error dynamics for one ω0 onto
    another's: convergence time ∝ 1/ω0; note the peaking of z_i, ∝ ω0^{i−1} for an initial
    error in z1.

    Discretisation (explicit, exact). The observer is LTI, so it is discretised exactly by
    zero-order hold (:func:`mjsmc.sampled_data.discretise`) with inputs [u, y] held over
    the period:

        Z_{k+1} = Φ Z_k + Γ_u u_k + Γ_y y_k,   Φ = e^{(A − LC) h},
        [Γ_u Γ_y] = ∫_0^h e^{(A − LC) s} ds [B L].

    Φ has all eigenvalues e^{−ω0 h} < 1: stable for any h and ω0 (no Euler stability limit).
    The hold is exact for u when the plant's input is itself held (a digital loop); for y it
    is the continuous observer driven by the staircase of the samples, which differs from the
    continuous observer on y(t) by at most ‖g_i‖₁ · h · sup|ẏ| in z_i, g_i the impulse response
    from y to z_i (for a smooth y mostly a lag of about h/2). ``substeps`` = m composes m
    ZOH steps of h/m with the same held inputs: the same map up to round-off (accepted for
    interface parity with ``LevantDifferentiator``; it buys no accuracy).

    The update is written as element-wise products summed in a fixed order (no BLAS), so a
    batch gives bit for bit the results of its members run one at a time.

    Timing and shapes: y and u are (N,) or (N, 1), one SISO observer per batch member; the
    estimate Z is (N, n+1) = [ẑ x1, …, ẑ xn, ẑ f]. ``reset(y0, z0)`` sets Z(t_0); after the
    k-th ``update(y_k, u_k)`` (y_k sampled at t_k, u_k applied over [t_k, t_k + h)) the
    estimate is Z(t_{k+1}), built from y_0 … y_k and u_0 … u_k. In a loop: at tick k read
    ``estimate`` (= Z(t_k)), compute u_k from it, then call ``update(y_k, u_k)``.
    """

    def __init__(self, n: int, omega0: float, b0: float, h: float, substeps: int = 1) -> None:
        if isinstance(n, bool) or not (isinstance(n, (int, np.integer)) and n >= 1):
            raise ConfigError(f"leso.n (plant order) must be an integer >= 1, got {n!r}")
        if not (np.isscalar(omega0) and np.isfinite(omega0) and omega0 > 0):
            raise ConfigError(f"leso.omega0 (observer bandwidth) must be positive and finite, got {omega0!r}")
        if not (np.isscalar(b0) and np.isfinite(b0) and b0 != 0):
            raise ConfigError(f"leso.b0 (input gain estimate) must be finite and non-zero, got {b0!r}")
        if not (np.isscalar(h) and np.isfinite(h) and h > 0):
            raise ConfigError(f"leso.h (sample period) must be positive, got {h!r}")
        if isinstance(substeps, bool) or not (isinstance(substeps, (int, np.integer)) and substeps >= 1):
            raise ConfigError(f"leso.substeps must be an integer >= 1, got {substeps!r}")
        self.n, self.omega0, self.b0 = int(n), float(omega0), float(b0)
        self.h, self.substeps = float(h), int(substeps)
        k = self.n + 1
        self.L = self.bandwidth_gains(self.n, self.omega0)                 # (4.137), (4.142)
        A = np.eye(k, k, 1)                                                # (4.136)
        B = np.zeros(k)
        B[self.n - 1] = self.b0
        C = np.eye(1, k)
        self.A, self.B, self.C = A, B, C
        self.A_obs = A - np.outer(self.L, C[0])                           # A − LC, (4.137)
        Phi, Gam = discretise(self.A_obs, np.column_stack([B, self.L]), self.h / self.substeps)   # ZOH (6.49)
        if self.substeps > 1:                                  # compose m steps, inputs held
            P, G = np.eye(k), np.zeros((k, 2))
            for _ in range(self.substeps):
                P, G = Phi @ P, Phi @ G + Gam
            Phi, Gam = P, G
        self.Phi, self.Gamma = Phi, Gam                                    # Γ = [Γ_u Γ_y]
        # Z_{k+1} = M [Z_k; u_k; y_k], applied column by column in ``update``
        self._M = np.column_stack([Phi, Gam])
        self.z: np.ndarray | None = None

    @staticmethod
    def bandwidth_gains(n: int, omega0: float) -> np.ndarray:
        """δ_i = C(n+1, i) ω0^i, i = 1 … n+1: s^{n+1} + δ1 s^n + … + δ_{n+1} = (s + ω0)^{n+1}."""
        from math import comb
        return np.array([comb(n + 1, i) * float(omega0) ** i for i in range(1, n + 2)])

    def reset(self, y0, z0=None) -> None:
        """Start at t_0: Z(t_0) = z0 ((n+1,) or (N, n+1)), default [y0, 0, …, 0].

        y0 ((N,) or (N, 1)) fixes the batch size N; it is not consumed: the first update is
        ``update(y_0, u_0)``.
        """
        y0 = np.asarray(y0, dtype=float).reshape(-1)
        if z0 is None:
            z = np.zeros((y0.size, self.n + 1))
            z[:, 0] = y0
        else:
            z = np.broadcast_to(np.asarray(z0, dtype=float), (y0.size, self.n + 1)).copy()
        self.z = z

    def update(self, y, u) -> np.ndarray:
        """Take y_k (sampled at t_k) and u_k (held over the period); return Z(t_{k+1}), (N, n+1)."""
        if self.z is None:
            raise RuntimeError("LinearESO.update called before reset")
        N = self.z.shape[0]
        y = np.asarray(y, dtype=float).reshape(-1)
        u = np.asarray(u, dtype=float).reshape(-1)
        if u.shape != (N,):
            u = np.broadcast_to(u, (N,))
        if y.shape != (N,):
            raise ValueError(f"measurement shape {y.shape} differs from the batch size {N}")
        cols = [self.z[:, j] for j in range(self.n + 1)] + [u, y]
        M = self._M
        znew = cols[0][:, None] * M[None, :, 0]
        for j in range(1, len(cols)):
            znew = znew + cols[j][:, None] * M[None, :, j]
        self.z = znew
        return znew.copy()

    @property
    def estimate(self) -> np.ndarray:
        """The current estimate [ẑ x1, …, ẑ xn, ẑ f] (N, n+1); after k updates it refers to t_k."""
        return self.z.copy()
