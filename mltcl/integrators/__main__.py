"""python -m mltcl.integrators: write the settings table the integrators' SPECs give
(mltcl/integrators/registry.py settings_table) into README.md."""
from mltcl.integrators.registry import README, write_readme

print(("wrote " if write_readme() else "unchanged: ") + str(README))
