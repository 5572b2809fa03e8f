study: bad_study
model: ../ross/three_disks_by_hand.yaml
overrides: {masses.dO.m: 40.0}
analysis: {type: python:_fake_analysis}
