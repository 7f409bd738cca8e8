"""The ``nao-kick`` command line: plan, kick (with an optional residual policy), view.

It sits on top of every other package (the model-based kick, the simulation, the policies and the
evaluation), so that none of them depends on it.
"""
