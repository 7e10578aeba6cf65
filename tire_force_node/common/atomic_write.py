"""
Write output files atomically: to a temporary name beside the target, then rename.

A reader never sees a half-written file, and a failure leaves any previous file intact.
"""

from __future__ import annotations

import contextlib
import os
from pathlib import Path
import tempfile
from typing import Iterator, Optional, Union

PathLike = Union[str, 'os.PathLike[str]']


@contextlib.contextmanager
def atomic_path(target: PathLike) -> Iterator[Path]:
    """
    Yield a temporary path to write; rename it to ``target`` when the block succeeds.

    The file gets the permissions of an ordinary new file (0666 less the umask), not the
    private 0600 of a temporary one. An ``OSError`` about the temporary file, the target or
    its folders names ``target``; other files' errors raised in the block pass unchanged.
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
        if not _concerns(error, target, tmp_path):
            raise  # another file's error, raised inside the block: keep its own name
        raise OSError(error.errno, error.strerror or str(error), str(target)) from error
    finally:
        if tmp_path is not None and tmp_path.exists():
            tmp_path.unlink()


def _concerns(error: OSError, target: Path, tmp_path: Optional[Path]) -> bool:
    """Return whether ``error`` is about the target, its folders or its temporary file."""
    if error.filename is None:
        return True
    name = Path(os.fsdecode(error.filename))
    return name == tmp_path or name == target or name in target.parents


def _umask() -> int:
    mask = os.umask(0)  # the only way to read it is to set it
    os.umask(mask)
    return mask


def write_text(target: PathLike, text: str) -> None:
    """Write ``text`` to ``target`` atomically (UTF-8)."""
    with atomic_path(target) as tmp:
        tmp.write_text(text, encoding='utf-8')
