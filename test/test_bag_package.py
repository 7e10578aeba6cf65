"""The bag tools' package code: every public name in it serves the tools, not only the tests."""

import ast
from pathlib import Path

import tire_force_node

PACKAGE = Path(tire_force_node.__file__).parent


def _defined_names(tree):
    """Return the public top-level functions, classes and constants of a module."""
    names = []
    for node in tree.body:
        if isinstance(node, (ast.FunctionDef, ast.ClassDef)):
            names.append(node.name)
        elif isinstance(node, (ast.Assign, ast.AnnAssign)):
            targets = node.targets if isinstance(node, ast.Assign) else [node.target]
            names += [t.id for t in targets if isinstance(t, ast.Name)]
    return [name for name in names if not name.startswith('_')]


def _used_names(tree):
    """Return every name the module reads: plain names and attribute names."""
    used = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Name) and isinstance(node.ctx, ast.Load):
            used.add(node.id)
        elif isinstance(node, ast.Attribute):
            used.add(node.attr)
    return used


def test_every_public_name_of_the_bag_tools_is_used_by_the_package():
    trees = {path: ast.parse(path.read_text()) for path in PACKAGE.rglob('*.py')}
    used = set().union(*(_used_names(tree) for tree in trees.values()))
    # A console script's entry point is called by its launcher, not by package code.
    used.add('main')
    unused = [f'{path.name}: {name}' for path, tree in trees.items()
              if path.parent.name == 'bag' for name in _defined_names(tree)
              if name not in used]
    assert unused == [], 'only used by tests (move into test/bag_test_utils.py): ' \
        + ', '.join(unused)
