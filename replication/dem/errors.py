"""The error of a DEM spec with a bad value (shared by the specs and the engines)."""


class SpecError(ValueError):
    """A DEM spec field with a bad value; the message names the field, value and fix."""
