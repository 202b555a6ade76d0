"""matchlab: a match lab for robot football.

Space (bounded Voronoi team space), concepts (primitives, variables, hubs) and control, after
J. A. Law, *Abstracting Multidimensional Concepts for Multilevel Decision Making in Multirobot
Systems*, PhD thesis, The Open University, 2007.
"""

__version__ = "0.1.0"
