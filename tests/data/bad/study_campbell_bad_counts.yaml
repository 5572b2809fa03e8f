study: bad_study
model: ../good/small_rotor.yaml
analysis:
  type: campbell
  n_speeds: 1
