study: bad_study
model: ../good/small_rotor.yaml
analysis:
  type: optimise
  variables:
    - {name: supports.left.sfd.C, lower: 1.0e-5, upper: 1.0e-4}
