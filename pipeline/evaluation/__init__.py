"""Objective checks of a handover (the companion benchmark's stability, plan, reach, affordance, safe).

`evaluate_trial` scores a trial of this harness, `evaluate_recorded` a recorded
`handover.trial.v1` trial of the companion benchmark; both return a `TrialMetrics`.
"""
from pipeline.evaluation.records import CHECKS, METRICS_SCHEMA, TrialMetrics, first_failure, make_metrics

__all__ = ["CHECKS", "METRICS_SCHEMA", "TrialMetrics", "first_failure", "make_metrics", "evaluate_trial",
           "evaluate_recorded", "load_recorded_trial"]


def __getattr__(name):
    if name == "evaluate_trial":
        from pipeline.evaluation.harness import evaluate_trial

        return evaluate_trial
    if name in ("evaluate_recorded", "load_recorded_trial"):
        from pipeline.evaluation import recorded

        return getattr(recorded, name)
    raise AttributeError(name)
