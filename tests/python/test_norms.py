"""The L1 norm, splash/Phantom convention: sum|v - e| / (N max|e|)."""

import numpy as np
import pytest

from kilonova.norms import l1_error


def test_hand_computed_example():
    # |differences| = 0, 1, 2, 2 -> 5; N = 4; max|exact| = 2 -> 5 / 8.
    assert l1_error([1.0, 2.0, 3.0, 4.0], [1.0, 1.0, 1.0, 2.0]) == pytest.approx(0.625)


def test_normalised_by_largest_magnitude_even_if_negative():
    # |differences| = 1, 0 -> 1; N = 2; max|exact| = 4 -> 1 / 8.
    assert l1_error([-3.0, 1.0], [-4.0, 1.0]) == pytest.approx(0.125)


def test_identical_arrays_give_zero():
    values = np.linspace(-1.0, 3.0, 17)
    assert l1_error(values, values.copy()) == 0.0


def test_identical_zero_arrays_give_zero():
    assert l1_error(np.zeros(5), np.zeros(5)) == 0.0


def test_difference_from_an_all_zero_solution_is_infinite():
    assert l1_error([0.0, 1e-3], [0.0, 0.0]) == float("inf")


def test_multidimensional_arrays_count_every_element():
    values = np.array([[1.0, 1.0], [1.0, 2.0]])
    exact = np.ones((2, 2))
    assert l1_error(values, exact) == pytest.approx(0.25)


def test_mismatched_sizes_are_refused():
    with pytest.raises(ValueError):
        l1_error([1.0, 2.0], [1.0])


def test_empty_input_is_refused():
    with pytest.raises(ValueError):
        l1_error([], [])
