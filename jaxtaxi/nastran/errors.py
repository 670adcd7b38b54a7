"""Error type for Nastran input that jaxtaxi cannot or will not use."""


class NastranInputError(ValueError):
    """Invalid, unsupported or inconsistent Nastran input (names the card, field and value)."""
