"""The recursive Newton–Euler programs agree with the Lagrangian (Christoffel) construction."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import EXAMPLES

import modelgen
from modelgen.evaluation.casadi_bridge import casadi_function

ROBOTS = ["planar2.yaml", "rrp3.yaml", "arm3_dh.urdf", "puma560.yaml", "arm7.yaml"]


@pytest.mark.parametrize("robot_file", ROBOTS)
def test_rnea_bias_and_polarised_regressor_equal_christoffel_forms(robot_file):
    model = modelgen.derive(modelgen.load_robot(EXAMPLES / robot_file))
    num = modelgen.numeric(model)
    args = [("q", model.q), ("qd", model.qd), ("v", model.v), ("vd", model.vd), ("geo", model.geometry_symbols)]
    f_h = casadi_function(
        "h",
        model.tape,
        [("q", model.q), ("qd", model.qd), ("theta", model.theta_std), ("geo", model.geometry_symbols)],
        [("h", model.bias_compact)],
    )
    f_y = casadi_function("Y", model.tape, args, [("Y", model.Y_recursive_compact)])
    rng = np.random.default_rng(21)
    geo = num.geometry()
    for _ in range(10):
        q, qd, v, vd = (rng.uniform(-2, 2, model.n) for _ in range(4))
        h_ref = num.C(q, qd) @ qd + num.phi(q)  # Christoffel C from the Lagrangian derivation
        np.testing.assert_allclose(np.array(f_h(q, qd, num.theta_std(), geo)).ravel(), h_ref, rtol=1e-12, atol=1e-12)
        Y = np.array(f_y(q, qd, v, vd, geo))
        lhs = num.D(q) @ vd + num.C(q, qd) @ v + num.phi(q)  # Slotine–Li form, v ≠ q̇
        np.testing.assert_allclose(Y @ num.theta_std(), lhs, rtol=1e-11, atol=1e-11)
