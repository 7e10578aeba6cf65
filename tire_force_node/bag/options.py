"""
Command-line parsing of the bag tools: option values checked while the line is parsed.

The type functions here return the parsed value or raise ``argparse.ArgumentTypeError``
saying what is allowed; ``ToolParser`` prints any usage error as one line
``tool: error: argument --option: what is wrong`` and exits with code 2, before the tool
opens a bag or starts a node.
"""

from __future__ import annotations

import argparse
import math
from typing import Callable, NoReturn

#: Exit code of a bad command line (argparse's).
EXIT_USAGE = 2


class ToolParser(argparse.ArgumentParser):
    """An ``ArgumentParser`` whose usage errors are one line (no usage block)."""

    def error(self, message: str) -> NoReturn:
        """Print ``prog: error: message`` and exit with ``EXIT_USAGE``."""
        self.exit(EXIT_USAGE, f'{self.prog}: error: {" ".join(message.split())} '
                  '(see --help)\n')


def finite(minimum: float, unit: str, strict: bool = False) -> Callable[[str], float]:
    """
    Return a type function for a finite number >= ``minimum`` (> with ``strict``).

    ``unit`` (e.g. ``'s'``, ``'m/s'``) is named in the error, which quotes the text given.
    """
    bound = f'{">" if strict else ">="} {minimum:g}{" " + unit if unit else ""}'

    def parse(text: str) -> float:
        try:
            value = float(text)
        except ValueError:
            value = math.nan
        if not (math.isfinite(value) and (value > minimum if strict else value >= minimum)):
            raise argparse.ArgumentTypeError(f'must be a finite number {bound}, got {text!r}')
        return value
    parse.__name__ = 'number'
    return parse


def integer(minimum: int) -> Callable[[str], int]:
    """Return a type function for a whole number >= ``minimum``."""
    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            value = minimum - 1
        if value < minimum:
            raise argparse.ArgumentTypeError(f'must be a whole number >= {minimum}, '
                                             f'got {text!r}')
        return value
    parse.__name__ = 'integer'
    return parse
