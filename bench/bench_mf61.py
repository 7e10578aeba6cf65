"""
Benchmark of the mf61 model: vectorized numpy evaluation against a plain per-sample loop.

Both run the same code, :func:`tire_force_node.models.tir_equations.evaluate`: once on
numpy arrays of all points, once per point on Python floats (``MATH_OPS``). The points are
random combined-slip samples (slip ratio, slip angle, camber, load, speed all varying).
The loop's rate is measured on the first ``--loop-samples`` points (all of them with
``--loop-samples 0``) and its results are compared with the vectorized ones.

Run: ``.venv/bin/python bench/bench_mf61.py [--samples 1000000] [--loop-samples 100000]``
"""

import argparse
import time

import numpy as np

from tire_force_node.models import make_model
from tire_force_node.models.tir_equations import evaluate, MATH_OPS


def random_points(count: int, seed: int = 1) -> np.ndarray:
    """Return ``count`` rows (kappa, alpha rad, gamma rad, Fz N, speed m/s) of combined slip."""
    rng = np.random.default_rng(seed)
    return np.column_stack([rng.uniform(-0.4, 0.4, count), rng.uniform(-0.25, 0.25, count),
                            rng.uniform(-0.08, 0.08, count), rng.uniform(1500, 8000, count),
                            rng.uniform(0.5, 40.0, count)])


def main() -> None:
    """Time both evaluations and print samples/s and their ratio."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[1])
    parser.add_argument('--samples', type=int, default=1_000_000)
    parser.add_argument('--loop-samples', type=int, default=100_000,
                        help='points timed in the per-sample loop (0: all)')
    parser.add_argument('--model', choices=('mf61', 'mf52'), default='mf61',
                        help='the .tir model (both run the same evaluate())')
    parser.add_argument('--tir-file', default=None,
                        help="the model's file (default: its shipped default)")
    args = parser.parse_args()
    model = make_model(args.model, **({'tir_file': args.tir_file} if args.tir_file else {}))
    c, settings = model.coefficients, model.settings
    points = random_points(args.samples)
    kappa, alpha, gamma, load, speed = points.T

    start = time.perf_counter()
    vectorized = evaluate(c, kappa, alpha, gamma, load, speed, settings)
    vector_s = time.perf_counter() - start

    n_loop = args.samples if args.loop_samples <= 0 else min(args.loop_samples, args.samples)
    rows = points[:n_loop].tolist()
    start = time.perf_counter()
    looped = [evaluate(c, k, a, g, f, u, settings, MATH_OPS) for k, a, g, f, u in rows]
    loop_s = time.perf_counter() - start

    loop_array = np.array(looped)  # (n_loop, 8) in Outputs order
    vector_array = np.column_stack(vectorized)[:n_loop]
    max_diff = float(np.max(np.abs(loop_array - vector_array)))
    vector_rate = args.samples / vector_s
    loop_rate = n_loop / loop_s
    print(f'{args.model} {model.parameters["tir_file"]}: combined slip, Fx Fy Mx My Mz '
          f'(+ pure-slip Fx0 Fy0 Mz0)')
    print(f'vectorized numpy : {args.samples:>9d} samples in {vector_s:8.3f} s = '
          f'{vector_rate:12.0f} samples/s')
    print(f'per-sample loop  : {n_loop:>9d} samples in {loop_s:8.3f} s = '
          f'{loop_rate:12.0f} samples/s')
    print(f'speed-up (vectorized / loop): {vector_rate / loop_rate:.1f}x')
    print(f'max |loop - vectorized| over {n_loop} samples, all outputs: {max_diff:.3g} '
          f'(N or N*m)')


if __name__ == '__main__':
    main()
