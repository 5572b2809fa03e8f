study: bad_study
model: ../good/small_rotor.yaml
analysis:
  type: optimise
  variables:
    - {name: supports.support2.k_b, lower: 1.0e5, upper: 1.0e7}
