"""Copy three.js from ``node_modules`` (npm, pinned in the root package.json) into
``viewer/assets/``, where the page builder inlines it. Run after changing the three
version, then commit the assets:

    npm ci && python -m lenscraft.viewer.build_assets

The copies are byte-for-byte except one rewrite: ``build/three.module.js`` imports its
core as ``'./three.core.js'``, a relative URL that cannot resolve from the ``data:`` URL the
page loads it from, so it is rewritten to the bare name ``'three/core'``, which the page's
import map maps to the inlined core. ``three-version.json`` records the version and the
SHA-256 of every source and output file. See docs/viewer.md for why it is done this way.
"""

from __future__ import annotations

import hashlib
import json
import sys
from pathlib import Path

ASSETS = Path(__file__).with_name("assets")
# output name -> (path inside node_modules/three, import-map name the page gives it)
FILES = {
    "three.core.js": ("build/three.core.js", "three/core"),
    "three.module.js": ("build/three.module.js", "three"),
    "OrbitControls.js": ("examples/jsm/controls/OrbitControls.js",
                         "three/addons/controls/OrbitControls.js"),
}
CORE_IMPORT = ("from './three.core.js'", "from 'three/core'")


def build(node_modules: Path, assets: Path = ASSETS) -> dict:
    """Copy (and rewrite) the files; write and return the manifest."""
    three = Path(node_modules) / "three"
    if not (three / "package.json").exists():
        raise SystemExit(f"{three} not found: run `npm ci` at the repository root first")
    version = json.loads((three / "package.json").read_text())["version"]
    assets.mkdir(parents=True, exist_ok=True)
    manifest = {"package": "three", "version": version, "license": "MIT", "files": {}}
    for out_name, (src_rel, import_name) in FILES.items():
        src = (three / src_rel).read_bytes()
        text = src.decode()
        if out_name == "three.module.js":
            if text.count(CORE_IMPORT[0]) != 2:  # one import, one re-export
                raise SystemExit(f"{src_rel}: expected two imports of './three.core.js'")
            text = text.replace(*CORE_IMPORT)
        if "</script" in text.lower():
            raise SystemExit(f"{src_rel} contains '</script', which cannot be inlined as is")
        out = text.encode()
        (assets / out_name).write_bytes(out)
        manifest["files"][out_name] = {
            "source": f"node_modules/three/{src_rel}",
            "import_name": import_name,
            "source_sha256": hashlib.sha256(src).hexdigest(),
            "sha256": hashlib.sha256(out).hexdigest(),
        }
    (assets / "three.LICENSE").write_bytes((three / "LICENSE").read_bytes())
    (assets / "three-version.json").write_text(json.dumps(manifest, indent=2) + "\n")
    return manifest


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    root = Path(argv[0]) if argv else Path(__file__).resolve().parents[3] / "node_modules"
    manifest = build(root)
    sys.stdout.write(f"three {manifest['version']}: {', '.join(manifest['files'])} -> {ASSETS}\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
