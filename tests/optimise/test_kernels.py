"""Tests for planner.optimise.kernels: the compiled linearisation equals the numpy one."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from planner.core.params import GPMP2Settings
from planner.optimise import kernels
from planner.optimise.gpmp2 import _Problem
from planner.world.sdf import SignedDistanceField

TOL = 1e-9


def random_field(rng: np.random.Generator, writable: bool = False) -> SignedDistanceField:
    """A rough random signed distance field (walls where it is negative), 0.5 m cells."""
    values = np.cumsum(rng.normal(0.0, 0.4, (23, 31)), axis=1) + rng.normal(1.0, 1.0)
    values.setflags(write=writable)
    return SignedDistanceField(values=values, origin=(-2.0, -1.5), cell=0.5)


def random_problem(rng: np.random.Generator, *, check_inter: int, curvature: float,
                   writable: bool = False) -> tuple[_Problem, np.ndarray]:
    """A problem with per-state hinges, anchors and curvature weights drawn at random, and
    states that wander in and out of the walls and past the field's edge."""
    n = int(rng.integers(2, 14))
    settings = replace(GPMP2Settings(), total_time=float(n - 1), epsilon=1.0,
                       check_inter=check_inter, max_curvature=curvature)
    x = np.column_stack([rng.uniform(-6.0, 20.0, n), rng.uniform(-5.0, 14.0, n),
                         rng.normal(0.0, 2.0, (n, 2))])
    # near a standstill, under the speed floor (an exact zero velocity has no heading: its
    # turn is atan2 of signed zeros, whose signs BLAS and the kernel may set differently)
    slow = rng.random(n) < 0.2
    x[slow, 2:] = rng.normal(0.0, 1e-4, (int(slow.sum()), 2))
    problem = _Problem(
        random_field(rng, writable), x[0].copy(), x[-1].copy(), n, settings,
        anchors=np.where(rng.random(n) < 0.5, rng.uniform(0.0, 50.0, n), 0.0),
        anchor_pos=x[:, :2] + rng.normal(0.0, 0.3, (n, 2)),
        epsilons=rng.uniform(0.2, 2.0, n), sigmas=rng.uniform(0.01, 0.5, n),
        curvature_weights=np.where(rng.random(n - 1) < 0.3, 0.0, rng.uniform(0.1, 2.0, n - 1)))
    return problem, x


@pytest.mark.parametrize("seed", range(30))
@pytest.mark.parametrize(("check_inter", "curvature"), [(0, 0.0), (3, 0.0), (4, 0.5),
                                                         (9, 0.42)])
def test_linearise_equals_the_numpy_blocks(seed, check_inter, curvature):
    rng = np.random.default_rng(seed)
    problem, x = random_problem(rng, check_inter=check_inter, curvature=curvature,
                                writable=bool(seed % 2))
    a1, a2, res, (r_last, g_last) = problem.linear_blocks(x)
    b1, b2, ref, (s_last, h_last) = problem.numpy_blocks(x)
    assert a1.shape == b1.shape == (problem.n - 1, problem.rows, 4)
    assert res.shape == ref.shape == (problem.n - 1, problem.rows)
    np.testing.assert_allclose(res, ref, rtol=0, atol=TOL)
    np.testing.assert_allclose(a1, b1, rtol=0, atol=TOL)
    np.testing.assert_allclose(a2, b2, rtol=0, atol=TOL)
    assert r_last == pytest.approx(s_last, abs=TOL)
    np.testing.assert_allclose(g_last, h_last, rtol=0, atol=TOL)


def test_the_random_problems_reach_every_branch():
    """The inputs above do exercise the hinges, the field's edge and the curvature rows."""
    rng = np.random.default_rng(0)
    active = outside = curved = 0
    for _ in range(20):
        problem, x = random_problem(rng, check_inter=4, curvature=0.5)
        _, _, res, _ = problem.numpy_blocks(x)
        active += int((res[:, 4:9] > 0).sum())
        curved += int((res[:, 11:] > 0).sum())
        field = problem.sdf
        h, w = field.values.shape
        inside = ((x[:, 0] > field.origin[0]) & (x[:, 0] < field.origin[0] + w * field.cell)
                  & (x[:, 1] > field.origin[1]) & (x[:, 1] < field.origin[1] + h * field.cell))
        outside += int((~inside).sum())
    assert active > 50 and outside > 20 and curved > 20


def test_read_only_keeps_the_values():
    values = np.arange(12.0).reshape(3, 4)
    view = kernels.read_only(values)
    assert not view.flags.writeable and values.flags.writeable
    assert np.shares_memory(view, values) and np.array_equal(view, values)
    strided = kernels.read_only(np.asfortranarray(values))
    assert strided.flags.c_contiguous and np.array_equal(strided, values)
