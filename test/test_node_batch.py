"""Batched model evaluation: one call for many samples, failures kept per sample."""

import math

import numpy as np
import pytest
from tire_force_node.models import make_model, MODEL_NAMES
from tire_force_node.models.base import Parameter, TireModel
from tire_force_node.node.batch import clamped_inputs, evaluate, Sample

SAMPLES = [Sample(-0.1, 0.02, 4000.0, 15.0, 0.0), Sample(0.05, -0.1, 3000.0, 20.0, 0.01),
           Sample(-3.0, 2.0, 5000.0, 10.0, 0.0), Sample(0.0, 0.0, -100.0, 15.0, 0.0)]


@pytest.mark.parametrize('name', MODEL_NAMES)
def test_batch_equals_one_sample_at_a_time(name):
    model = make_model(name)
    batch = evaluate(model, SAMPLES)
    for sample, row in zip(SAMPLES, batch):
        single = tuple(float(v) for v in model.forces(*sample))
        assert row == pytest.approx(single, rel=1e-12, abs=1e-9)
    assert batch[3] == (0.0, 0.0, 0.0)  # airborne


class Fragile(TireModel):
    """Raises for kappa > 0.5, returns inf for kappa == 0.25, else Fx = 100 kappa."""

    NAME = 'fragile'
    PARAMETERS = (Parameter('gain', 100.0, 'N', 'gain'),)

    def _evaluate(self, inputs):
        kappa = inputs.slip_ratio
        if np.any(kappa > 0.5):
            raise ValueError('kappa too large for this test model')
        fx = np.where(kappa == 0.25, np.inf, self._params['gain'] * kappa)
        return fx, 0.0 * kappa, 0.0 * kappa


def test_failures_are_found_per_sample():
    samples = [Sample(0.1, 0.0, 4000.0, 15.0, 0.0), Sample(0.9, 0.0, 4000.0, 15.0, 0.0),
               Sample(0.25, 0.0, 4000.0, 15.0, 0.0), Sample(-0.2, 0.0, 4000.0, 15.0, 0.0)]
    results = evaluate(Fragile(), samples)
    assert results[0] == pytest.approx((10.0, 0.0, 0.0))  # 100 * 0.1
    assert results[1] == 'ValueError: kappa too large for this test model'
    assert results[2].startswith('non-finite result') and 'inf' in results[2]
    assert results[3] == pytest.approx((-20.0, 0.0, 0.0))
    assert all(math.isfinite(v) for r in (results[0], results[3]) for v in r)


def test_clamped_inputs_per_sample():
    model = make_model('dugoff')
    assert clamped_inputs(model, SAMPLES) == [(), (), ('slip_ratio', 'slip_angle'), ()]
    assert clamped_inputs(model, SAMPLES[:2]) == [(), ()]
