study: bad_study
model: ../good/small_rotor.yaml
analysis: {speeds_rpm: [1000]}
