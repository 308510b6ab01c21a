"""Shared test configuration: hypothesis profiles, kernels under test, an off-screen backend."""

from __future__ import annotations

import os

# The demo and car tests draw off screen, through real matplotlib events, on any machine.
os.environ["MPLBACKEND"] = "Agg"

from hypothesis import HealthCheck, settings

# The everyday command and CI must not pass or fail by luck: "dev" (default) and "ci" draw the
# same examples every run (derandomize) and keep no example database, so a fresh clone cannot
# replay another run's failures or depend on its own history. "thorough" explores at random and
# saves what it finds in .hypothesis/; each failure it finds becomes an @example or a regression
# test.
settings.register_profile(
    "ci",
    max_examples=60,
    deadline=None,
    derandomize=True,
    database=None,
    suppress_health_check=[HealthCheck.too_slow],
)
settings.register_profile("dev", max_examples=30, deadline=None, derandomize=True, database=None)
settings.register_profile(
    "thorough", max_examples=2000, deadline=None, suppress_health_check=[HealthCheck.too_slow]
)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "dev"))
