study: ../escape
model: ../good/small_rotor.yaml
analysis: {type: python:_fake_analysis}
