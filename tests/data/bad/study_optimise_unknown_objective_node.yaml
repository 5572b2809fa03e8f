study: bad_study
model: ../good/small_rotor.yaml
analysis:
  type: optimise
  objective_nodes: [disc]
  variables:
    - {name: supports.left.k_b, lower: 1.0e5, upper: 1.0e7}
