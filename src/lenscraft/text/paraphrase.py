"""A paraphrase corpus: many natural ways to ask for a sampled shot (the translator's data).

The paper feeds its translator LLM-written paraphrases of permuted SCDs; we cannot call an
LLM here, so a grammar writes them (docs/text.md documents it):

1. ``sample_codes`` draws a partial SCD: each of the 10 high-level fields is mentioned or
   not ("not specified" = code -1), values uniform over the vocabulary.
2. Each mentioned value becomes one of its surface forms (lexicon.py, >= 5 per value;
   formal, informal, abbreviations). Setups become noun phrases ("a low-angle close-up
   from behind with her on the left third") or, for shot-size-only setups in "from X to
   Y" clauses, bare words ("from wide to close"); movements are verb phrases conjugated
   as the template needs (``push in`` / ``pushes in`` / ``pushing in``).
3. A *template family* (``FAMILIES``) places the clauses: its own connectives and order
   (initial first, final first, spec-like "Start: ... End: ..."). Train and test use
   disjoint families, so test sentences come from templates the translator never saw.
4. Noise: distractor scene text ("the knight sings softly in a misty forest"), moods,
   misspellings, lower case, dropped punctuation.

Everything is drawn from one ``numpy.random.Generator``: same seed, same corpus.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

import numpy as np

from lenscraft.errors import InputError
from lenscraft.language import vocabulary as V
from lenscraft.text import lexicon as L

#: dotted field keys in token order (vocabulary.HIGH_LEVEL_FIELDS)
FIELD_KEYS: tuple[str, ...] = V.FIELD_KEYS
FIELD_VALUES: tuple[tuple[str, ...], ...] = tuple(V.field_values(s, f) for s, f in V.HIGH_LEVEL_FIELDS)

# probability that a field is mentioned (given that its section is)
_P_EMPTY = 0.03
_P_MOVE, _P_SPEED = 0.75, 0.4
_P_INITIAL, _P_FINAL = 0.8, 0.45
_P_SETUP_FIELD = {"initial": (0.4, 0.7, 0.35, 0.3), "final": (0.3, 0.7, 0.25, 0.25)}


def sample_codes(n: int, rng: np.random.Generator) -> np.ndarray:
    """Random partial SCDs as codes, (n, 10) int64: index into each field's vocabulary
    (FIELD_VALUES), -1 = not specified. About 3% are empty (no camera content)."""
    codes = np.full((n, len(FIELD_KEYS)), -1, np.int64)
    sizes = np.array([len(v) for v in FIELD_VALUES])
    values = (rng.random((n, len(FIELD_KEYS))) * sizes).astype(np.int64)
    mention = np.zeros((n, len(FIELD_KEYS)), bool)
    move = rng.random(n) < _P_MOVE
    mention[:, 4] = move
    mention[:, 5] = move & (rng.random(n) < _P_SPEED)
    for section, cols, p_section in (("initial", slice(0, 4), _P_INITIAL),
                                     ("final", slice(6, 10), _P_FINAL)):
        on = rng.random(n) < p_section
        m = rng.random((n, 4)) < np.array(_P_SETUP_FIELD[section])
        # a mentioned setup mentions at least one field
        forced = rng.integers(0, 4, n)
        m[np.arange(n), forced] |= ~m.any(1)
        mention[:, cols] = m & on[:, None]
    mention[rng.random(n) < _P_EMPTY] = False
    codes[mention] = values[mention]
    return codes


def codes_to_fields(codes: np.ndarray) -> dict[str, str | None]:
    """(10,) codes -> {dotted key: value or None}."""
    return {k: (vals[c] if c >= 0 else None) for k, vals, c in zip(FIELD_KEYS, FIELD_VALUES, codes)}


# --- conjugation of verb-first phrases -------------------------------------------------

_GERUND = {"do": "doing", "go": "going", "pan": "panning", "whip": "whipping", "tip": "tipping",
           "crab": "crabbing", "ped": "pedding", "drop": "dropping", "run": "running",
           "jib": "jibbing", "sidestep": "sidestepping", "swivel": "swiveling",
           "travel": "traveling", "see": "seeing"}
_THIRD = {"do": "does", "go": "goes"}


def _conjugate(vp: str, form: str) -> str:
    verb, _, rest = vp.partition(" ")
    if form == "third":
        if verb in _THIRD:
            verb = _THIRD[verb]
        elif re.search(r"(s|sh|ch|x|z)$", verb):
            verb += "es"
        elif re.search(r"[^aeiou]y$", verb):
            verb = verb[:-1] + "ies"
        else:
            verb += "s"
    elif form == "gerund":
        if verb in _GERUND:
            verb = _GERUND[verb]
        elif verb.endswith("e") and not verb.endswith("ee"):
            verb = verb[:-1] + "ing"
        else:
            verb += "ing"
    return f"{verb} {rest}".strip()


# --- rendering a setup ------------------------------------------------------------------

_GENERIC_HEADS = ("a shot", "a view", "a frame", "a composition", "a framing")


def _pick(rng: np.random.Generator, items):
    return items[int(rng.integers(len(items)))]


def _article(word: str) -> str:
    return "an" if word[:1].lower() in "aeiou" else "a"


def _setup_np(setup: dict[str, str], rng: np.random.Generator) -> str:
    """A noun phrase for one setup (dict field -> value, at least one field)."""
    adverbials = []
    angle = setup.get("camera_angle")
    if "shot_size" in setup:
        head = _pick(rng, L.SHOT_NP[setup["shot_size"]])
        if angle and rng.random() < 0.5:
            mod = _pick(rng, L.ANGLE_MOD[angle])
            noun = head.split(" ", 1)[1]
            head = f"{_article(mod)} {mod} {noun}"
            angle = None
    elif angle and rng.random() < 0.6:
        head, angle = _pick(rng, L.ANGLE_NP[angle]), None
    else:
        head = _pick(rng, _GENERIC_HEADS)
    if angle:
        adverbials.append(_pick(rng, L.ANGLE_ADV[angle]))
    if "subject_view" in setup:
        adverbials.append(_pick(rng, L.VIEW_ADV[setup["subject_view"]]))
    if "subject_framing" in setup:
        adverbials.append(_pick(rng, L.FRAMING_ADV[setup["subject_framing"]]))
    rng.shuffle(adverbials)
    text = head
    for i, adv in enumerate(adverbials):
        last = i == len(adverbials) - 1 and i > 0
        sep = " and " if last and rng.random() < 0.4 else (", " if rng.random() < 0.5 else " ")
        text += sep + adv
    return text


def _setup_bare(setup: dict[str, str], rng: np.random.Generator) -> str:
    """Bare form for "from X to Y" when only the shot size is given, else the noun phrase."""
    if set(setup) == {"shot_size"} and rng.random() < 0.6:
        return _pick(rng, L.SHOT_BARE[setup["shot_size"]])
    return _setup_np(setup, rng)


# --- template families ------------------------------------------------------------------
# A pattern is text with optional [segments]; a segment is dropped when a {PLACEHOLDER}
# directly inside it has no value. A pattern is usable only if every part the shot has
# appears in it. Placeholders: S0/S1 setup noun phrases, B0/B1 bare-or-noun-phrase,
# MOVE (imperative), MOVES (third person), MOVING (gerund), SPEED, SCENE (a sentence), O.

FAMILIES: dict[str, tuple[str, ...]] = {
    # --- train families
    "start_then_end": ("[Start on {S0}][, then {MOVE}[ {SPEED}]][, and end on {S1}].",
                       "[Begin with {S0}][ and {MOVE}[ {SPEED}]][, finishing on {S1}]."),
    "from_to": ("[{MOVE}[ {SPEED}]][ from {B0}][ to {B1}].",
                "[{MOVE}[ {SPEED}], going ][from {B0} ][to {B1}]."),
    "spec_colon": ("[Start: {S0}. ][Move: {MOVE}. ][Speed: {SPEED}. ][End: {S1}.]",
                   "[Initial framing - {S0}. ][Camera move - {MOVE}[, {SPEED}]. ]"
                   "[Final framing - {S1}.]"),
    "open_sentences": ("[Open on {S0}. ][The camera {MOVES}[ {SPEED}]. ][We end on {S1}.]",
                       "[Open with {S0}.][ Then {MOVE}[ {SPEED}].][ Close on {S1}.]"),
    "request": ("[Can you {MOVE}[ {SPEED}]?][ Begin with {S0}.][ Finish with {S1}.]",
                "[Could we get {S0}][ and {MOVE}[ {SPEED}]][, ending with {S1}]?"),
    "reverse_having": ("[Finish on {S1}][, having opened on {S0}][; {MOVING}[ {SPEED}]].",
                       "[Make the last frame {S1}][; the first frame is {S0}][; keep {MOVING}"
                       "[ {SPEED}]]."),
    "until": ("[Start on {S0}. ][{MOVE}[ {SPEED}]][ until you reach {S1}].",
              "[Starting from {S0}, ][{MOVE}[ {SPEED}]][ until it becomes {S1}]."),
    "scene_first": ("{SCENE}[ {MOVE}[ {SPEED}]][, beginning on {S0}][ and ending on {S1}].",
                    "{SCENE}[ The camera {MOVES}[ {SPEED}].][ It opens on {S0}][ and closes on {S1}]."),
    "terse_to": ("[{B0} to {B1}][, {MOVING}[ {SPEED}]]", "[{B0} -> {B1}][ | {MOVE}[ {SPEED}]]",
                 "[{MOVE}[ {SPEED}], ][{B0} to {B1}]"),
    "i_want": ("[I want {S0} at first][, then the camera should {MOVE}[ {SPEED}]][ into {S1}].",
               "[I'd like the camera to {MOVE}[ {SPEED}]][, opening on {S0}][, finishing on {S1}]."),
    "move_into": ("[{MOVE}[ {SPEED}]][ into {S1}][, starting from {S0}].",
                  "[{MOVE}[ {SPEED}]][ and settle into {S1}][ - we start on {S0}]."),
    "gerund_lead": ("[{MOVING}[ {SPEED}], ][go from {B0} ][to {B1}].",
                    "[{MOVING}[ {SPEED}]][, starting on {S0}][, landing on {S1}]."),
    "we_see": ("[We see {O} in {S0}; ][the camera {MOVES}[ {SPEED}]][ and settles on {S1}].",
               "[We meet {O} in {S0}][, then the camera {MOVES}[ {SPEED}]][; we leave {O} in {S1}]."),
    "direction_note": ("[Direction: {MOVE}[ {SPEED}]][, opening on {S0}][, closing on {S1}].",
                       "[Note for camera: {S0} to start.][ {MOVE}[ {SPEED}].][ {S1} to finish.]"),
    "shot_is": ("[The shot is {S0}][ that {MOVES}[ {SPEED}]][ and ends up as {S1}].",
                "[This is {S0}][; the camera {MOVES}[ {SPEED}]][, and it becomes {S1}]."),
    "land_first": ("[Land on {S1}][ - get there by {MOVING}[ {SPEED}]][ from {S0}].",
                   "[The goal is {S1}][, reached by {MOVING}[ {SPEED}]][, out of {S0}]."),
    "ends_with": ("[It ends with {S1}][, but first we see {S0}][; {MOVE}[ {SPEED}] in between].",
                  "[The closing image is {S1}][; the opening one is {S0}][; the camera {MOVES}"
                  "[ {SPEED}]]."),
    "labels": ("[Beginning: {S0}; ][motion: {MOVE}[ {SPEED}]; ][ending: {S1}]",
               "[Opening frame: {S0}][ | closing frame: {S1}][ | camera: {MOVING}[ {SPEED}]]"),
    "get_to": ("[Get to {S1}][ from {S0}][ by {MOVING}[ {SPEED}]].",
               "[Reach {S1}][, coming from {S0}][, {MOVING}[ {SPEED}]]."),
    "while_first": ("[While {MOVING}[ {SPEED}], ][start with {S0} ][and wind up with {S1}].",
                    "[As the camera {MOVES}[ {SPEED}], ][we go from {B0} ][to {B1}]."),
    "initially_finally": ("[Initially {S0}][; finally {S1}][; the camera should {MOVE}[ {SPEED}]].",
                          "[At the beginning, {S0}.][ At the end, {S1}.][ {MOVING}[ {SPEED}].]"),
    "and_then": ("[{S0}, and then ][{MOVE}[ {SPEED}]][ to end in {S1}].",
                 "[{S0} first, ][then {MOVE}[ {SPEED}]][, concluding in {S1}]."),
    "after_moving": ("[After {MOVING}[ {SPEED}], ][we arrive at {S1}][; we began on {S0}].",
                     "[Once the camera is done {MOVING}, ][it rests on {S1}][ - it set out from {S0}]."),
    "later_earlier": ("[Later in the shot, {S1}][; earlier, {S0}][. {MOVE}[ {SPEED}].]",
                      "[By the last frame we have {S1}][, though we opened on {S0}][; {MOVE}[ {SPEED}]]."),
    "stop_on": ("[{MOVE}[ {SPEED}]][ out of {S0}][ and stop on {S1}].",
                "[Kick off with {S0}][, {MOVE}[ {SPEED}]][, and come to rest on {S1}]."),
    "caption_like": ("[The shot opens on {S0}][, then the camera {MOVES}[ {SPEED}]][, ending on {S1}].",
                     "[The camera {MOVES}[ {SPEED}]][, starting on {S0}][ and finishing on {S1}].",
                     "[Start on {S0}][; {MOVE}[ {SPEED}]][; end on {S1}]."),
    "postfix_markers": ("[{S0} to begin with][, {S1} at the finish][; {MOVE}[ {SPEED}]].",
                        "[{MOVE}[ {SPEED}]][ - {S0} initially][, {S1} in the final frame].",
                        "[{S1} as the final image][, {S0} as the opening one][; {MOVING}[ {SPEED}]]."),
    "conclude": ("[{MOVE}[ {SPEED}]][, opening with {S0}][, and conclude on {S1}].",
                 "[Set up {S0}][, {MOVE}[ {SPEED}]][, then wind up on {S1}].",
                 "[Close out on {S1}][; the camera {MOVES}[ {SPEED}]][; it begins on {S0}]."),
    "bring_camera": ("[Bring the camera from {B0} ][toward {B1}][, {MOVING}[ {SPEED}]].",
                     "[Take us from {B0} ][to {B1}][ with the camera {MOVING}[ {SPEED}]]."),
    # marker families, built from marker lists (_START_POST etc. below): the ways of
    # marking the start / end of a shot vary independently of the clause order.
    "post_markers": (),
    "verb_markers": (),
    "lead_markers": (),
    "mixed_markers": (),
    # issue #4: role nouns instead of markers ("for the opening", "end point")
    "role_nouns": ("[For the opening, {S0}][; for the close, {S1}][; {MOVE}[ {SPEED}]].",
                   "[{MOVE}[ {SPEED}]][ - starting point {S0}][, end point {S1}].",
                   "[{S1} is the end point][ and {S0} the starting point][; {MOVING}[ {SPEED}]].",
                   "[{MOVE}[ {SPEED}]][, with {S0} as the opening image][ and {S1} as the closing one]."),
    # --- test families (never seen in training)
    "end_after": ("[End on {S1}][ after starting on {S0}][, {MOVING}[ {SPEED}]].",
                  "[End up in {S1}][ after opening on {S0}][; {MOVE}[ {SPEED}] to get there]."),
    "first_then_last": ("[First, {S0}. ][Then {MOVE}[ {SPEED}]. ][Last, {S1}.]",),
    "let_camera": ("[Let the camera {MOVE}[ {SPEED}]][: {S0} at the start][, {S1} by the end].",),
    "should_begin_as": ("[The shot should begin as {S0}][ and end as {S1}]"
                        "[, with the camera {MOVING}[ {SPEED}]].",),
    "transition": ("[Transition from {B0} ][into {B1}][ while {MOVING}[ {SPEED}]].",
                   "[Move the camera from {B0} ][over to {B1}][ by {MOVING}[ {SPEED}]]."),
    "please_wrap": ("[Please {MOVE}[ {SPEED}]][; open with {S0}][, wrap up on {S1}].",),
}
# Markers for the marker families. The exact connectives of the test families
# ("at the start", "by the end", "wrap up on", ...) are deliberately left out, so the
# test still measures unseen wordings.
_START_POST = ("to begin with", "initially", "at first", "at the outset", "at the top",
               "up front", "early on", "at the beginning", "to open", "to kick off",
               "as the opener", "in the first frame", "to start off",
               # issue #4 additions
               "at the opening", "from the outset", "on the first beat", "at the head of the shot",
               "from the get-go", "in the opening frame", "right off the bat", "at the onset",
               "before anything moves", "at the very top", "as the starting point",
               "for openers")
_END_POST = ("at the finish", "in the end", "by the finish", "at the close", "at the end",
             "as the closer", "by the last frame", "eventually", "in the final frame",
             "to finish", "to close", "by the close", "at the very end", "by the final frame",
             "when it is over", "to end on",
             # issue #4 additions
             "at the conclusion", "by the conclusion", "at the tail", "on the final beat",
             "by the time it stops", "once it settles", "as it closes", "as the payoff",
             "at the finale", "when it comes to rest", "on arrival", "as the end point",
             "to round it off", "once the move is done")
_START_VERB = ("begin on", "start on", "open on", "kick off with", "lead with", "start from",
               "begin with", "start out on", "set out from", "open up on", "come in on",
               # issue #4 additions
               "lead off with", "fade in on", "come up on", "launch from", "pick up on",
               "establish", "start with", "begin from", "set up on", "get going on")
_END_VERB = ("finish on", "end on", "close on", "settle on", "come to rest on", "land on",
             "finish up on", "end up on", "round off on", "arrive at", "conclude on",
             "resolve on", "end with", "finish with", "settle into", "hold on",
             "finish up in", "close out on", "end in",
             # issue #4 additions
             "tie off on", "sign off on", "bow out on", "fade out on", "cap it off with",
             "round out with", "leave off on", "top it off with", "culminate in",
             "come out on", "finish off on", "taper into", "resolve into", "break off on",
             "park on", "stop on", "rest on", "touch down on")
_START_LEAD = ("At the outset,", "To begin,", "First off,", "Early on,", "In the first frame,",
               "To open,", "Up front,", "At first,", "Initially,",
               # issue #4 additions
               "From the outset,", "At the opening,", "On the first beat,", "Before it moves,",
               "For openers,", "Right off the bat,")
_END_LEAD = ("in the end,", "by the finish,", "at the close,", "finally,", "eventually,",
             "in the final frame,", "to finish,", "by the last frame,", "at the very end,",
             "ultimately,",
             # issue #4 additions
             "at the conclusion,", "on the final beat,", "to conclude,", "once it settles,",
             "in conclusion,", "to round it off,", "by the time it stops,", "as it closes,")


def _marker_patterns() -> dict[str, tuple[str, ...]]:
    pats: dict[str, list[str]] = {"post_markers": [], "verb_markers": [], "lead_markers": []}
    for sm in _START_POST:
        for em in _END_POST:
            pats["post_markers"] += [
                f"[{{MOVE}}[ {{SPEED}}]][: {{S0}} {sm}][, {{S1}} {em}].",
                f"[{{S0}} {sm}][, {{S1}} {em}][; {{MOVE}}[ {{SPEED}}]].",
                f"[{{S1}} {em}][, {{S0}} {sm}][ - {{MOVING}}[ {{SPEED}}]].",
                f"[The camera {{MOVES}}[ {{SPEED}}]][, with {{S0}} {sm}][ and {{S1}} {em}].",
            ]
    for sv in _START_VERB:
        for ev in _END_VERB:
            pats["verb_markers"] += [
                f"[{{MOVE}}[ {{SPEED}}]][; {sv} {{S0}}][, {ev} {{S1}}].",
                f"[{sv.capitalize()} {{S0}}][, {ev} {{S1}}][, and {{MOVE}}[ {{SPEED}}] on the way].",
                f"[{ev.capitalize()} {{S1}}][; {sv} {{S0}}][; {{MOVE}}[ {{SPEED}}]].",
                f"[{{MOVE}}[ {{SPEED}}]][ and {ev} {{S1}}][ - {sv} {{S0}}].",
            ]
    for sl in _START_LEAD:
        for el in _END_LEAD:
            pats["lead_markers"] += [
                f"[{sl} {{S0}}; ][{{MOVE}}[ {{SPEED}}]; ][{el} {{S1}}.]",
                f"[{{MOVE}}[ {{SPEED}}]. ][{sl} {{S0}}. ][{el.capitalize()} {{S1}}.]",
                f"[{el.capitalize()} {{S1}}][; {sl[0].lower() + sl[1:]} {{S0}}][; {{MOVING}}[ {{SPEED}}]].",
            ]
    # issue #4: start and end marked in *different* ways in one prompt (a verb for one
    # setup, a trailing / leading marker for the other), so no pairing of marker kinds is
    # tied to one clause order. Pairs are drawn from a fixed generator (same patterns
    # every run).
    mix = np.random.default_rng(4)
    pats["mixed_markers"] = []
    for _ in range(1500):
        sm, em = _pick(mix, _START_POST), _pick(mix, _END_POST)
        sv, ev = _pick(mix, _START_VERB), _pick(mix, _END_VERB)
        sl, el = _pick(mix, _START_LEAD), _pick(mix, _END_LEAD)
        pats["mixed_markers"] += [
            f"[{{MOVE}}[ {{SPEED}}]][; {sv} {{S0}}][, {{S1}} {em}].",
            f"[{{MOVE}}[ {{SPEED}}]][: {{S0}} {sm}][; {ev} {{S1}}].",
            f"[{{S1}} {em}][; {sv} {{S0}}][; {{MOVE}}[ {{SPEED}}]].",
            f"[{ev.capitalize()} {{S1}}][, {{S0}} {sm}][, {{MOVING}}[ {{SPEED}}]].",
            f"[{sl} {{S0}}; ][{{MOVE}}[ {{SPEED}}]][, and {ev} {{S1}}].",
            f"[{{MOVE}}[ {{SPEED}}]][ - {sv} {{S0}}][; {el} {{S1}}].",
        ]
    return {k: tuple(v) for k, v in pats.items()}


FAMILIES.update(_marker_patterns())
TEST_FAMILIES: tuple[str, ...] = ("end_after", "first_then_last", "let_camera",
                                  "should_begin_as", "transition", "please_wrap")
TRAIN_FAMILIES: tuple[str, ...] = tuple(f for f in FAMILIES if f not in TEST_FAMILIES)

_SEGMENT = re.compile(r"\[([^\[\]]*)\]")
_PLACEHOLDER = re.compile(r"\{([A-Z0-9]+)\}")


def _fill(pattern: str, parts: dict[str, str]) -> tuple[str, set[str]]:
    """Fill a pattern, innermost segments first. Returns (text, placeholders used)."""
    used: set[str] = set()

    def sub_placeholders(text: str) -> str | None:
        names = _PLACEHOLDER.findall(text)
        if any(n not in parts for n in names):
            return None
        used.update(names)
        return _PLACEHOLDER.sub(lambda m: parts[m.group(1)], text)

    text = pattern
    while True:
        m = _SEGMENT.search(text)
        if m is None:
            break
        # a segment holding only text and placeholders (its nested ones already filled)
        inner = sub_placeholders(m.group(1))
        text = text[: m.start()] + (inner.replace("{", "\x00") if inner else "") + text[m.end():]
    text = sub_placeholders(text) or ""
    return text.replace("\x00", "{"), used


def _tidy(text: str) -> str:
    text = re.sub(r"\s+", " ", text).strip()
    text = re.sub(r"\s+([,;:.?!])", r"\1", text)
    text = re.sub(r"([,;:])(?=[,;:.?!])", "", text)
    text = re.sub(r"^[\s,;:.|\-]+", "", text)
    text = re.sub(r"^(and|then) ", "", text, flags=re.IGNORECASE)
    text = re.sub(r"\.\s*\.", ".", text)
    return text[:1].upper() + text[1:] if text else text


def _parts(fields: dict[str, str | None], rng: np.random.Generator, obj: tuple[str, str],
           scene: str) -> dict[str, str]:
    o, p = obj
    parts: dict[str, str] = {"O": o, "SCENE": scene}
    for i, section in ((0, "initial"), (1, "final")):
        setup = {f: fields[f"{section}.{f}"] for f in V.SETUP_FIELDS if fields[f"{section}.{f}"]}
        if setup:
            parts[f"S{i}"] = _setup_np(setup, rng)
            parts[f"B{i}"] = _setup_bare(setup, rng)
    if fields["movement.type"]:
        vp = _pick(rng, L.MOVE_VP[fields["movement.type"]])
        parts["MOVE"] = vp
        parts["MOVES"] = _conjugate(vp, "third")
        parts["MOVING"] = _conjugate(vp, "gerund")
    if fields["movement.speed"]:
        parts["SPEED"] = _pick(rng, L.SPEED_ADV[fields["movement.speed"]])
    return {k: v.replace("{o}", o).replace("{p}", p) for k, v in parts.items()}


def _need(parts: dict[str, str]) -> list[set[str]]:
    """For each part present, the placeholders that can carry it."""
    need = []
    for i in (0, 1):
        if f"S{i}" in parts:
            need.append({f"S{i}", f"B{i}"})
    if "MOVE" in parts:
        need.append({"MOVE", "MOVES", "MOVING"})
    if "SPEED" in parts:
        need.append({"SPEED"})
    return need


# --- noise -----------------------------------------------------------------------------

_KEYS = "qwertyuiopasdfghjklzxcvbnm"


def _typo(word: str, rng: np.random.Generator) -> str:
    i = int(rng.integers(1, len(word) - 1))
    kind = int(rng.integers(4))
    if kind == 0:  # drop a letter
        return word[:i] + word[i + 1:]
    if kind == 1:  # swap two letters
        return word[: i - 1] + word[i] + word[i - 1] + word[i + 1:]
    if kind == 2:  # double a letter
        return word[:i] + word[i] + word[i:]
    return word[:i] + _KEYS[int(rng.integers(len(_KEYS)))] + word[i + 1:]


def misspell(text: str, rng: np.random.Generator, rate: float = 0.12, most: int = 2) -> str:
    """Introduce at most ``most`` typos (drop, swap, double, replace a letter) in words of
    four letters or more, each such word hit with probability ``rate``."""
    words = text.split(" ")
    hits = 0
    for i, w in enumerate(words):
        if hits < most and len(w) >= 4 and w.isalpha() and rng.random() < rate:
            words[i] = _typo(w, rng)
            hits += 1
    return " ".join(words)


def _scene(rng: np.random.Generator) -> tuple[tuple[str, str], str]:
    obj = _pick(rng, L.SUBJECTS)
    text = f"{obj[0]} {_pick(rng, L.ACTIONS)} {_pick(rng, L.SETTINGS)}."
    return obj, text[0].upper() + text[1:]


# --- the corpus --------------------------------------------------------------------------


@dataclass(frozen=True)
class Corpus:
    """Prompts and their ground truth. ``codes`` (N, 10) int64, -1 = not specified;
    ``family`` (N,) the template family of each prompt."""

    texts: list[str]
    codes: np.ndarray
    family: list[str]


def render(codes: np.ndarray, family: str, rng: np.random.Generator, *, noise: bool = True) -> str:
    """One prompt for one SCD (codes (10,)) in a template family."""
    if family not in FAMILIES:
        raise InputError(f"family: unknown template family {family!r}; "
                         f"allowed: {', '.join(FAMILIES)}")
    fields = codes_to_fields(codes)
    scene_obj, scene = _scene(rng)
    use_scene = rng.random() < 0.4
    obj = scene_obj if use_scene else _pick(rng, L.PRONOUNS)
    parts = _parts(fields, rng, obj, scene)
    need = _need(parts)
    patterns = list(FAMILIES[family])
    order = rng.permutation(len(patterns))
    text = None
    for j in order:
        candidate, used = _fill(patterns[j], parts)
        if all(alts & used for alts in need):
            text = candidate
            break
    if text is None or not need:  # no camera content: the scene alone
        text = scene if not need else _fill(patterns[order[0]], parts)[0]
        use_scene = use_scene and bool(need)
    text = _tidy(text)
    if use_scene and "SCENE" not in text and rng.random() < 0.7:
        text = f"{scene} {text}" if rng.random() < 0.6 else f"{text} {scene}"
    if rng.random() < 0.2:
        text = f"{text} {_pick(rng, L.MOODS).capitalize()}."
    if noise:
        if rng.random() < 0.3:
            text = misspell(text, rng)
        if rng.random() < 0.3:
            text = text.lower()
        if rng.random() < 0.3:
            text = text.rstrip(".")
    return _tidy(text)


def generate_corpus(n: int, seed: int, split: str = "train", *, noise: bool = True) -> Corpus:
    """``n`` prompts from the ``split`` ("train" or "test") template families, with their
    ground-truth codes. Deterministic in (n, seed, split)."""
    if split not in ("train", "test"):
        raise InputError(f"split: expected 'train' or 'test', got {split!r}")
    if not isinstance(n, (int, np.integer)) or n < 0:
        raise InputError(f"n: expected a non-negative integer, got {n!r}")
    rng = np.random.default_rng([seed, 0 if split == "train" else 1])
    families = TRAIN_FAMILIES if split == "train" else TEST_FAMILIES
    codes = sample_codes(n, rng)
    fam = [families[int(i)] for i in rng.integers(0, len(families), n)]
    texts = [render(c, f, rng, noise=noise) for c, f in zip(codes, fam)]
    return Corpus(texts=texts, codes=codes, family=fam)


def caption_corpus(n: int, seed: int) -> Corpus:
    """``n`` dataset captions (``language.captions.caption``, styles in turn) of sampled
    non-empty SCDs: how well the translator reads the project's own captions."""
    from lenscraft.language import captions
    from lenscraft.language.schema import Shot

    rng = np.random.default_rng([seed, 2])
    codes = sample_codes(2 * n + 10, rng)
    codes = codes[(codes >= 0).any(1)][:n]
    texts = [captions.caption(Shot.from_fields(codes_to_fields(c)), i % captions.N_STYLES)
             for i, c in enumerate(codes)]
    return Corpus(texts=texts, codes=codes, family=["caption"] * len(texts))


# ======================================================================================
# v2 corpus (DESIGN.md §6): subjects, sequences of beats, compound moves, pace, amount,
# duration, style, cuts, and negative families (things it cannot film). The truth is a
# dict per prompt (``V2Corpus.truth``); train and test use disjoint template families
# (different sequence and concurrency connectives and sentence frames).
# ======================================================================================

#: movement names a v2 beat may combine (one per axis; no dolly-zoom pairs, which the
#: reader merges into the dolly-zoom names, and no rides with other moves)
_V2_SINGLE = tuple(n for n in V.MOVEMENT_TYPES if n not in ("static",))
_V2_COMBINABLE = tuple(n for n in V.MOVEMENT_TYPES if n not in ("static", "follow", "track",
                                                                 "dollyOutZoomIn", "dollyInZoomOut"))
_DZ_PAIRS = ({"dollyOut", "zoomIn"}, {"dollyIn", "zoomOut"})

#: family -> (sequence connectives between beats, concurrency frames, sentence style)
#: a concurrency frame joins two verb phrases: {A} imperative / third person, {B} gerund
#: or the same form as {A}
V2_FAMILIES: dict[str, dict] = {
    # --- train
    "v2_then": {"seq": [", then ", ". Then ", ", and then "], "conc": ["{A} while {Bing}", "{A} and {B}"],
                "person": "imperative"},
    "v2_camera_then": {"seq": [", then ", ", and then ", ". After that, it "],
                       "conc": ["{A} while {Bing}", "{A} and {B}", "{A} as it {B}"],
                       "person": "third"},
    "v2_next": {"seq": [". Next, ", "; next, ", ", and next "],
                "conc": ["{A} and at the same time {B}", "{A}, {Bing} at the same time"],
                "person": "imperative"},
    "v2_caption": {"seq": [", then ", ", and finally ", ", then "],
                   "conc": ["{A} while {Bing}", "{A} and {B}"], "person": "third"},
    "v2_list": {"seq": ["; ", ". ", "; then "], "conc": ["{A} and simultaneously {B}", "{A} while {Bing}"],
                "person": "imperative"},
    # --- test (held out)
    "v2_followed_by": {"seq": [", followed by ", ", followed by "],
                       "conc": ["{A} whilst {Bing}", "{A} together with {Bing}"],
                       "person": "third", "gerund_after_seq": True},
    "v2_afterwards": {"seq": [". Afterwards, ", "; afterwards ", ". Afterwards, "],
                      "conc": ["{A}, and meanwhile {B}", "{A} as you {B}"], "person": "imperative"},
    "v2_finally": {"seq": [", after which it ", ", and lastly "],
                   "conc": ["{A} while also {Bing}", "{A} in tandem with {Bing}"], "person": "third"},
}
V2_TEST_FAMILIES: tuple[str, ...] = ("v2_followed_by", "v2_afterwards", "v2_finally")
V2_TRAIN_FAMILIES: tuple[str, ...] = tuple(f for f in V2_FAMILIES if f not in V2_TEST_FAMILIES)
#: how each family says a duration, a whole-shot duration and a cut
_V2_DURATION = {"train": ["for {d} seconds", "over {d} seconds", "for {d} s", "in {d} seconds"],
                "test": ["over the course of {d} seconds", "lasting {d} seconds", "for {d} secs"]}
_V2_TOTAL = {"train": ["The whole shot lasts {d} seconds.", "Make it a {d} second shot."],
             "test": ["The shot is {d} seconds long in total.", "{d} seconds overall."]}
_V2_CUT = {"train": ["cut to {S}", "then cut to {S}"], "test": ["smash cut to {S}", "hard cut to {S}"]}
_V2_NUM_WORDS = {1: "one", 2: "two", 3: "three", 4: "four", 5: "five", 6: "six", 8: "eight",
                 10: "ten"}


@dataclass(frozen=True)
class V2Corpus:
    """v2 prompts, their truth and family. ``truth[i]``: {"subject": {"class", "size_word",
    "motion"}, "segments": [{"moves": [...], "pace", "amount", "duration_s", "cut"}],
    "style", "duration_s", "unsupported": bool}."""

    texts: list[str]
    truth: list[dict]
    family: list[str]


def _v2_truth(rng: np.random.Generator) -> dict:
    n_seg = int(rng.choice([1, 2, 3, 4], p=[0.3, 0.35, 0.25, 0.1]))
    segs = []
    for k in range(n_seg):
        r = rng.random()
        if r < 0.12:
            moves = ["static"]
        elif r < 0.55:
            moves = [str(_pick(rng, _V2_SINGLE))]
        else:
            a = str(_pick(rng, _V2_COMBINABLE))
            rest = [b for b in _V2_COMBINABLE
                    if not {x for x, _ in V.MOVEMENT_AXIS[b]} & {x for x, _ in V.MOVEMENT_AXIS[a]}
                    and {a, b} not in _DZ_PAIRS]
            moves = [a, str(_pick(rng, rest))]
        moving = moves != ["static"]
        seg = {"moves": moves, "cut": k > 0 and rng.random() < 0.15,
               "pace": str(_pick(rng, V.PACES)) if moving and rng.random() < 0.4 else None,
               "amount": None, "duration_s": None}
        if moving and rng.random() < 0.2:
            seg["amount"] = str(_pick(rng, ("slight", "small", "large")))
        elif moving and rng.random() < 0.1 and all(V.AXIS_UNIT[x] == "angle"
                                                  for n in moves for x, _ in V.MOVEMENT_AXIS[n]):
            seg["amount"] = {"angle_deg": float(_pick(rng, (15, 30, 45, 90)))}
        if rng.random() < 0.3:
            seg["duration_s"] = float(_pick(rng, (1, 1.5, 2, 3, 4, 5, 6, 8)))
        segs.append(seg)
    noun, cls = _pick(rng, L.SUBJECT_NOUNS) if rng.random() < 0.85 else (None, None)
    subject = {"noun": noun, "class": cls, "size_word": None, "motion": None}
    if noun and cls and rng.random() < 0.2:
        subject["size_word"] = str(_pick(rng, ("tiny", "small", "giant", "huge")))
    rides = any(n in ("follow", "track") for s in segs for n in s["moves"])
    if noun and (rides or rng.random() < 0.35):
        options = [m for m in L.SUBJECT_MOTION_CLAUSES if m != "static"] if rides else list(L.SUBJECT_MOTION_CLAUSES)
        subject["motion"] = str(_pick(rng, options))
    total = None
    if not any(s["duration_s"] for s in segs) and rng.random() < 0.15:
        total = float(_pick(rng, (5, 6, 8, 10)))
    return {"subject": subject, "segments": segs,
            "style": str(_pick(rng, V.STYLES)) if rng.random() < 0.3 else None,
            "duration_s": total, "unsupported": rng.random() < 0.15}


def _v2_vp(name: str, rng: np.random.Generator, o: str) -> str:
    forms = list(L.MOVE_VP.get(name, [])) + list(L.MOVE_VP_V2.get(name, []))
    forms = [f for f in forms if "whip" not in f]  # "whip" also says the pace
    return _pick(rng, forms).replace("{o}", o).replace("{p}", "its")


def _v2_num(d: float, rng: np.random.Generator) -> str:
    if d == int(d) and int(d) in _V2_NUM_WORDS and rng.random() < 0.4:
        return _V2_NUM_WORDS[int(d)]
    return f"{d:g}"


def _v2_beat(seg: dict, fam: dict, split: str, rng: np.random.Generator, o: str, form: str) -> str:
    """One beat as a verb phrase in ``form`` (imperative, third or gerund)."""
    names = seg["moves"]
    vps = [_v2_vp(n, rng, o) for n in names]

    def conj(vp: str, f: str) -> str:
        if f == "imperative":
            return vp
        return _conjugate(vp.replace(" the camera", " itself" if f == "third" else " the camera"),
                          "third" if f == "third" else "gerund")

    if len(vps) == 1:
        text = conj(vps[0], form)
    else:
        frame = _pick(rng, fam["conc"])
        text = frame.replace("{A}", conj(vps[0], form)).replace("{Bing}", conj(vps[1], "gerund"))
        text = text.replace("{B}", conj(vps[1], form if "{A} as" not in frame else
                                        ("third" if "as it" in frame else "imperative")))
    mods = []
    if seg["pace"]:
        mods.append(_pick(rng, L.PACE_ADV[seg["pace"]]))
    if isinstance(seg["amount"], str):
        mods.append(_pick(rng, L.AMOUNT_ADV[seg["amount"]]))
    elif isinstance(seg["amount"], dict):
        mods.append(f"{seg['amount']['angle_deg']:g} degrees")
    if seg["duration_s"]:
        mods.append(_pick(rng, _V2_DURATION[split]).replace("{d}", _v2_num(seg["duration_s"], rng)))
    rng.shuffle(mods)
    if mods:
        text = f"{text} {' '.join(mods)}" if len(vps) == 1 or rng.random() < 0.5 else f"{text}, {', '.join(mods)}"
    return text


def _v2_setup(rng: np.random.Generator) -> tuple[str, dict]:
    size = str(_pick(rng, V.SHOT_SIZES))
    text = _pick(rng, L.SHOT_NP[size])
    setup = {"shot_size": size}
    if rng.random() < 0.4:
        view = str(_pick(rng, ("front", "back", "left", "right")))
        text += " " + _pick(rng, [f for f in L.VIEW_ADV[view] if "{" not in f])
        setup["subject_view"] = view
    return text, setup


def render_v2(truth: dict, family: str, rng: np.random.Generator, *, noise: bool = True) -> str:
    """One v2 prompt for ``truth`` (``_v2_truth``) in a v2 template family."""
    if family not in V2_FAMILIES:
        raise InputError(f"family: unknown v2 template family {family!r}; "
                         f"allowed: {', '.join(V2_FAMILIES)}")
    fam = V2_FAMILIES[family]
    split = "test" if family in V2_TEST_FAMILIES else "train"
    subj = truth["subject"]
    det = "the"
    if subj["noun"]:
        noun = f"{subj['size_word']} {subj['noun']}" if subj["size_word"] else subj["noun"]
        o = f"{det} {noun}"
    else:
        o = "it"
    intro = ""
    if subj["motion"]:
        clause = _pick(rng, L.SUBJECT_MOTION_CLAUSES[subj["motion"]])
        intro = f"{o[0].upper() + o[1:]} {clause}."
    parts = []
    person = fam["person"]
    for k, seg in enumerate(truth["segments"]):
        if k == 0:
            form = person
        else:
            form = "gerund" if fam.get("gerund_after_seq") else person
        beat = _v2_beat(seg, fam, split, rng, o if (k == 0 and not intro) else
                        ("it" if o == "it" else o), form)
        if seg["cut"]:
            setup_text, setup = _v2_setup(rng)
            seg["initial"] = setup
            cut = _pick(rng, _V2_CUT[split]).replace("{S}", setup_text)
            beat = f"{cut} and {beat}" if person == "imperative" or form == "gerund" else \
                f"{cut}, where the camera {beat}"
            parts.append(("cut", beat))
        else:
            parts.append(("seq", beat))
    text = ""
    for k, (kind, beat) in enumerate(parts):
        if k == 0:
            text = ("The camera " + beat) if person == "third" else beat
        elif kind == "cut":
            text += ". " + beat[0].upper() + beat[1:]
        else:
            sep = _pick(rng, fam["seq"])
            if person == "third" and sep.strip().endswith(("it", "Afterwards,")) is False and sep.startswith(". "):
                beat = "the camera " + beat
            text += sep + beat
    if truth["segments"] and subj["noun"] and o not in text and not intro:
        text += f", framing {o}"
    text = text.strip()
    if intro:
        text = f"{intro} {text[0].upper() + text[1:]}" if rng.random() < 0.6 else f"{text}. {intro}"
    if truth["style"]:
        st = _pick(rng, L.STYLE_PHRASES[truth["style"]])
        text = f"{text}, {st}" if rng.random() < 0.5 else f"{st[0].upper() + st[1:]}: {text}"
    if truth["duration_s"]:
        text += ". " + _pick(rng, _V2_TOTAL[split]).replace("{d}", f"{truth['duration_s']:g}")
    if truth["unsupported"]:
        text += " " + _pick(rng, L.NEGATIVE_PHRASES)
    text = _tidy(text.replace(" .", ".").replace("..", "."))
    if not text.endswith((".", "?", "!")):
        text += "."
    if noise:
        if rng.random() < 0.15:
            text = misspell(text, rng, rate=0.08, most=1)
        if rng.random() < 0.3:
            text = text.lower()
    return text


def generate_v2_corpus(n: int, seed: int, split: str = "test", *, noise: bool = True) -> V2Corpus:
    """``n`` v2 prompts from the ``split`` template families with their truth."""
    if split not in ("train", "test"):
        raise InputError(f"split: expected 'train' or 'test', got {split!r}")
    rng = np.random.default_rng([seed, 10 if split == "train" else 11])
    families = V2_TRAIN_FAMILIES if split == "train" else V2_TEST_FAMILIES
    texts, truths, fams = [], [], []
    for _ in range(n):
        truth = _v2_truth(rng)
        fam = families[int(rng.integers(len(families)))]
        texts.append(render_v2(truth, fam, rng, noise=noise))
        truths.append(truth)
        fams.append(fam)
    return V2Corpus(texts=texts, truth=truths, family=fams)
