import pathlib

import pytest

import taskstack as ts

DATA = pathlib.Path(__file__).parent / "data"
REPO = pathlib.Path(__file__).resolve().parents[2]


@pytest.fixture
def arm_path():
    return DATA / "arm7.urdf"


@pytest.fixture
def arm(arm_path):
    return ts.Model.from_urdf(arm_path)
