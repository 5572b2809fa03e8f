"""rotordesign: high-speed flexible rotors with squeeze film dampers.

One CasADi model of a finite-element rotor serves Newmark time integration, a CasADi integrator
cross-check, harmonic balance with continuation and stability, and Ipopt design optimisation.
Heavy modules are imported on first use; ``import rotordesign`` itself is light.
"""

__version__ = "0.1.0"
