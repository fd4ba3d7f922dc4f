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
