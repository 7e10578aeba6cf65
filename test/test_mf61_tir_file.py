"""The .tir reader and the checks of a property file: good files, bad files, error texts."""

import math

from mf61_test_utils import CAR, edited_tir, line_of, VAN
import numpy as np
import pytest

from tire_force_node.models import make_model
from tire_force_node.models.mf61.coefficients import load_coefficients
from tire_force_node.models.tir_file import (MAX_LISTED_PROBLEMS, parse_tir, read_tir,
                                             TirFileError)
from tire_force_node.models.tir_model import DATA_DIR, resolve_tir_path, shipped_tir_files

SAMPLE = """\
[MDI_HEADER]
FILE_TYPE = 'tir'
! a comment line
$ another comment line
[model]
fittyp = 61            $ version
TYRESIDE = 'RIGHT'     ! side
NOTE = 'a $ and a ! in quotes'   $ the real comment
PLAIN = some_word
[SHAPE]
{radial width}
 1.0    0.0
 0.9    1.0
[CUSTOM_SECTION]
MY_KEY = 3.5E-2
FORTRAN = 1.5D+03
"""


def test_sections_comments_quotes_tables_and_unknown_keys():
    tir = parse_tir(SAMPLE, 'sample.tir')
    assert list(tir.sections) == ['MDI_HEADER', 'MODEL', 'SHAPE', 'CUSTOM_SECTION']
    assert tir.section_lines['MODEL'] == 5
    fittyp = tir.entry('FITTYP')  # keys and sections are case-insensitive
    assert (fittyp.value, fittyp.line, fittyp.section, fittyp.quoted) == (61.0, 6, 'MODEL',
                                                                          False)
    assert tir.string('TYRESIDE') == 'RIGHT'
    assert tir.entry('NOTE').value == 'a $ and a ! in quotes'
    assert tir.entry('PLAIN').value == 'some_word' and not tir.entry('PLAIN').quoted
    assert tir.tables['SHAPE'] == ((1.0, 0.0), (0.9, 1.0))
    assert tir.number('MY_KEY') == pytest.approx(0.035)
    assert tir.number('FORTRAN') == pytest.approx(1500.0)
    assert tir.entry('ABSENT') is None
    assert tir.number('ABSENT', default=7.0) == 7.0


def test_units_convert_dimensional_values_to_si():
    tir = parse_tir("[UNITS]\nLENGTH = 'mm'\nFORCE = 'kN'\nTIME = 'ms'\n"
                    '[X]\nR = 313.5\nF = 4\nP = 2.2E-4\nV = 16.7\n')
    assert tir.number('R', (1, 0, 0)) == pytest.approx(0.3135)
    assert tir.number('F', (0, 1, 0)) == pytest.approx(4000.0)
    # kN/mm^2 -> Pa: 1e3 / 1e-6 = 1e9, so 2.2e-4 kN/mm^2 = 220000 Pa.
    assert tir.number('P', (-2, 1, 0)) == pytest.approx(220000.0)
    # mm/ms = m/s.
    assert tir.number('V', (1, 0, -1)) == pytest.approx(16.7)


def test_file_in_millimetres_and_kilonewtons_gives_the_same_tyre(tmp_path):
    si = make_model('mf61')
    scaled = edited_tir(tmp_path, {
        'LENGTH': "'mm'", 'FORCE': "'kN'", 'UNLOADED_RADIUS': '313.5', 'FNOMIN': '4',
        'FZMIN': '0.1', 'FZMAX': '10', 'INFLPRES': '2.2E-4', 'NOMPRES': '2.2E-4',
        'PRESMIN': '1E-5', 'PRESMAX': '1E-3', 'LONGVL': '16700', 'VXLOW': '1000'})
    other = make_model('mf61', tir_file=str(scaled))
    args = (np.array([-0.2, 0.05]), np.array([0.1, -0.03]), np.array([3000.0, 6000.0]))
    for a, b in zip(si.outputs(*args, speed=0.5, camber=0.02),
                    other.outputs(*args, speed=0.5, camber=0.02)):
        np.testing.assert_allclose(b, a, rtol=1e-12, atol=1e-9)


def test_angles_other_than_radians_are_refused(tmp_path):
    path = edited_tir(tmp_path, {'ANGLE': "'degrees'"})
    with pytest.raises(TirFileError) as info:
        read_tir(path)
    assert info.value.line == line_of(path, r'^ANGLE') and info.value.key == 'ANGLE'
    assert str(path) in str(info.value) and 'radian' in str(info.value)


def _error(path):
    with pytest.raises(TirFileError) as info:
        load_coefficients(path)
    text = str(info.value)
    assert text.startswith(str(path))
    return info.value


def test_malformed_line_names_file_line_and_key(tmp_path):
    path = edited_tir(tmp_path, append='PDY9 0.5\n')
    error = _error(path)
    assert (error.line, error.key) == (line_of(path, r'^PDY9 0\.5'), 'PDY9')
    assert f'{path}:{error.line}: PDY9: malformed line' in str(error)


@pytest.mark.parametrize('bad, what', [
    ('[MODEL', 'malformed section header'),
    ("TYRESIDE_2 = 'LEFT", 'unterminated quoted string'),
    ("EXTRA = 'x' junk", 'unexpected text'),
    ('1ABC = 3', 'malformed key'),
])
def test_malformed_syntax_names_the_line(tmp_path, bad, what):
    path = edited_tir(tmp_path, append=bad + '\n')
    error = _error(path)
    assert error.line == len(path.read_text().splitlines()) and what in str(error)


def test_missing_required_coefficient_names_key_and_section(tmp_path):
    path = edited_tir(tmp_path, remove=['PKY1'])
    error = _error(path)
    assert error.key == 'PKY1'
    assert error.line == line_of(path, r'^\[LATERAL_COEFFICIENTS\]')
    assert 'missing required coefficient (expected in [LATERAL_COEFFICIENTS])' in str(error)


@pytest.mark.parametrize('value', ['abc', "'0.9x'", '1.2.3', 'nan'])
def test_non_numeric_value_names_line_and_key(tmp_path, value):
    path = edited_tir(tmp_path, {'PDY1': value})
    error = _error(path)
    assert (error.line, error.key) == (line_of(path, r'^PDY1'), 'PDY1')
    assert 'expected a number' in str(error)


def test_duplicate_keys_and_sections_are_errors(tmp_path):
    path = edited_tir(tmp_path, append='[LONG_SLIP_RANGE]\nKPUMIN = -1\n')
    assert 'section [LONG_SLIP_RANGE] appears twice' in str(_error(path))
    path = edited_tir(tmp_path, append='[EXTRA]\nPCX1 = 2\n')
    error = _error(path)
    assert error.key == 'PCX1' and 'defined twice' in str(error)
    path = edited_tir(tmp_path, append='PCX2 = 1\nPCX2 = 2\n')
    assert 'duplicate key' in str(_error(path))


def test_unknown_keys_and_sections_are_kept_and_ignored(tmp_path):
    path = edited_tir(tmp_path, append="[MY_SECTION]\nMY_KEY = 12\nLABEL = 'x'\n"
                                       'PDYP1 = 0.4\nPLAIN_TEXT = hello\n')
    coefficients = load_coefficients(path)
    assert coefficients.tir.entry('MY_KEY').value == 12.0
    assert coefficients.tir.entry('PLAIN_TEXT').value == 'hello'
    reference = make_model('mf61')
    extended = make_model('mf61', tir_file=str(path))
    args = (np.linspace(-0.3, 0.3, 7), 0.05, 4500.0)
    for a, b in zip(reference.outputs(*args), extended.outputs(*args)):
        np.testing.assert_array_equal(a, b)


@pytest.mark.parametrize('fittyp, version', [('5', 'MF-Tyre 5.0/5.1'), ('52', 'unknown'),
                                             ('70', 'unknown'), ('6.5', 'not an integer')])
def test_unsupported_fittyp_is_refused_first(tmp_path, fittyp, version):
    # The family is decided first: the bad PDY1 is not reported for a file of no model.
    path = edited_tir(tmp_path, {'FITTYP': fittyp, 'PDY1': 'oops'})
    error = _error(path)
    assert (error.line, error.key) == (line_of(path, r'^FITTYP'), 'FITTYP')
    assert version in str(error) and 'mf61: FITTYP 61 (MF 6.1), 62 (MF 6.2)' in str(error)
    assert "mf52: FITTYP 6 (MF 5.2), 21 (MF 5.2), PROPERTY_FILE_FORMAT 'PAC2002'" in str(error)
    assert len(error.problems) == 1 and 'PDY1' not in str(error)


@pytest.mark.parametrize('edit', [{'FITTYP': '6'}, {'FITTYP': '21'}, {'FITTYP': "'6'"}])
def test_mf52_file_is_refused_naming_mf52(tmp_path, edit):
    path = edited_tir(tmp_path, edit)
    error = _error(path)
    assert (error.line, error.key) == (line_of(path, r'^FITTYP'), 'FITTYP')
    assert 'MF 5.2 file (FITTYP 6 at line' in str(error) or 'FITTYP 21' in str(error)
    assert "is evaluated by model 'mf52', not 'mf61'" in str(error)


def test_pac2002_file_without_fittyp_is_refused_naming_mf52(tmp_path):
    path = edited_tir(tmp_path, remove=['FITTYP'],
                      append="[X]\nPROPERTY_FILE_FORMAT = 'PAC2002'\n")
    error = _error(path)
    assert "PAC2002 (MF 5.2) file (PROPERTY_FILE_FORMAT 'PAC2002' at line" in str(error)
    assert "evaluated by model 'mf52'" in str(error)


def test_file_without_fittyp_or_format_names_the_missing_key(tmp_path):
    path = edited_tir(tmp_path, remove=['FITTYP'])
    error = _error(path)
    assert error.key == 'FITTYP' and error.line == line_of(path, r'^\[MODEL\]')
    assert 'missing required entry (the Magic Formula version' in str(error)


@pytest.mark.parametrize('changes, key, what', [
    ({'FZMIN': '20000'}, 'FZMIN', 'must be below FZMAX'),
    ({'ALPMIN': '2'}, 'ALPMIN', 'must be below ALPMAX'),
    ({'FNOMIN': '0'}, 'FNOMIN', 'must be > 0'),
    ({'PCY1': '-1.3'}, 'PCY1', 'must be > 0'),
    ({'TYRESIDE': "'MIDDLE'"}, 'TYRESIDE', 'LEFT or RIGHT'),
    ({'INFLPRES': '5000'}, 'INFLPRES', 'outside [PRESMIN, PRESMAX]'),
])
def test_unusable_values_name_line_and_key(tmp_path, changes, key, what):
    path = edited_tir(tmp_path, changes)
    error = _error(path)
    assert (error.line, error.key) == (line_of(path, rf'^{key}\b'), key)
    assert what in str(error)


def test_unreadable_file_names_the_file(tmp_path):
    missing = tmp_path / 'nope.tir'
    with pytest.raises(TirFileError, match='nope.tir: cannot read'):
        load_coefficients(missing)


def test_model_with_a_bad_file_raises_value_error_and_keeps_the_old_model(tmp_path):
    good = make_model('mf61', friction_scale=0.9)
    before = good.forces(0.1, 0.05, 4000.0)
    path = edited_tir(tmp_path, {'PDY1': 'oops'})
    with pytest.raises(ValueError) as info:
        good.with_parameters(tir_file=str(path))
    text = str(info.value)
    assert str(path) in text and f':{line_of(path, "^PDY1")}:' in text and 'PDY1' in text
    assert good.parameters['tir_file'] == 'car_205_60R15.tir'
    np.testing.assert_array_equal(good.forces(0.1, 0.05, 4000.0), before)


def test_pressure_outside_the_file_range_is_refused():
    with pytest.raises(ValueError, match=r'pressure must be in \[10000, 1e\+06\] Pa'):
        make_model('mf61', pressure=2.0e6)
    with pytest.raises(ValueError, match=r'pressure must be in \[190000, 190000\] Pa'):
        make_model('mf61', tir_file='van_185_80R14.tir', pressure=200000.0)
    assert make_model('mf61', tir_file='van_185_80R14.tir', pressure=190000.0)


def test_tir_file_names_resolve_to_shipped_files_or_paths(tmp_path, monkeypatch):
    assert set(shipped_tir_files()) >= {'car_205_60R15.tir', 'van_185_80R14.tir'}
    assert resolve_tir_path('car_205_60R15.tir') == DATA_DIR / 'car_205_60R15.tir'
    local = edited_tir(tmp_path, {'LMUY': '0.5'}, name='car_205_60R15.tir')
    monkeypatch.chdir(tmp_path)
    # A bare shipped name means the shipped file; ./name the local one.
    assert resolve_tir_path('car_205_60R15.tir') == DATA_DIR / 'car_205_60R15.tir'
    assert make_model('mf61', tir_file='./car_205_60R15.tir').coefficients['LMUY'] == 0.5
    assert make_model('mf61', tir_file=str(local)).coefficients['LMUY'] == 0.5
    assert make_model('mf61', tir_file=str(VAN)).coefficients['FNOMIN'] == 3800.0


@pytest.mark.parametrize('path', [CAR, VAN])
def test_shipped_files_load_completely(path):
    c = load_coefficients(path)
    assert c.fittyp in (61, 62) and c.tyre_side == 'LEFT'
    assert all(math.isfinite(v) for v in c.values.values())
    with pytest.raises(TypeError):
        c.values['PDY1'] = 2.0  # the coefficients of a model cannot change under it
    header = path.read_text().splitlines()[:12]
    assert any('Source of the values' in line for line in header)


def test_every_problem_of_a_file_is_listed_in_one_error(tmp_path):
    path = edited_tir(tmp_path, {'PDY1': 'abc', 'PCX1': '0', 'FNOMIN': '-1'},
                      remove=['PKY1'], append='PDY9 0.5\n')
    error = _error(path)
    lines = str(error).splitlines()
    assert lines[0] == f'{path}: MF 6.2 file (FITTYP 62 at line {line_of(path, "^FITTYP")}' \
                       f'): 5 problems:'
    expected = {f'{path}:{line_of(path, "^PDY9")}: PDY9: malformed line',
                f'{path}:{line_of(path, "^PDY1")}: PDY1: expected a number',
                f'{path}:{line_of(path, "^PCX1")}: PCX1: must be > 0, got 0',
                f'{path}:{line_of(path, "^FNOMIN")}: FNOMIN: must be > 0, got -1',
                f'{path}:{line_of(path, "^.LATERAL_COEFFICIENTS")}: PKY1: missing required'}
    assert len(lines) == 6 and len(error.problems) == 5
    assert all(any(line.startswith(start) for line in lines[1:]) for start in expected)


def test_the_list_of_problems_is_capped(tmp_path):
    bad = ''.join(f'BAD{i} 1 x\n' for i in range(40))
    error = _error(edited_tir(tmp_path, append=bad))
    lines = str(error).splitlines()
    assert len(error.problems) == 40 and lines[0].endswith('40 problems:')
    assert len(lines) == 1 + MAX_LISTED_PROBLEMS + 1
    assert lines[-1] == f'... and {40 - MAX_LISTED_PROBLEMS} more problem(s)'


def test_format_variants_real_files_use_are_accepted(tmp_path):
    # A byte-order mark, a quoted number, empty values, an Adams (COMMENTS) sub-block with a
    # {comment_string} table, and header-less rows in a section the model does not read.
    text = CAR.read_text()
    text = '\ufeff' + text.replace('FITTYP                   = 62', "FITTYP = '62'", 1)
    assert "FITTYP = '62'" in text
    text = text.replace('[UNITS]', "(COMMENTS)\n{comment_string}\n'a comment row'\n"
                                   "'another $ one'\n[UNITS]", 1)
    path = tmp_path / 'variants.tir'
    path.write_text(text + 'ROAD_INCREMENT =\nWIDTH =     $ empty\n[SHAPE]\n 1.0 0.0\n'
                           ' 0.9 1.0\n', encoding='utf-8')
    model = make_model('mf61', tir_file=str(path))
    tir = model.coefficients.tir
    assert model.coefficients.fittyp == 62 and tir.entry('ROAD_INCREMENT') is None
    assert set(tir.empty) == {'ROAD_INCREMENT', 'WIDTH'}
    assert tir.tables['MDI_HEADER(COMMENTS)'] == (('a comment row',), ('another $ one',))
    assert tir.tables['SHAPE'] == ((1.0, 0.0), (0.9, 1.0)) and 'SHAPE' in tir.headerless
    reference = make_model('mf61')
    args = (np.linspace(-0.3, 0.3, 7), 0.05, 4500.0)
    for a, b in zip(reference.outputs(*args), model.outputs(*args)):
        np.testing.assert_array_equal(a, b)


def test_headerless_rows_in_a_section_the_model_reads_are_refused(tmp_path):
    path = edited_tir(tmp_path, append='[LATERAL_COEFFICIENTS_TABLE]\n1 2\n')
    assert make_model('mf61', tir_file=str(path))  # a section mf61 does not read
    text = CAR.read_text().replace('[VERTICAL]\n', '[VERTICAL]\n 1.0 2.0\n', 1)
    path.write_text(text)
    error = _error(path)
    assert error.line == line_of(path, r'^ 1\.0 2\.0') and '[VERTICAL]' in error.reason


def test_an_empty_required_value_is_named_at_its_line(tmp_path):
    path = edited_tir(tmp_path, {'FZMIN': ''})
    error = _error(path)
    assert (error.line, error.key) == (line_of(path, r'^FZMIN'), 'FZMIN')
    assert 'missing required coefficient: the value is empty' in str(error)


def test_strict_parse_raises_and_lenient_parse_keeps_the_problems():
    text = '[A]\nX = 1\nX = 2\nJUNK LINE\n'
    with pytest.raises(TirFileError) as info:
        parse_tir(text, 'p.tir')
    assert len(info.value.problems) == 2
    tir = parse_tir(text, 'p.tir', strict=False)
    assert [p.line for p in tir.problems] == [3, 4] and tir.number('X') == 1.0
