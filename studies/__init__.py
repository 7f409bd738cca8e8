"""Studies: scripts that compare variants of the kick, of the mismatch or of the simulation and print tables.

Each is run as ``python -m studies.NAME [options]`` from the repository root; its module docstring says what
it compares. The speed benchmarks are in ``benchmarks/``.
"""
