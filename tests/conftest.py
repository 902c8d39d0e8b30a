"""Shared test setup: no network. Rerun turns its analytics off when CI is set."""

import os

os.environ.setdefault("CI", "1")
