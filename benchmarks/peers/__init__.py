"""The riser right-hand side expressed for the solvers a user would pick instead of SciPy, and
one runner per solver (``bench_peers.py``).

``numba_rhs``: orelift's own compiled ``force_terms`` behind the C signature numbalsoda calls
(and behind the Python callback scikit-sundae calls); ``jax_rhs``: the same physics re-expressed
in JAX for diffrax. ``tests/test_peer_rhs.py`` checks both against ``force_terms`` at random
states. Each runner module imports its solver lazily and reports it missing instead of failing.
"""
