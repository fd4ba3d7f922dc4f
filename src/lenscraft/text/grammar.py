"""The v2 reader of a prompt: a phrase tagger plus a grammar over beats (docs/text.md).

1. **Tagger** (``tag``): the prompt is folded into words (lower case; hyphens, "/" and
   apostrophes removed) and every span that a phrase table of ``text/lexicon.py`` holds is
   tagged, longest match first: camera verbs (by axis family, all inflections),
   directions, whole moves ("dolly zoom", "whip pan"), sequence / concurrency / cut
   markers, pace, profile (the v1 speed phrases), amounts, numbers and units, styles,
   subject nouns, size and motion words, and the things it cannot film.
2. **Grammar** (``read``): the tagged words split into *beats* at sequence markers
   ("then", "finally", "after that", "followed by", "before"), sentence ends and ", VERB"
   lists ("starts static, moves down, pitches up"); a cut marker starts a beat with
   ``cut: true``. Every camera move inside one beat happens at the same time ("while",
   "as", "and", a participle after a comma): one compound segment. Each camera verb
   takes the directions that follow it ("moves left and forward" = truckLeft +
   dollyIn). A verb whose clause subject is the subject ("the character moves right",
   "as she walks") is the subject's motion, not a camera move. Beats with no move lend
   their pace, amount, duration and style to the nearest beat with one.

Pure Python over a few dozen words: ~1 ms a prompt; no trained parameters.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from functools import lru_cache

from lenscraft.language import vocabulary as V
from lenscraft.text import lexicon as L

# --- words ---------------------------------------------------------------------------------

_TOKEN = re.compile(r"\d+(?:\.\d+)?|[a-z]+|[.,;:!?|]|°")


def words(text: str) -> list[str]:
    """The prompt folded into matching units: ``"Close-up, 2.5s"`` -> close up , 2.5 s."""
    return [w for w, _, _ in word_spans(text)]


def word_spans(text: str) -> list[tuple[str, int, int]]:
    """``words`` with each word's character span [start, end) in ``text``."""
    kept, where = [], []
    low = text.lower().replace("->", " ,")
    for i, c in enumerate(low):
        if c in "'’":
            continue
        kept.append(" " if c in "-/_–—" else c)
        where.append(i)
    folded = "".join(kept)
    return [(m.group(), where[m.start()], where[m.end() - 1] + 1) for m in _TOKEN.finditer(folded)]


def _inflections(verb: str) -> dict[str, str]:
    """form -> grammatical form ("base", "third", "gerund", "past") of a verb."""
    from lenscraft.text.paraphrase import _conjugate

    out = {verb: "base", _conjugate(verb, "third"): "third", _conjugate(verb, "gerund"): "gerund"}
    if verb.endswith("e"):
        past = verb + "d"
    elif re.search(r"[^aeiou]y$", verb):
        past = verb[:-1] + "ied"
    elif re.search(r"[^aeiou][aeiou][bdgmnpt]$", verb) and len(verb) <= 4:
        past = verb + verb[-1] + "ed"
    else:
        past = verb + "ed"
    out[past] = "past"
    for form in L.IRREGULAR.get(verb, ()):
        out.setdefault(form, "gerund" if form.endswith("ing") else
                       "third" if form.endswith("s") and not form.endswith("ss") else "past")
    if verb in ("pan", "ped", "tip", "step", "drop", "crab"):
        out[verb + verb[-1] + "ing"] = "gerund"
        out[verb + verb[-1] + "ed"] = "past"
    return out


def _phrase_form(phrase: str) -> str:
    """Grammatical form of a move phrase: a noun ("dolly zoom", "tracking shot") or the
    form of its first word ("pulls back" third, "backing away" gerund)."""
    first, *rest = phrase.split()
    if not rest or rest[-1] in ("shot", "zoom", "effect", "camera", "angle", "tilt", "rise",
                                "movement", "vertigo") or first in ("reverse", "no", "static",
                                                                    "still", "drone", "dutch", "tracking", "follow",
                                                                    "arc", "orbit", "crane", "pan",
                                                                    "dolly", "truck", "zoom",
                                                                    "travelling", "traveling",
                                                                    "hitchcock", "trombone"):
        return "noun"
    if first.endswith("ing"):
        return "gerund"
    if first.endswith("s") and not first.endswith("ss"):
        return "third"
    return "base"


@dataclass(frozen=True)
class Tag:
    kind: str        # see _table()
    value: object
    start: int       # word index
    end: int         # one past the last word
    form: str = ""   # verbs: base / third / gerund / past / noun
    surface: str = ""  # the words as folded

    def text(self, ws: list[str]) -> str:
        return " ".join(ws[self.start:self.end])


@lru_cache(maxsize=1)
def _table() -> tuple[dict[tuple[str, ...], tuple[str, object, str]], int]:
    """phrase (word tuple) -> (kind, value, form); the first table to claim a phrase wins."""
    table: dict[tuple[str, ...], tuple[str, object, str]] = {}

    def add(phrase: str, kind: str, value, form: str = "") -> None:
        key = tuple(words(phrase))
        if key and key not in table:
            table[key] = (kind, value, form)

    for phrase, what in L.UNSUPPORTED.items():
        add(phrase, "unsupported", what)
    for value, forms in L.SPEED_ADV.items():
        for f in forms:
            add(f, "speed", value)
    for alias, value in (("steadily", "constant"), ("steady pace", "constant"),
                         ("smoothly", "smoothStartStop"), ("accelerates", "slowToFast"),
                         ("speeds up", "slowToFast"), ("speeding up", "slowToFast"),
                         ("decelerates", "fastToSlow"), ("slows down", "fastToSlow"),
                         ("slowing down", "fastToSlow"), ("eases out", "fastToSlow"),
                         ("eases in", "slowToFast"), ("at a constant rate", "constant"),
                         ("ease in and out", "smoothStartStop"), ("linearly", "constant")):
        add(alias, "speed", value)
    for phrase in L.STATIC_START:
        add(phrase, "ignore", None)
    for phrase in L.NOT_VERBS:
        add(phrase, "word", phrase)
    for phrase, (what, pace) in L.MOVE_PHRASES.items():
        add(phrase, "move", (what, pace), _phrase_form(phrase))
    for phrase, motion in L.SUBJECT_MOTION_PHRASES.items():
        add(phrase, "smotion_phrase", motion)
    for phrase in L.CUT_MARKERS:
        add(phrase, "cut", None)
    for phrase in L.SEQUENCE_MARKERS:
        add(phrase, "seq", None)
    for phrase in L.CONCURRENCY_MARKERS:
        add(phrase, "conc", None)
    for phrase, style in L.STYLE_WORDS.items():
        add(phrase, "style", style)
    for phrase, value in L.AMOUNT_FIXED.items():
        add(phrase, "amount_fixed", value)
    for phrase, pace in L.PACE_WORDS.items():
        add(phrase, "pace", pace)
    for phrase, amount in L.AMOUNT_PHRASES.items():
        add(phrase, "amount", amount)
    for phrase in L.STATIC_WORDS:
        add(phrase, "still", None)
    for family, verbs in L.CAMERA_VERBS.items():
        for verb in verbs:
            for form, kind in _inflections(verb).items():
                add(form, "verb", (family, verb), kind)
    for verb, motion in L.SUBJECT_MOTION_VERBS.items():
        for form, kind in _inflections(verb).items():
            add(form, "sverb", (motion, verb), kind)
    for phrase, d in L.DIRECTION_WORDS.items():
        add(phrase, "dir", d)
    for cls, nouns in L.SUBJECT_WORDS.items():
        for noun in nouns:
            add(noun, "subject", cls)
            if not noun.endswith("s"):
                add(noun + ("es" if noun.endswith(("ch", "sh", "x")) else "s"), "subject", cls)
    for phrase in L.SUBJECT_PRONOUNS:
        add(phrase, "pronoun", None)
    for word, factor in L.SUBJECT_SIZE_WORDS.items():
        add(word, "size", factor)
    for phrase, n in L.NUMBER_WORDS.items():
        add(phrase, "num", float(n))
    for unit, (key, factor) in L.UNITS.items():
        add(unit, "unit", (key, factor))
    for noun in L.CAMERA_NOUNS:
        add(noun, "camera", None)
    return table, max(len(k) for k in table)


@lru_cache(maxsize=1)
def _spelling() -> tuple[frozenset[str], dict[str, str]]:
    """Every word of the phrase tables (4+ letters) and its one-letter deletions."""
    table, _ = _table()
    targets = frozenset(w for key in table for w in key if len(w) >= 4 and w.isalpha())
    index: dict[str, str] = {}
    for t in sorted(targets):
        index.setdefault(t, t)
        for j in range(len(t)):
            index.setdefault(t[:j] + t[j + 1:], t)
    return targets, index


def respell(ws: list[str], known: set[str] | frozenset[str] = frozenset()) -> list[str]:
    """Words one typo away (a letter dropped, added, doubled, swapped or replaced) from a
    word of the phrase tables, and not themselves words of ``known`` (an English word
    list), become that word: "craane" -> crane, "duch" -> dutch, "wjipping" -> whipping."""
    targets, index = _spelling()
    out = []
    for w in ws:
        if len(w) < 4 or not w.isalpha() or w in targets or w in known:
            out.append(w)
            continue
        hit = index.get(w)
        if hit is None:
            for j in range(len(w)):
                d = w[:j] + w[j + 1:]
                if d in targets:
                    hit = d
                    break
            else:
                for j in range(len(w)):
                    d = w[:j] + w[j + 1:]
                    if d in index and len(index[d]) == len(w):
                        hit = index[d]
                        break
        out.append(hit or w)
    return out


def tag(ws: list[str]) -> list[Tag]:
    """Longest-match tags over the words; untagged words become ``Tag("word", w)``,
    digits ``Tag("num", float)``, punctuation ``Tag("punct", p)``."""
    table, longest = _table()
    out: list[Tag] = []
    i = 0
    while i < len(ws):
        hit = None
        for n in range(min(longest, len(ws) - i), 0, -1):
            entry = table.get(tuple(ws[i:i + n]))
            if entry is not None:
                hit = Tag(entry[0], entry[1], i, i + n, entry[2], " ".join(ws[i:i + n]))
                break
        if hit is None:
            w = ws[i]
            if re.fullmatch(r"\d+(?:\.\d+)?", w):
                hit = Tag("num", float(w), i, i + 1, surface=w)
            elif w in ".,;:!?|":
                hit = Tag("punct", w, i, i + 1, surface=w)
            else:
                hit = Tag("word", w, i, i + 1, surface=w)
        out.append(hit)
        i = hit.end
    return out


# --- reading --------------------------------------------------------------------------------


@dataclass
class Beat:
    """One beat: moves performed together, with their modifiers."""

    moves: list[str] = field(default_factory=list)
    static: bool = False
    hold_after: bool = False  # "roll right and hold": a hold said after the beat's moves
    cut: bool = False
    pace: str | None = None
    speed: str | None = None
    amount: str | dict | None = None
    duration_s: float | None = None
    style: str | None = None
    tags: list[Tag] = field(default_factory=list)

    @property
    def has_move(self) -> bool:
        return bool(self.moves) or self.static


@dataclass
class Reading:
    """What the grammar read: segments (beats with a move), the subject, the shot-level
    style and duration, the unsupported phrases and notes, and the text the setup net
    reads (everything before the first cut)."""

    beats: list[Beat]
    subject: dict
    style: str | None
    duration_s: float | None
    unsupported: list[str]
    notes: list[str]
    setup_text: str
    cut_setups: list[dict]          # per beat: the setup a cut starts from ({} if none)
    words: list[str]


_STOP = {"on", "of", "from", "with", "into", "onto", "at", "until", "for", "by", "that",
         "which", "who", "when", "once", "so", "over", "revealing", "reveal", "reveals",
         "to", "showing", "show", "highlighting", "capturing", "but", "or", "if", "because",
         "where", "like", "than", "keeping", "maintaining", "maintain", "keep"}
#: direction words too loose to reach back to a noun before them ("a left pan" yes,
#: "back movement" no)
_LOOSE = {"in", "out", "up", "down", "around", "round", "back", "away", "toward", "towards",
          "closer", "along"}
_DETERMINERS = {"the", "a", "an", "his", "her", "their", "its", "this", "that", "our", "my",
                "your", "some"}
_CLAUSE_BREAK = {"and", "but", "when", "once", "until", "that", "who", "which", "after",
                 "because", "so", "if", "where"}
_NOT_SUBJECT = {
    "scene", "frame", "shot", "camera", "lens", "left", "right", "top", "bottom", "center",
    "centre", "middle", "side", "edge", "corner", "third", "horizon", "sky", "ground",
    "floor", "ceiling", "room", "wall", "walls", "street", "road", "city", "landscape", "view",
    "angle", "background", "foreground", "distance", "action", "face", "eyes", "hand",
    "hands", "head", "body", "shoulders", "back", "front", "rear", "profile", "way",
    "position", "space", "area", "environment", "setting", "surroundings", "subject",
    "subjects", "image", "picture", "composition", "framing", "moment", "end",
    "start", "beginning", "close", "opening", "closing", "final", "first", "last", "same",
    "time", "pace", "speed", "rate", "level", "eye", "line", "height", "above", "below",
    "table", "details", "detail", "texture", "textures", "light", "lighting", "shadows",
    "screen", "up", "closeup", "wide", "medium", "long", "extreme", "tight",
    "full", "low", "high", "overhead", "birds", "aerial", "entire", "whole", "sequence",
    "other", "opposite", "world", "move", "movement", "motion", "zoom", "pan", "tilt",
    "dolly", "truck", "arc", "orbit", "crane", "boom", "jib", "pov", "sun",
}


def _is_particle(t: Tag) -> bool:
    return t.kind == "dir" and t.end - t.start == 1 and t.value in ("in", "out", "up", "down",
                                                                    "around", "along")


def _resolve_verb(tags: list[Tag], i: int, family: str, base: str, noun: bool = False) -> list[str]:
    """Movement names of the camera verb at ``tags[i]`` from the directions after it (and,
    for nouns, before it), else its own direction or its family's default."""
    table = L.VERB_DIRECTIONS[family]
    names: list[str] = []
    j, steps = i + 1, 0
    while j < len(tags) and steps < 7:
        t = tags[j]
        steps += 1
        if t.kind == "dir":
            if t.surface in ("in", "over") and j + 1 < len(tags) and tags[j + 1].kind == "num":
                break  # "in 3 seconds"
            if _is_particle(t) and steps > 3 and not (tags[j - 1].kind == "word" and tags[j - 1].value == "and"):
                break
            d = t.value
            if family == "vertical" and tags[j].value in ("in", "out"):
                d = None
            nxt = tags[j + 2] if j + 2 < len(tags) else None
            if (tags[j + 1].surface if j + 1 < len(tags) else "") == "to" and nxt is not None \
                    and nxt.kind == "dir" and nxt.value in table and d in table:
                d = nxt.value  # "pan left to right": where it goes
                j += 2
            if d in table and table[d] not in names:
                names.append(table[d])
            j += 1
            continue
        if t.kind == "smotion_phrase" and t.value == "circular" and "around" in table:
            names.append(table["around"])
            break
        if t.kind == "word" and t.value == "and":
            if j + 1 < len(tags) and tags[j + 1].kind == "dir":
                j += 1
                continue
            break
        if t.kind in ("punct", "seq", "conc", "cut", "verb", "move", "sverb", "unsupported"):
            break
        if t.kind == "word" and t.value in _STOP:
            # "to the left" is one dir tag; "move to reveal", "on her face" end the verb
            break
        if t.kind == "word" and t.value in ("crane", "jib", "boom") and family == "vertical":
            family, table = "crane", L.VERB_DIRECTIONS["crane"]
        j += 1
    if not names and noun:  # "a left pan", "continued backward movement"
        for k in (i - 1, i - 2):
            if (k >= 0 and tags[k].kind == "dir" and tags[k].value in table
                    and tags[k].surface not in _LOOSE):
                names.append(table[tags[k].value])
                break
    if not names:
        own = L.VERB_OWN_DIRECTION.get(base)
        if own is not None and own in table:
            names.append(table[own])
        elif L.VERB_DEFAULT.get(family):
            names.append(L.VERB_DEFAULT[family])
    return names


def _clause_actor(tags: list[Tag], i: int, prev_actor: str) -> str:
    """"camera" or "subject": who does the verb at ``tags[i]``, from the nearest noun
    before it in its clause (a camera word, a subject noun or pronoun, or "the X")."""
    crossed_and = False
    for k in range(i - 1, -1, -1):
        t = tags[k]
        if t.kind in ("punct", "seq", "conc", "cut"):
            return "camera"
        if t.kind == "camera":
            return "camera"
        if t.kind in ("subject", "pronoun"):
            if crossed_and and _object_of_verb(tags, k):
                return prev_actor  # "circle the dog and push in": the dog was the object
            return "subject"
        if t.kind in ("verb", "move", "sverb"):
            return prev_actor if _joined_by_and(tags, k, i) else "camera"
        if t.kind == "word" and t.value in _CLAUSE_BREAK:
            if t.value == "and":
                crossed_and = True
                continue
            return "camera"
        if (t.kind == "word" and t.value not in _NOT_SUBJECT and t.value not in _DETERMINERS
                and t.value not in L.SUBJECT_ADJECTIVES and k > 0
                and tags[k - 1].surface in _DETERMINERS and k == i - 1):
            return "subject"  # "the robot moves left": an unknown noun right before the verb
    return "camera"


def _object_of_verb(tags: list[Tag], k: int) -> bool:
    """Is the noun at ``k`` the object of a verb before it in its clause?"""
    for t in reversed(tags[:k]):
        if t.kind in ("verb", "move"):
            return True
        if t.kind in ("punct", "seq", "conc", "cut", "camera", "subject", "pronoun", "sverb"):
            return False
        if t.kind == "word" and t.value in _CLAUSE_BREAK:
            return False
    return False


def _joined_by_and(tags: list[Tag], k: int, i: int) -> bool:
    return any(t.kind == "word" and t.value == "and" for t in tags[k + 1:i])


def _starts_new_beat(tags: list[Tag], j: int) -> bool:
    """After a comma at ``j``: a finite camera verb ("..., moves down") starts a new beat;
    a participle ("..., panning left") or anything else continues this one."""
    k = j + 1
    while k < len(tags) and ((tags[k].kind == "word" and tags[k].value in ("and", "the", "it", "also", "now"))
                             or tags[k].kind in ("camera", "pace", "amount", "speed")):
        if tags[k].kind == "word" and tags[k].value == "and" and k + 1 < len(tags) \
                and tags[k + 1].kind in ("word",) and tags[k + 1].value not in ("the", "it"):
            return False
        k += 1
    if k >= len(tags):
        return False
    t = tags[k]
    if t.kind in ("verb", "move"):
        return t.form in ("base", "third", "past") or (t.kind == "move" and t.form == "")
    return False


def _number_before(tags: list[Tag], u: int) -> float | None:
    """The number of a unit at ``tags[u]`` ("2.5 seconds", "one and a half seconds")."""
    k = u - 1
    half = 0.0
    if k >= 2 and [tags[x].surface for x in range(k - 2, k + 1)] == ["and", "a", "half"]:
        half, k = 0.5, k - 3
    if k >= 0 and tags[k].kind == "num":
        return float(tags[k].value) + half
    if k >= 0 and tags[k].surface in ("a", "an"):  # "for a second"
        return 1.0 + half
    return None


def read(text: str, known: set[str] | frozenset[str] = frozenset()) -> Reading:
    """The grammar's reading of one prompt (see the module docstring). ``known``: English
    words that are never respelled (``respell``); empty, no word is respelled."""
    ws = respell(words(text), known) if known else words(text)
    tags = _nouns(tag(ws))
    beats: list[Beat] = [Beat()]
    unsupported: list[str] = []
    notes: list[str] = []
    motion: str | None = None
    subject_hits: list[tuple[int, str, float | None]] = []   # (tag index, class, size factor)
    unknown: list[str] = []
    shot_duration: float | None = None
    prev_actor = "camera"
    first_cut_word = None

    def new_beat(cut: bool = False) -> None:
        if beats[-1].has_move or beats[-1].cut or any(t.kind != "punct" for t in beats[-1].tags):
            beats.append(Beat(cut=cut))
        elif cut:
            beats[-1].cut = True

    for i, t in enumerate(tags):
        if t.kind == "seq":
            new_beat()
            continue
        if t.kind == "cut":
            if first_cut_word is None:
                first_cut_word = t.start
            new_beat(cut=True)
            continue
        if t.kind == "punct":
            if t.value in ".;!?|" or (t.value in ",:" and _starts_new_beat(tags, i)):
                new_beat()
            beats[-1].tags.append(t)
            continue
        beat = beats[-1]
        beat.tags.append(t)
        if t.kind == "unsupported":
            unsupported.append(t.text(ws))
        elif t.kind == "speed":
            beat.speed = beat.speed or t.value
        elif t.kind == "pace":
            beat.pace = beat.pace or t.value
        elif t.kind == "style":
            beat.style = beat.style or t.value
        elif t.kind == "amount":
            nxt = tags[i + 1] if i + 1 < len(tags) else None
            if nxt is not None and nxt.kind == "subject" and ws[t.end - 1] in L.SUBJECT_SIZE_WORDS:
                subject_hits.append((i + 1, nxt.value, L.SUBJECT_SIZE_WORDS.get(ws[t.end - 1])))
            elif beat.amount is None:
                beat.amount = t.value
        elif t.kind == "amount_fixed":
            if not isinstance(beat.amount, dict):
                beat.amount = dict(t.value)
        elif t.kind == "unit":
            n = _number_before(tags, i)
            key, factor = t.value
            if n is None or n <= 0:
                continue
            value = n * factor
            if key == "seconds":
                whole = _whole_shot(tags, i)
                if value > 600:
                    notes.append(f"duration {value:g} s ignored (a shot lasts at most 600 s)")
                elif whole:
                    shot_duration = shot_duration or value
                elif beat.duration_s is None:
                    beat.duration_s = value
            else:
                amt = beat.amount if isinstance(beat.amount, dict) else {}
                amt.setdefault(key, value)
                beat.amount = amt
        elif t.kind == "smotion_phrase":
            # "runs in circles": the phrase says more than the verb
            motion = motion if motion not in (None, "static", "linear") else t.value
        elif t.kind == "sverb":
            if motion in (None, "static"):
                motion = t.value[0] if motion is None or t.value[0] != "static" else motion
            prev_actor = "subject"
        elif t.kind == "subject":
            factor = None
            for k in (i - 1, i - 2):
                if k >= 0 and tags[k].kind == "size":
                    factor = tags[k].value
                    break
            subject_hits.append((i, t.value, factor))
        elif t.kind in ("verb", "move"):
            what = t.value[0]
            base = t.value[1] if t.kind == "verb" else ws[t.start]
            pace = t.value[1] if t.kind == "move" else None
            nxt = tags[i + 1] if i + 1 < len(tags) else None
            ends_setup = nxt is not None and nxt.kind == "word" and nxt.value in (
                L.HOLD_END_MARKERS if what == "hold" else ("on", "onto", "into", "upon"))
            actor = _clause_actor(tags, i, prev_actor)
            prev_actor = actor
            if actor == "subject":
                m = L.SUBJECT_SHARED_VERBS.get(base)
                if what in ("static", "hold"):
                    if what == "static" or _has_still(tags, i) or base in L.HOLD_BARE:
                        motion = motion or "static"
                elif m is not None and motion in (None, "static"):
                    motion = m
                continue
            if what in V.MOVEMENT_TYPES:
                names = [] if (what == "static" and ends_setup) else [what]
            elif what == "hold":
                still = _has_still(tags, i)
                bare = (base in L.HOLD_BARE and not ends_setup
                        and not (nxt is not None and nxt.kind in ("dir", "subject")))
                names = ["static"] if still or bare else []
            else:
                names = _resolve_verb(tags, i, what, base,
                                      noun=t.form == "noun" or what == "translate_noun")
                if not names:
                    notes.append(f"{t.text(ws)!r}: no direction given, so no move was read")
            for n in names:
                if n == "static" and beat.moves:
                    beat.hold_after = True
                elif n == "static":
                    beat.static = True
                elif n not in beat.moves:
                    beat.moves.append(n)
            if pace and names and not beat.pace:
                beat.pace = pace
        elif t.kind == "still":
            if (ws[t.start] in ("static", "stationary", "motionless", "locked")
                    and _clause_actor(tags, i, prev_actor) == "camera"
                    and not _after_hold(tags, i)):
                beat.static = True
        elif (t.kind == "word" and t.value not in _NOT_SUBJECT and t.value not in _DETERMINERS
              and t.value not in L.SUBJECT_ADJECTIVES and re.fullmatch(r"[a-z]+", t.value)
              and i > 0 and _det_before(tags, i) and _object_position(tags, _det_before(tags, i))):
            unknown.append(t.value)

    beats = [b for b in beats if b.has_move or b.cut or _has_modifier(b)]
    segs = _assemble(beats, notes)
    subject = _subject(subject_hits, motion, unknown, notes, unsupported, ws, tags)
    styles = [b.style for b in segs if b.style]
    style = None
    if len(set(styles)) == 1:
        style = styles[0]
        for b in segs:
            b.style = None
    setup_text = _setup_text(text, tags, first_cut_word)
    cut_setups = [read_setup(b.tags, ws) if b.cut else {} for b in segs]
    return Reading(segs, subject, style, shot_duration, list(dict.fromkeys(unsupported)), notes,
                   setup_text, cut_setups, ws)


#: what the setup net never saw in training: left out of the text it reads
_V2_ONLY = {"unit", "amount", "amount_fixed", "style", "unsupported", "pace", "smotion_phrase",
            "size", "ignore"}


def _setup_text(text: str, tags: list[Tag], first_cut_word: int | None) -> str:
    """The prompt before its first cut, without pace, amount, duration, style and
    unsupported phrases (the setup net was trained on v1 prompts, and reads "for 2 s" or
    "slowly" as setups or profiles)."""
    spans = word_spans(text)
    drop = [False] * len(spans)
    for i, t in enumerate(tags):
        if t.kind in _V2_ONLY:
            lo = t.start
            if t.kind == "unit":  # "for 2 seconds": the number and its preposition too
                k = i - 1
                while k >= 0 and (tags[k].kind == "num" or tags[k].surface in ("and", "a", "half")):
                    lo = tags[k].start
                    k -= 1
                if k >= 0 and tags[k].surface in ("for", "over", "in", "lasting", "taking",
                                                  "during", "within", "across"):
                    lo = tags[k].start
            for j in range(lo, t.end):
                drop[j] = True
    end = len(spans) if first_cut_word is None else first_cut_word
    out, pos = [], 0
    for j in range(end):
        if drop[j]:
            out.append(text[pos:spans[j][1]])
            pos = spans[j][2]
    stop = len(text) if end == len(spans) else spans[end][1]
    out.append(text[pos:stop])
    return re.sub(r"\s+([,.;:])", r"\1", re.sub(r"\s+", " ", "".join(out))).strip(" ,;:")


@lru_cache(maxsize=1)
def _noun_verbs() -> dict[str, str]:
    """Verb forms that are also subject nouns ("truck", "rose") -> class."""
    table, _ = _table()
    out = {}
    for cls, nouns in L.SUBJECT_WORDS.items():
        for noun in nouns:
            for w in (noun, noun + "s"):
                e = table.get((w,))
                if e is not None and e[0] in ("verb", "sverb"):
                    out[w] = cls
    return out


def _nouns(tags: list[Tag]) -> list[Tag]:
    """"the truck", "a small red rose": the class, not the verb (truck, rise)."""
    nv = _noun_verbs()
    out = list(tags)
    for i, t in enumerate(tags):
        if t.kind in ("verb", "sverb") and t.surface in nv:
            k = i - 1
            while k >= 0 and (tags[k].surface in L.SUBJECT_ADJECTIVES or tags[k].kind == "size"
                              or tags[k].surface in L.SUBJECT_SIZE_WORDS):
                k -= 1
            if k >= 0 and tags[k].surface in _DETERMINERS and k < i:
                out[i] = Tag("subject", nv[t.surface], t.start, t.end, surface=t.surface)
    return out


def _det_before(tags: list[Tag], i: int) -> int:
    """Index of the determiner before the noun at ``i`` (skipping adjectives), else 0."""
    k = i - 1
    while k >= 0 and tags[k].kind in ("word", "size") and tags[k].value in L.SUBJECT_ADJECTIVES:
        k -= 1
    if k >= 0 and tags[k].kind == "word" and tags[k].value in _DETERMINERS:
        return k
    return 0


def _whole_shot(tags: list[Tag], u: int) -> bool:
    """Is the duration whose unit is ``tags[u]`` the whole shot's? "in total", "overall",
    "the whole shot lasts 8 s", "a 10 second shot", "the clip is 6 s"."""
    near = " ".join(t.surface for t in tags[max(0, u - 6):u + 4]
                    if t.kind in ("word", "camera", "num", "unit", "punct"))
    if any(re.search(rf"\b{w}\b", near) for w in L.WHOLE_SHOT_WORDS):
        return True
    after = tags[u + 1] if u + 1 < len(tags) else None
    if after is not None and after.surface in L.SHOT_NOUNS:
        return True
    before = " ".join(t.surface for t in tags[max(0, u - 5):u])
    return bool(re.search(rf"\b({'|'.join(L.SHOT_NOUNS)}) (lasts|runs|is|should last|takes)\b", before))


def _has_still(tags: list[Tag], i: int) -> bool:
    for t in tags[i + 1:i + 5]:
        if t.kind == "still":
            return True
        if t.kind in ("punct", "seq", "conc", "cut", "verb", "move"):
            return False
    return False


def _after_hold(tags: list[Tag], i: int) -> bool:
    for t in tags[max(0, i - 4):i]:
        if t.kind in ("verb",) and t.value[0] == "hold":
            return True
    return False


def _object_position(tags: list[Tag], det: int) -> bool:
    """Is the determiner at ``det`` the start of the object of a camera verb or of a
    preposition that points at the subject ("on the robot", "around the statue")?"""
    if det == 0:
        return False
    p = tags[det - 1]
    if p.kind == "word" and p.value in ("on", "around", "toward", "towards", "at", "of",
                                        "behind", "past", "beside", "alongside", "after", "follow"):
        return True
    if p.kind == "dir" and p.value in ("in", "around", "along"):
        return True
    return p.kind in ("verb", "move") and p.value[0] in ("follow", "track", "arc", "push", "approach")


def _has_modifier(b: Beat) -> bool:
    return any(x is not None for x in (b.pace, b.speed, b.amount, b.style)) or any(
        t.kind == "unit" for t in b.tags)


def _assemble(beats: list[Beat], notes: list[str]) -> list[Beat]:
    """Beats with a move (or a cut) become segments; the others lend their modifiers to the
    nearest one before (else after)."""
    segs: list[Beat] = []
    pending: list[Beat] = []
    for b in beats:
        if b.has_move or b.cut:
            if b.moves and b.static:
                notes.append("a hold read together with a move; the move is kept")
                b.static = False
            for p in pending:
                _lend(p, b)
            pending = []
            segs.append(b)
            if b.hold_after:  # "... and hold": a hold after the move
                segs.append(Beat(static=True))
        elif segs:
            _lend(b, segs[-1])
        else:
            pending.append(b)
    if pending and segs:
        for p in pending:
            _lend(p, segs[0])
    for b in segs:
        b.moves = _combine(b.moves, notes)
        if b.cut and not b.has_move:
            b.static = True
    if segs and segs[0].cut:
        segs.insert(0, Beat(static=True))
    return segs


def _lend(src: Beat, dst: Beat) -> None:
    for f in ("pace", "speed", "amount", "style"):
        if getattr(dst, f) is None and getattr(src, f) is not None:
            setattr(dst, f, getattr(src, f))


def _combine(names: list[str], notes: list[str]) -> list[str]:
    """One name per axis; a dolly out with a zoom in is a dolly zoom (DESIGN.md §6)."""
    s = set(names)
    for a, b, dz in (("dollyOut", "zoomIn", "dollyOutZoomIn"), ("dollyIn", "zoomOut", "dollyInZoomOut")):
        if {a, b} <= s:
            names = [dz if n == a else n for n in names if n != b]
            s = set(names)
    out: list[str] = []
    axes: dict[str, str] = {}
    for n in names:
        clash = [axes[a] for a, _ in V.MOVEMENT_AXIS[n] if a in axes]
        if clash:
            notes.append(f"{n} and {clash[0]} drive the same axis; {clash[0]} is kept")
            continue
        for a, _ in V.MOVEMENT_AXIS[n]:
            axes[a] = n
        out.append(n)
    return out


def _place_durations(beats: list[Beat], segs: list[Beat], per_beat: list[tuple[int, float]]) -> None:
    """A duration said in a beat belongs to that beat's segment (or the one it lent to)."""
    for bi, seconds in per_beat:
        target = None
        if bi < len(beats):
            b = beats[bi]
            if b in segs:
                target = b
            else:
                before = [s for s in segs if beats.index(s) < bi] if all(s in beats for s in segs) else []
                target = before[-1] if before else (segs[0] if segs else None)
        if target is not None and target.duration_s is None:
            target.duration_s = seconds


def _subject(hits, motion, unknown, notes, unsupported, ws, tags) -> dict:
    from lenscraft.subject.classes import SUBJECT_CLASSES

    out: dict = {}
    if hits:
        i, cls, factor = hits[0]
        out["class"] = cls
        if factor is not None:
            size = SUBJECT_CLASSES[cls].size
            out["size"] = [round(x * factor, 4) for x in size]
        dynamic = {c for _, c, _ in hits if SUBJECT_CLASSES[c].dynamic}
        if len(dynamic) > 1:
            words_ = [tags[j].text(ws) for j, c, _ in hits if c in dynamic]
            unsupported.append(" and ".join(dict.fromkeys(words_)))
            notes.append(f"two subjects ({', '.join(sorted(dynamic))}): the shot films one, "
                         f"the {cls}")
    elif unknown:
        notes.append(f"unknown subject {unknown[0]!r}: no size prior for it, so the class is "
                     "left open (the default stands in); give --subject or --subject-size")
    if motion is not None and motion in V.SUBJECT_MOTIONS:
        out["motion"] = motion
    return out


# --- setups of a cut (the setup net reads only the text before the first cut) ----------------


@lru_cache(maxsize=1)
def _setup_table() -> dict[tuple[str, ...], tuple[str, str]]:
    table: dict[tuple[str, ...], tuple[str, str]] = {}

    def add(phrase: str, fld: str, value: str) -> None:
        if "{" in phrase:
            return
        key = tuple(words(re.sub(r"^(a|an) ", "", phrase)))
        if key:
            table.setdefault(key, (fld, value))

    for value, forms in L.SHOT_NP.items():
        for f in forms:
            add(f, "shot_size", value)
    for value, forms in L.SHOT_BARE.items():
        for f in forms:
            add(f, "shot_size", value)
    for table_, fld in ((L.ANGLE_MOD, "camera_angle"), (L.ANGLE_NP, "camera_angle"),
                        (L.ANGLE_ADV, "camera_angle"), (L.VIEW_ADV, "subject_view")):
        for value, forms in table_.items():
            for f in forms:
                add(f, fld, value)
    return table


def read_setup(tags: list[Tag], ws: list[str]) -> dict:
    """Shot size, angle and view named in a cut's words (longest phrase first)."""
    if not tags:
        return {}
    table = _setup_table()
    lo, hi = tags[0].start, tags[-1].end
    out: dict = {}
    i = lo
    while i < hi:
        for n in range(min(6, hi - i), 0, -1):
            hit = table.get(tuple(ws[i:i + n]))
            if hit is not None:
                out.setdefault(hit[0], hit[1])
                i += n
                break
        else:
            i += 1
    return out


def to_segments(reading: Reading) -> list[dict]:
    """The reading's segments as §6 dicts (no setups; the translator adds those)."""
    out = []
    for b in reading.beats:
        mv: dict = {}
        if b.static or not b.moves:
            mv["type"] = "static"
        else:
            mv["type"] = b.moves[0] if len(b.moves) == 1 else list(b.moves)
        if b.speed:
            mv["speed"] = b.speed
        if b.pace and mv["type"] != "static":
            mv["pace"] = b.pace
        if b.amount is not None and mv["type"] != "static":
            mv["amount"] = b.amount
        seg: dict = {"movement": mv}
        if b.duration_s is not None:
            seg["duration_s"] = b.duration_s
        if b.cut:
            seg["cut"] = True
        if b.style:
            seg["style"] = b.style
        out.append(seg)
    return out
