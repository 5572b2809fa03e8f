study: bad_study
analysis: {type: python:_fake_analysis}
