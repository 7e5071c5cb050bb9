"""The foundation every layer may use: argument checks (``inputs``), rotations and transforms (``spatial``),
native code run safely (``native``), where dynval caches (``cache_dir``) and Drake's XML namespace (``xmlns``).
With ``dynval.errors``, ``dynval.tolerances`` and ``dynval.constants`` it is the lowest layer of
docs/architecture.md; it imports nothing of dynval's above it."""
