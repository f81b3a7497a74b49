"""Illustrative seated body trees shared by the reference-model and FMU tests."""

from seatfmu import presets

# Illustrative seated bodies (not a published model): m0 the buttocks and
# thighs on the cushion, then pelvis, torso and head in a chain; the branching
# tree hangs the third mass (say the viscera) from the pelvis instead.
CHAIN = {
    "driver": "body_tree", "m0": 12.0, "body_count": 3,
    "body_mass_1": 20.0, "body_parent_1": 0, "body_k_1": 40000.0, "body_c_1": 800.0,
    "body_mass_2": 15.0, "body_parent_2": 1, "body_k_2": 30000.0, "body_c_2": 400.0,
    "body_mass_3": 6.0, "body_parent_3": 2, "body_k_3": 25000.0, "body_c_3": 150.0,
}
BODIES = {
    "chain": CHAIN,
    "branch": {**CHAIN, "body_parent_3": 1},
    "contact": {**CHAIN, "contact_k": 90000.0, "contact_c": 900.0},  # buttock tissue under m0
}


def body_parameters(name, seat="isri", **over):
    return presets.parameters(seat, "rigid", {**BODIES[name], **over})
