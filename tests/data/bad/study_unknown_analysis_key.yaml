study: bad_study
model: ../good/small_rotor.yaml
analysis: {type: python:_fake_analysis, delay: 1.0}   # the field is delay_s
