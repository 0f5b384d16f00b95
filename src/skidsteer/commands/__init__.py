"""Subcommands of the ``skidsteer`` command line, one module per group of commands.

Modules here import only click (and the standard library) at the top; the library is
imported inside each command.
"""
