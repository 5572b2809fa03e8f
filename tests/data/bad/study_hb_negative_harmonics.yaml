study: bad_study
model: ../good/small_rotor.yaml
analysis:
  type: hb
  n_harmonics: -1
