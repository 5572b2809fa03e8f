# a typo of the required k_b: the unknown key is the error, not a missing k_b
name: bad
material: {E: 2.1e11, rho: 7850}
shaft: [{length: 1.0, outer_radius: 0.02}]
supports: {s1: {position: 0.0, kb: 1.0e8}}
