"""The field's baselines as grasp policies over this project's candidates (one module each).

`fc_handover` (Meng et al.), `handover_va` (Lehotsky et al.), `contact_handover` (Wang et
al.): each re-implements its paper's published idea, names its source, and works on all
candidates at once; `common` holds what they share. `pipeline.methods` is the registry
that runs them (and the paper's own method) for a trial.
"""
