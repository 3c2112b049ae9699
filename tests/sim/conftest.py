import pytest

from p2a.sim.world import World, WorldConfig


@pytest.fixture
def world():
    w = World(WorldConfig())
    yield w
    w.close()
