r"""
Write the node's generated reference files: the params YAML and the Markdown table.

    python -m tire_force_node.node.write_reference config/tire_force_node.yaml --markdown \
        docs/node_parameters.md

A separate module from :mod:`tire_force_node.node.config_file`, which the node imports, so
``python -m`` runs it without a second copy of an imported module.
"""

from __future__ import annotations

import argparse
from typing import Callable, Optional, Sequence

from tire_force_node.common.atomic_write import write_text
from tire_force_node.node.config_file import render, render_markdown


def write_files(argv: Optional[Sequence[str]], description: str, yaml_text: Callable[[], str],
                markdown_text: Callable[[], str]) -> int:
    """Write ``yaml_text()`` to the path of the command line (``markdown_text()`` too)."""
    parser = argparse.ArgumentParser(description=description)
    parser.add_argument('output', help='path of the YAML file to write')
    parser.add_argument('--markdown', metavar='PATH',
                        help='also write the Markdown parameter reference to PATH')
    args = parser.parse_args(argv)
    write_text(args.output, yaml_text())
    print(f'wrote {args.output}')
    if args.markdown:
        write_text(args.markdown, markdown_text())
        print(f'wrote {args.markdown}')
    return 0


def main(argv: Optional[Sequence[str]] = None) -> int:
    """Write the force node's parameter file (and the Markdown table) to the paths given."""
    return write_files(argv, __doc__.strip().splitlines()[0], render, render_markdown)


if __name__ == '__main__':
    raise SystemExit(main())
