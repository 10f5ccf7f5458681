"""Subcommands of ``python -m sim_robot``, one module each.

A module here defines ``NAME`` (the subcommand), ``HELP`` (one line),
``add_arguments(parser)`` and ``main(args) -> int``; :mod:`sim_robot.cli` finds
them, so adding a subcommand touches no shared file.
"""
