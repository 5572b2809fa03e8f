study: bad_study
model: ../good/small_rotor.yaml
grid:
  zip:
    supports.left.k_b: [1.0e6, 2.0e6, 3.0e6]
    supports.right.k_b: [1.0e6, 2.0e6]
analysis: {type: python:_fake_analysis}
