study: bad_study
model: no_such_model.yaml
analysis: {type: python:_fake_analysis}
