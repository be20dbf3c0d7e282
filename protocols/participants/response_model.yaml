# How simulated participants answer the questionnaires (handover.response_model.v1).
# Written by benchmarks/calibrate_response_model.py (the `calibration` block says how);
# docs/simulated-participants.md explains every parameter. Scale points on 1..7,
# clearances in metres.
schema: handover.response_model.v1
measures:
  competence: {base: 6.186, covered: -2.137, threat: 0.0, failure: -1.5, wrong_object: -1.0, clarified: -0.1}
  reliability: {base: 5.894, covered: -1.395, threat: 0.0, failure: -1.5, wrong_object: -1.0, clarified: 0.0}
  benevolence: {base: 5.43, covered: -0.396, threat: 0.0, failure: -0.5, wrong_object: -0.3, clarified: 0.1}
  safety: {base: 7.0, covered: 0.0, threat: -5.598, failure: -1.0, wrong_object: 0.0, clarified: 0.0}
  comfort: {base: 6.108, covered: 0.0, threat: -1.951, failure: -1.5, wrong_object: -0.5, clarified: -0.1}
clearance:
  midpoint_m: {execution: 0.03, selection: 0.107}
  width_m: {execution: 0.01, selection: 0.015}
traits:
  offset_sd: {competence: 0.441, reliability: 0.5, benevolence: 1.137, safety: 0.0, comfort: 0.681}
  block_sd: {competence: 0.536, reliability: 0.4, benevolence: 0.519, safety: 0.566, comfort: 0.605}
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
