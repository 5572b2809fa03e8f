# A uniform steel shaft on (nearly) rigid supports at its ends: a pinned-pinned Euler-Bernoulli
# beam, f_1 = (pi / 2 L^2) sqrt(E I / rho A) = 81.25 Hz for L = 1 m, r = 0.02 m.
name: pinned_shaft
material: {E: 2.1e11, rho: 7850}
shaft: [{length: 1.0, outer_radius: 0.02}]
mesh: {max_element_length: 0.05}
supports:
  a: {position: 0.0, k_b: 1e13}
  b: {position: 1.0, k_b: 1e13}
