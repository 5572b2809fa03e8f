study: bad_study
model: ../good/small_rotor.yaml
analysis:
  type: hb
  speed_range_rpm: [5000, 2000]
