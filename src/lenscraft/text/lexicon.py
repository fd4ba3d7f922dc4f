"""The words the paraphrase generator uses for each high-level field value.

Every value has at least five surface forms (formal, informal, abbreviations). ``{o}`` is
replaced by the object (``the knight``, ``her``, ``the subject``) and ``{p}`` by its
possessive (``the knight's``, ``her``). Movement phrases are verb phrases whose first word
is the verb, so they can be conjugated (``push in`` / ``pushes in`` / ``pushing in``).
The lexicon is shared by every template family; the train / test split is by template
family (paraphrase.py), see docs/text.md.
"""

from __future__ import annotations

# --- shot size: noun phrases (with article) and bare adjectives ("from wide to close")

SHOT_NP: dict[str, list[str]] = {
    "extremeCloseUp": ["an extreme close-up", "an ECU", "an extreme closeup", "a very tight close-up",
                       "a detail shot", "an XCU", "a macro-tight shot"],
    "closeUp": ["a close-up", "a closeup", "a CU", "a close shot", "a tight shot",
                "a head-and-shoulders shot"],
    "mediumCloseUp": ["a medium close-up", "an MCU", "a medium closeup", "a chest-up shot",
                      "a bust shot", "a medium-close shot"],
    "mediumShot": ["a medium shot", "a mid shot", "an MS", "a waist-up shot", "a mid-shot",
                   "a medium"],
    "fullShot": ["a full shot", "a full-body shot", "an FS", "a head-to-toe shot",
                 "a full figure shot"],
    "longShot": ["a long shot", "a wide shot", "an LS", "a wide", "a WS"],
    "veryLongShot": ["a very long shot", "a very wide shot", "a VLS", "a really wide shot",
                     "a very wide"],
    "extremeLongShot": ["an extreme long shot", "an extreme wide shot", "an establishing shot",
                        "an ELS", "an extremely wide shot"],
}
SHOT_BARE: dict[str, list[str]] = {
    "extremeCloseUp": ["extremely close", "super tight", "extreme close-up", "ECU", "macro close"],
    "closeUp": ["close", "tight", "close-up", "CU", "closeup"],
    "mediumCloseUp": ["medium close", "medium close-up", "MCU", "chest-up", "bust"],
    "mediumShot": ["medium", "mid", "waist-up", "mid-shot", "MS"],
    "fullShot": ["full body", "full", "head to toe", "full shot", "full figure"],
    "longShot": ["wide", "long", "long shot", "wide shot", "LS"],
    "veryLongShot": ["very wide", "very long", "really wide", "VLS", "very long shot"],
    "extremeLongShot": ["extremely wide", "extreme wide", "extreme long", "ELS", "establishing"],
}

# --- camera angle: modifiers before the shot noun, adverbials, bare noun phrases

ANGLE_MOD: dict[str, list[str]] = {
    "low": ["low-angle", "low", "worm's-eye", "low angle", "ground-level"],
    "eye": ["eye-level", "eye level", "neutral-height", "level", "eye-height"],
    "high": ["high-angle", "high", "high angle", "raised", "elevated"],
    "overhead": ["overhead", "steep overhead", "top-angle", "high overhead", "steep top"],
    "birdsEye": ["bird's-eye", "top-down", "birds-eye", "straight-down", "bird's eye"],
}
ANGLE_ADV: dict[str, list[str]] = {
    "low": ["from a low angle", "from below", "looking up at {o}", "from down low",
            "with the camera low to the ground", "from a worm's-eye view"],
    "eye": ["at eye level", "from eye height", "at {p} eye line", "level with {o}",
            "from a neutral eye-level angle"],
    "high": ["from a high angle", "from above", "looking down at {o}", "from up high",
             "from a raised position looking down"],
    "overhead": ["from overhead", "from a steep overhead angle", "from high overhead",
                 "looking steeply down on {o}", "from an overhead angle"],
    "birdsEye": ["from a bird's-eye view", "straight down from above", "from directly above",
                 "from a top-down view", "looking straight down at {o}"],
}
ANGLE_NP: dict[str, list[str]] = {
    "low": ["a low angle", "a worm's-eye view", "a low-angle view", "a low vantage point",
            "a view from below"],
    "eye": ["an eye-level view", "eye level", "a neutral angle", "an eye-level angle",
            "a level view"],
    "high": ["a high angle", "a high-angle view", "a view from above", "a raised angle",
             "a high vantage point"],
    "overhead": ["an overhead view", "an overhead angle", "a steep overhead angle",
                 "a view from high overhead", "an overhead shot"],
    "birdsEye": ["a bird's-eye view", "a top-down view", "a view straight down",
                 "an aerial view looking straight down", "a birds-eye angle"],
}

# --- subject view: where the camera stands around the subject

VIEW_ADV: dict[str, list[str]] = {
    "front": ["from the front", "seen from the front", "facing {o}", "head-on", "from straight ahead",
              "with {o} facing the camera", "frontally"],
    "back": ["from behind", "seen from behind", "from the back", "from the rear", "with {o} facing away",
             "from behind {o}", "with the camera at {p} back"],
    "left": ["from {p} left side", "seen from its left side", "in left profile", "from the left side",
             "in profile from {p} left", "on {p} left flank"],
    "right": ["from {p} right side", "seen from its right side", "in right profile", "from the right side",
              "in profile from {p} right", "on {p} right flank"],
    "threeQuarterFrontLeft": ["from the front-left three-quarter angle",
                              "from a three-quarter front left view", "from the front left",
                              "at a front-left three-quarter", "from {p} front left, three-quarter"],
    "threeQuarterFrontRight": ["from the front-right three-quarter angle",
                               "from a three-quarter front right view", "from the front right",
                               "at a front-right three-quarter",
                               "from {p} front right, three-quarter"],
    "threeQuarterBackLeft": ["from the back-left three-quarter angle",
                             "from a three-quarter back left view", "from behind on the left",
                             "at a rear-left three-quarter", "from {p} back left, three-quarter"],
    "threeQuarterBackRight": ["from the back-right three-quarter angle",
                              "from a three-quarter back right view", "from behind on the right",
                              "at a rear-right three-quarter",
                              "from {p} back right, three-quarter"],
}

# --- subject framing: where the subject sits in the frame

FRAMING_ADV: dict[str, list[str]] = {
    "center": ["with {o} centered", "framed in the center", "with {o} in the center of frame", "dead center",
               "centered in frame", "with {o} in the middle of the frame"],
    "left": ["with {o} on the left third", "framed on the left third", "with {o} framed on the left", "on frame left",
             "placed screen left", "with {o} in the left third of the frame"],
    "right": ["with {o} on the right third", "framed on the right third", "with {o} framed on the right", "on frame right",
              "placed screen right", "with {o} in the right third of the frame"],
    "top": ["with {o} in the upper third", "framed in the upper third", "framed high in the frame",
            "with {o} near the top of frame", "in the top third of the frame",
            "placed at the top of the frame"],
    "bottom": ["with {o} in the lower third", "framed in the lower third", "framed near the bottom of the frame",
               "with {o} near the bottom of frame", "in the bottom third of the frame",
               "placed at the bottom of the frame"],
    "topLeft": ["with {o} in the top-left of frame", "framed in the top left", "in the upper-left corner of the frame",
                "framed top left", "with {o} placed upper left in frame",
                "in the top left third of the frame"],
    "topRight": ["with {o} in the top-right of frame", "framed in the top right", "in the upper-right corner of the frame",
                 "framed top right", "with {o} placed upper right in frame",
                 "in the top right third of the frame"],
    "bottomLeft": ["with {o} in the bottom-left of frame", "framed in the bottom left", "in the lower-left corner of the frame",
                   "framed bottom left", "with {o} placed lower left in frame",
                   "in the bottom left third of the frame"],
    "bottomRight": ["with {o} in the bottom-right of frame", "framed in the bottom right",
                    "in the lower-right corner of the frame", "framed bottom right",
                    "with {o} placed lower right in frame", "in the bottom right third of the frame"],
    "outerLeft": ["with {o} mostly out of frame on the left", "mostly out of frame on the left", "almost off the left edge of frame",
                  "with {o} peeking in from the left edge", "cut off by the left edge of frame",
                  "with {o} half out of frame to the left"],
    "outerRight": ["with {o} mostly out of frame on the right", "mostly out of frame on the right",
                   "almost off the right edge of frame", "with {o} peeking in from the right edge",
                   "cut off by the right edge of frame", "with {o} half out of frame to the right"],
    "outerTop": ["with {o} mostly out of frame at the top", "mostly out of frame at the top", "almost off the top edge of frame",
                 "with {o} peeking in from the top edge", "cut off by the top edge of frame",
                 "with {o} half out of frame at the top"],
    "outerBottom": ["with {o} mostly out of frame at the bottom", "mostly out of frame at the bottom",
                    "almost off the bottom edge of frame",
                    "with {o} peeking in from the bottom edge",
                    "cut off by the bottom edge of frame",
                    "with {o} half out of frame at the bottom"],
}

# --- movement type: verb phrases, verb first

MOVE_VP: dict[str, list[str]] = {
    "static": ["hold the shot", "hold still", "keep the camera still", "lock off the camera", "stay locked off",
               "hold perfectly still", "remain static", "keep the frame static"],
    "follow": ["follow {o} from behind", "follow behind {o}", "tail {o}", "trail {o}",
               "chase after {o}", "follow {o}"],
    "track": ["track alongside {o}", "track with {o} from the side", "move parallel to {o}",
              "run alongside {o}", "travel beside {o}", "keep pace beside {o}"],
    "dollyIn": ["push in", "dolly in", "creep closer", "move in on {o}", "close in on {o}",
                "push toward {o}", "glide closer to {o}", "dolly forward"],
    "dollyOut": ["pull back", "pull back to reveal the scene", "dolly out", "back away from {o}",
                 "retreat from {o}", "pull out", "dolly backward"],
    "panLeft": ["pan left", "pan to the left", "whip pan left", "turn the camera to the left",
                "swivel left", "pan across to the left"],
    "panRight": ["pan right", "pan to the right", "whip pan right", "turn the camera to the right",
                 "swivel right", "pan across to the right"],
    "tiltUp": ["tilt up", "tilt upward", "angle the lens upward", "tip the camera up",
               "tilt up toward the sky", "tilt the camera up"],
    "tiltDown": ["tilt down", "tilt downward", "angle the lens downward", "tip the camera down",
                 "tilt down toward the ground", "tilt the camera down"],
    "truckLeft": ["truck left", "slide left", "crab left", "sidestep to the left",
                  "move laterally to the left", "slide sideways to the left"],
    "truckRight": ["truck right", "slide right", "crab right", "sidestep to the right",
                   "move laterally to the right", "slide sideways to the right"],
    "pedestalUp": ["pedestal up", "raise the camera straight up", "rise vertically",
                   "lift the camera straight up", "ped up", "elevate the camera vertically"],
    "pedestalDown": ["pedestal down", "lower the camera straight down", "sink vertically",
                     "drop the camera straight down", "ped down", "descend vertically"],
    "arcLeft": ["arc left around {o}", "orbit to the left around {o}", "circle {o} to the left",
                "whip around {o} to the left", "swing around {o} to the left",
                "orbit leftward around {o}"],
    "arcRight": ["arc right around {o}", "orbit to the right around {o}", "circle {o} to the right",
                 "whip around {o} to the right", "swing around {o} to the right",
                 "orbit rightward around {o}"],
    "craneUp": ["crane up", "boom up", "jib up", "rise up on a crane", "swoop up and over {o}",
                "soar up above {o}"],
    "craneDown": ["crane down", "boom down", "jib down", "swoop down", "swoop down toward {o}",
                  "descend on the crane"],
    "dollyOutZoomIn": ["do a dolly zoom", "do a vertigo shot", "dolly out while zooming in",
                       "pull back and zoom in at the same time", "do a Hitchcock zoom",
                       "dolly back while zooming in"],
    "dollyInZoomOut": ["do a reverse dolly zoom", "dolly in while zooming out",
                       "push in and zoom out at the same time", "do a reverse vertigo shot",
                       "push in while widening the lens"],
    "dutchLeft": ["roll into a dutch angle to the left", "cant the camera left", "roll left",
                  "go dutch to the left", "lean the horizon to the left",
                  "roll the frame counterclockwise"],
    "dutchRight": ["roll into a dutch angle to the right", "cant the camera right", "roll right",
                   "go dutch to the right", "lean the horizon to the right",
                   "roll the frame clockwise"],
    "zoomIn": ["zoom in", "zoom in on {o}", "punch in with the lens", "tighten the zoom",
               "push the zoom in", "zoom closer"],
    "zoomOut": ["zoom out", "zoom out from {o}", "widen the lens", "pull the zoom out",
                "zoom back out"],
}

# --- movement speed: adverbials

SPEED_ADV: dict[str, list[str]] = {
    "slowToFast": ["slowly at first, then faster", "picking up speed", "accelerating",
                   "starting slow and speeding up", "gaining momentum", "building speed as it goes"],
    "fastToSlow": ["decelerating", "slowing to a stop", "fast at first, then easing off",
                   "losing speed", "starting fast and slowing down", "braking gently at the end"],
    "constant": ["at a steady pace", "at a constant speed", "evenly", "at an even rate",
                 "uniformly", "at one unchanging speed"],
    "smoothStartStop": ["with a smooth start and stop", "easing in and out",
                        "with a gentle start and a soft landing", "smoothly, easing at both ends",
                        "with soft acceleration and deceleration", "ramping up and down smoothly"],
}

# --- distractor scene text: no camera words in any of it (tests check this)

SUBJECTS: list[tuple[str, str]] = [  # (object, possessive)
    ("the knight", "the knight's"), ("the old woman", "the old woman's"),
    ("the red car", "the red car's"), ("the dog", "the dog's"), ("the dancer", "the dancer's"),
    ("the lighthouse", "the lighthouse's"), ("the child", "the child's"),
    ("the robot", "the robot's"), ("the horse", "the horse's"), ("the singer", "the singer's"),
    ("the statue", "the statue's"), ("the cyclist", "the cyclist's"),
    ("the detective", "the detective's"), ("the chef", "the chef's"), ("the cat", "the cat's"),
    ("the soldier", "the soldier's"), ("the truck", "the truck's"), ("the tree", "the tree's"),
    ("the astronaut", "the astronaut's"), ("the boxer", "the boxer's"),
]
PRONOUNS: list[tuple[str, str]] = [
    ("the subject", "the subject's"), ("her", "her"), ("him", "his"), ("it", "its"),
    ("them", "their"), ("the actor", "the actor's"),
]
SETTINGS: list[str] = [
    "in a misty forest", "on a rainy street at night", "in a crowded market", "at dawn",
    "in an abandoned warehouse", "on a windswept beach", "in a candlelit hall",
    "beside a quiet lake", "in the desert at noon", "on a snowy mountain pass",
    "in a neon-lit alley", "inside a busy kitchen", "under a stormy sky",
    "in a sunlit meadow", "on the deck of a ship", "in a dusty library",
]
ACTIONS: list[str] = [
    "walks through the crowd", "waits patiently", "sings softly", "stares into the distance",
    "laughs", "draws a sword", "breathes heavily", "sits on a bench", "reads a letter",
    "dances", "shivers in the cold", "smiles", "drinks tea", "paints a portrait",
]
MOODS: list[str] = [
    "make it feel tense", "keep it moody", "it should feel dreamy", "for a dramatic reveal",
    "very cinematic", "think film noir", "keep it intimate", "like a music video",
    "give it an epic feel", "in the style of a documentary",
]

# ======================================================================================
# Shot language v2 (DESIGN.md §6): the words the tagger (text/grammar.py) reads and the v2
# paraphrase families (paraphrase.py) write. Phrases are lower-case words separated by
# spaces; the tagger folds hyphens, apostrophes and "/" the same way before matching.
# ======================================================================================

#: camera verbs by the axis family they drive; a direction word after the verb picks the
#: movement name (``VERB_DIRECTIONS``), none picks the family's default (``VERB_DEFAULT``)
CAMERA_VERBS: dict[str, tuple[str, ...]] = {
    "translate": ("move", "shift", "go", "travel", "glide", "slide", "drift", "head", "step",
                  "proceed", "fly", "float", "cruise", "sweep", "veer"),
    "dolly": ("dolly",),
    "push": ("push", "advance", "approach", "creep"),
    "pull": ("pull", "retreat", "recede", "withdraw"),
    "truck": ("truck", "crab", "sidestep", "strafe"),
    "pan": ("pan", "swivel", "yaw", "turn", "rotate"),
    "tilt": ("tilt", "pitch", "tip"),
    "vertical": ("pedestal", "ped", "rise", "raise", "lift", "elevate", "ascend", "climb",
                 "lower", "sink", "drop", "descend"),
    "crane": ("crane", "boom", "jib", "swoop", "soar"),
    "arc": ("arc", "orbit", "circle", "revolve", "circumnavigate"),
    "roll": ("roll", "cant", "lean", "dutch"),
    "zoom": ("zoom", "punch"),
    # nouns of a move: "a movement to the left", "continued backward movement"
    "translate_noun": ("movement", "motion"),
    "follow": ("follow", "tail", "trail", "chase", "shadow", "pursue"),
    "track": ("track",),
    "hold": ("hold", "stay", "remain", "keep", "stop", "settle", "stabilize", "stabilise", "pause",
             "linger", "freeze", "halt", "return", "start", "begin", "finish", "end"),
}
#: irregular inflections (past and participle) the conjugator does not derive
IRREGULAR: dict[str, tuple[str, ...]] = {
    "go": ("went", "gone", "goes", "going"), "fly": ("flew", "flown", "flies", "flying"),
    "rise": ("rose", "risen"), "sink": ("sank", "sunk"), "slide": ("slid",),
    "sweep": ("swept",), "hold": ("held",), "keep": ("kept",), "lean": ("leant",),
    "begin": ("began", "begun"), "swing": ("swung",), "freeze": ("froze", "frozen"),
}
#: direction word -> direction; multi-word phrases included
DIRECTION_WORDS: dict[str, str] = {
    "left": "left", "leftward": "left", "leftwards": "left", "to the left": "left",
    "to its left": "left", "screen left": "left", "right": "right", "rightward": "right",
    "rightwards": "right", "to the right": "right", "to its right": "right",
    "screen right": "right",
    "up": "up", "upward": "up", "upwards": "up", "skyward": "up", "skywards": "up",
    "down": "down", "downward": "down", "downwards": "down",
    "in": "in", "inward": "in", "inwards": "in", "forward": "in", "forwards": "in",
    "ahead": "in", "closer": "in", "nearer": "in", "toward": "in", "towards": "in",
    "tighter": "in",
    "out": "out", "outward": "out", "outwards": "out", "back": "out", "backward": "out",
    "backwards": "out", "away": "out", "wider": "out", "further away": "out",
    "clockwise": "cw", "counterclockwise": "ccw", "counter clockwise": "ccw",
    "anticlockwise": "ccw", "anti clockwise": "ccw",
    "around": "around", "round": "around",
    "alongside": "along", "beside": "along", "parallel": "along", "parallel to": "along",
}
#: (verb family, direction) -> movement name; a direction a family does not take is skipped
VERB_DIRECTIONS: dict[str, dict[str, str]] = {
    "translate": {"left": "truckLeft", "right": "truckRight", "in": "dollyIn", "out": "dollyOut",
                  "up": "pedestalUp", "down": "pedestalDown", "around": "arcLeft",
                  "along": "track", "cw": "arcLeft", "ccw": "arcRight"},
    "dolly": {"in": "dollyIn", "out": "dollyOut", "left": "truckLeft", "right": "truckRight"},
    "push": {"in": "dollyIn", "out": "dollyOut"},
    "pull": {"out": "dollyOut", "in": "dollyIn"},
    "truck": {"left": "truckLeft", "right": "truckRight"},
    "pan": {"left": "panLeft", "right": "panRight", "around": "arcLeft", "cw": "panRight",
            "ccw": "panLeft"},
    "tilt": {"up": "tiltUp", "down": "tiltDown"},
    "vertical": {"up": "pedestalUp", "down": "pedestalDown"},
    "crane": {"up": "craneUp", "down": "craneDown"},
    # seen from above, the camera going to its own right round the subject turns
    # counterclockwise (vocabulary.MOVEMENT_AXIS: arcRight = +angle about +Y)
    "arc": {"left": "arcLeft", "right": "arcRight", "cw": "arcLeft", "ccw": "arcRight"},
    "roll": {"left": "dutchLeft", "right": "dutchRight", "ccw": "dutchLeft", "cw": "dutchRight"},
    "zoom": {"in": "zoomIn", "out": "zoomOut"},
    "follow": {}, "track": {"left": "truckLeft", "right": "truckRight", "along": "track"},
    "hold": {},
}
VERB_DIRECTIONS["translate_noun"] = VERB_DIRECTIONS["translate"]
#: a verb family's movement when no direction follows (None: the verb needs one)
VERB_DEFAULT: dict[str, str | None] = {
    "translate": None, "dolly": "dollyIn", "push": "dollyIn", "pull": "dollyOut",
    "truck": "truckLeft", "pan": "panLeft", "tilt": "tiltUp", "vertical": None, "crane": "craneUp",
    "arc": "arcLeft", "roll": "dutchLeft", "zoom": "zoomIn", "follow": "follow", "track": "track",
    "hold": None, "translate_noun": None,
}
#: vertical verbs whose direction is in the word itself
VERB_OWN_DIRECTION: dict[str, str] = {
    "rise": "up", "raise": "up", "lift": "up", "elevate": "up", "ascend": "up", "climb": "up",
    "lower": "down", "sink": "down", "drop": "down", "descend": "down", "soar": "up",
    "swoop": "down", "advance": "in", "approach": "in", "creep": "in", "retreat": "out",
    "recede": "out", "withdraw": "out",
}
#: phrases that name a whole move (noun phrases, idioms): phrase -> (family or name, pace)
MOVE_PHRASES: dict[str, tuple[str, str | None]] = {
    "dolly zoom": ("dollyOutZoomIn", None), "vertigo": ("dollyOutZoomIn", None),
    "vertigo shot": ("dollyOutZoomIn", None), "vertigo effect": ("dollyOutZoomIn", None),
    "zolly": ("dollyOutZoomIn", None), "hitchcock zoom": ("dollyOutZoomIn", None),
    "trombone shot": ("dollyOutZoomIn", None),
    "reverse dolly zoom": ("dollyInZoomOut", None), "reverse vertigo": ("dollyInZoomOut", None),
    "reverse vertigo shot": ("dollyInZoomOut", None),
    "push in": ("push", None), "push forward": ("push", None), "push out": ("pull", None),
    "pull back": ("pull", None), "pull out": ("pull", None), "pull away": ("pull", None),
    "back away": ("dollyOut", None), "backs away": ("dollyOut", None),
    "backing away": ("dollyOut", None), "back up": ("dollyOut", None),
    "close in": ("dollyIn", None), "closes in": ("dollyIn", None),
    "closing in": ("dollyIn", None),
    "whip pan": ("pan", "fast"), "whip pans": ("pan", "fast"), "whip panning": ("pan", "fast"),
    "swish pan": ("pan", "fast"), "whip around": ("arc", "fast"),
    "whips around": ("arc", "fast"), "whipping around": ("arc", "fast"),
    "swing around": ("arc", None), "swings around": ("arc", None),
    "swinging around": ("arc", None), "crash zoom": ("zoomIn", "fast"),
    "snap zoom": ("zoomIn", "fast"),
    "tighten the zoom": ("zoomIn", None), "tightens the zoom": ("zoomIn", None),
    "tightening the zoom": ("zoomIn", None), "push the zoom in": ("zoomIn", None),
    "pushes the zoom in": ("zoomIn", None), "pushing the zoom in": ("zoomIn", None),
    "pull the zoom out": ("zoomOut", None), "pulls the zoom out": ("zoomOut", None),
    "pulling the zoom out": ("zoomOut", None), "widen the lens": ("zoomOut", None),
    "widens the lens": ("zoomOut", None), "widening the lens": ("zoomOut", None),
    "punch in": ("zoomIn", None), "punches in": ("zoomIn", None), "punching in": ("zoomIn", None),
    "angle the lens upward": ("tiltUp", None), "angles the lens upward": ("tiltUp", None),
    "angling the lens upward": ("tiltUp", None), "angle the lens downward": ("tiltDown", None),
    "angles the lens downward": ("tiltDown", None),
    "angling the lens downward": ("tiltDown", None),
    "roll into a dutch angle": ("roll", None), "rolls into a dutch angle": ("roll", None),
    "rolling into a dutch angle": ("roll", None), "go dutch": ("roll", None),
    "goes dutch": ("roll", None), "going dutch": ("roll", None),
    "dutch angle": ("roll", None), "dutch tilt": ("roll", None),
    "rise up on a crane": ("craneUp", None), "rises up on a crane": ("craneUp", None),
    "rising up on a crane": ("craneUp", None), "descend on the crane": ("craneDown", None),
    "descends on the crane": ("craneDown", None), "descending on the crane": ("craneDown", None),
    "drone rise": ("pedestalUp", None), "drone shot rising": ("pedestalUp", None),
    "run alongside": ("track", None), "runs alongside": ("track", None),
    "running alongside": ("track", None), "keep pace beside": ("track", None),
    "keeps pace beside": ("track", None), "keeping pace beside": ("track", None),
    "keep pace with": ("track", None), "keeps pace with": ("track", None),
    "keeping pace with": ("track", None), "tracking shot": ("track", None),
    "travelling shot": ("track", None), "traveling shot": ("track", None),
    "follow shot": ("follow", None), "chase after": ("follow", None),
    "chases after": ("follow", None), "chasing after": ("follow", None),
    "tail behind": ("follow", None),
    "lock off": ("static", None), "locks off": ("static", None), "locked off": ("static", None),
    "locking off": ("static", None), "locked down": ("static", None),
    "static shot": ("static", None), "still shot": ("static", None),
    "static camera": ("static", None), "stays put": ("static", None), "stay put": ("static", None),
    "comes to a stop": ("static", None), "come to a stop": ("static", None),
    "coming to a stop": ("static", None), "comes to rest": ("static", None),
    "come to rest": ("static", None), "coming to rest": ("static", None),
    "no camera movement": ("static", None), "no movement": ("static", None),
    "does not move": ("static", None), "doesnt move": ("static", None),
    "stands still": ("static", None),
    "arc shot": ("arc", None), "orbit shot": ("arc", None), "crane shot": ("crane", None),
    "zoom shot": ("zoom", None), "pan shot": ("pan", None), "tilt shot": ("tilt", None),
    "dolly shot": ("dolly", None), "truck shot": ("truck", None),
    "move parallel to": ("track", None), "moves parallel to": ("track", None),
    "moving parallel to": ("track", None),
}
#: words that make a hold verb ("remains", "keeps", "stays") mean "the camera does not move"
STATIC_WORDS: tuple[str, ...] = (
    "static", "still", "stationary", "motionless", "steady", "fixed", "locked", "in place",
    "in position", "unmoving", "perfectly still", "the shot", "the frame", "a static position",
    "static position", "its position", "position", "the camera still", "the frame static",
    "the camera static", "the camera steady",
)
#: after a hold verb, these make it an end marker of a setup ("settle on a close-up"), not
#: a hold: the next word is a preposition of place
HOLD_END_MARKERS: tuple[str, ...] = ("on", "onto", "into", "in", "with", "at", "upon", "to",
                                     "out")
#: "from a static position": where a move starts, not a beat of its own
STATIC_START: tuple[str, ...] = ("from a static position", "from a static start",
                                 "from a standstill", "from rest", "from stillness",
                                 "from a still position")

#: beat boundaries: what comes after happens after what came before
SEQUENCE_MARKERS: tuple[str, ...] = (
    "then", "and then", "after that", "afterwards", "afterward", "next", "finally",
    "and finally", "lastly", "eventually", "followed by", "before", "later", "subsequently",
    "once that is done", "once done", "when that is done", "after which", "thereafter",
    "and after that", "then finally", "concludes by", "and concludes by", "ends by",
    "finishes by", "and ends by", "and finishes by", "to finish", "at the end", "in the end",
    "after a moment", "after a beat", "from there", "and from there", "ultimately", "at last",
    "and to finish", "and at the end", "once there", "when it gets there",
    "once it gets there", "and once there", "follows with", "follows up with",
    "follow up with", "follows this with", "and follows with", "follow with",
)
#: words that look like camera verbs but are setup words here ("in the lower third", "a
#: raised angle", "a head-and-shoulders shot"): tagged as plain words
NOT_VERBS: tuple[str, ...] = (
    "lower third", "the lower", "lower left", "lower right", "lower corner", "lower half",
    "lower part", "lower edge", "raised", "elevated", "lowered", "head and shoulders",
    "head on", "head to toe", "the end", "the start", "the finish",
    "the beginning", "track record",
)
#: "A while B": done at the same time (one compound segment)
CONCURRENCY_MARKERS: tuple[str, ...] = (
    "while", "whilst", "as", "at the same time", "simultaneously", "meanwhile",
    "in the meantime", "all the while", "as well as", "together with", "combined with",
    "along with", "at once", "in tandem", "at the same time as", "during",
)
#: "cut to": a new shot starts (``"cut": true``)
CUT_MARKERS: tuple[str, ...] = (
    "cut to", "cuts to", "cutting to", "then cut to", "and cut to", "smash cut to",
    "smash cut", "hard cut to", "hard cut", "jump cut to", "jump cut", "match cut to",
    "cut away to", "cuts away to", "cutaway to", "we cut to", "new shot",
    "switch to", "switches to", "a cut to", "a hard cut to", "after a cut",
)

#: pace words (DESIGN.md §6 ``movement.pace``)
PACE_WORDS: dict[str, str] = {
    "slow": "slow", "slowly": "slow", "gently": "slow", "gentle": "slow", "gradually": "slow",
    "gradual": "slow", "leisurely": "slow", "unhurried": "slow", "languidly": "slow",
    "lazily": "slow", "at a slow pace": "slow", "at a crawl": "slow", "at a snails pace": "slow",
    "very slowly": "slow", "slow moving": "slow", "at a leisurely pace": "slow",
    "fast": "fast", "quickly": "fast", "quick": "fast", "rapidly": "fast", "rapid": "fast",
    "swiftly": "fast", "swift": "fast", "briskly": "fast", "brisk": "fast", "suddenly": "fast",
    "sudden": "fast", "abruptly": "fast", "at speed": "fast", "at high speed": "fast",
    "at a fast pace": "fast", "hurriedly": "fast", "in a hurry": "fast", "speedily": "fast",
    "very fast": "fast", "very quickly": "fast", "snappy": "fast", "in a flash": "fast",
    "at a normal pace": "normal", "at normal speed": "normal", "at a moderate pace": "normal",
    "moderately": "normal", "at medium speed": "normal", "at an average pace": "normal",
    "at a regular pace": "normal", "at normal pace": "normal", "at a medium pace": "normal",
    "neither fast nor slow": "normal",
}
#: amount words (``movement.amount``)
AMOUNT_PHRASES: dict[str, str] = {
    "slightly": "slight", "slight": "slight", "a touch": "slight", "a hair": "slight",
    "subtly": "slight", "subtle": "slight", "a tad": "slight", "barely": "slight",
    "just a little": "slight", "ever so slightly": "slight",
    "a little": "small", "a bit": "small", "a little bit": "small", "small": "small",
    "a short way": "small", "a few steps": "small", "somewhat": "small",
    "some distance": "medium", "a fair bit": "medium", "partway": "medium",
    "part of the way": "medium", "moderate": "medium", "a moderate": "medium",
    "a lot": "large", "far": "large", "a long way": "large", "large": "large",
    "a big": "large", "a large": "large", "dramatically": "large",
    "a great deal": "large", "a sweeping": "large", "sweeping": "large",
    "all the way": "large",
    "full circle": "full", "a full circle": "full", "all the way around": "full",
    "a complete circle": "full", "a full orbit": "full", "a full turn": "full",
    "a full rotation": "full", "a full 360": "full", "360 degrees around": "full",
    "a complete orbit": "full", "a complete turn": "full", "full 360": "full",
    "a full revolution": "full", "a 360": "full", "the full 360": "full",
}
#: fixed numeric amounts: phrase -> {amount key: value}
AMOUNT_FIXED: dict[str, dict[str, float]] = {
    "a quarter turn": {"angle_deg": 90.0}, "quarter turn": {"angle_deg": 90.0},
    "a quarter of the way around": {"angle_deg": 90.0}, "a half turn": {"angle_deg": 180.0},
    "half turn": {"angle_deg": 180.0}, "halfway around": {"angle_deg": 180.0},
    "a half circle": {"angle_deg": 180.0}, "a semicircle": {"angle_deg": 180.0},
    "half the distance": {"distance_ratio": 0.5}, "halfway": {"distance_ratio": 0.5},
    "halfway in": {"distance_ratio": 0.5},
}
#: units after a number: word -> (amount key or "seconds", factor)
UNITS: dict[str, tuple[str, float]] = {
    "degree": ("angle_deg", 1.0), "degrees": ("angle_deg", 1.0), "deg": ("angle_deg", 1.0),
    "°": ("angle_deg", 1.0),
    "meter": ("distance_m", 1.0), "meters": ("distance_m", 1.0), "metre": ("distance_m", 1.0),
    "metres": ("distance_m", 1.0), "m": ("distance_m", 1.0), "cm": ("distance_m", 0.01),
    "centimeters": ("distance_m", 0.01), "centimetres": ("distance_m", 0.01),
    "foot": ("distance_m", 0.3048), "feet": ("distance_m", 0.3048), "ft": ("distance_m", 0.3048),
    "x": ("zoom_ratio", 1.0), "times": ("zoom_ratio", 1.0),
    "second": ("seconds", 1.0), "seconds": ("seconds", 1.0), "sec": ("seconds", 1.0),
    "secs": ("seconds", 1.0), "s": ("seconds", 1.0), "minute": ("seconds", 60.0),
    "minutes": ("seconds", 60.0), "min": ("seconds", 60.0), "mins": ("seconds", 60.0),
}
NUMBER_WORDS: dict[str, float] = {
    "zero": 0, "half a": 0.5, "half": 0.5, "one": 1, "two": 2, "three": 3,
    "four": 4, "five": 5, "six": 6, "seven": 7, "eight": 8, "nine": 9, "ten": 10,
    "eleven": 11, "twelve": 12, "thirteen": 13, "fourteen": 14, "fifteen": 15, "sixteen": 16,
    "seventeen": 17, "eighteen": 18, "nineteen": 19, "twenty": 20, "thirty": 30, "forty": 40,
    "forty five": 45, "fifty": 50, "sixty": 60, "seventy": 70, "eighty": 80, "ninety": 90,
    "a hundred": 100, "one hundred": 100, "a hundred and eighty": 180,
    "one hundred and eighty": 180, "three hundred and sixty": 360, "a couple of": 2,
    "a couple": 2, "a few": 3, "twice": 2, "double": 2,
}
#: a duration near these words is the whole shot's (``Shot.duration_s``), not one beat's
WHOLE_SHOT_WORDS: tuple[str, ...] = ("total", "in all", "overall", "whole", "entire",
                                     "altogether", "all together")
#: ... and so is one right after or before these ("a 10 second shot", "the clip lasts 8 s")
SHOT_NOUNS: tuple[str, ...] = ("shot", "clip", "take", "sequence", "scene")

#: camera styles (``style``)
STYLE_WORDS: dict[str, str] = {
    "handheld": "handheld", "hand held": "handheld", "handheld camera": "handheld",
    "on the shoulder": "handheld", "shoulder mounted": "handheld", "shoulder rig": "handheld",
    "documentary style": "handheld", "run and gun": "handheld",
    "shaky": "shaky", "shaky cam": "shaky", "shakycam": "shaky", "shaking": "shaky",
    "jittery": "shaky", "wobbly": "shaky", "unsteady": "shaky", "found footage": "shaky",
    "camera shake": "shaky", "with shake": "shaky", "jerky": "shaky", "trembling": "shaky",
    "steadicam": "steadicam", "steady cam": "steadicam", "gimbal": "steadicam",
    "on a gimbal": "steadicam", "stabilized": "steadicam", "stabilised": "steadicam",
    "floating": "steadicam", "floaty": "steadicam", "gliding smoothly": "steadicam",
    "on a tripod": "locked", "tripod": "locked", "from a tripod": "locked",
    "tripod mounted": "locked", "rock steady": "locked", "rock solid": "locked",
    "perfectly stable": "locked",
}

#: things it cannot film: phrase -> what it is (the ``unsupported`` list names the phrase)
UNSUPPORTED: dict[str, str] = {
    "over the shoulder": "over-the-shoulder framing (two subjects)",
    "over shoulder": "over-the-shoulder framing (two subjects)",
    "ots": "over-the-shoulder framing (two subjects)",
    "two shot": "two subjects", "two people": "two subjects", "two characters": "two subjects",
    "both characters": "two subjects", "both of them": "two subjects",
    "the couple": "two subjects", "a couple of people": "two subjects",
    "each other": "two subjects", "between them": "two subjects",
    "between the two": "two subjects", "the two of them": "two subjects",
    "shot reverse shot": "shot / reverse shot (two subjects)",
    "reverse shot": "shot / reverse shot (two subjects)",
    "conversation between": "two subjects",
    "rack focus": "focus changes", "pull focus": "focus changes", "pulls focus": "focus changes",
    "pulling focus": "focus changes", "focus pull": "focus changes",
    "shift focus": "focus changes", "shifts focus": "focus changes", "refocus": "focus changes",
    "refocuses": "focus changes", "focus on the background": "focus changes",
    "shallow depth of field": "depth of field", "depth of field": "depth of field",
    "bokeh": "depth of field", "deep focus": "depth of field", "out of focus": "focus changes",
    "slow motion": "playback speed", "slow mo": "playback speed", "slowmo": "playback speed",
    "time lapse": "playback speed", "timelapse": "playback speed",
    "speed ramp": "playback speed", "freeze frame": "playback speed",
    "in reverse": "playback speed", "reverse motion": "playback speed",
    "split screen": "frame layout", "picture in picture": "frame layout",
    "fade to black": "transitions other than a cut", "fade out": "transitions other than a cut",
    "fade in": "transitions other than a cut", "dissolve": "transitions other than a cut",
    "dissolves": "transitions other than a cut", "cross fade": "transitions other than a cut",
    "crossfade": "transitions other than a cut", "wipe to": "transitions other than a cut",
    "iris out": "transitions other than a cut",
    "lens flare": "lens effects", "fisheye": "lens effects", "fish eye": "lens effects",
    "tilt shift": "lens effects", "anamorphic": "lens effects", "motion blur": "lens effects",
    "point of view": "point-of-view (the camera as the subject's eyes)",
    "pov": "point-of-view (the camera as the subject's eyes)",
    "first person": "point-of-view (the camera as the subject's eyes)",
    "through her eyes": "point-of-view (the camera as the subject's eyes)",
    "through his eyes": "point-of-view (the camera as the subject's eyes)",
    "through the eyes of": "point-of-view (the camera as the subject's eyes)",
    "upside down": "camera rolls beyond a dutch angle", "barrel roll": "camera rolls beyond a dutch angle",
    "through the window": "passing through obstacles", "through the keyhole": "passing through obstacles",
    "through the wall": "passing through obstacles",
    "reflection in the mirror": "reflections", "in the mirror": "reflections",
    "crowd of people": "many subjects", "group of people": "many subjects",
    "black and white": "image look (grading)", "color grade": "image look (grading)",
    "colour grade": "image look (grading)", "in sepia": "image look (grading)",
}

#: subject classes (``lenscraft.subject.classes``) and the words that name them
SUBJECT_WORDS: dict[str, tuple[str, ...]] = {
    "human": ("human", "person", "man", "woman", "actor", "actress", "character",
              "main character", "guy", "lady", "gentleman", "people", "protagonist",
              "hero", "heroine", "villain", "knight", "dancer", "singer", "soldier",
              "detective", "chef", "astronaut", "boxer", "runner", "hiker", "driver",
              "worker", "officer", "cop", "doctor", "nurse", "student", "teacher", "king",
              "queen", "prince", "princess", "pedestrian", "businessman", "businesswoman",
              "model", "musician", "athlete", "player", "skater", "surfer", "warrior",
              "stranger", "old man", "old woman", "young man", "young woman", "policeman",
              "fighter", "farmer", "traveler", "traveller", "tourist", "host", "presenter",
              "speaker", "performer", "bride", "groom", "waiter", "waitress", "girl"),
    "child": ("child", "kid", "boy", "toddler", "baby", "son", "daughter", "little girl",
              "little boy", "schoolboy", "schoolgirl", "children", "infant"),
    "dog": ("dog", "puppy", "pup", "hound", "retriever", "terrier", "labrador", "poodle",
            "spaniel", "beagle", "bulldog", "sheepdog", "collie", "husky", "corgi",
            "german shepherd", "doggy", "doggo"),
    "cat": ("cat", "kitten", "kitty", "tabby", "tomcat", "feline"),
    "horse": ("horse", "pony", "stallion", "mare", "foal", "steed", "colt", "mustang"),
    "car": ("car", "sedan", "suv", "jeep", "taxi", "cab", "automobile", "vehicle", "sports car",
            "convertible", "coupe", "hatchback", "limo", "limousine", "van", "racecar",
            "race car", "minivan", "pickup", "station wagon", "police car", "roadster"),
    "truck": ("truck", "lorry", "semi", "semi truck", "fire truck", "tractor", "trailer",
              "bus", "dump truck", "big rig", "tanker"),
    "bicycle": ("bicycle", "bike", "cyclist", "mountain bike", "motorbike", "motorcycle",
                "scooter", "biker", "rider on a bike"),
    "building": ("building", "skyscraper", "tower", "cathedral", "church", "castle",
                 "office block", "monument", "temple", "palace", "lighthouse", "stadium",
                 "factory", "tower block", "high rise", "apartment block", "mosque",
                 "office building", "museum", "fortress", "pyramid"),
    "house": ("house", "home", "cottage", "cabin", "barn", "hut", "villa", "mansion", "shed",
              "bungalow", "farmhouse", "chalet"),
    "tree": ("tree", "oak", "pine", "palm", "palm tree", "birch", "willow", "sapling",
             "oak tree", "pine tree", "maple", "redwood", "cedar", "baobab"),
    "flower": ("flower", "rose", "tulip", "daisy", "sunflower", "bloom", "blossom", "orchid",
               "lily", "poppy", "dandelion", "bouquet"),
    "book": ("book", "novel", "diary", "journal", "magazine", "paperback", "notebook"),
    "laptop": ("laptop", "computer", "macbook", "notebook computer", "pc"),
    "chair": ("chair", "armchair", "stool", "throne", "seat", "rocking chair", "office chair"),
    "table": ("table", "desk", "dining table", "workbench", "coffee table"),
    "ant": ("ant", "insect", "bug", "beetle", "ladybug", "ladybird", "spider", "caterpillar"),
}
#: size words before a subject noun -> factor on the class's size prior
SUBJECT_SIZE_WORDS: dict[str, float] = {
    "tiny": 0.3, "miniature": 0.3, "minuscule": 0.3, "toy": 0.3, "mini": 0.4,
    "small": 0.6, "little": 0.6, "short": 0.8,
    "tall": 1.3, "big": 1.6, "large": 1.6, "huge": 3.0, "giant": 3.0, "enormous": 3.0,
    "massive": 3.0, "gigantic": 3.0, "colossal": 4.0, "towering": 2.0,
}
#: how the subject moves (vocabulary.SUBJECT_MOTIONS): verbs only a subject does
SUBJECT_MOTION_VERBS: dict[str, str] = {
    "walk": "linear", "run": "linear", "jog": "linear", "drive": "linear", "ride": "linear",
    "stroll": "linear", "march": "linear", "race": "linear", "sprint": "linear",
    "gallop": "linear", "trot": "linear", "cycle": "linear", "pedal": "linear",
    "cross": "linear", "pass": "linear", "speed": "linear", "hurry": "linear",
    "rush": "linear", "wander": "linear", "roam": "linear", "amble": "linear",
    "zigzag": "zigzag", "weave": "zigzag", "swerve": "zigzag", "dodge": "zigzag",
    "spiral": "spiral", "sway": "wave", "bob": "wave", "undulate": "wave",
    "meander": "wave", "snake": "wave", "slither": "wave",
    "stand": "static", "sit": "static", "wait": "static", "sleep": "static", "lie": "static",
    "pose": "static", "kneel": "static", "crouch": "static",
}
#: verbs the camera and the subject share: read as the subject's only when a subject
#: noun or pronoun is the clause's subject ("the character moves right")
SUBJECT_SHARED_VERBS: dict[str, str] = {
    "move": "linear", "go": "linear", "travel": "linear", "head": "linear", "approach": "linear",
    "advance": "linear", "circle": "circular", "orbit": "circular", "turn": "linear",
    "fly": "linear", "glide": "linear", "drift": "linear", "step": "linear",
    "come": "linear", "hold": "static", "keep": "static", "settle": "static",
    "freeze": "static", "halt": "static", "stop": "static", "remain": "static",
    "stay": "static", "pause": "static",
}
#: hold verbs that mean "the camera holds" on their own ("and finally holds"); the others
#: need a word of ``STATIC_WORDS`` ("remains static", "keeps the frame still")
HOLD_BARE: tuple[str, ...] = ("hold", "stop", "pause", "linger", "halt", "settle", "stabilize",
                              "stabilise", "freeze")
#: phrases of subject motion read anywhere
SUBJECT_MOTION_PHRASES: dict[str, str] = {
    "in circles": "circular", "in a circle": "circular", "round and round": "circular",
    "in a figure eight": "figureEight", "figure eight": "figureEight",
    "figure of eight": "figureEight", "figure 8": "figureEight", "in a spiral": "spiral",
    "zig zag": "zigzag", "zig zagging": "zigzag", "zig zags": "zigzag",
    "in a zigzag": "zigzag", "in waves": "wave", "side to side": "wave",
}
#: pronouns that can be the clause subject of a subject-motion verb
SUBJECT_PRONOUNS: tuple[str, ...] = ("he", "she", "they", "the subject", "the subjects",
                                     "someone", "somebody")
#: words that name the camera as a clause subject
CAMERA_NOUNS: tuple[str, ...] = ("camera", "we", "lens", "it", "shot", "operator",
                                 "cameraman", "camerawoman", "rig", "view", "frame", "i",
                                 "drone")
#: words between a determiner and a noun that are not the noun
SUBJECT_ADJECTIVES: tuple[str, ...] = (
    "red", "blue", "green", "yellow", "black", "white", "grey", "gray", "brown", "orange",
    "purple", "pink", "silver", "golden", "old", "young", "main", "lone", "lonely", "single",
    "ancient", "modern", "tall", "new", "vintage", "wooden", "stone", "elderly", "sleek",
    "shiny", "dark", "bright", "running", "walking", "sleeping", "parked", "abandoned",
    "beautiful", "lonely", "mysterious", "brave", "happy", "sad", "angry", "same", "whole",
    "entire", "famous", "rusty", "classic", "fluffy", "stray", "wild", "majestic", "empty",
    "distant", "nearby", "other", "first",
)

# --- v2 paraphrase lexicon (paraphrase.py, the v2 families) ----------------------------------

#: caption-style verb phrases (DataDoP / E.T.) added to ``MOVE_VP`` for the v2 corpus
MOVE_VP_V2: dict[str, list[str]] = {
    "truckLeft": ["move left", "shift left", "glide left", "truck left", "slide to the left"],
    "truckRight": ["move right", "shift right", "glide right", "truck right", "slide to the right"],
    "dollyIn": ["move forward", "push forward", "advance", "shift forward", "push in"],
    "dollyOut": ["move backward", "pull back", "retreat", "shift backward", "dolly out"],
    "panLeft": ["yaw left", "pan left", "turn to the left", "swivel left"],
    "panRight": ["yaw right", "pan right", "turn to the right", "swivel right"],
    "tiltUp": ["pitch up", "tilt up", "tilt upward"],
    "tiltDown": ["pitch down", "tilt down", "tilt downward"],
    "pedestalUp": ["move up", "rise", "pedestal up", "ascend"],
    "pedestalDown": ["move down", "descend", "pedestal down", "sink"],
    "arcLeft": ["orbit left around {o}", "arc left", "circle {o} to the left"],
    "arcRight": ["orbit right around {o}", "arc right", "circle {o} to the right"],
    "craneUp": ["crane up", "boom up", "jib up"],
    "craneDown": ["crane down", "boom down", "jib down"],
    "dutchLeft": ["roll left", "cant the camera left", "roll counterclockwise"],
    "dutchRight": ["roll right", "cant the camera right", "roll clockwise"],
    "zoomIn": ["zoom in", "zoom in on {o}", "punch in"],
    "zoomOut": ["zoom out", "zoom out from {o}", "widen the lens"],
    "follow": ["follow {o}", "follow behind {o}", "trail {o}"],
    "track": ["track alongside {o}", "travel beside {o}", "keep pace with {o}"],
    "static": ["hold still", "remain static", "stay still", "hold the frame", "stay locked off"],
    "dollyOutZoomIn": ["do a dolly zoom", "do a vertigo shot"],
    "dollyInZoomOut": ["do a reverse dolly zoom"],
}
#: pace phrases the v2 corpus writes (adverbs before or after the verb)
PACE_ADV: dict[str, list[str]] = {
    "slow": ["slowly", "gently", "gradually", "at a slow pace", "leisurely"],
    "normal": ["at a normal pace", "at a moderate pace", "at normal speed"],
    "fast": ["quickly", "fast", "rapidly", "swiftly", "at speed"],
}
AMOUNT_ADV: dict[str, list[str]] = {
    "slight": ["slightly", "a touch", "just a little"],
    "small": ["a little", "a bit", "a little bit"],
    "large": ["a lot", "a long way", "dramatically"],
}
STYLE_PHRASES: dict[str, list[str]] = {
    "handheld": ["handheld", "hand-held", "shot handheld", "on the shoulder"],
    "shaky": ["shaky cam", "with camera shake", "jittery, found-footage style", "shaky"],
    "steadicam": ["on a steadicam", "on a gimbal", "steadicam", "smooth and floating"],
    "locked": ["on a tripod", "tripod-mounted", "rock steady on a tripod"],
}
#: (noun, class) the v2 corpus names subjects with; unknown nouns have class None
SUBJECT_NOUNS: list[tuple[str, str | None]] = [
    ("woman", "human"), ("man", "human"), ("actor", "human"), ("dancer", "human"),
    ("person", "human"), ("kid", "child"), ("boy", "child"), ("puppy", "dog"), ("dog", "dog"),
    ("kitten", "cat"), ("cat", "cat"), ("pony", "horse"), ("horse", "horse"), ("SUV", "car"),
    ("sedan", "car"), ("car", "car"), ("truck", "truck"), ("bus", "truck"), ("bike", "bicycle"),
    ("cyclist", "bicycle"), ("skyscraper", "building"), ("cathedral", "building"),
    ("cottage", "house"), ("house", "house"), ("oak tree", "tree"), ("tree", "tree"),
    ("rose", "flower"), ("sunflower", "flower"), ("book", "book"), ("laptop", "laptop"),
    ("armchair", "chair"), ("desk", "table"), ("ant", "ant"), ("beetle", "ant"),
    ("robot", None), ("statue", None), ("sailboat", None), ("scarecrow", None),
]
SUBJECT_MOTION_CLAUSES: dict[str, list[str]] = {
    "linear": ["walks", "runs", "drives by", "strolls along", "moves forward"],
    "circular": ["runs in circles", "goes round and round", "circles"],
    "zigzag": ["zigzags", "weaves from side to side"],
    "static": ["stands still", "waits", "sits"],
    "figureEight": ["moves in a figure eight"],
    "wave": ["sways"],
    "spiral": ["spirals"],
}
#: (phrase, what) of things it cannot film, written into the negative families
NEGATIVE_PHRASES: list[str] = [
    "with a rack focus to the background", "over the shoulder", "in slow motion",
    "then fade to black", "with a shallow depth of field", "from her point of view",
    "as a split screen", "in time lapse", "pulling focus onto the face", "with lens flare",
    "as two people talk to each other", "through a fisheye lens", "ending on a freeze frame",
    "as a shot reverse shot", "in black and white", "with a dissolve", "as a POV shot",
]
