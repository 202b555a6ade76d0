"""Concepts, primitives, variables and hubs: the abstraction architecture of thesis chapter 4.

One sub-package per block of Fig. 4.1 (README.md here walks the figure):
:mod:`~matchlab.concepts.measure` (primitive generation, with the variable
:mod:`~matchlab.concepts.catalogue`), :mod:`~matchlab.concepts.classify` (variable and primitive
classification), :mod:`~matchlab.concepts.mining` (hub generation, hypotheses and
representatives), :mod:`~matchlab.concepts.validation` (significance of the analysis) and
:mod:`~matchlab.concepts.levels` (hubs across levels and leagues).
"""
