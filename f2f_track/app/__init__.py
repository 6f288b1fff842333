"""The application around the library: the command line, benchmarks, replay and evaluation, plots.

Nothing in the library (the package's top level, ``graph``, ``tracker``, ``io``) imports from
here; a robot's perception stack needs none of it.
"""
