"""
Write output files atomically: to a temporary name beside the target, then rename.

A reader never sees a half-written file, and a failure leaves any previous file intact.
"""

from __future__ import annotations

import contextlib
import os
from pathlib import Path
import tempfile
from typing import Iterator, Union

PathLike = Union[str, 'os.PathLike[str]']


@contextlib.contextmanager
def atomic_path(target: PathLike) -> Iterator[Path]:
    """
    Yield a temporary path to write; rename it to ``target`` when the block succeeds.

    The file gets the permissions of an ordinary new file (0666 less the umask), not the
    private 0600 of a temporary one. An ``OSError`` names ``target``, not the temporary name.
    """
    target = Path(target)
    tmp_path = None
    try:
        target.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(prefix=f'.{target.name}.', suffix='.tmp' + target.suffix,
                                   dir=target.parent)
        os.close(fd)
        tmp_path = Path(tmp)
        yield tmp_path
        os.chmod(tmp_path, 0o666 & ~_umask())
        os.replace(tmp_path, target)
    except OSError as error:
        raise OSError(error.errno, error.strerror or str(error), str(target)) from error
    finally:
        if tmp_path is not None and tmp_path.exists():
            tmp_path.unlink()


def _umask() -> int:
    mask = os.umask(0)  # the only way to read it is to set it
    os.umask(mask)
    return mask


def write_text(target: PathLike, text: str) -> None:
    """Write ``text`` to ``target`` atomically (UTF-8)."""
    with atomic_path(target) as tmp:
        tmp.write_text(text, encoding='utf-8')
