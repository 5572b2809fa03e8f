name: bad
material: {E: 2.1e11, rho: 7850}
shaft: [{length: 1.0, outer_radius: 0.02}]
masses:
  d1: {position: 0.5, m: 3.0, m: 30.0}
supports: {s1: {position: 0.0, k_b: 1.0e6}}
