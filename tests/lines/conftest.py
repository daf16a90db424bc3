"""Fixtures of the line engine's tests: one GL context (a LinePreview) for the session."""
from __future__ import annotations

import numpy as np
import pytest

from toonshade.camera import look_at, perspective


@pytest.fixture(scope="session")
def preview():
    from toonshade.lines.preview import LinePreview
    pv = LinePreview()
    yield pv
    pv.release()


def corner_view(distance: float = 4.0, size: int = 512):
    """(model, view, projection) looking at the origin from the (1, 1, 1) corner."""
    eye = np.array([1.0, 1.0, 1.0]) / np.sqrt(3.0) * distance
    return np.eye(4), look_at(eye, (0, 0, 0)), perspective(40.0, 1.0, 0.5, 20.0)


def front_view(distance: float = 5.0):
    return np.eye(4), look_at((0, 0, distance), (0, 0, 0)), perspective(45.0, 1.0, 1.0, 10.0)
