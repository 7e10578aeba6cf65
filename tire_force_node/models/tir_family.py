"""
Which Magic Formula family a ``.tir`` file is, decided before any coefficient is read.

``FITTYP`` decides when present (61, 62: MF 6.1/6.2, model ``mf61``; 6, 21: MF 5.2, model
``mf52``); without it ``PROPERTY_FILE_FORMAT = 'PAC2002'`` (Adams / Project Chrono) means
MF 5.2. Anything else is refused with what the file declares, so a user learns first
which model (if any) evaluates the file, and only then what is wrong inside it.
"""

from __future__ import annotations

from typing import NamedTuple, Optional

from tire_force_node.models.tir_file import TirEntry, TirFile, TirFileError

#: FITTYP values evaluated, with (model name, Magic Formula version).
FITTYP_FAMILIES = {61: ('mf61', 'MF 6.1'), 62: ('mf61', 'MF 6.2'),
                   6: ('mf52', 'MF 5.2'), 21: ('mf52', 'MF 5.2')}
#: FITTYP values that are recognised and refused, with their version.
REFUSED_FITTYP = {5: 'MF-Tyre 5.0/5.1'}
#: PROPERTY_FILE_FORMAT values that name a family when FITTYP is absent.
FORMAT_FAMILIES = {'PAC2002': ('mf52', 'PAC2002 (MF 5.2)')}
#: PROPERTY_FILE_FORMAT values that are recognised and refused.
REFUSED_FORMATS = {'MF_05': 'MF-Tyre 5.0/5.1'}


class Family(NamedTuple):
    """The model that evaluates a file, its version, and where the file says so."""

    model: str
    version: str
    fittyp: Optional[int]
    declared: str

    def describe(self) -> str:
        """Return e.g. ``MF 6.2 file (FITTYP 62, line 14)``."""
        return f'{self.version} file ({self.declared})'


def _supported() -> str:
    models = {}
    for fittyp, (model, version) in FITTYP_FAMILIES.items():
        models.setdefault(model, []).append(f'{fittyp} ({version})')
    for text, (model, _) in FORMAT_FAMILIES.items():
        models[model].append(f"PROPERTY_FILE_FORMAT '{text}'")
    return '; '.join(f'{model}: FITTYP {", ".join(kinds)}' for model, kinds in models.items())


def _where(entry: TirEntry) -> str:
    if isinstance(entry.value, str):
        return f'{entry.key} {entry.value[:40]!r} at line {entry.line}'
    return f'{entry.key} {entry.value:g} at line {entry.line}'


def _integer(tir: TirFile) -> Optional[int]:
    """Return FITTYP as an integer (quoted or not), None when it is not one."""
    try:
        number = tir.number('FITTYP')
    except TirFileError:
        return None
    return int(number) if number == int(number) else None


def model_family(tir: TirFile) -> Family:
    """Return the :class:`Family` of ``tir``; raise :class:`TirFileError` if none fits."""
    fmt = tir.sections.get('MODEL', {}).get('PROPERTY_FILE_FORMAT') \
        or tir.entry('PROPERTY_FILE_FORMAT')
    fmt_text = str(fmt.value).strip().upper() if fmt is not None else ''
    fmt_note = f', {_where(fmt)}' if fmt is not None else ''
    entry = tir.entry('FITTYP')
    if entry is not None:
        number = _integer(tir)
        if number in FITTYP_FAMILIES:
            model, version = FITTYP_FAMILIES[number]
            return Family(model, version, number,
                          f'FITTYP {number} at line {entry.line}{fmt_note}')
        known = REFUSED_FITTYP.get(number, 'an unknown version') if number is not None \
            else 'not an integer'
        shown = f'{number}' if number is not None else repr(entry.value)
        raise TirFileError(tir.path, entry.line, 'FITTYP',
                           f'{shown} ({known}{fmt_note}) is not evaluated by any '
                           f'model; supported: {_supported()}')
    if fmt_text in FORMAT_FAMILIES:
        model, version = FORMAT_FAMILIES[fmt_text]
        return Family(model, version, None, f'{_where(fmt)}, no FITTYP')
    if fmt is not None:
        known = REFUSED_FORMATS.get(fmt_text, 'which does not name a Magic Formula version')
        raise TirFileError(tir.path, fmt.line, 'FITTYP',
                           f'missing, and {_where(fmt)} ({known}) is not evaluated by any '
                           f'model; supported: {_supported()}')
    raise tir.missing('FITTYP', 'MODEL', f'missing required entry (the Magic Formula '
                                         f'version; supported: {_supported()})')
