"""The version of the numerics: part of every stored run's key (``workbench.engine.store.run_key``).

Bump ``NUMERICS_VERSION`` when a change moves any computed output beyond round-off: a new or
corrected equation, a changed default, discretisation, filter, statistic or contact law.  Do
NOT bump it for refactors, comments, speed-ups or new options that leave every existing
output as it was (bit for bit, or within the round-off of a double-precision step): stored
runs stay valid across those.  Bumping it makes every stored run a miss, so all studies
recompute.

``tests/solvers/test_numerics_version.py`` guards the rule: it runs a few cheap canonical
cases and compares their statistics with ``tests/solvers/numerics_fingerprint.json`` (which
records the version it belongs to).  If the outputs moved while the version did not, it
fails.  After bumping, regenerate the fingerprint:

    python -m tests.solvers.numerics_fingerprint --update
"""

# 2026.12.21-1: RVPCP (``rvpcp_mm``) is the range of the contact point's height, the wire's
#   position plus the contact-wire irregularity dz(x) (it was the wire's position alone);
#   moves RVPCP of runs with a ``catenary.irregularity``, nothing else.
NUMERICS_VERSION = "2026.12.21-1"
