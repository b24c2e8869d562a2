"""Fixtures: one `pathlab serve` for the session (pathlab.Server: the binary at
PATHLAB_BIN, on PATH, or the repository's build), and the outside data in
../shared/ (tests that need it say so and skip when it is absent)."""

from __future__ import annotations

import os
from typing import Iterator

import pytest

import pathlab

REPO = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
CALIBRATION = os.path.join(REPO, "..", "shared", "data", "barn-calibration")


def _require(what: str) -> None:
    # .ci/run sets PATHLAB_REQUIRE_TOOLS: what is missing there is a failure.
    if os.environ.get("PATHLAB_REQUIRE_TOOLS"):
        pytest.fail(f"{what} is required")
    pytest.skip(f"SKIPPED: {what} is absent")


@pytest.fixture(scope="session")
def server() -> Iterator[pathlab.Server]:
    try:
        pathlab._service.binary()
    except pathlab.ServiceError:
        _require("a pathlab binary (PATHLAB_BIN, or cargo build)")
    s = pathlab.Server(workers=2)
    yield s
    s.stop()


@pytest.fixture(scope="session")
def client(server: pathlab.Server) -> Iterator[pathlab.Client]:
    c = pathlab.Client(server.address.grpc, server.address.url)
    yield c
    c.close()


@pytest.fixture(scope="session")
def calibration() -> str:
    """../shared/data/barn-calibration (BARN's 25 calibration worlds)."""
    if not os.path.isdir(CALIBRATION):
        # Outside data is never required: it lives beside the repository.
        pytest.skip(f"SKIPPED: {CALIBRATION} is absent (outside data lives in ../shared/)")
    return CALIBRATION
