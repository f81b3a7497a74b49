"""The physical ranges every entry point holds a seat test to: the command
line, a plan, a data file and the Python API refuse a value outside them
before any run, naming it (a 1e6 Hz sine or a 5 m stroke is a typo, not a
test, and would run for hours or exhaust memory)."""

FREQUENCY_HZ = (0.01, 1000.0)  # a shaker table's and a vehicle's band, with margin both ways
MAX_AMPLITUDE_PP_M = 1.0  # a seat laboratory's shaker; beyond it the floor input is absurd
# A seat's transmissibility is of order 0.1 to 5; a thousand is no measurement of one.
MAX_TRANSMISSIBILITY = 1000.0
MAX_ACCELERATION = 1000.0  # m/s2, about 100 g: no seat test's floor or seat
MAX_TRAVEL_M = 1.0  # a seat suspension's stroke is a tenth of it
MAX_DURATION_S = 24 * 3600.0  # a record: the ISO 2631 (1985) exposure table ends at 24 h
MIN_DURATION_S = 2.0  # a random record: a PSD needs whole segments after the settling time
MAX_SAMPLE_RATE_HZ = 1e5  # a record's sampling: a hundred times what a seat responds to
# ISO 2631-1's Wk reaches 80 Hz and its band limit sits at 100 Hz: a record sampled below this cannot be assessed
MIN_SAMPLE_RATE_HZ = 250.0
# FMU runs of one command or plan (a sine run per amplitude, frequency and load; a random record per load
# and repeat): beyond it a grid step or a count is a typo (the CLI's --max-runs default)
MAX_RUNS = 5000


def out_of_range(name: str, value: float) -> str | None:
    """Why ``value`` is outside ``name``'s range (None where it is inside)."""
    if name == "frequency_hz":
        low, high = FREQUENCY_HZ
        if not low <= value <= high:
            return f"is outside {low:g} to {high:g} Hz"
    elif name == "amplitude_pp_m":
        if not 0 < value <= MAX_AMPLITUDE_PP_M:
            return f"is outside 0 to {MAX_AMPLITUDE_PP_M:g} m peak to peak"
    elif name == "transmissibility":
        if not 0 < value <= MAX_TRANSMISSIBILITY:
            return f"is outside 0 to {MAX_TRANSMISSIBILITY:g}"
    elif name in ("a_floor", "a_seat"):
        if not abs(value) <= MAX_ACCELERATION:
            return f"is beyond +-{MAX_ACCELERATION:g} m/s2"
    elif name == "travel_m":
        if not abs(value) <= MAX_TRAVEL_M:
            return f"is beyond +-{MAX_TRAVEL_M:g} m"
    return None
