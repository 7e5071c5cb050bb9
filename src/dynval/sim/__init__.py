"""Simulation: ``statespace`` (x' = f(x, u), linearisation), ``simulation`` (both engines integrated, the
energy account) and ``step_response`` (Algorithm 2.1, Fig 2.3 of the lecture notes)."""
