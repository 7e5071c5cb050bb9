"""File formats in: each reader turns one format into dynval's :class:`~dynval.model.Model`.

``urdf`` (a hardened parse, ``schema``'s document rules, yourdfpy through ``yourdfpy_import``). A reader that
uses an engine's own compiler is named after it. Engines never see a file format: the Pinocchio adapter reads
its file with Pinocchio's own parser, the Lagrangian engine works from the Model a reader built.
"""
