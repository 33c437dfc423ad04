"""The wheel holds every Python package of the source tree: pyproject.toml lists packages
explicitly, and a subpackage missing from that list installs without its modules (the
installed ``mltcl`` then fails at import)."""
import pytest

tomllib = pytest.importorskip("tomllib")
from pathlib import Path  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]


def test_every_subpackage_is_listed_in_pyproject():
    listed = set(tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"]["packages"])
    found = {".".join(p.parent.relative_to(ROOT).parts) for p in (ROOT / "mltcl").rglob("__init__.py")}
    assert found - listed == set(), f"add to [tool.setuptools] packages: {sorted(found - listed)}"
