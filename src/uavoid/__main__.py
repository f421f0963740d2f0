"""``python -m uavoid`` runs the command line."""

from uavoid.cli import main

raise SystemExit(main())
