study: bad_study
model: ../good/small_rotor.yaml
analysis:
  type: optimise
  variables:
    - {name: supports.left.k_b, lower: 1.0e5, upper: 1.0e7}
  limits: {amplitude_disk: 25}
