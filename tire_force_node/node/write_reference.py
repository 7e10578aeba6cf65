r"""
Write the node's generated reference files: the params YAML and the Markdown table.

    python -m tire_force_node.node.write_reference config/tire_force_node.yaml --markdown \
        docs/node_parameters.md

A separate module from :mod:`tire_force_node.node.config_file`, which the node imports, so
``python -m`` runs it without a second copy of an imported module.
"""

from __future__ import annotations

import argparse
from typing import Optional, Sequence

from tire_force_node.common.atomic_write import write_text
from tire_force_node.node.config_file import render, render_markdown


def main(argv: Optional[Sequence[str]] = None) -> int:
    """Write the parameter file (and the Markdown table) to the paths given."""
    parser = argparse.ArgumentParser(description=__doc__.strip().splitlines()[0])
    parser.add_argument('output', help='path of the YAML file to write')
    parser.add_argument('--markdown', metavar='PATH',
                        help='also write the Markdown parameter reference to PATH')
    args = parser.parse_args(argv)
    write_text(args.output, render())
    print(f'wrote {args.output}')
    if args.markdown:
        write_text(args.markdown, render_markdown())
        print(f'wrote {args.markdown}')
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
