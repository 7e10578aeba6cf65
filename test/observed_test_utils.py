"""Helpers of the observed-force tests: the demo's simulated drive estimated, car files."""

from pathlib import Path

from tire_force_node.car_logs import estimate
from tire_force_node.simulation import make_bag
import yaml

PARAMS = Path(__file__).resolve().parents[1] / 'config' / 'vehicle_pair.yaml'


def estimated_drive(folder):
    """Return (the simulated bag, its estimate) of the demo's 25 s drive, made in ``folder``."""
    assert make_bag.main([str(folder / 'vehicle'), '--scenario', 'vehicle']) == 0
    assert estimate.main([str(folder / 'vehicle'), str(folder / 'estimated'),
                          '--params-file', str(PARAMS)]) == 0
    return folder / 'vehicle', folder / 'estimated'


def car_file(tmp_path, **changes):
    """Return a copy of the shipped car file with estimator parameters changed."""
    text = yaml.safe_load(PARAMS.read_text())
    section = text['tire_slip_estimator']['ros__parameters']  # flat keys, as generated
    for dotted, value in changes.items():
        assert dotted in section, dotted
        section[dotted] = value
    path = tmp_path / 'car.yaml'
    path.write_text(yaml.safe_dump(text))
    return path
