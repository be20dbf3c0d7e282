"""The batched closed-form IK gives the branches `ur-analytic-ik` gives, pose by pose."""
from __future__ import annotations

import numpy as np
import pytest

from pipeline.robot.ik_batch import ik_many, ik_wrapped_many
from pipeline.robot.kinematics import JointLimits, _raw_ik, fk, ik_wrapped


def _same_set(a: np.ndarray, b: np.ndarray, tol: float = 1e-6) -> bool:
    """Whether two sets of joint vectors are equal up to 2 pi per joint."""
    def covered(x, ys):
        return len(ys) and np.min(np.max(np.abs((ys - x + np.pi) % (2 * np.pi) - np.pi), axis=1)) <= tol
    return all(covered(x, b) for x in a) and all(covered(y, a) for y in b)


def test_every_branch_matches_the_one_pose_solver_on_random_configurations():
    rng = np.random.default_rng(7)
    q = rng.uniform(-np.pi, np.pi, (400, 6))
    T = fk(q)
    S = ik_many(T)
    assert S.shape == (400, 8, 6)
    for k in range(len(T)):
        mine = S[k][np.all(np.isfinite(S[k]), axis=1)]
        assert _same_set(mine, _raw_ik(T[k])), k
        assert np.max(np.abs(fk(mine) - T[k])) < 1e-9
        # the configuration the pose came from is one of its branches
        assert _same_set(q[k:k + 1], mine[np.argmin(np.max(np.abs((mine - q[k] + np.pi) % (2 * np.pi) - np.pi), axis=1))][None])


def test_a_pose_out_of_reach_has_no_branch():
    T = fk(np.zeros(6))
    T[:3, 3] = (2.0, 0.0, 0.3)  # two metres out, beyond the UR5e's 0.85 m
    assert np.all(np.isnan(ik_many(T[None])))
    assert len(_raw_ik(T)) == 0


def test_a_wrist_singularity_is_answered_like_the_one_pose_solver():
    q = np.array([0.3, -1.1, 1.4, -0.9, 0.0, 0.7])  # q5 = 0: q4 and q6 turn about one axis
    T = fk(q)
    S = ik_many(T[None])[0]
    mine = S[np.all(np.isfinite(S), axis=1)]
    assert len(mine)
    assert np.max(np.abs(fk(mine) - T)) < 1e-9
    assert _same_set(mine, _raw_ik(T), tol=1e-5)


@pytest.mark.parametrize("tol", [1e-6, 1e-5])
def test_wrapped_many_equals_the_one_pose_wrapping(tol):
    limits = JointLimits(np.full(6, -2 * np.pi), np.full(6, 2 * np.pi)) if tol == 1e-6 else JointLimits(
        np.array([-3.0, -3.2, -2.8, -3.5, -3.5, -6.0]), np.array([3.0, 0.1, 2.8, 3.5, 3.5, 6.0]))
    rng = np.random.default_rng(3)
    T = fk(rng.uniform(-np.pi, np.pi, (60, 6)))
    W, owner = ik_wrapped_many(T, limits, tol=tol)
    for k in range(len(T)):
        one = ik_wrapped(T[k], limits, tol=tol)
        assert len(one) == np.count_nonzero(owner == k)
        assert _same_set(W[owner == k], one, tol=1e-9)
        assert limits.contains(W[owner == k]).all()
