import os
import shutil
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
SCENARIOS = ROOT / "scenarios"


def _binary() -> Path:
    env = os.environ.get("ETHICAL_LAYER_BIN")
    if env:
        return Path(env)
    found = shutil.which("ethical-layer")
    return Path(found) if found else ROOT / "target" / "release" / "ethical-layer"


@pytest.fixture(scope="session")
def cli():
    """Runs the command line (the release binary), returning the completed process."""
    binary = _binary()
    if not binary.exists():
        pytest.fail(f"{binary} not found: build it (cargo build --release) or set ETHICAL_LAYER_BIN")

    def call(*args, input=None, check=True):
        return subprocess.run(
            [str(binary), *map(str, args)],
            input=input,
            capture_output=True,
            text=True,
            check=check,
            cwd=ROOT,
        )

    return call


@pytest.fixture
def scenario_path():
    return lambda name: SCENARIOS / f"{name}.toml"
