"""Shared test settings: hypothesis is derandomized so every run is the same."""

import os

from hypothesis import HealthCheck, settings

settings.register_profile(
    "tenstack", derandomize=True, deadline=None, max_examples=60,
    suppress_health_check=[HealthCheck.too_slow],
)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "tenstack"))
