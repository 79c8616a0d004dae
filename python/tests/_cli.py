"""Where the tests find the `csea` binary they compare the package with, and whether they may skip.

The binary is $CSEA_BIN, else `release/csea` under $CARGO_TARGET_DIR (where cargo puts it when
that is set), else target/release/csea of this checkout (built by the README's
`cargo test --release --workspace`). A test that needs it skips where it is missing, unless
$CSEA_REQUIRE_CLI is set (as `.ci/run` sets it): then a comparison that cannot run fails.
"""

import os
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


def _find():
    if os.environ.get("CSEA_BIN"):
        return Path(os.environ["CSEA_BIN"])
    target = os.environ.get("CARGO_TARGET_DIR")
    if target:
        base = Path(target)
        return (base if base.is_absolute() else ROOT / base) / "release" / "csea"
    return ROOT / "target" / "release" / "csea"


CLI = _find()

if os.environ.get("CSEA_REQUIRE_CLI") and not CLI.exists():
    raise RuntimeError(f"CSEA_REQUIRE_CLI is set but there is no csea binary at {CLI}")

needs_cli = pytest.mark.skipif(not CLI.exists(), reason=f"no csea binary at {CLI}")


def cli(*args, check=True):
    return subprocess.run([str(CLI), *map(str, args)], capture_output=True, text=True, check=check)
