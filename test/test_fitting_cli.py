"""tire_force_fit's command line: all of its outputs or none, and its help text."""

import re

import pytest
from tire_force_node.common.param_file import write_params_file
from tire_force_node.fitting import cli

#: A fit that takes well under a second: one parameter, a 21-point sweep.
QUICK = ['--model', 'dugoff', '--reference', 'dugoff', '--reference-set', 'mu0=0.9',
         '--sweep', 'pure', '--points', '21', '--free', 'mu0']
PNG = b'\x89PNG\r\n\x1a\n'


def outputs(tmp_path, **paths):
    """Return the output options, every output in ``tmp_path`` unless ``paths`` says."""
    chosen = {'output': tmp_path / 'fit.yaml', 'report': tmp_path / 'ok.md',
              'plot': tmp_path / 'fit.png', **paths}
    return chosen, ['-o', str(chosen['output']), '--report', str(chosen['report']),
                    '--plot', str(chosen['plot'])]


def test_every_output_is_written_on_success(tmp_path, capsys):
    paths, args = outputs(tmp_path, report=tmp_path / 'new' / 'dir' / 'ok.md')
    assert cli.main(QUICK + args) == 0
    assert paths['report'].read_text() in capsys.readouterr().out
    assert paths['plot'].read_bytes()[:8] == PNG
    assert 'mu0: 0.9' in paths['output'].read_text()
    assert sorted(p.name for p in tmp_path.iterdir()) == ['fit.png', 'fit.yaml', 'new']


@pytest.mark.parametrize('bad', ['output', 'report', 'plot'])
def test_one_unwritable_output_writes_none(tmp_path, capsys, bad):
    blocker = tmp_path / 'blocker'   # a file, so nothing can be written under it
    blocker.write_text('not a folder')
    paths, args = outputs(tmp_path, **{bad: blocker / 'sub' / f'x.{bad}'})
    assert cli.main(QUICK + args) == 1
    err = capsys.readouterr().err
    assert err.startswith('tire_force_fit: error: ')
    assert str(paths[bad]) in err, err   # the path the user gave,
    assert '.tmp' not in err, err        # not a temporary one
    assert [p.name for p in tmp_path.iterdir()] == ['blocker']
    assert blocker.read_text() == 'not a folder'


def test_failed_output_keeps_the_previous_files_and_no_new_folders(tmp_path, capsys):
    paths, args = outputs(tmp_path, plot=tmp_path / 'new' / 'sub' / 'x.png',
                          report=tmp_path / 'new' / 'ok.md')
    write_params_file(paths['output'], 'dugoff', {'mu0': 0.7})
    before = paths['output'].read_text()
    (tmp_path / 'new').mkdir()
    paths['report'].write_text('previous report')
    # A folder where the plot's file should be: the renames cannot all succeed.
    paths['plot'].mkdir(parents=True)
    assert cli.main(QUICK + args) == 1
    err = capsys.readouterr().err
    assert f'{paths["plot"]}: it is a folder' in err, err
    assert paths['output'].read_text() == before
    assert paths['report'].read_text() == 'previous report'
    assert sorted(p.name for p in (tmp_path / 'new').iterdir()) == ['ok.md', 'sub']


def test_a_new_folder_is_removed_when_the_run_fails(tmp_path, capsys):
    paths, args = outputs(tmp_path, report=tmp_path / 'new' / 'deeper' / 'ok.md',
                          plot=tmp_path / 'blocker' / 'x.png')
    (tmp_path / 'blocker').write_text('')
    assert cli.main(QUICK + args) == 1
    assert str(paths['plot']) in capsys.readouterr().err
    assert [p.name for p in tmp_path.iterdir()] == ['blocker']


def help_text(monkeypatch, capsys):
    """Return ``tire_force_fit --help`` at 100 columns."""
    monkeypatch.setenv('COLUMNS', '100')
    with pytest.raises(SystemExit) as info:
        cli.main(['--help'])
    assert info.value.code == 0
    return capsys.readouterr().out


def option_help(text):
    """Return {first option string: its help, unwrapped} of a help text."""
    blocks = re.split(r'\n  (?=-)', text.split('options:', 1)[1])
    return {block.split()[0].rstrip(','): ' '.join(block.split()) for block in blocks
            if block.strip()}


def test_help_shows_each_real_default_once(monkeypatch, capsys):
    text = help_text(monkeypatch, capsys)
    flat = ' '.join(text.split())
    for junk in ('default: None', 'default: []', 'default: )', '[4000.0'):
        assert junk not in flat, junk
    options = option_help(text)
    assert set(options) == {action.option_strings[0]
                            for action in cli.build_parser()._actions}   # every option
    for option, block in options.items():
        assert block.count('default:') <= 1, block
    # The ones with a value show it, written as the user would type it.
    for option, shown in (('--sweep', '(default: paper)'), ('--points', '(default: 401)'),
                          ('--loads', '(default: 4000,6000,8000)'),
                          ('--speed', '(default: 15)'), ('--load-timeout', '(default: 0.1)'),
                          ('--loss', '(default: linear)'), ('--f-scale', '(default: 1)'),
                          ('--weighting', '(default: none)'),
                          ('--node-name', '(default: tire_force_node)')):
        assert shown in options[option], options[option]
