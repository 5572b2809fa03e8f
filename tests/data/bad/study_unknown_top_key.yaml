study: bad_study
model: ../good/small_rotor.yaml
analysis: {type: python:_fake_analysis}
parameters: {supports.left.k_b: [1.0e6]}
