"""One module per ``iras`` sub-command.

Each module exposes ``HELP`` (one line), ``add_arguments(parser)`` and ``run(args) -> int``;
:mod:`iras.cli` lists them in ``COMMANDS``.
"""
