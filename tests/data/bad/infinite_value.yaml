name: bad
material: {E: .inf, rho: 7850}
shaft: [{length: 1.0, outer_radius: 0.02}]
supports: {s1: {position: 0.0, k_b: 1.0e6}}
