"""``python -m iras``: the same as the ``iras`` command."""

from iras.cli import main

raise SystemExit(main())
