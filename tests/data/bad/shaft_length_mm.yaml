name: bad
material: {E: 2.1e11, rho: 7850}
shaft: [{length: 600, outer_radius: 0.015}]
mesh: {max_element_length: 0.03}
supports:
  s1: {position: 0.02, k_b: 1.0e6}
