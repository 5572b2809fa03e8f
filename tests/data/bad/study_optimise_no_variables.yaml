study: bad_study
model: ../good/small_rotor.yaml
analysis:
  type: optimise
  speed_range_rpm: [2000, 5000]
