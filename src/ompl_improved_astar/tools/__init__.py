"""
tools
-----

The ``ompl.tools`` side of the library: benchmark campaigns with
``ompl.tools.Benchmark`` (:mod:`ompl_improved_astar.tools.benchmark`).
"""
