"""UR5e kinematics: batched DH forward kinematics and all-branch analytic IK.

Forward kinematics is written from Universal Robots' published DH parameters
(design.md) so it can check `ur-analytic-ik`, whose closed-form inverse gives the up
to eight branches. IK results are wrapped into the study's joint limits (a joint
may take q or q +- 2 pi) and verified by FK before anyone uses them.
"""
from __future__ import annotations

from collections import OrderedDict
from dataclasses import dataclass

import numpy as np

# Universal Robots' published UR5e DH parameters (standard DH: Rz(q) Tz(d) Tx(a) Rx(alpha)).
UR5E_D = np.array([0.1625, 0.0, 0.0, 0.1333, 0.0997, 0.0996])
UR5E_A = np.array([0.0, -0.425, -0.3922, 0.0, 0.0, 0.0])
UR5E_ALPHA = np.array([np.pi / 2, 0.0, 0.0, np.pi / 2, -np.pi / 2, 0.0])
HARDWARE_LIMIT = 2 * np.pi
_CA, _SA = np.cos(UR5E_ALPHA), np.sin(UR5E_ALPHA)
_TURNS = 2 * np.pi * np.arange(-2, 3)


def link_frames(q: np.ndarray) -> np.ndarray:
    """Frames of the base and the six DH links for joint vectors q (..., 6) -> (..., 7, 4, 4).

    Index 0 is the base (identity), index 6 the tool flange, all in the base frame.
    The six DH matrices are built in one array operation; only the chain is a loop.
    """
    q = np.asarray(q, float)
    batch = q.shape[:-1]
    ct, st = np.cos(q), np.sin(q)
    A = np.zeros(batch + (6, 4, 4))
    A[..., 0, 0], A[..., 0, 1], A[..., 0, 2], A[..., 0, 3] = ct, -st * _CA, st * _SA, UR5E_A * ct
    A[..., 1, 0], A[..., 1, 1], A[..., 1, 2], A[..., 1, 3] = st, ct * _CA, -ct * _SA, UR5E_A * st
    A[..., 2, 1], A[..., 2, 2], A[..., 2, 3] = _SA, _CA, UR5E_D
    A[..., 3, 3] = 1.0
    out = np.empty(batch + (7, 4, 4))
    out[..., 0, :, :] = np.eye(4)
    T = A[..., 0, :, :]
    out[..., 1, :, :] = T
    for i in range(1, 6):
        T = T @ A[..., i, :, :]
        out[..., i + 1, :, :] = T
    return out


def fk(q: np.ndarray) -> np.ndarray:
    """`T_base_flange` for joint vectors q (..., 6) -> (..., 4, 4)."""
    return link_frames(q)[..., 6, :, :]


@dataclass(frozen=True)
class JointLimits:
    lower: np.ndarray
    upper: np.ndarray

    def contains(self, q: np.ndarray, tol: float = 1e-9) -> np.ndarray:
        q = np.asarray(q, float)
        return np.all((q >= self.lower - tol) & (q <= self.upper + tol), axis=-1)

    def violations(self, q: np.ndarray) -> list[str]:
        """Human-readable list of joints outside the limits."""
        q = np.asarray(q, float)
        out = []
        for i in range(6):
            if not (self.lower[i] - 1e-9 <= q[i] <= self.upper[i] + 1e-9):
                out.append(
                    f"joint {i + 1} at {q[i]:+.3f} rad outside [{self.lower[i]:+.3f}, {self.upper[i]:+.3f}]"
                )
        return out


def _wrap_into(q: np.ndarray, limits: JointLimits, reference: np.ndarray) -> np.ndarray | None:
    """Choose per joint q + 2 pi k inside the limits and nearest the reference; None if impossible."""
    w, ok = _wrap_many(np.asarray(q, float)[None], limits, np.asarray(reference, float))
    return w[0] if ok[0] else None


def _turn_range(S: np.ndarray, limits: JointLimits) -> tuple[np.ndarray, np.ndarray]:
    """Per joint angle of S (..., 6), the whole turns k of -2..2 that keep S + 2 pi k inside the
    limits: an interval [k_lo, k_hi] (empty where k_lo > k_hi)."""
    two_pi = 2 * np.pi
    k_lo = np.maximum(np.ceil((limits.lower - 1e-9 - S) / two_pi), _TURNS[0] / two_pi)
    k_hi = np.minimum(np.floor((limits.upper + 1e-9 - S) / two_pi), _TURNS[-1] / two_pi)
    return k_lo, k_hi


def _nearest_turn(S: np.ndarray, reference: np.ndarray, k_lo: np.ndarray, k_hi: np.ndarray) -> np.ndarray:
    """S wrapped, joint by joint, to the inside turn nearest the reference: the turn nearest it,
    clipped to the inside interval (the distance is convex in the turn)."""
    two_pi = 2 * np.pi
    return S + two_pi * np.clip(np.round((reference - S) / two_pi), k_lo, k_hi)


def _wrap_many(S: np.ndarray, limits: JointLimits, reference: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """`_wrap_into` for solutions S (k, 6): wrapped solutions (k, 6) and which are possible (k,)."""
    k_lo, k_hi = _turn_range(S, limits)
    return _nearest_turn(S, reference, k_lo, k_hi), np.all(k_lo <= k_hi, axis=1)


def _raw_ik(T: np.ndarray) -> np.ndarray:
    from ur_analytic_ik import ur5e

    sols = ur5e.inverse_kinematics(np.ascontiguousarray(T))
    if not len(sols):
        return np.zeros((0, 6))
    S = np.asarray(sols, float).reshape(-1, 6)
    return S[np.all(np.isfinite(S), axis=1)]


def ik_all(
    T_base_flange: np.ndarray,
    limits: JointLimits,
    reference: np.ndarray | None = None,
    tol: float = 1e-6,
) -> list[np.ndarray]:
    """Every IK branch within the limits (FK-verified), nearest the reference first."""
    T = np.ascontiguousarray(np.asarray(T_base_flange, float))
    ref = np.zeros(6) if reference is None else np.asarray(reference, float)
    S = _raw_ik(T)
    if not len(S):
        return []
    W, ok = _wrap_many(S, limits, ref)
    W = W[ok]
    if not len(W):
        return []
    err = np.max(np.abs(fk(W) - T), axis=(1, 2))
    W = W[err <= tol]
    sols: list[np.ndarray] = []
    for w in W:
        if any(np.all(np.abs(w - o) <= 1e-6 + 1e-5 * np.abs(o)) for o in sols):
            continue
        sols.append(w)
    sols.sort(key=lambda s: float(np.sum((s - ref) ** 2)))
    return sols


def ik_wrapped(T_base_flange: np.ndarray, limits: JointLimits, tol: float = 1e-6) -> np.ndarray:
    """Every IK branch (k, 6) that fits the limits, wrapped nearest zero, FK-verified to `tol`.

    Unsorted and not deduplicated: for questions that do not depend on how a joint is
    wrapped (collision checks), where `ik_all`'s ordering is wasted work.
    """
    T = np.ascontiguousarray(np.asarray(T_base_flange, float))
    S = _raw_ik(T)
    if not len(S):
        return S
    W, ok = _wrap_many(S, limits, np.zeros(6))
    W = W[ok]
    return W[np.max(np.abs(fk(W) - T), axis=(1, 2)) <= tol] if len(W) else W


def ik_nearest(T_base_flange: np.ndarray, limits: JointLimits, reference: np.ndarray) -> np.ndarray | None:
    """The IK branch nearest the reference configuration, or None when unreachable."""
    sols = ik_all(T_base_flange, limits, reference)
    return sols[0] if sols else None


def interpolate_poses(T0: np.ndarray, T1: np.ndarray, n: int) -> np.ndarray:
    """n+1 poses from T0 to T1: straight line in position, slerp in rotation (as UR movel)."""
    from scipy.spatial.transform import Rotation, Slerp

    s = np.linspace(0.0, 1.0, n + 1)
    R0, R1 = T0[:3, :3], T1[:3, :3]
    if np.max(np.abs(R0 - R1)) < 1e-12:  # a move without a turn
        rots = np.broadcast_to(R0, (n + 1, 3, 3)).copy()
        rots[-1] = R1
    else:
        rots = Slerp([0.0, 1.0], Rotation.from_matrix(np.stack([R0, R1])))(s).as_matrix()
    out = np.tile(np.eye(4), (n + 1, 1, 1))
    out[:, :3, :3] = rots
    out[:, :3, 3] = T0[:3, 3] + s[:, None] * (T1[:3, 3] - T0[:3, 3])
    return out


class LinearPathError(ValueError):
    """A straight tool move that the arm cannot follow without a configuration change."""


_LINEAR_CACHE: OrderedDict[tuple, tuple[np.ndarray, np.ndarray] | str] = OrderedDict()
_LINEAR_CACHE_SIZE = 512


def linear_ik_path(
    q0: np.ndarray,
    T_base_flange_goal: np.ndarray,
    limits: JointLimits,
    step_m: float = 0.005,
    step_rad: float = 0.05,
    max_joint_jump: float = 0.25,
) -> tuple[np.ndarray, np.ndarray]:
    """Joint samples (N, 6) and flange positions (N, 3) following a straight move from FK(q0).

    Each sample takes the IK branch nearest the previous one; a jump larger than
    `max_joint_jump` rad between samples means the arm would have to reconfigure.
    The same move is asked for by the planner, the safety envelope and the backend in
    turn, so answers (read-only arrays) and refusals are remembered by their inputs.
    """
    q0 = np.asarray(q0, float)
    T1 = np.asarray(T_base_flange_goal, float)
    key = (q0.tobytes(), T1.tobytes(), np.asarray(limits.lower, float).tobytes(),
           np.asarray(limits.upper, float).tobytes(), step_m, step_rad, max_joint_jump)
    hit = _LINEAR_CACHE.get(key)
    if hit is None:
        try:
            Q, P = _linear_ik_path(q0, T1, limits, step_m, step_rad, max_joint_jump)
            Q.setflags(write=False)
            P.setflags(write=False)
            hit = (Q, P)
        except LinearPathError as e:
            hit = str(e)
        _LINEAR_CACHE[key] = hit
        if len(_LINEAR_CACHE) > _LINEAR_CACHE_SIZE:
            _LINEAR_CACHE.popitem(last=False)
    else:
        _LINEAR_CACHE.move_to_end(key)
    if isinstance(hit, str):
        raise LinearPathError(hit)
    return hit


def _linear_ik_path(q0, T1, limits, step_m, step_rad, max_joint_jump) -> tuple[np.ndarray, np.ndarray]:
    T0 = fk(q0)
    dist = float(np.linalg.norm(T1[:3, 3] - T0[:3, 3]))
    ang = float(np.arccos(np.clip((np.trace(T0[:3, :3].T @ T1[:3, :3]) - 1) / 2, -1, 1)))
    n = max(int(np.ceil(max(dist / step_m, ang / step_rad))), 1)
    poses = interpolate_poses(T0, T1, n)
    Q = _follow_branches(q0, poses, limits, max_joint_jump)
    if Q is not None:
        return Q, poses[:, :3, 3].copy()
    return _follow_step_by_step(q0, poses, limits, max_joint_jump)


def _follow_branches(q0: np.ndarray, poses: np.ndarray, limits: JointLimits, max_joint_jump: float,
                     tol: float = 1e-6) -> np.ndarray | None:
    """The step-by-step nearest-branch path computed for all samples at once, or None.

    Guesses the path (each sample's nearest branch to an unwrapped previous guess),
    then checks that every sample is exactly what the step-by-step rule would choose
    after the sample before it: then, by induction, it is that path. Anything else (a
    missing branch, a jump, a tie) is left to the step-by-step rule, which also words
    the error.
    """
    from pipeline.robot.ik_batch import ik_many

    n = len(poses) - 1
    S = ik_many(poses[1:])  # (n, 8, 6), NaN where a branch does not exist
    if n == 0 or not np.all(np.any(np.all(np.isfinite(S), axis=2), axis=1)):
        return None
    finite = np.all(np.isfinite(S), axis=2)
    S0 = np.where(finite[..., None], S, 0.0)
    k_lo, k_hi = _turn_range(S0, limits)
    fits = np.all(k_lo <= k_hi, axis=2) & finite  # (n, m)

    def choose(prev: np.ndarray, verify: bool = True) -> tuple[np.ndarray, np.ndarray]:
        """Per sample k, the rule's choice after prev[k] (n, 6), and whether there is one.

        Each branch is wrapped to the inside turn nearest prev (`_nearest_turn`); `verify`
        checks by FK the branch chosen, and where it fails, every branch."""
        W = _nearest_turn(S0, prev[:, None], k_lo, k_hi)  # (n, m, 6)
        d2 = np.where(fits, np.sum((W - prev[:, None]) ** 2, axis=2), np.inf)
        best = np.argmin(d2, axis=1)
        rows = np.arange(n)
        out, ok = W[rows, best], np.isfinite(d2[rows, best])
        if verify and np.any(ok):
            good = np.max(np.abs(fk(np.where(ok[:, None], out, 0.0)) - poses[1:]), axis=(1, 2)) <= tol
            if not np.all(good[ok]):  # a spurious branch nearest: verify them all, as the rule does
                valid = fits & (np.max(np.abs(fk(np.where(fits[..., None], W, 0.0)) - poses[1:, None]), axis=(2, 3)) <= tol)
                d2 = np.where(valid, d2, np.inf)
                best = np.argmin(d2, axis=1)
                out, ok = W[rows, best], np.isfinite(d2[rows, best])
        return out, ok

    # a guess: follow the nearest branch of an unwrapped running estimate
    guess = np.empty((n + 1, 6))
    guess[0] = q0
    prev = np.broadcast_to(q0, (n, 6)).copy()
    for _ in range(4):
        Q1, ok = choose(prev, verify=False)
        if not np.all(ok):
            return None
        guess[1:] = Q1
        if np.array_equal(prev, guess[:-1]):
            break
        prev = guess[:-1].copy()
    Q1, ok = choose(guess[:-1])
    if not np.all(ok) or not np.array_equal(Q1, guess[1:]):
        return None
    if np.max(np.abs(np.diff(guess, axis=0))) > max_joint_jump:
        return None
    return guess


def _follow_step_by_step(q0, poses, limits, max_joint_jump) -> tuple[np.ndarray, np.ndarray]:
    n = len(poses) - 1
    Q = np.empty((n + 1, 6))
    Q[0] = q0
    for k in range(1, n + 1):
        q = _nearest_branch(poses[k], limits, Q[k - 1])
        if q is None:
            raise LinearPathError(f"no IK within the joint limits at {100 * k / n:.0f}% of the straight move")
        if np.max(np.abs(q - Q[k - 1])) > max_joint_jump:
            raise LinearPathError(
                f"the straight move needs a configuration change at {100 * k / n:.0f}% of the path"
            )
        Q[k] = q
    return Q, poses[:, :3, 3].copy()


def _nearest_branch(T: np.ndarray, limits: JointLimits, reference: np.ndarray, tol: float = 1e-6) -> np.ndarray | None:
    """`ik_nearest` without building the sorted list: the same branch, fewer array calls."""
    S = _raw_ik(T)
    if not len(S):
        return None
    W, ok = _wrap_many(S, limits, reference)
    W = W[ok]
    if not len(W):
        return None
    W = W[np.max(np.abs(fk(W) - T), axis=(1, 2)) <= tol]
    if not len(W):
        return None
    return W[int(np.argmin(np.sum((W - reference) ** 2, axis=1)))]
