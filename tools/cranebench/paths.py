"""Where the repository is: the package runs from the tree (editable install, tools/setup.sh), so the
tree's config/, tools/vcan-vm/ and build/ are found from this file; CRANE_ROOT overrides that."""
from __future__ import annotations

import os
from pathlib import Path

ROOT = Path(os.environ.get("CRANE_ROOT") or Path(__file__).resolve().parents[2])
CRANE_INI = ROOT / "config" / "crane.ini"
RUNTIME_INI = ROOT / "config" / "runtime.ini"
