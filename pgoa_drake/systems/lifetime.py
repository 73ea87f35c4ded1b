"""Python LeafSystems that pydrake lets go of once their episode is over.

pydrake 1.51 keeps every Python ``LeafSystem`` alive for the life of the process, which
cost 3.2 MB per episode (``benchmarks/bench_memory.py``). Two references do it, neither of
which CPython's collector can break:

- an output port's calculation callback is held in C++, out of the collector's sight, so a
  bound method there holds its system forever (drake issue #24162; drake PR #24852 fixes
  vector output ports after 1.51.1);
- each system and the ports it declared hold one another (``_pydrake_internal_ref_cycle_peers``,
  the system's own attributes that keep its ports) in a cycle the collector leaves alone.

:func:`weak_calc` removes the first, at the declaration; :func:`release` breaks the second
once the Diagram that ran the systems is done with.
"""

from __future__ import annotations

import weakref
from collections.abc import Callable, Iterable


def weak_calc(method: Callable) -> Callable:
    """An output-port calculation callback that calls the bound `method` of a system without
    keeping the system alive (the first reference of the module docstring)."""
    system, function = weakref.ref(method.__self__), method.__func__

    def calc(context, output):
        return function(system(), context, output)
    return calc


def release(systems: Iterable) -> None:
    """Drop the attributes of each of `systems` (its ports, configuration, world and planner),
    so that pydrake can free it: call only once nothing will evaluate them again, after their
    Diagram's simulation and logs have been read. Their C++ side stays valid; a Python method
    called on a released system raises AttributeError."""
    for system in systems:
        system.__dict__.clear()
