"""Physics of the twin: induction machine (dq model) coupled to a 5-DOF bearing model.

numpy, scipy and numba only.
"""
