"""Closed-form UR5e inverse kinematics for many poses at once (numpy).

The straight-move follower and the pick test ask for the IK of tens to thousands of
poses in one go; `ur-analytic-ik` answers one pose per call, so the per-call overhead
dominates there. This is the same closed form (the eight branches of a UR arm:
shoulder left/right, wrist up/down, elbow up/down; Hawkins, "Analytic Inverse
Kinematics for the Universal Robots UR-5/UR-10 Arms", 2013) written over an array of
poses from the published DH parameters, checked against `ur-analytic-ik` and FK in
the tests. Branches that do not exist (a pose out of reach) are NaN; a wrist
singularity (sin q5 = 0) leaves q6 free and takes q6 = 0 on the first wrist branch and pi on
the second, as the one-pose solver does.
"""
from __future__ import annotations

import numpy as np

from pipeline.robot.kinematics import UR5E_A, UR5E_ALPHA, UR5E_D

_D1, _A2, _A3, _D4, _D5, _D6 = UR5E_D[0], UR5E_A[1], UR5E_A[2], UR5E_D[3], UR5E_D[4], UR5E_D[5]
_SINGULAR = 1e-10


def _dh(i: int, theta: np.ndarray) -> np.ndarray:
    """DH matrix of joint i (0-based) at angles theta (...) -> (..., 4, 4)."""
    ct, st = np.cos(theta), np.sin(theta)
    ca, sa = np.cos(UR5E_ALPHA[i]), np.sin(UR5E_ALPHA[i])
    A = np.zeros(np.shape(theta) + (4, 4))
    A[..., 0, 0], A[..., 0, 1], A[..., 0, 2], A[..., 0, 3] = ct, -st * ca, st * sa, UR5E_A[i] * ct
    A[..., 1, 0], A[..., 1, 1], A[..., 1, 2], A[..., 1, 3] = st, ct * ca, -ct * sa, UR5E_A[i] * st
    A[..., 2, 1], A[..., 2, 2], A[..., 2, 3] = sa, ca, UR5E_D[i]
    A[..., 3, 3] = 1.0
    return A


def _inv(T: np.ndarray) -> np.ndarray:
    out = np.zeros_like(T)
    R = np.swapaxes(T[..., :3, :3], -1, -2)
    out[..., :3, :3] = R
    out[..., :3, 3] = -np.einsum("...ij,...j->...i", R, T[..., :3, 3])
    out[..., 3, 3] = 1.0
    return out


def ik_many(T_base_flange: np.ndarray) -> np.ndarray:
    """All eight IK branches of every pose (N, 4, 4) -> (N, 8, 6) radians in (-pi, pi], NaN where none.

    Branch order: q1 (2) x q5 (2) x q3 (2). Not wrapped into joint limits and not
    FK-verified: callers do both, as for the one-pose solver.
    """
    T = np.asarray(T_base_flange, float).reshape(-1, 4, 4)
    n = len(T)
    with np.errstate(invalid="ignore", divide="ignore"):
        # q1: the wrist centre P05 seen from the base, two shoulder branches
        p05 = T[:, :3, 3] - _D6 * T[:, :3, 2]
        r = np.hypot(p05[:, 0], p05[:, 1])
        phi = np.arccos(_D4 / r)  # NaN when the wrist centre is inside the shoulder cylinder
        psi = np.arctan2(p05[:, 1], p05[:, 0])
        q1 = psi[:, None] + np.stack([phi, -phi], axis=1) + np.pi / 2  # (N, 2)
        s1, c1 = np.sin(q1), np.cos(q1)
        px, py = T[:, None, 0, 3], T[:, None, 1, 3]
        # q5: two wrist branches per q1
        a5 = np.arccos(np.clip((px * s1 - py * c1 - _D4) / _D6, -1.0 - 1e-12, 1.0 + 1e-12).clip(-1.0, 1.0))
        bad5 = np.abs((px * s1 - py * c1 - _D4) / _D6) > 1.0 + 1e-9
        a5 = np.where(bad5, np.nan, a5)
        q5 = np.stack([a5, -a5], axis=2)  # (N, 2, 2)
        s5 = np.sin(q5)
        R = T[:, :3, :3]
        # q6 from the base axes seen in the flange frame
        y = (-R[:, None, None, 0, 1] * s1[..., None] + R[:, None, None, 1, 1] * c1[..., None]) / s5
        x = (R[:, None, None, 0, 0] * s1[..., None] - R[:, None, None, 1, 0] * c1[..., None]) / s5
        q6 = np.where(np.abs(s5) < _SINGULAR, np.array([0.0, np.pi]), np.arctan2(y, x))  # (N, 2, 2)
        # T14 = inv(T01) T06 inv(T45 T56): the planar 2-3-4 chain
        Q1 = np.broadcast_to(q1[:, :, None], q5.shape)
        T01 = _dh(0, Q1)
        T45 = _dh(4, q5)
        T56 = _dh(5, q6)
        T14 = _inv(T01) @ T[:, None, None] @ _inv(T45 @ T56)
        p13 = T14[..., :3, 3] - _D4 * T14[..., :3, 1]
        L2 = np.sum(p13 * p13, axis=-1)
        c3 = (L2 - _A2 ** 2 - _A3 ** 2) / (2 * _A2 * _A3)
        c3 = np.where(np.abs(c3) > 1.0 + 1e-9, np.nan, np.clip(c3, -1.0, 1.0))
        a3 = np.arccos(c3)
        q3 = np.stack([a3, -a3], axis=3)  # (N, 2, 2, 2)
        L = np.sqrt(L2)[..., None]
        q2 = -np.arctan2(p13[..., None, 1], -p13[..., None, 0]) + np.arcsin(np.clip(_A3 * np.sin(q3) / L, -1.0, 1.0))
        T12 = _dh(1, q2)
        T23 = _dh(2, q3)
        T34 = _inv(T23) @ _inv(T12) @ T14[..., None, :, :]
        q4 = np.arctan2(T34[..., 1, 0], T34[..., 0, 0])
    shape = q3.shape
    Q = np.stack([np.broadcast_to(q1[:, :, None, None], shape), q2, q3, q4,
                  np.broadcast_to(q5[..., None], shape), np.broadcast_to(q6[..., None], shape)], axis=-1)
    Q = Q.reshape(n, 8, 6)
    Q = (Q + np.pi) % (2 * np.pi) - np.pi
    Q[~np.all(np.isfinite(Q), axis=-1)] = np.nan
    return Q


def ik_wrapped_many(T_base_flange: np.ndarray, limits, tol: float = 1e-6) -> tuple[np.ndarray, np.ndarray]:
    """`kinematics.ik_wrapped` of every pose (N, 4, 4) in one batch: the branches (K, 6) that fit the
    limits, wrapped nearest zero and FK-verified to `tol`, and the pose each belongs to (K,)."""
    from pipeline.robot.kinematics import _wrap_many, fk

    T = np.asarray(T_base_flange, float).reshape(-1, 4, 4)
    S = ik_many(T).reshape(-1, 6)
    owner = np.repeat(np.arange(len(T)), 8)
    keep = np.all(np.isfinite(S), axis=1)
    S, owner = S[keep], owner[keep]
    if not len(S):
        return S, owner
    W, ok = _wrap_many(S, limits, np.zeros(6))
    W, owner = W[ok], owner[ok]
    if not len(W):
        return W, owner
    good = np.max(np.abs(fk(W) - T[owner]), axis=(1, 2)) <= tol
    return W[good], owner[good]
