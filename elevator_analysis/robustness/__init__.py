"""Robustness at scale: parameter distributions, Monte Carlo sweeps, tuning and Pareto fronts,
and the executors that run them (local processes, Dask).
"""
