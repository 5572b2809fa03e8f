"""Cubic support restoring force (SPEC §3), acting per axis as in the paper.

The linear part k_b sits in K; this law is the cubic load only: F = −k_bnl (v³, w³).
"""

from __future__ import annotations

import functools

import casadi as ca

from rotordesign.system import ForceLaw

PARAMS = ("k_bnl",)


@functools.cache  # one law object: functions built from it (HB's AFT) can be reused
def cubic_support_law() -> ForceLaw:
    u, v, p = ca.SX.sym("u", 2), ca.SX.sym("v", 2), ca.SX.sym("p", 1)
    f = -p[0] * u**3
    return ForceLaw(
        name="cubic",
        function=ca.Function("cubic", [u, v, p], [f], ["u", "v", "p"], ["f"]),
        param_names=PARAMS,
    )
