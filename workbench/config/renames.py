"""Fields renamed since run keys were first computed, by case section: {old name: today's name}.

One table serves the three places a rename must reach: the schema still reads a section under
its old name (``schema.Pantograph``), a dotted path still resolves under it (``load.current_path``:
``--set``, a study's parameters and overrides), and a run key hashes the case under the old name
(``engine.store.key_form``), so a rename moves no stored run's key. Imports nothing.
"""

# 2026-12-21: pantograph.uplift (the lift force) became lift_force; "uplift" is the wire's rise
RENAMED = {"pantograph": {"uplift": "lift_force"}}


def read_old_names(section: str, data):
    """A section's mapping with its old field names read as today's; ValueError where a mapping
    gives a field under both names."""
    names = RENAMED.get(section, {})
    if not isinstance(data, dict) or not any(old in data for old in names):
        return data
    for old, new in names.items():
        if old in data and new in data:
            raise ValueError(f"{old}: the old name of {new}; give {new} only")
    return {names.get(k, k): v for k, v in data.items()}
