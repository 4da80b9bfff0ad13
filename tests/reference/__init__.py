"""Independent reference implementations used by the physics tests (not part of bhraster)."""
