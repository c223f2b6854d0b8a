import pytest

from orelift.config import load_case


@pytest.fixture
def case():
    """Build a case from dotted overrides: case(**{"riser.motion.frequency": 1.5})."""

    def make(**overrides):
        return load_case(None, overrides)

    return make


VACUUM = {
    "forces.drag": False,
    "forces.lift": False,
    "forces.added_mass": False,
    "forces.pressure_gradient": False,
    "forces.gravity": False,
}
