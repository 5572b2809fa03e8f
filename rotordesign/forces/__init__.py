"""Force laws, each written once as a pointwise CasADi function (see :class:`ForceLaw`)."""

from rotordesign.forces.cubic import cubic_support_law
from rotordesign.forces.sfd import sfd_law
from rotordesign.forces.unbalance import unbalance_vectors

__all__ = ["cubic_support_law", "sfd_law", "unbalance_vectors"]
