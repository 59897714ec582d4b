"""The exit codes of the ``racesim`` command line, in one place (every command returns one of these).

======  ====================  ==============================================================
code    name                  meaning
======  ====================  ==============================================================
0       :data:`OK`            done; every solve converged
1       :data:`STALE`         ``racesim docs --check``: a generated reference is out of date
2       :data:`BAD_INPUT`     a file, key or option was refused (one line on stderr names it)
3       :data:`NOT_CONVERGED` a solve did not converge; its last iterate is saved and says so
130     :data:`INTERRUPTED`   stopped by SIGINT or SIGTERM; what was computed is saved
======  ====================  ==============================================================
"""

from __future__ import annotations

OK = 0
STALE = 1
BAD_INPUT = 2
NOT_CONVERGED = 3
INTERRUPTED = 130
