"""The compiled planner step (core/stepkernels.py) computes as the Python code it replaced:
CPython's math.hypot, NumPy's summation and Python's modulo, bit for bit (issue 15)."""

from __future__ import annotations

import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from core import stepkernels as sk
from core.geometry import wrap_angle

finite = st.floats(allow_nan=False, allow_infinity=False)


@settings(max_examples=400, deadline=None)
@given(finite, finite)
def test_py_hypot_is_cpythons_math_hypot_bit_for_bit(x, y):
    assert sk.py_hypot(x, y) == math.hypot(x, y)


def test_py_hypot_agrees_with_cpython_where_the_c_librarys_hypot_does_not():
    rng = np.random.default_rng(15)
    x, y = rng.uniform(-60.0, 60.0, (2, 20_000))
    differ = np.hypot(x, y) != np.array([math.hypot(a, b) for a, b in zip(x, y, strict=True)])
    assert differ.any()                  # the case this kernel exists for
    assert all(sk.py_hypot(a, b) == math.hypot(a, b) for a, b in zip(x, y, strict=True))


@settings(max_examples=200, deadline=None)
@given(st.lists(st.floats(0.0, 1e4), max_size=1200), st.integers(0, 5))
def test_np_sum_is_numpys_pairwise_sum_bit_for_bit(values, cut):
    a = np.array(values, dtype=float)
    lo = min(cut, a.size)
    assert sk.np_sum(a, lo, a.size) == float(a[lo:].sum())


@settings(max_examples=300, deadline=None)
@given(st.floats(-1e3, 1e3))
def test_wrap_angle_is_pythons(a):
    assert sk.wrap_angle(a) == wrap_angle(a)


def test_np_sum_groups_as_numpy_does_at_every_length():
    rng = np.random.default_rng(15)
    for n in [*range(300), 801, 1600]:
        a = rng.uniform(0.0, 3.0, n) * rng.choice([1e-3, 1.0, 1e3], n)
        assert sk.np_sum(a, 0, n) == float(a.sum()), n
