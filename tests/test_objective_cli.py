"""`handover metrics` on recorded trials (the companion's and this harness's), the checks on a real
chain trial moved into failing cases, the benchmark's receivers, Table I and a tiny end-to-end run."""
from __future__ import annotations

import json
from dataclasses import replace
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from typer.testing import CliRunner

from pipeline.evaluation.records import CHECKS
from study.cli import app

TRIALS = Path(__file__).parent / "fixtures" / "r2handoversim" / "trials"
EXPECTED = {"intent_aware": None, "region_agnostic": "affordance", "execution_deviation": "safe",
            "missed_delivery": "reach"}
runner = CliRunner()
_SIMULATION: dict = {}  # the simulated robot of the module's harness trial (its logged motion)


@pytest.mark.parametrize("path", sorted(TRIALS.glob("*.json")), ids=lambda p: p.stem)
def test_metrics_command_on_the_recorded_trials(path):
    r = runner.invoke(app, ["metrics", "--trial", str(path), "--json"])
    assert r.exit_code == 0, r.output
    out = json.loads(r.stdout)
    variant = path.stem.split("_", 1)[1]
    assert out["first_failure"] == EXPECTED[variant]
    assert set(out["metrics"]) == set(CHECKS)
    assert [c for c in CHECKS if out["metrics"][c] is False] == ([] if EXPECTED[variant] is None else [EXPECTED[variant]])


def test_metrics_command_names_a_bad_file(tmp_path):
    p = tmp_path / "t.json"
    p.write_text("{not json")
    r = runner.invoke(app, ["metrics", "--trial", str(p), "--json"])
    assert r.exit_code != 0 and "t.json" in r.output and "line 1" in r.output
    p.write_text(json.dumps({"hello": 1}))
    r = runner.invoke(app, ["metrics", "--trial", str(p)])
    assert r.exit_code != 0 and "neither a trial of this harness" in r.output


# ---------------------------------------------------------------------- a trial of this harness
@pytest.fixture(scope="module")
def harness_trial():
    from pipeline.backends import make_executor, object_intent
    from pipeline.evaluation.receivers import StaticReceiverSource, delivery_pose, sample_receivers
    from pipeline.handover import Handover, TrialSpec
    from pipeline.lab import load_lab
    from pipeline.objects import load_catalogue
    from pipeline.records import Constraints

    lab, cat = load_lab(), load_catalogue()
    chain = Handover(lab, None, None, make_executor("sim", lab), cat, check_receiver=False)
    r = sample_receivers(2, 1)[1]
    robot = tuple(lab.T_world_base()[:3, 3])
    spec = TrialSpec(("hammer",), ("centre",), "FS+reach", Constraints.for_condition("FS"), seed=7, method="FS+reach")
    res = chain.run(spec, intent=object_intent(cat["hammer"], r.side), receiver=StaticReceiverSource(r, robot),
                    delivery=delivery_pose(r, robot))
    assert res.success and res.metrics is not None, res.failure
    _SIMULATION["last"] = chain.last_simulation
    return res, lab, cat


def test_a_chain_trial_carries_its_checks_and_they_re_evaluate_offline_from_its_json(harness_trial, tmp_path):
    from pipeline.jsonable import to_jsonable

    res, lab, cat = harness_trial
    m = res.metrics
    assert m.success and m.first_failure is None
    assert all(m.flags[c] is True for c in CHECKS)
    assert 0 < m.width_m <= 0.085 and m.finger_usage_share == 0.0
    # the whole path (retreat included) comes at least as close as the runner's own record up to the release
    assert m.min_gripper_hand_clearance_m <= res.execution.min_clearance_m + 1e-3
    data = to_jsonable(res)
    data.update(stage_times_s={}, min_clearance_m=0.0, planned_path={})  # what `handover deliver --json` adds
    p = tmp_path / "trial.json"
    p.write_text(json.dumps(data))
    r = runner.invoke(app, ["metrics", "--trial", str(p), "--json"])
    assert r.exit_code == 0, r.output
    out = json.loads(r.stdout)
    assert out["metrics"] == m.flags and out["first_failure"] is None
    assert out["numbers"]["min_gripper_hand_clearance_m"] == pytest.approx(m.min_gripper_hand_clearance_m, abs=1e-9)
    assert out["numbers"]["width_m"] == pytest.approx(m.width_m, abs=1e-12)


def test_the_rebuilt_path_is_the_one_the_simulated_robot_followed(harness_trial):
    from pipeline.evaluation.harness import executed_segments

    res, lab, _ = harness_trial
    _, Q, _ = _SIMULATION["last"].robot.log.arrays()
    P = np.vstack([s.Q for s in executed_segments(res, lab)])
    A, d = P[:-1], P[1:] - P[:-1]
    worst = 0.0
    for q in Q:  # every configuration the simulator logged lies on the rebuilt polyline
        t = np.clip(np.einsum("ij,ij->i", q - A, d) / np.maximum(np.einsum("ij,ij->i", d, d), 1e-18), 0.0, 1.0)
        worst = max(worst, float(np.linalg.norm(A + t[:, None] * d - q, axis=1).min()))
    assert len(Q) > 500 and worst < 1e-9


def test_the_rebuilt_lift_follows_the_recorded_displacement(harness_trial):
    from pipeline.evaluation.harness import executed_segments
    from pipeline.robot.kinematics import fk

    res, lab, _ = harness_trial
    keys = res.execution.key_poses
    T_fg, T_wb = lab.gripper.T_flange_grasp(), lab.T_world_base()
    tool = lambda q: (T_wb @ fk(np.asarray(q)) @ T_fg)[:3, 3]  # noqa: E731
    for d in (None, (0.06, -0.04, 0.12)):
        moved = replace(res, execution=replace(res.execution, key_poses=replace(keys, lift_world_m=d)))
        lift = executed_segments(moved, lab)[2]
        want = np.array((0.0, 0.0, lab.handover.lift_height_m) if d is None else d)
        assert np.allclose(tool(lift.Q[-1]) - tool(lift.Q[0]), want, atol=1e-4)


def test_a_result_logged_before_the_checks_existed_still_loads(harness_trial):
    from pipeline.handover import TrialResult
    from pipeline.jsonable import from_jsonable, to_jsonable

    res, _, _ = harness_trial
    data = to_jsonable(res)
    back = from_jsonable(TrialResult, json.loads(json.dumps(data)))
    assert back.metrics.flags == res.metrics.flags
    assert back.metrics.min_arm_hand_clearance_m == pytest.approx(res.metrics.min_arm_hand_clearance_m)
    del data["metrics"]
    assert from_jsonable(TrialResult, data).metrics is None


def test_the_same_trial_with_the_hand_moved_fails_safe_or_reach(harness_trial):
    from pipeline.delivery.frames import make_T
    from pipeline.evaluation.harness import evaluate_trial
    from pipeline.robot.kinematics import fk

    res, lab, cat = harness_trial
    e = res.execution
    # the hand where the gripper passes on its way to the pre-grasp pose: the path runs into it
    T_tool = lab.T_world_base() @ fk(np.asarray(e.key_poses.pregrasp)) @ lab.gripper.T_flange_grasp()
    T_hand = np.asarray(res.target.T_world_hand).copy()
    T_hand[:3, 3] = T_tool[:3, 3]
    m = evaluate_trial(replace(res, target=replace(res.target, T_world_hand=T_hand)), lab, cat)
    assert m.safe is False and m.min_gripper_hand_clearance_m == 0.0
    # the hand 0.6 m away from where the object was delivered: the object misses the reach sphere
    far = make_T(None, (0.0, 0.0, 0.6)) @ np.asarray(res.target.T_world_hand)
    m = evaluate_trial(replace(res, target=replace(res.target, T_world_hand=far)), lab, cat)
    assert m.reach is False and m.reach_gap_m > 0.3 and m.first_failure == "reach"


def test_export_cells_follow_the_trials_checks(harness_trial):
    from study.export import TRIAL_COLUMNS, _check_cells
    from study.export_codebook import trial_columns
    from study.protocol import load_study_protocol

    res, _, _ = harness_trial
    cells = _check_cells(res.metrics)
    assert set(cells) <= set(TRIAL_COLUMNS)
    assert cells["check_safe"] is True and cells["check_first_failure"] is None
    assert cells["min_gripper_hand_clearance_m"] == pytest.approx(res.metrics.min_gripper_hand_clearance_m)
    assert all(v is None for v in _check_cells(None).values())
    assert set(trial_columns(load_study_protocol())) == set(TRIAL_COLUMNS)


# ---------------------------------------------------------------------- receivers and Table I
def test_receivers_are_seeded_alternate_hands_and_stay_in_the_sampling_box():
    from pipeline.evaluation.receivers import load_sampling, sample_receivers

    s = load_sampling()
    a, b = sample_receivers(20, 1), sample_receivers(20, 1)
    assert a == b and a != sample_receivers(20, 2)
    assert [r.side for r in a[:4]] == ["left", "right", "left", "right"]
    P = np.array([r.palm_position for r in a])
    assert np.all(P >= np.array(s.position_min)) and np.all(P <= np.array(s.position_max))
    for r in a:
        T = r.T_world_hand()
        assert np.allclose(T[:3, :3].T @ T[:3, :3], np.eye(3), atol=1e-9) and np.linalg.det(T[:3, :3]) > 0
        # the template's normal and finger direction turned by the sampled angles (extrinsic x-y-z)
        from scipy.spatial.transform import Rotation

        R = Rotation.from_euler("xyz", r.rpy_deg, degrees=True).as_matrix()
        assert np.allclose(T[:3, 2], R @ np.asarray(s.palm_normal[r.side]), atol=1e-9)
        f = R @ np.asarray(s.finger_direction[r.side])
        assert float(T[:3, 0] @ f) > 0.99 and abs(float(T[:3, 2] @ T[:3, 0])) < 1e-9


def test_table_one_takes_equal_object_means_and_first_failure_shares():
    from analysis.benchmark import table_markdown, table_one, published_rows

    rows = []
    # object a: 4 trials, 3 successes, 1 plan failure; object b: 2 trials, 0 successes (reach, safe)
    for ok, ff, p, e in [(True, None, 1.0, 10.0)] * 3 + [(False, "plan", 2.0, 0.0)]:
        rows.append(dict(method="M", object="a", receiver="r", success=ok, first_failure=ff, plan_s=p, exec_s=e))
    rows += [dict(method="M", object="b", receiver="r", success=False, first_failure="reach", plan_s=0.5, exec_s=4.0),
             dict(method="M", object="b", receiver="r", success=False, first_failure="safe", plan_s=0.5, exec_s=6.0)]
    t = table_one(pd.DataFrame(rows))
    r = t.loc["M"]
    assert r["SR"] == pytest.approx(100 * (0.75 + 0.0) / 2)
    assert r["Fplan"] == pytest.approx(100 * (0.25 + 0) / 2) and r["Freach"] == pytest.approx(25.0)
    assert r["Fsafe"] == pytest.approx(25.0) and r["Fstab"] == 0.0
    assert r["Tplan"] == pytest.approx((1.25 + 0.5) / 2) and r["Texec"] == pytest.approx((7.5 + 5.0) / 2)
    assert r["Ttot"] == pytest.approx(r["Tplan"] + r["Texec"]) and r["trials"] == 6
    md = table_markdown(t, published_rows())
    assert "| M (this harness) | 37.5 |" in md
    assert "Intent-Handover (published, R2HandoverSim Table I, avg.) | 67.9 | 2.47 | 8.83 | 11.30 | 3.9 | 15.6" in md
    with pytest.raises(ValueError, match="row 1: first_failure 'crash'"):
        table_one(pd.DataFrame([dict(rows[0], first_failure="crash")]))


# ---------------------------------------------------------------------- the benchmark end to end
@pytest.mark.slow
def test_benchmark_end_to_end_writes_every_output(tmp_path):
    out = tmp_path / "bench"
    r = runner.invoke(app, ["benchmark", "--receivers", "2", "--seed", "1", "--out", str(out), "--object", "hammer",
                            "--object", "bottle", "--method", "FS+reach", "--method", "fc-handover", "--workers", "1"])
    assert r.exit_code == 0, r.output
    trials = json.loads((out / "trials.json").read_text())
    assert isinstance(trials, list) and len(trials) == 2 * 2 * 2
    for t in trials:
        for key in ("method", "object", "receiver", "success", "first_failure", *CHECKS, "min_clearance_m",
                    "plan_s", "exec_s"):
            assert key in t, key
        assert t["method"] in ("FS+reach", "fc-handover") and t["object"] in ("hammer", "bottle")
        assert isinstance(t["success"], bool)
        assert t["first_failure"] in (None, *CHECKS)
        assert all(t[c] in (True, False, None) for c in CHECKS)
        assert t["success"] == (t["first_failure"] is None and all(t[c] is True for c in ("stability", "plan",
                                                                                          "reach", "safe")))
        if t["min_clearance_m"] is not None:
            assert t["min_clearance_m"] >= 0
    assert {(t["receiver"][-1], t["side"]) for t in trials} == {("L", "left"), ("R", "right")}
    csv = pd.read_csv(out / "trials.csv")
    assert len(csv) == len(trials) and list(csv["method"]) == [t["method"] for t in trials]
    md = (out / "table.md").read_text()
    assert "FS+reach (this harness)" in md and "(published, R2HandoverSim Table I, avg.)" in md
    assert (out / "figure.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    summary = json.loads((out / "summary.json").read_text())
    assert summary["trials"] == 8 and summary["methods_summary"]["FS+reach"]["trials"] == 4
    # the receivers' file requires a reference IK: the draws it took and how many it rejected are recorded
    assert summary["require_reference_ik"] is True
    assert summary["receiver_draws"] == 2 + summary["receivers_rejected"] and summary["receivers_rejected"] > 0
    assert f"kept of {summary['receiver_draws']:,} draws; {summary['receivers_rejected']:,} rejected" in md
    # the same seed gives the same trials (times aside)
    r2 = runner.invoke(app, ["benchmark", "--receivers", "2", "--seed", "1", "--out", str(tmp_path / "b2"),
                             "--object", "hammer", "--object", "bottle", "--method", "FS+reach", "--method",
                             "fc-handover", "--workers", "1"])
    assert r2.exit_code == 0, r2.output
    again = json.loads((tmp_path / "b2" / "trials.json").read_text())
    strip = lambda d: {k: v for k, v in d.items() if not k.endswith("_s")}  # noqa: E731
    assert [strip(t) for t in again] == [strip(t) for t in trials]


def test_benchmark_refuses_unknown_methods_and_objects(tmp_path):
    r = runner.invoke(app, ["benchmark", "--receivers", "1", "--out", str(tmp_path), "--method", "magic"])
    assert r.exit_code != 0 and "magic" in r.output and "FS+reach" in r.output
    r = runner.invoke(app, ["benchmark", "--receivers", "1", "--out", str(tmp_path), "--object", "anvil"])
    assert r.exit_code != 0 and "anvil" in r.output
