"""mjsmc's native plant forces: the C library ``mjsmc/native/forces.c``, built by ``pip install``.

The library exports MuJoCo's actuator-bias callback. Installed with
``mujoco.set_mjcb_act_bias``, MuJoCo calls it for every actuator with ``biastype="user"``, at
every integrator stage, in plain ``mj_step`` and inside ``mujoco.batch`` (which accepts only C
callbacks). A plant whose model has such actuators calls :func:`install` before it steps.

The callback is process-global: :func:`install` refuses to replace another one that is already
installed, and the plant checks before stepping that it is still ours. The library is built
against one MuJoCo's headers (struct layouts change between versions), and :func:`library`
refuses another MuJoCo with one line.
"""

from __future__ import annotations

import ctypes
import importlib.util
from functools import lru_cache

import mujoco

from mjsmc.errors import ConfigError

KINDS = {"trms-yaw": 1, "trms-pitch": 2, "vtol-fm": 3, "sinusoids": 4, "trms-thrust": 5,
         "trms-rotor-motor": 6, "pendulum-delta": 7}
"""``actuator_biasprm[0]`` of each native force (see forces.c)."""


@lru_cache(maxsize=1)
def library() -> ctypes.CDLL:
    """The built library, checked against the installed MuJoCo."""
    spec = importlib.util.find_spec("mjsmc._native")
    if spec is None or spec.origin is None:
        raise ConfigError("mjsmc's native forces are not built: install mjsmc with pip (pip install -e .), "
                          "which compiles mjsmc/native/forces.c")
    lib = ctypes.CDLL(spec.origin)
    lib.mjsmc_mujoco_version.restype = ctypes.c_int
    built, installed = lib.mjsmc_mujoco_version(), mujoco.mj_version()
    if built != installed:
        raise ConfigError(f"mjsmc's native forces were built against MuJoCo {_version(built)}, but MuJoCo "
                          f"{_version(installed)} is installed: reinstall mjsmc (pip install -e .) or MuJoCo "
                          f"{_version(built)}")
    return lib


def _version(v: int) -> str:
    return f"{v // 1000000}.{v // 1000 % 1000}.{v % 1000}"


def _address(fn) -> int | None:
    return ctypes.cast(fn, ctypes.c_void_p).value


@lru_cache(maxsize=1)
def _our_address() -> int | None:
    return _address(library().mjsmc_act_bias)


def _ours(fn) -> bool:
    return fn is not None and _address(fn) == _our_address()


def add_sinusoid_forces(spec, joint: str, terms, name: str) -> int:
    """Append to ``spec`` the native force sum_j a_j sin(w_j t + phi_j) on ``joint`` (kind 4), t
    the time of each integrator stage: ``terms`` are (a_j [N·m or N], w_j [rad/s], phi_j [rad])
    triples, three per actuator (named ``name``, ``name_1``, …). Returns the actuators added."""
    import mujoco

    terms = [tuple(map(float, t)) for t in terms if float(t[0]) != 0.0]
    for i in range(0, len(terms), 3):
        chunk = terms[i:i + 3]
        prm = [float(KINDS["sinusoids"])] + [x for t in chunk for x in t] + [0.0] * (3 * (3 - len(chunk)))
        spec.add_actuator(name=name if i == 0 else f"{name}_{i // 3}", target=joint,
                          trntype=mujoco.mjtTrn.mjTRN_JOINT, gainprm=[0.0] * 10,
                          biastype=mujoco.mjtBias.mjBIAS_USER, biasprm=prm)
    return (len(terms) + 2) // 3


def install() -> None:
    """Install the actuator-bias callback (idempotent); another callback already installed is
    one line, not replaced."""
    current = mujoco.get_mjcb_act_bias()
    if current is None:
        mujoco.set_mjcb_act_bias(library().mjsmc_act_bias)
    elif not _ours(current):
        raise ConfigError("another mjcb_act_bias callback is installed in this process; mjsmc's native plant "
                          "forces need theirs (mujoco.set_mjcb_act_bias(None) to remove it)")


def installed() -> bool:
    """Whether mjsmc's callback is the one MuJoCo calls now (MuJoCo hands back the object it was
    given, so the usual answer is one identity test)."""
    current = mujoco.get_mjcb_act_bias()
    return current is library().mjsmc_act_bias or _ours(current)
