"""``python -m nao_kick_cli``: the ``nao-kick`` command line."""

from nao_kick_cli.cli import main

raise SystemExit(main())
