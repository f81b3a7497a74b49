"""The one limit grammar (seatfmu.lab.limits) that plans and optimisation
constraints share: every form, its bounds open or closed, its margin and
violation, and the same text read alike by a plan and by optimize."""

import math

import pytest

from seatfmu.lab import limits
from seatfmu.workflows import optimize, plan

# text, a value inside, a value on the bound (inside unless the bound is open), a value outside
FORMS = [
    ("<= 0.9", 0.5, (0.9, True), 0.9000001),
    ("< 0.9", 0.5, (0.9, False), 1.0),
    (">= 1", 2.0, (1.0, True), 0.99),
    ("> 1", 2.0, (1.0, False), 0.5),
    ("== 0", 0.0, (0.0, True), 1.0),
    ("0.5..1.2", 1.0, (1.2, True), 1.21),
    ("<=-1e-3", -0.002, (-1e-3, True), 0.0),
]


@pytest.mark.parametrize("text, inside, on_bound, outside", FORMS)
def test_every_form_holds_where_it_should(text, inside, on_bound, outside):
    lim = limits.parse_limit(text)
    assert lim.holds(inside) and lim.violation(inside) == 0
    assert lim.margin(inside) > 0 or lim.op == "=="  # an exact limit has only its bound inside
    value, closed = on_bound
    assert lim.holds(value) is closed and lim.margin(value) == 0
    assert not lim.holds(outside) and lim.margin(outside) < 0 and lim.violation(outside) > 0
    assert not lim.holds(math.nan) and not lim.holds(None) and lim.violation(math.inf) == math.inf


def test_violation_is_the_distance_to_the_missed_bound_relative_to_it():
    assert limits.parse_limit("<= 2").violation(3.0) == pytest.approx(0.5)
    assert limits.parse_limit("1..2").violation(0.5) == pytest.approx(0.5)  # below: to the lower bound
    assert limits.parse_limit("1..2").violation(2.5) == pytest.approx(0.25)
    assert limits.parse_limit("== 0").violation(0.25) == pytest.approx(0.25)  # a zero bound: absolute
    assert 0 < limits.parse_limit("< 1").violation(1.0) < 1e-9  # on an open bound: violated, barely


def test_worst_case_of_several_loads_is_the_least_margin():
    assert limits.parse_limit("<= 1").worst([0.2, 0.9, 0.5]) == 0.9
    assert limits.parse_limit(">= 1").worst([2.0, 1.5, 3.0]) == 1.5
    assert limits.parse_limit("1..2").worst([1.9, 1.05, 1.5]) == 1.05


@pytest.mark.parametrize("text", [form[0] for form in FORMS])
def test_a_plan_and_optimize_read_the_same_limit(text):
    in_plan = plan.parse_limit(text, "tests.limits.seat_value")
    in_optimize = optimize.parse_constraint(f"seat_value {text}").limit
    assert (in_plan.lo, in_plan.hi, in_plan.lo_open, in_plan.hi_open) == \
           (in_optimize.lo, in_optimize.hi, in_optimize.lo_open, in_optimize.hi_open)


@pytest.mark.parametrize("text, words", [
    ("<= ?", "placeholder"), ("~ 1", "unknown operator '~'"), ("<=", "has no value"), ("2..1", "lower bound exceeds"),
    ("<= 1e999", "not a finite number"), ("about 3", "is not"),
])
def test_bad_limits_say_what_is_wrong(text, words):
    with pytest.raises(limits.LimitError, match=words):
        limits.parse_limit(text)
    with pytest.raises(plan.PlanError, match=f"^here: .*{words}"):
        plan.parse_limit(text, "here")
    with pytest.raises(optimize.ProblemError, match="METRIC OP VALUE"):
        optimize.parse_constraint(f"seat_value {text}")
