"""Benchmarks (each a script: ``python benchmarks/NAME.py``) and the workloads and references they time.

The tests take two of them from here: the planner problems (:mod:`benchmarks.planner_problems`) and
toppra, the retiming's reference (:mod:`benchmarks.toppra_reference`); nothing here imports the tests.
"""
