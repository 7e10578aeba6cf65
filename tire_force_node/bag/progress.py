"""Progress bars for passes over a bag: shown on a terminal once a pass takes over 1 s."""

from __future__ import annotations

from typing import Any

from tqdm import tqdm

#: Seconds before a bar appears, so quick passes print nothing.
DELAY_S = 1.0


def progress(total: int, description: str, unit: str = 'msg') -> Any:
    """Return a tqdm bar on stderr over ``total`` items (hidden when not a terminal)."""
    return tqdm(total=total, desc=description, unit=unit, unit_scale=True, delay=DELAY_S,
                disable=None, leave=False, dynamic_ncols=True)
