"""The controller's kernels compiled ahead of time: a build that loads without numba (see compiled.py)."""
