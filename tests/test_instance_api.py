"""The instance API of an exported law (``<id>_init``, ``<id>_step``, ``<id>_reset``), driven by a C program.

Checked against independent numbers: the quintic's closed form at the times the clock must give
(t0 + k dt, counted again from the sample where dt changes), bit-identical replays after a reset,
two instances side by side equal to each alone, and the faults of a bad sample period or parameter.
"""

from __future__ import annotations

import shutil
import subprocess

import numpy as np
import pytest
from conftest import EXAMPLES

from modelgen.export import export_controller

ROBOT = EXAMPLES / "planar2.yaml"
CC = shutil.which("gcc") or shutil.which("clang")
pytestmark = pytest.mark.skipif(CC is None, reason="needs a C compiler")
FLAGS = ["-std=c99", "-Wall", "-Wextra", "-Wpedantic", "-Werror", "-O2"]


def _run(folder, work, main: str, single: bool = False) -> str:
    """Compile ``main`` with the exported library in ``folder`` (into ``work``) and return what it prints."""
    (work / "check.c").write_text(main)
    sources = [str(p) for p in folder.glob("*.c")] + [str(work / "check.c")]
    exe = work / "check"
    flags = [*FLAGS, "-DRT_SINGLE"] if single else FLAGS
    proc = subprocess.run([CC, *flags, f"-I{folder}", *sources, "-o", str(exe), "-lm"], capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr
    proc = subprocess.run([str(exe)], capture_output=True, text=True)
    assert proc.returncode == 0, (proc.returncode, proc.stdout[-2000:])
    return proc.stdout


@pytest.fixture(scope="module")
def quintic(tmp_path_factory):
    out = tmp_path_factory.mktemp("quintic") / "lib"
    return export_controller("trajectory_quintic", ROBOT, "host", "double", out).folder


@pytest.fixture(scope="module")
def slotine(tmp_path_factory):
    out = tmp_path_factory.mktemp("slotine") / "lib"
    return export_controller("slotine_li", ROBOT, "host", "double", out).folder


def _quintic(t: np.ndarray, T: float = 2.0) -> np.ndarray:
    """Rest-to-rest quintic from 0 to 1 over [0, T] (the defaults): 10 s^3 - 15 s^4 + 6 s^5, s = t / T."""
    s = np.clip(t / T, 0.0, 1.0)
    return 10 * s**3 - 15 * s**4 + 6 * s**5


def test_the_clock_counts_samples_and_restarts_where_the_period_changes(quintic, tmp_path):
    main = r"""
#include <stdio.h>
#include "planar2_trajectory_quintic.h"
int main(void) {
    planar2_trajectory_quintic_Instance c;
    planar2_trajectory_quintic_Params p;
    planar2_trajectory_quintic_Inputs u = {0};
    planar2_trajectory_quintic_Outputs y;
    int k;
    planar2_trajectory_quintic_defaults(&p);
    if (planar2_trajectory_quintic_init(&c, &p, &u, 0.05) != 0) return 2;
    for (k = 0; k < 50; k++) {
        if (planar2_trajectory_quintic_step(&c, &u, 0.01, &y) != 0) return 3;
        printf("%.17g %.17g\n", y.q_d[0], y.qd_d[1]);
    }
    for (k = 0; k < 80; k++) {
        if (planar2_trajectory_quintic_step(&c, &u, 0.02, &y) != 0) return 3;
        printf("%.17g %.17g\n", y.q_d[0], y.qd_d[1]);
    }
    printf("%.17g\n", planar2_trajectory_quintic_time(&c));
    return 0;
}
"""
    lines = _run(quintic, tmp_path, main).split("\n")
    values = np.array([[float(v) for v in line.split()] for line in lines[:130]])
    # sample k at 0.05 + 0.01 k (k < 50); from the 51st sample on, 0.55 + 0.02 j
    t = np.concatenate([0.05 + 0.01 * np.arange(50), 0.55 + 0.02 * np.arange(80)])
    np.testing.assert_allclose(values[:, 0], _quintic(t), rtol=0, atol=1e-14)
    s = np.clip(t / 2.0, 0.0, 1.0)
    np.testing.assert_allclose(values[:, 1], (30 * s**2 - 60 * s**3 + 30 * s**4) / 2.0, rtol=0, atol=1e-14)
    assert float(lines[130]) == pytest.approx(0.55 + 0.02 * 80, abs=1e-15)  # the next sample's time


SLOTINE_MAIN = r"""
#include <math.h>
#include <stdio.h>
#include "planar2_slotine_li.h"
typedef planar2_slotine_li_Inputs In;
static void inputs(int k, double phase, In *u) {
    const double t = 0.001 * k;
    u->q_d[0] = 0.5 * sin(t + phase); u->q_d[1] = 0.25 * sin(2 * t);
    u->qd_d[0] = 0.5 * cos(t + phase); u->qd_d[1] = 0.5 * cos(2 * t);
    u->qdd_d[0] = -0.5 * sin(t + phase); u->qdd_d[1] = -sin(2 * t);
    u->q[0] = 0.2 + 0.1 * sin(3 * t); u->q[1] = -0.2 + 0.1 * cos(t);
    u->qd[0] = 0.3 * cos(3 * t); u->qd[1] = -0.1 * sin(t);
}
int main(void) {
    static planar2_slotine_li_Instance a, b, alone;
    planar2_slotine_li_Params pa, pb;
    planar2_slotine_li_Outputs y;
    In u;
    int k, run;
    planar2_slotine_li_defaults(&pa);
    pb = pa;
    pb.KD[0] = 25.0;
    pb.Gamma[2] = 0.5;
    inputs(0, 0.0, &u);
    if (planar2_slotine_li_init(&a, &pa, &u, 0.0) != 0) return 2;
    inputs(0, 1.0, &u);
    if (planar2_slotine_li_init(&b, &pb, &u, 0.0) != 0) return 2;
    /* a and b interleaved */
    for (k = 0; k < 500; k++) {
        inputs(k, 0.0, &u);
        if (planar2_slotine_li_step(&a, &u, 0.001, &y) != 0) return 3;
        printf("A %a %a\n", y.tau[0], a.x.theta_hat[2]);
        inputs(k, 1.0, &u);
        if (planar2_slotine_li_step(&b, &u, 0.001, &y) != 0) return 3;
        printf("B %a %a\n", y.tau[0], b.x.theta_hat[2]);
    }
    /* b's law alone, twice: the second run after a reset */
    inputs(0, 1.0, &u);
    if (planar2_slotine_li_init(&alone, &pb, &u, 0.0) != 0) return 2;
    for (run = 0; run < 2; run++) {
        if (run == 1) { inputs(0, 1.0, &u); planar2_slotine_li_reset(&alone, &u); }
        for (k = 0; k < 500; k++) {
            inputs(k, 1.0, &u);
            if (planar2_slotine_li_step(&alone, &u, 0.001, &y) != 0) return 3;
            printf("%c %a %a\n", run ? 'R' : 'S', y.tau[0], alone.x.theta_hat[2]);
        }
    }
    /* faults: a bad sample period, a bad parameter */
    {
        const double bad[3] = {0.0, -0.001, NAN};
        for (k = 0; k < 3; k++) {
            int status = planar2_slotine_li_step(&a, &u, bad[k], &y);
            printf("dt %d %s\n", status, a.fault.name);
        }
        int status;
        pa.KD[1] = -1.0;
        status = planar2_slotine_li_init(&a, &pa, &u, 0.0);
        printf("init %d %s %d %g\n", status, a.fault.name, a.fault.index, a.fault.value);
    }
    return 0;
}
"""


def test_instances_are_independent_and_reset_replays_bit_for_bit(slotine, tmp_path):
    out = _run(slotine, tmp_path, SLOTINE_MAIN).splitlines()
    rows = {tag: [line[2:] for line in out if line.startswith(tag + " ")] for tag in "ABSR"}
    assert len(rows["B"]) == len(rows["S"]) == len(rows["R"]) == 500
    assert rows["B"] == rows["S"]  # b, interleaved with a, is what b alone is: no shared state
    assert rows["S"] == rows["R"]  # reset: the same run again, to the bit
    assert rows["A"] != rows["B"]  # the two parameter sets do differ
    tau_a = [float.fromhex(r.split()[0]) for r in rows["A"]]
    tau_b = [float.fromhex(r.split()[0]) for r in rows["B"]]
    assert max(abs(x - y) for x, y in zip(tau_a, tau_b)) > 0.1
    assert [line for line in out if line.startswith("dt ")] == ["dt 1 dt"] * 3
    assert [line for line in out if line.startswith("init ")] == ["init 1 KD 2 -1"]


def test_a_constant_estimate_rate_integrates_exactly_in_single_precision(slotine, tmp_path):
    """q held off q_d by a constant, qd = qd_d = qdd_d = 0: Y and s are constant, so the estimate follows
    θ̂(t) = θ̂0 − t Γ⁻¹ Yᵀ s exactly (Eq. 14).  After 20 000 samples the single-precision build is within
    a few ulp of that line; a plain float sum of its 4.8e-6 increments to θ̂ ≈ 5 (ulp 4.8e-7) would be
    off by up to 20 000 half-ulps."""
    main = r"""
#include <stdio.h>
#include "planar2_slotine_li.h"
int main(void) {
    static planar2_slotine_li_Instance c;
    planar2_slotine_li_Params p;
    planar2_slotine_li_Inputs u;
    planar2_slotine_li_Outputs y;
    int k, j;
    planar2_slotine_li_defaults(&p);
    for (j = 0; j < 2; j++) u.qd_d[j] = u.qdd_d[j] = u.qd[j] = RT(0.0);
    u.q_d[0] = RT(0.3); u.q_d[1] = RT(-0.4);
    u.q[0] = RT(0.3) + RT(1e-3); u.q[1] = RT(-0.4);
    if (planar2_slotine_li_init(&c, &p, &u, RT(0.0)) != 0) return 2;
    for (k = 0; k < 20000; k++)
        if (planar2_slotine_li_step(&c, &u, RT(0.001), &y) != 0) return 3;
    for (j = 0; j < 9; j++) printf("%.9g %.9g\n", (double)c.x.theta_hat[j], (double)p.theta_hat0[j]);
    printf("%.9g %.9g\n", (double)y.s[0], (double)y.s[1]);
    return 0;
}
"""
    out = _run(slotine, tmp_path, main, single=True).splitlines()
    theta = np.array([[float(v) for v in line.split()] for line in out[:9]])
    s = np.array([float(v) for v in out[9].split()])  # as the float build computed it
    q1, q2 = float(np.float32(0.3) + np.float32(1e-3)), float(np.float32(-0.4))
    np.testing.assert_allclose(s, [5.0 * 1e-3, 0.0], rtol=1e-4, atol=1e-12)  # s = Lambda e, Lambda = 5
    # qd = 0 and vd = 0: only the gravity columns of Y (ERRATA: theta_7..9 = M1 g lc1, M2 g l1, M2 g lc2)
    Y = np.zeros((2, 9))
    Y[0, 6] = Y[0, 7] = np.cos(q1)
    Y[0, 8] = Y[1, 8] = np.cos(q1 + q2)
    expected = theta[:, 1] - 20.0 * Y.T @ s  # Gamma = 1 (defaults)
    ulp = np.spacing(np.abs(expected).astype(np.float32)).astype(float)
    moved = np.abs(expected - theta[:, 1])
    assert moved[6] > 0.09  # the estimate did move: about 200 000 ulp of theta_hat0
    assert np.all(np.abs(theta[:, 0] - expected) <= 4 * ulp + 1e-6 * moved), (theta[:, 0] - expected) / ulp
