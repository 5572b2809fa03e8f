study: bad_study
model: ../good/small_rotor.yaml
analysis:
  type: time
  integrator: foo
