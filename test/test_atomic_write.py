"""Atomic output files: all or nothing, ordinary permissions, errors naming the target."""

import os
import stat

import pytest

from tire_force_node.common.atomic_write import atomic_path, write_text


def test_written_file_has_ordinary_permissions(tmp_path):
    old = os.umask(0o022)
    try:
        write_text(tmp_path / 'report.md', 'x')
    finally:
        os.umask(old)
    assert stat.S_IMODE((tmp_path / 'report.md').stat().st_mode) == 0o644


def test_failure_keeps_the_previous_file_and_leaves_no_temporary(tmp_path):
    target = tmp_path / 'out.txt'
    target.write_text('previous')
    with pytest.raises(RuntimeError):
        with atomic_path(target) as tmp:
            tmp.write_text('half')
            raise RuntimeError('renderer failed')
    assert target.read_text() == 'previous'
    assert os.listdir(tmp_path) == ['out.txt']


def test_error_names_the_target_not_the_temporary(tmp_path):
    blocker = tmp_path / 'file'
    blocker.write_text('x')
    target = blocker / 'sub' / 'plot.png'
    with pytest.raises(OSError) as info:
        write_text(target, 'x')
    assert str(target) in str(info.value) and '.tmp' not in str(info.value)


def test_another_files_error_inside_the_block_keeps_its_name(tmp_path):
    missing = tmp_path / 'input.csv'
    with pytest.raises(FileNotFoundError) as info:
        with atomic_path(tmp_path / 'out.txt'):
            missing.read_text()
    assert info.value.filename == str(missing)
    assert os.listdir(tmp_path) == []
