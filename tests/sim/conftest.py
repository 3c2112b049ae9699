import pytest

from p2a.sim.physics.world import World, WorldConfig


@pytest.fixture
def world():
    w = World(WorldConfig())
    yield w
    w.close()
