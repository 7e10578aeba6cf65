"""Helpers of the mf61 tests: shipped files, edited copies of them, line numbers."""

import os
from pathlib import Path
import re
from typing import Dict, Iterable, Optional

import pytest

from tire_force_node.models.tir_model import DATA_DIR

CAR = DATA_DIR / 'car_205_60R15.tir'
VAN = DATA_DIR / 'van_185_80R14.tir'
VAN_MF52 = DATA_DIR / 'van_185_80R14_mf52.tir'


def edited_tir(tmp_path: Path, changes: Optional[Dict[str, str]] = None,
               remove: Iterable[str] = (), append: str = '', base: Path = CAR,
               name: str = 'edited.tir') -> Path:
    """
    Write a copy of ``base`` with values replaced, keys removed and text appended.

    ``changes`` maps a key to the new value text (e.g. ``{'LMUY': '0.5'}``); every key must
    exist in ``base``, so a typo fails the test instead of silently changing nothing.
    """
    text = base.read_text()
    for key, value in (changes or {}).items():
        text, count = re.subn(rf'^({key}\s*=\s*)\S+', rf'\g<1>{value}', text, flags=re.M)
        assert count == 1, f'{key} not found exactly once in {base.name}'
    for key in remove:
        text, count = re.subn(rf'^{key}\s*=.*\n', '', text, flags=re.M)
        assert count == 1, f'{key} not found exactly once in {base.name}'
    path = tmp_path / name
    path.write_text(text + append)
    return path


def line_of(path: Path, pattern: str) -> int:
    """Return the 1-based number of the first line of ``path`` matching regex ``pattern``."""
    for number, line in enumerate(path.read_text().splitlines(), start=1):
        if re.search(pattern, line):
            return number
    raise AssertionError(f'{pattern!r} not in {path}')


def shared_dir(name: str) -> Path:
    """
    Return the folder ``name`` of the project's shared data, or skip the test.

    Looked up as ``$TIRE_FORCE_SHARED/name``, else ``<repo>/../shared/name``, else
    ``/work/shared/name`` (a worktree's ``../shared`` does not exist).
    """
    repo = Path(__file__).resolve().parents[1]
    candidates = [Path(os.environ['TIRE_FORCE_SHARED']) / name] \
        if os.environ.get('TIRE_FORCE_SHARED') else []
    candidates += [repo.parent / 'shared' / name, Path('/work/shared') / name]
    for folder in candidates:
        if folder.is_dir():
            return folder
    pytest.skip(f'shared data folder {name!r} not found in {", ".join(map(str, candidates))}')
