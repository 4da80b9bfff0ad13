"""`python -m bhraster` runs the command line, as `bhraster` does."""

from .cli.main import main

raise SystemExit(main())
