"""Shared test configuration: hypothesis profiles, kernels under test, an off-screen backend."""

from __future__ import annotations

import os

# The demo and car tests draw off screen, through real matplotlib events, on any machine.
os.environ["MPLBACKEND"] = "Agg"

from hypothesis import HealthCheck, settings

# "ci" is sized for the 2-core CI machine; "thorough" is for local runs before a release.
settings.register_profile(
    "ci", max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow]
)
settings.register_profile("dev", max_examples=30, deadline=None)
settings.register_profile(
    "thorough", max_examples=2000, deadline=None, suppress_health_check=[HealthCheck.too_slow]
)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "dev"))
