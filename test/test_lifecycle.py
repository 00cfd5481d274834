"""How programs end: an rclpy finalizer's complaint about an object a Ctrl-C cut short."""

import sys

from dh_robot_sim.ros import lifecycle
import pytest
import rclpy
from rclpy.task import Task

pytestmark = pytest.mark.ros


class Ours:
    """An object of this project whose finalizer fails."""

    def __del__(self):
        raise AttributeError('ours')


def complaint(make):
    """Return the UnraisableHookArgs of the object ``make()`` returns, collected at once."""
    caught = []
    previous, sys.unraisablehook = sys.unraisablehook, caught.append
    try:
        make()
    finally:
        sys.unraisablehook = previous
    return caught[0]


def half_built_task():
    """Return a Task as a Ctrl-C inside its __init__ leaves it: no Future fields yet."""
    return Task.__new__(Task)


@pytest.fixture
def ending():
    """Yield lifecycle.ENDING set, as after a Ctrl-C; clear it after."""
    lifecycle.ENDING.set()
    yield lifecycle.ENDING
    lifecycle.ENDING.clear()


def test_once_the_program_ends_rclpys_finalizers_are_quiet_and_others_are_not(ending, capsys):
    lifecycle._quiet_once_ended(complaint(half_built_task))
    assert capsys.readouterr().err == ''
    lifecycle._quiet_once_ended(complaint(Ours))
    assert 'ours' in capsys.readouterr().err


def test_while_the_program_runs_rclpys_finalizers_are_reported(capsys):
    lifecycle.ENDING.clear()
    rclpy.init()  # the default context, which rclpy.ok() asks about
    try:
        lifecycle._quiet_once_ended(complaint(half_built_task))
    finally:
        rclpy.try_shutdown()
    assert "no attribute '_exception'" in capsys.readouterr().err
