"""``seatfmu params``: every FMU parameter with its unit, value, min, max and
description, from the model description: the names --set, --vary, --free and
a plan's parameters take (seatfmu.fmu.parameters.describe)."""

from __future__ import annotations

from . import options, seat

NAME = "params"
HELP = ("list every FMU parameter: unit, start (or preset) value, min, max, description: the names --set, --vary "
        "and --free take")


def add_arguments(p) -> None:
    options.parameter_set(p)


def run(args) -> int:
    """The value column is the FMU's start value, or the value the given presets and --set make."""
    import shutil
    import textwrap

    from ..fmu.parameters import code_name, describe

    params = seat.params(args)
    given = args.preset != "isri" or args.driver is not None or args.parameters or args.set

    def text(row, key):
        v = row[key]
        if v is None:
            return "-"
        if key in ("value", "start") and "Codes:" in row["description"]:
            return f"{v} ({code_name(row['name'], v)})"
        return f"{v:g}" if isinstance(v, float) else str(v)

    rows = describe(params)
    value = "value" if given else "start"
    heads = {"name": "name", "unit": "unit", value: value, "min": "min", "max": "max"}
    cells = [[text(r, k) if k not in ("name", "unit") else (r[k] or "-") for k in heads] for r in rows]
    widths = [max(len(h), *(len(c[i]) for c in cells)) for i, h in enumerate(heads.values())]
    lead = sum(widths) + 2 * len(widths)
    # the description wrapped in its column; a narrow terminal still gets 40 characters of it
    room = max(40, shutil.get_terminal_size((120, 24)).columns - lead - 1)
    print(f"{len(rows)} parameters of the FMU ({seat.title(args, params)}); set them with --set NAME=VALUE, "
          "in a plan's parameters or in an .ssv file")
    print("  ".join(h.ljust(w) for h, w in zip(heads.values(), widths)) + "  description")
    print("  ".join("-" * w for w in widths) + "  " + "-" * min(room, 11))
    for r, c in zip(rows, cells):
        lines = textwrap.wrap(r["description"], room) or [""]
        print("  ".join(v.ljust(w) if i < 2 else v.rjust(w) for i, (v, w) in enumerate(zip(c, widths)))
              + "  " + lines[0])
        for more in lines[1:]:
            print(" " * lead + more)
    return 0
