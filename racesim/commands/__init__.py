"""CLI subcommands: each module defines ``NAME``, ``HELP``, ``add_arguments(parser)`` and ``run(args) -> int``.

Modules here are discovered automatically, so an issue that adds a command adds one file.
"""
