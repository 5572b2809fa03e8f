name: bad
material: {E: 2.1e11, rho: 7850}
shaft: [{length: 0.6, outer_radius: 0.02}, {length: 0.4, outer_radius: 0.015}]
supports:
  s1: {position: 0.0, k_b: 1.0e6}
  s2: {position: 1.2, k_b: 1.0e6}    # the shaft ends at 1.0 m
