study: bad_study
model: ../good/small_rotor.yaml
grid:
  product:
    supports.left.k_b: [1.0e6, 2.0e6]
    supports.left.k_b: [3.0e6]
analysis: {type: python:_fake_analysis}
