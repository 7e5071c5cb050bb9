"""The front: the ``dynval`` command (``cli``, one ``commands`` function per subcommand, ``cache_command``),
its ``plots``, ``progress`` and ``outputs``, and the pytest plugin (``pytest_plugin``)."""
