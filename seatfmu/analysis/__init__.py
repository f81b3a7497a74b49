"""Analyses beside the FMU: the equivalent linearisation, the independent
scipy reference model, and the cross-check of one against the FMU."""
