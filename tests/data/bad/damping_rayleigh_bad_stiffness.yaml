name: bad
material: {E: 2.1e11, rho: 7850}
shaft: [{length: 1.0, outer_radius: 0.02}]
supports:
  s1: {position: 0.0, k_b: 1.0e6}
damping: {rayleigh: {alpha: 1.0, beta: 1.0e-5, stiffness: bearings}}
