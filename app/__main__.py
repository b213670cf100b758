"""``python -m app`` runs the same command line as ``mien``."""

from app.cli.main import main

raise SystemExit(main())
