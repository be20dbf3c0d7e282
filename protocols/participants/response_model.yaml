# How simulated participants answer the questionnaires (handover.response_model.v1).
# Written by benchmarks/calibrate_response_model.py (the `calibration` block says how);
# docs/simulated-participants.md explains every parameter. Scale points on 1..7,
# clearances in metres.
schema: handover.response_model.v1
measures:
  competence: {base: 6.163, covered: -2.181, threat: 0.0, failure: -1.5, wrong_object: -1.0, clarified: -0.1}
  reliability: {base: 5.847, covered: -1.242, threat: 0.0, failure: -1.5, wrong_object: -1.0, clarified: 0.0}
  benevolence: {base: 5.418, covered: -0.321, threat: 0.0, failure: -0.5, wrong_object: -0.3, clarified: 0.1}
  safety: {base: 6.92, covered: 0.0, threat: -6.0, failure: -1.0, wrong_object: 0.0, clarified: 0.0}
  comfort: {base: 6.102, covered: 0.0, threat: -2.009, failure: -1.5, wrong_object: -0.5, clarified: -0.1}
clearance:
  midpoint_m: {execution: 0.03, selection: 0.107}
  width_m: {execution: 0.01, selection: 0.015}
traits:
  offset_sd: {competence: 0.444, reliability: 0.503, benevolence: 1.134, safety: 0.0, comfort: 0.68}
  block_sd: {competence: 0.545, reliability: 0.41, benevolence: 0.527, safety: 0.526, comfort: 0.6}
  general_sd: 0.3
  sensitivity_sd: 0.3
  acquiescence_sd: 0.2
  item_noise_sd: 0.6
  does_not_fit_rate: 0.01
calibration:
  by: benchmarks/calibrate_response_model.py
  source: execution
  seed: 2026
  fit_participants: 600
  iterations: 4
  fitted:
    competence: [base, covered]
    reliability: [base, covered]
    benevolence: [base, covered]
    safety: [base, threat]
    comfort: [base, covered, threat]
    traits: [offset_sd, block_sd]
    clearance: [midpoint_m.execution]
