"""ROS pep257 docstring lint test (ament_pep257 with the ROS conventions)."""

from pathlib import Path

from ament_pep257.main import main
import pytest

ROOT = Path(__file__).resolve().parents[1]
CHECKED = ['tire_force_node', 'test', 'bench', 'launch', 'setup.py']


@pytest.mark.linter
@pytest.mark.pep257
def test_pep257():
    paths = [str(ROOT / p) for p in CHECKED if (ROOT / p).exists()]
    assert main(argv=paths) == 0, 'Found code style errors / warnings'
