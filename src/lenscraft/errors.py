"""The exceptions LensCraft raises. The CLI maps ``InputError`` to exit code 2 (usage / bad
input) and any other ``LensCraftError`` to exit code 1. Library code never prints or exits."""


class LensCraftError(Exception):
    """Base class of every error LensCraft raises on purpose."""


class InputError(LensCraftError, ValueError):
    """Bad input from the user: an unknown value, a malformed file, an impossible request.
    The message names what is wrong and, where possible, what would be accepted."""


class MissingDependencyError(LensCraftError, ImportError):
    """An optional dependency (Ray, CLIP weights, bpy, ...) is absent; says how to get it."""
