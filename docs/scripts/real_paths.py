"""The inspector v2's reading of every real camera path in ``../shared/thirdparty``: the
E.T. samples (as camera paths, without their characters), DataDoP, MotionCtrl and
RealEstate10K, one line each. docs/inspector.md "Real paths" quotes it.

    python docs/scripts/real_paths.py [THIRDPARTY] [--set NAME=VALUE ...]

``--set`` changes a constant of ``lenscraft.inspect.segments`` for the run (e.g.
``--set RHO_FREE=0.03``), so a change can be diffed against the listing without it.
Per path: the folder, the file, the pivot (subject, convergence, ahead) and the segments as
``names first-last``; a hold's drift where it turns half a degree or more.
"""
import sys
import warnings
from pathlib import Path

from lenscraft.formats import import_file
from lenscraft.inspect import inspect_trajectory
from lenscraft.inspect import segments as S


def paths(root: Path):
    """(source label, path, import options) of every real path, in a fixed order."""
    et = root / "et"
    for traj in sorted((et / "traj").glob("*.txt")):
        yield "et", traj, {"fmt": "kitti", "intrinsics": et / "intrinsics" / f"{traj.stem}.npy"}
    for p in sorted((root / "datadop").glob("*transforms*.json")):
        yield "datadop", p, {}
    for folder, label in (("basic", "motionctrl"), ("realestate10k", "motionctrl-re10k")):
        for p in sorted((root / "motionctrl" / folder).glob("*.json")):
            yield label, p, {}
    for p in sorted((root / "realestate10k").glob("*.txt")):
        yield "re10k", p, {"fmt": "re10k"}


def _usage(message: str) -> None:
    print(message, file=sys.stderr)
    raise SystemExit(2)


def main(argv: list[str]) -> None:
    root = Path("../shared/thirdparty")
    args = list(argv)
    while "--set" in args:
        i = args.index("--set")
        spec = args[i + 1] if i + 1 < len(args) else ""
        name, _, value = spec.partition("=")
        if not value or not hasattr(S, name):
            _usage(f"--set: expected NAME=VALUE with NAME a constant of "
                   f"lenscraft.inspect.segments, got {spec!r}")
        try:
            setattr(S, name, type(getattr(S, name))(float(value)))
        except ValueError:
            _usage(f"--set {name}: expected a number, got {value!r}")
        del args[i:i + 2]
    if args:
        root = Path(args[0])
    if not root.is_dir():
        _usage(f"THIRDPARTY: no folder {root} (run from the project root, or name the folder)")
    for label, path, opts in paths(root):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # the importers' notes (up axis, focal length)
            traj = import_file(path, **opts)
        v2 = inspect_trajectory(traj).v2
        segs = []
        for seg in v2["segments"]:
            drift = seg.get("drift_deg", 0.0)
            segs.append(f"{'+'.join(seg['names'])} {seg['first']}-{seg['last']}"
                        + (f" (drift {drift:g} deg)" if drift >= 0.5 else ""))
        print(f"{label:16s} {path.stem[:34]:34s} {v2['pivot']:11s} {' | '.join(segs)}")


if __name__ == "__main__":
    main(sys.argv[1:])
