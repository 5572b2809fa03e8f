study: bad_study
model: ../good/small_rotor.yaml
analysis: {type: python:_fake_analysis}
outputs: {nodes: [left, Disk]}
