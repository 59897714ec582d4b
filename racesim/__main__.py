"""``python -m racesim``: the command line, as the ``racesim`` script (:func:`racesim.cli.main`)."""

from racesim.cli import main

raise SystemExit(main())
