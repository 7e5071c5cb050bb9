"""The engines: every one answers :class:`dynval.engines.interface.Dynamics`.

``pinocchio`` (the adapter and reference; the only module that imports pinocchio), ``lagrange`` (the
hand-written Euler-Lagrange engine, with its numpy reference beside its compiled core), ``symbolic`` (SymPy's
closed forms). Engines do not import each other; they share only ``interface``.
"""
