"""Kept only for tests/test_sweep_hardening.py, which imports time_limit from here: the bad-input cases and
the helpers moved to tests/references.py. Delete this module when that file imports from references
(and its entry in test_architecture.TEST_PENDING)."""

from references import time_limit

__all__ = ["time_limit"]
