"""Omniglot's online handwriting: every character drawn once by each of 20 people.

Omniglot (Lake, Salakhutdinov & Tenenbaum 2015, *Science* 350(6266):1332-1338; MIT licence)
records each drawing as pen strokes with timestamps. Five of its alphabets are bundled in
``<repo>/data/omniglot/strokes_dev.zip`` (the wheel's ``p2a/_omniglot``): Early_Aramaic,
Greek, Japanese_(katakana), Latin and Sanskrit, 161 characters, 3220 drawings.
:func:`load_omniglot` reads that zip, or a user's full ``strokes_background.zip`` /
``strokes_evaluation.zip`` (zipped or unpacked), which have the same layout::

    <top>/<Alphabet>/characterNN/NNNN_DD.txt        DD = the drawer, 01-20

A file is a line ``START``, then one ``x,y,t`` line per sample (pixels, y up, ``t`` in
milliseconds) and a line ``BREAK`` after each pen stroke.

**Timestamp cleaning.** The times are raw browser sampling: irregular, sometimes repeated or
running backwards. Within each stroke a sample is dropped when its time equals that of the
previous kept sample (counted ``repeated``) or is earlier (counted ``backward``), so the kept
times rise strictly; a stroke's first sample is always kept. Across strokes, a stroke that
starts before the previous one ended is shifted later so that the pen-up gap is 0 (counted
``overlapping``). :attr:`OmniglotDrawing.dropped` holds the counts of one drawing,
:attr:`Omniglot.cleaning` their sums over the set (with ``samples``, the samples read).

**The dev/test split** is by alphabet, as Omniglot's own background/evaluation protocol is:
settings are chosen on :data:`DEV_ALPHABETS` and :data:`TEST_ALPHABETS` is read once, for the
report. An alphabet in neither (from a user's full download) is held out: ``half`` is None.

Example:
    >>> from p2a.datasets.omniglot import load_omniglot
    >>> data = load_omniglot()                    # the bundled five alphabets
    >>> len(data), data.alphabets[:2], len(data.characters("Latin"))
    (3220, ['Early_Aramaic', 'Greek'], 26)
    >>> len(data.drawings(half="dev")), len(data.drawings(half="test"))
    (1940, 1280)
    >>> d = data.drawings(alphabet="Latin", character="character01", drawer=1)[0]
    >>> d.half, d.n_strokes, [s.shape for s in d.strokes(rate=20.0)]   # pixels, 20 Hz
    ('dev', 2, [(7, 2), (32, 2)])
    >>> d.joined(rate=20.0).shape, d.pen_up_gaps()                       # the pen-up move drawn in
    ((55, 2), [0.842])
"""

from __future__ import annotations

import functools
import re
import zipfile
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path, PurePosixPath

import numpy as np

from p2a.drawing import Drawing
from p2a.validation import counted, positive

__all__ = [
    "OMNIGLOT_DIR",
    "DEV_ALPHABETS",
    "TEST_ALPHABETS",
    "half_of",
    "OmniglotDrawing",
    "Omniglot",
    "load_omniglot",
]

_HERE = Path(__file__).resolve().parents[1]   # the p2a package
OMNIGLOT_DIR = next((d for d in (_HERE / "_omniglot", _HERE.parent / "data" / "omniglot") if d.is_dir()),
                    _HERE.parent / "data" / "omniglot")
"""Folder of the bundled ``strokes_dev.zip``: ``<repo>/data/omniglot`` in a source checkout, the
wheel's ``p2a/_omniglot`` (the same files, see pyproject.toml) in a regular install.

:meta hide-value:
"""

BUNDLED_ZIP = "strokes_dev.zip"

DEV_ALPHABETS = ("Greek", "Japanese_(katakana)", "Latin")
"""Alphabets settings may be tuned on."""

TEST_ALPHABETS = ("Early_Aramaic", "Sanskrit")
"""Alphabets read once, for the report; never tuned on."""

_CHARACTER = re.compile(r"character(\d+)")
_DRAWING = re.compile(r"\d+_(\d+)\.txt")


def half_of(alphabet: str) -> str | None:
    """``"dev"`` or ``"test"`` for a bundled alphabet, None for any other (held out).

    Example:
        >>> half_of("Greek"), half_of("Sanskrit"), half_of("Korean")
        ('dev', 'test', None)
    """
    if alphabet in DEV_ALPHABETS:
        return "dev"
    if alphabet in TEST_ALPHABETS:
        return "test"
    return None


# --------------------------------------------------------------------------- one drawing


def _sample_count(duration: float, rate: float) -> int:
    """Samples of a resampled stroke of ``duration`` s: round(duration * rate) + 1, at least 2."""
    return max(int(np.floor(duration * rate + 0.5 + 1e-9)) + 1, 2)


def _resample_stroke(stroke: np.ndarray, rate: float) -> np.ndarray:
    """``(n, 2)`` positions at ``t0 + k/rate``, the last sample at the stroke's end time."""
    if len(stroke) == 1:
        return stroke[:, :2].copy()
    t = (stroke[:, 2] - stroke[0, 2]) / 1000.0
    tq = np.arange(_sample_count(t[-1], rate)) / rate
    tq[-1] = t[-1]
    return np.column_stack([np.interp(tq, t, stroke[:, 0]), np.interp(tq, t, stroke[:, 1])])


def _check_rate(rate) -> float:
    return positive(rate, "rate")   # samples per second


@dataclass(frozen=True, eq=False)
class OmniglotDrawing:
    """One person's drawing of one character, its timestamps cleaned (see the module docstring).

    Attributes:
        alphabet: the alphabet's folder name, e.g. ``"Japanese_(katakana)"``.
        character: the character's folder name, e.g. ``"character07"``.
        drawer: the drawer, 1-20 (the file name's ``DD``).
        raw_strokes: one read-only ``(n_i, 3)`` float64 array ``[x, y, t_ms]`` per pen stroke
            (pixels, y up), times strictly increasing within a stroke and across strokes.
        dropped: what cleaning did here: ``repeated``, ``backward`` (samples dropped) and
            ``overlapping`` (strokes shifted later).
    """

    alphabet: str
    character: str
    drawer: int
    raw_strokes: tuple[np.ndarray, ...]
    dropped: dict[str, int] = field(default_factory=dict)

    @property
    def n_strokes(self) -> int:
        """Number of pen strokes."""
        return len(self.raw_strokes)

    @property
    def duration(self) -> float:
        """Seconds from the first sample to the last, pen-up gaps included."""
        return float(self.raw_strokes[-1][-1, 2] - self.raw_strokes[0][0, 2]) / 1000.0

    @property
    def half(self) -> str | None:
        """``"dev"``, ``"test"`` or None (an alphabet held out), see :func:`half_of`."""
        return half_of(self.alphabet)

    def strokes(self, rate: float = 20.0) -> list[np.ndarray]:
        """Each stroke resampled in time, linearly, at ``rate`` samples per second.

        A stroke of duration D gives round(D * rate) + 1 samples at ``t0 + k/rate``, the last
        one moved to the stroke's end (so the last step is 0.5-1.5 periods); a stroke shorter
        than one period gives its start and end, a stroke of a single sample (a dot) that
        sample. Positions are pixels, y up.

        Returns:
            one ``(n_i, 2)`` float64 array per stroke.
        """
        rate = _check_rate(rate)
        return [_resample_stroke(s, rate) for s in self.raw_strokes]

    def pen_up_gaps(self) -> list[float]:
        """Seconds between one stroke's last sample and the next one's first (``n_strokes - 1``)."""
        return [float(b[0, 2] - a[-1, 2]) / 1000.0 for a, b in zip(self.raw_strokes, self.raw_strokes[1:])]

    def drawing(self, rate: float = 20.0) -> Drawing:
        """The strokes at ``rate`` (:meth:`strokes`, pixels, y up) with the pen lifted between
        them for :meth:`pen_up_gaps` seconds, as a :class:`~p2a.drawing.Drawing`.

        Example:
            >>> d = load_omniglot().drawings(alphabet="Latin", character="character01", drawer=1)[0]
            >>> d.drawing(rate=20.0)
            Drawing(2 strokes of [7, 32] samples, d=2)
            >>> d.drawing().gaps
            (0.842,)
        """
        return Drawing(self.strokes(rate), self.pen_up_gaps())

    def joined(self, rate: float = 20.0, *, return_pen: bool = False):
        """All strokes as one trajectory at ``rate``, the pen-up moves drawn in.

        The resampled strokes (:meth:`strokes`) are kept sample for sample; between two of them
        the pen moves in a straight line, at constant speed, from the end of one to the start of
        the next, in round(gap * rate) sample periods (at least one).

        Args:
            rate: samples per second.
            return_pen: also return a boolean ``(T,)`` mask, True on the strokes' samples.

        Returns:
            ``(T, 2)`` float64 positions, or ``(positions, pen_down)``.
        """
        rate = _check_rate(rate)
        strokes = self.strokes(rate)
        parts, pen = [strokes[0]], [np.ones(len(strokes[0]), bool)]
        for gap, a, b in zip(self.pen_up_gaps(), strokes, strokes[1:]):
            periods = max(int(np.floor(gap * rate + 0.5 + 1e-9)), 1)
            frac = np.arange(1, periods)[:, None] / periods
            parts += [a[-1] + frac * (b[0] - a[-1]), b]
            pen += [np.zeros(periods - 1, bool), np.ones(len(b), bool)]
        positions = np.concatenate(parts)
        return (positions, np.concatenate(pen)) if return_pen else positions


# --------------------------------------------------------------------------- parsing


def _parse_sample(line: str, where: str) -> tuple[float, float, float]:
    parts = line.split(",")
    if len(parts) != 3:
        raise ValueError(f"{where}: expected 'x,y,t' (3 values), got {len(parts)} in {line!r}")
    try:
        x, y, t = (float(p) for p in parts)
    except ValueError:
        raise ValueError(f"{where}: not a number in {line!r}") from None
    if not np.isfinite([x, y, t]).all():
        raise ValueError(f"{where}: NaN or inf in {line!r}")
    return x, y, t


def _diagnose(text: str, name: str) -> None:
    """Go through a faulty file line by line and raise a ValueError naming its first problem."""
    current, started, closed = [], False, 0
    for lineno, raw in enumerate(text.splitlines(), start=1):
        line = raw.strip()
        where = f"{name}:{lineno}"
        if not line:
            continue
        if line == "START":
            if started:
                raise ValueError(f"{where}: a second START")
            started = True
        elif not started:
            raise ValueError(f"{where}: {'BREAK' if line == 'BREAK' else 'sample'} before START")
        elif line == "BREAK":
            if not current:
                raise ValueError(f"{where}: empty stroke (BREAK with no samples before it)")
            current, closed = [], closed + 1
        else:
            current.append(_parse_sample(line, where))
    if not started:
        raise ValueError(f"{name}: no START line (not an Omniglot stroke file)")
    if current:
        raise ValueError(f"{name}: {counted(len(current), 'sample')} after the last BREAK "
                         "(the file ends inside a stroke)")
    if not closed:
        raise ValueError(f"{name}: the drawing has no samples")
    raise ValueError(f"{name}: malformed Omniglot stroke file (its numbers cannot be read)")


def _layout(text: str, name: str) -> tuple[list[str], list[int]]:
    """A file's sample lines and its strokes' sizes; ValueError naming the problem.

    Only the structure is checked here (START first, a BREAK closing each stroke); the
    sample lines are converted for all files at once (:func:`_to_numbers`).
    """
    lines = [line for line in map(str.strip, text.splitlines()) if line]
    breaks = [i for i, line in enumerate(lines) if line == "BREAK"]
    samples = [line for line in lines[1:] if line != "BREAK"]
    sizes = np.diff([0, *breaks]) - 1
    if not (lines[:1] == ["START"] and breaks and breaks[-1] == len(lines) - 1 and sizes.min() > 0):
        _diagnose(text, name)
    return samples, sizes.tolist()


def _to_numbers(samples: list[str]) -> np.ndarray | None:
    """``(n, 3)`` float64 values of ``x,y,t`` lines, or None when one is not finite numbers."""
    try:
        values = np.loadtxt(samples, delimiter=",", comments=None, dtype=np.float64, ndmin=2)
    except ValueError:
        return None
    return values if values.shape == (len(samples), 3) and np.isfinite(values).all() else None


def _parse_all(texts: list[tuple[str, str]]) -> list[list[np.ndarray]]:
    """The uncleaned strokes of each ``(name, text)``, as ``(n_i, 3)`` arrays."""
    layouts = [_layout(text, name) for name, text in texts]
    values = _to_numbers([line for samples, _ in layouts for line in samples])
    if values is None:   # find the file at fault, and its line
        for (name, text), (samples, _) in zip(texts, layouts):
            if _to_numbers(samples) is None:
                _diagnose(text, name)
    bounds = np.cumsum([n for _, sizes in layouts for n in sizes])[:-1]
    strokes = iter(np.split(values, bounds))
    return [[next(strokes) for _ in sizes] for _, sizes in layouts]


def _clean(strokes: list[np.ndarray]) -> tuple[tuple[np.ndarray, ...], dict[str, int]]:
    """Drop repeated and backward timestamps, shift overlapping strokes (module docstring)."""
    counts = {"repeated": 0, "backward": 0, "overlapping": 0}
    if np.all(np.diff(np.concatenate([s[:, 2] for s in strokes])) > 0):   # the common case: clean
        return tuple(_read_only(s.copy()) for s in strokes), counts
    cleaned, end = [], -np.inf
    for s in strokes:
        t = s[:, 2]
        # the last kept time is the running maximum of all earlier times (drops never raise it)
        before = np.maximum.accumulate(t)[:-1]
        keep = np.concatenate([[True], t[1:] > before])
        counts["repeated"] += int(np.sum(t[1:] == before))
        counts["backward"] += int(np.sum(t[1:] < before))
        s = s[keep]
        if s[0, 2] < end:
            counts["overlapping"] += 1
            s[:, 2] += end - s[0, 2]
        end = s[-1, 2]
        cleaned.append(_read_only(s))
    return tuple(cleaned), counts


def _read_only(a: np.ndarray) -> np.ndarray:
    a.flags.writeable = False
    return a


# --------------------------------------------------------------------------- sources


def _drawing_key(parts: tuple[str, ...], name: str) -> tuple[str, str, int] | None:
    """``(alphabet, character, drawer)`` for a stroke file's path parts, None for other files."""
    if len(parts) < 3 or not parts[-1].endswith(".txt") or not _CHARACTER.fullmatch(parts[-2]):
        return None
    if any(p.startswith(("__MACOSX", ".")) for p in parts):   # macOS zip debris, hidden files
        return None
    m = _DRAWING.fullmatch(parts[-1])
    if not m or int(m.group(1)) < 1:
        raise ValueError(f"{name}: a stroke file's name must be NNNN_DD.txt with DD the drawer (>= 1)")
    return parts[-3], parts[-2], int(m.group(1))


def _decode(data: bytes, name: str) -> str:
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise ValueError(f"{name}: not a text file ({exc})") from None


def _zip_files(path: Path) -> Iterator[tuple[tuple[str, str, int], str, str]]:
    try:
        archive = zipfile.ZipFile(path)
    except (OSError, zipfile.BadZipFile) as exc:
        raise ValueError(f"cannot read Omniglot zip {path}: {exc}") from None
    with archive:
        for info in archive.infolist():
            name = f"{path}:{info.filename}"
            key = None if info.is_dir() else _drawing_key(PurePosixPath(info.filename).parts, name)
            if key is not None:
                yield key, name, _decode(archive.read(info), name)


def _folder_files(path: Path) -> Iterator[tuple[tuple[str, str, int], str, str]]:
    for file in sorted(path.rglob("*.txt")):
        key = _drawing_key(file.absolute().parts, str(file)) if file.is_file() else None
        if key is not None:
            yield key, str(file), _decode(file.read_bytes(), str(file))


def _read(path: Path) -> list[OmniglotDrawing]:
    if path.is_dir():
        files = _folder_files(path)
    elif path.is_file():
        files = _zip_files(path)
    else:
        raise ValueError(f"cannot read Omniglot strokes from {path}: no such file or folder")
    keys, texts, seen = [], [], {}
    for key, name, text in files:
        if key in seen:
            raise ValueError(f"{name}: the same drawing (alphabet, character, drawer) as {seen[key]}")
        seen[key] = name
        keys.append(key)
        texts.append((name, text))
    if not keys:
        raise ValueError(f"{path}: no stroke files (<Alphabet>/characterNN/NNNN_DD.txt) in it")
    drawings = []
    for key, strokes in zip(keys, _parse_all(texts)):
        cleaned, dropped = _clean(strokes)
        drawings.append(OmniglotDrawing(*key, raw_strokes=cleaned, dropped=dropped))
    return drawings


# --------------------------------------------------------------------------- the set


def _order(d: OmniglotDrawing) -> tuple[str, int, int]:
    """Sort key: alphabet, character by number (character9 before character10), drawer."""
    return d.alphabet, int(_CHARACTER.fullmatch(d.character).group(1)), d.drawer


class Omniglot:
    """A set of Omniglot drawings, sorted by alphabet, character and drawer.

    Attributes:
        source: the zip or folder it was read from.
    """

    def __init__(self, drawings: list[OmniglotDrawing], source: Path | None = None):
        self._drawings = sorted(drawings, key=_order)
        self.source = source
        self._characters: dict[str, list[str]] = {}
        for d in self._drawings:
            chars = self._characters.setdefault(d.alphabet, [])
            if not chars or chars[-1] != d.character:
                chars.append(d.character)

    def __len__(self) -> int:
        return len(self._drawings)

    def __repr__(self) -> str:
        return f"Omniglot({len(self)} drawings, {len(self.alphabets)} alphabets, source={self.source})"

    @property
    def alphabets(self) -> list[str]:
        """The alphabets' names, sorted."""
        return list(self._characters)

    def characters(self, alphabet: str) -> list[str]:
        """The characters of ``alphabet``, sorted by number (``"character01"``, ...)."""
        self._check_alphabet(alphabet)
        return list(self._characters[alphabet])

    def drawings(self, alphabet: str | None = None, character: str | None = None,
                 drawer: int | None = None, half: str | None = None) -> list[OmniglotDrawing]:
        """The drawings that match every filter given, in the set's sorted order.

        Args:
            alphabet: one alphabet's name.
            character: a character's folder name (in every alphabet unless ``alphabet`` is given).
            drawer: one drawer, 1-20.
            half: ``"dev"`` or ``"test"`` (:data:`DEV_ALPHABETS`, :data:`TEST_ALPHABETS`).

        Raises:
            ValueError: an alphabet or character not in the set, or an unknown half.
        """
        if alphabet is not None:
            self._check_alphabet(alphabet)
        if character is not None:
            known = {c for a in ([alphabet] if alphabet else self.alphabets) for c in self._characters[a]}
            if character not in known:
                raise ValueError(f"no character {character!r} in {alphabet or 'the set'}")
        if half not in (None, "dev", "test"):
            raise ValueError(f"half must be 'dev' or 'test', got {half!r}")
        return [d for d in self._drawings
                if (alphabet is None or d.alphabet == alphabet)
                and (character is None or d.character == character)
                and (drawer is None or d.drawer == drawer)
                and (half is None or d.half == half)]

    @property
    def cleaning(self) -> dict[str, int]:
        """What timestamp cleaning did over the set: samples read, ``repeated`` and ``backward``
        samples dropped, ``overlapping`` strokes shifted."""
        total = {"samples": 0, "repeated": 0, "backward": 0, "overlapping": 0}
        for d in self._drawings:
            for k, v in d.dropped.items():
                total[k] += v
            total["samples"] += sum(len(s) for s in d.raw_strokes)
        total["samples"] += total["repeated"] + total["backward"]   # as read, before cleaning
        return total

    def _check_alphabet(self, alphabet: str) -> None:
        if alphabet not in self._characters:
            raise ValueError(f"no alphabet {alphabet!r} in the set; it has: {', '.join(self.alphabets)}")


@functools.lru_cache(maxsize=1)
def _bundled() -> Omniglot:
    path = OMNIGLOT_DIR / BUNDLED_ZIP
    if not path.is_file():
        raise ValueError(f"bundled Omniglot strokes not found at {path}: the install lacks "
                         "p2a/_omniglot and this is not a source checkout with data/omniglot")
    return Omniglot(_read(path), path)


def load_omniglot(source=None) -> Omniglot:
    """Read Omniglot stroke files.

    Args:
        source: None for the bundled five alphabets (read once, then shared: the arrays are
            read-only); else a ``.zip`` (read in memory, never unpacked) or a folder in
            Omniglot's layout, ``<top>/<Alphabet>/characterNN/NNNN_DD.txt`` (the top folder's
            name does not matter; alphabets are the parents of ``characterNN`` folders).

    Raises:
        ValueError: a missing path, a zip or folder with no stroke files, or a malformed file
        (the message names the file, the line and the problem).
    """
    if source is None:
        return _bundled()
    path = Path(source)
    return Omniglot(_read(path), path)
