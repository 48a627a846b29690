"""Block draws of the simulator's generators: the same numbers as one call at a time."""

from __future__ import annotations

import numpy as np
import pytest

from sim.draws import NormalDraws, standard_normal


@pytest.mark.parametrize("seed", [0, 1, 12345])
def test_compiled_normals_are_numpys_bit_for_bit(seed):
    # 300,000 draws reach the ziggurat's rare wedge and tail branches many times
    ours = standard_normal(np.random.default_rng(seed), 300_000)
    assert np.array_equal(ours, np.random.default_rng(seed).standard_normal(300_000))


def test_compiled_normals_leave_the_generator_where_numpy_would():
    a, b = np.random.default_rng(7), np.random.default_rng(7)
    standard_normal(a, 1001)
    b.standard_normal(1001)
    assert np.array_equal(a.standard_normal(50), b.standard_normal(50))


def test_takes_across_blocks_give_the_numbers_of_one_call_each():
    sizes = [361, 361, 16, 2, 700, 5, 361, 361, 1000]
    draws = NormalDraws(np.random.default_rng(3), block=500)  # smaller than some takes
    ref = np.random.default_rng(3)
    for n in sizes:
        assert np.array_equal(draws.take(n), ref.standard_normal(n))


def test_floats_are_the_same_numbers_as_python_floats():
    draws = NormalDraws(np.random.default_rng(5), block=3)
    ref = np.random.default_rng(5)
    for _ in range(10):
        got = draws.floats(2)
        assert got == [float(v) for v in ref.standard_normal(2)]
        assert all(type(v) is float for v in got)


def test_taken_numbers_are_read_only():
    view = NormalDraws(np.random.default_rng(0)).take(4)
    with pytest.raises(ValueError):
        view[0] = 1.0
