"""
run_polled's idle work (the planner validating a fallback stage while a compiled stage
runs in a worker thread) starts only once the stage has run IDLE_AFTER_SECONDS: a short
stage wastes none, a long one still gets its fallback validated while it runs.
"""

from __future__ import annotations

import threading

import pytest

from ompl_improved_astar.geometric.planners import budget
from ompl_improved_astar.geometric.planners.budget import Stopped, run_polled


def _idle_counter():
    calls = []

    def idle(pause):
        calls.append(1)
        while not pause():
            pass
        return True

    return idle, calls


def test_a_stage_ending_before_the_delay_costs_no_idle_work(monkeypatch):
    monkeypatch.setattr(budget, "IDLE_AFTER_SECONDS", 30.0)
    idle, calls = _idle_counter()
    assert run_polled(lambda: 42, lambda: False, idle=idle) == 42
    assert calls == []


def test_a_long_stage_gets_its_idle_work(monkeypatch):
    monkeypatch.setattr(budget, "IDLE_AFTER_SECONDS", 0.0)
    release = threading.Event()
    idle, calls = _idle_counter()

    def stage():
        release.wait(5.0)
        return "done"

    def ptc():
        if calls:  # the idle work ran: let the stage end
            release.set()
        return False

    assert run_polled(stage, ptc, idle=idle) == "done"
    assert calls


def test_the_termination_condition_is_polled_during_the_delay(monkeypatch):
    monkeypatch.setattr(budget, "IDLE_AFTER_SECONDS", 30.0)
    release = threading.Event()
    idle, calls = _idle_counter()
    polls = []

    def ptc():
        polls.append(1)
        return len(polls) >= 3

    with pytest.raises(Stopped):
        run_polled(lambda: release.wait(5.0), ptc, idle=idle)
    release.set()
    assert calls == []  # stopped within the delay: no idle work
