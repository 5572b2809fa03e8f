study: bad_study
model: ../good/small_rotor.yaml
overrides:
  supports.left.sfd: {mu: 0.03, R: 0.025, L: 0.005, C: -5.0e-5}
analysis: {type: python:_fake_analysis}
