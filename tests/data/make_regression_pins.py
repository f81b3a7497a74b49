"""Pin the sweep, random and direct-run outputs of the three thesis drivers, as made at commit b6b5888, before the one-source redesign (issue 9); kept as the record of how tests/data/regression_before_redesign.json was made (it uses the pre-redesign API)."""
import json, math, sys
import numpy as np
import seatfmu
from seatfmu import presets
out = {"sweep": {}, "random": {}}
for seat in ("isri", "sifra"):
    for driver in ("rigid", "one_dof", "two_dof"):
        p = presets.parameters(seat, driver)
        r = seatfmu.sweep(p, [0.025], [0.8, 1.4, 2.6, 5.0], vehicle_frequency_hz=2.6, workers=1, progress=False)
        rows = [{k: v for k, v in row.items() if isinstance(v, (int, float)) and not isinstance(v, bool)} for row in r.rows]
        out["sweep"][f"{seat}/{driver}"] = rows
        rr = seatfmu.random_test(p, "class2", duration=30.0, seed=1)
        m = {k: v for k, v in rr.metrics.items() if isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)}
        psd = {k: [float(x) for x in np.asarray(v)[::50]] for k, v in rr.psd.items()}
        out["random"][f"{seat}/{driver}"] = {"metrics": m, "psd": psd}
json.dump(out, open(sys.argv[1], "w"), indent=1)
# every output of a direct run, sampled, for each driver (body outputs included)
from seatfmu.fmu import SeatFMU
from seatfmu.lab.random_test import floor_input
t, a, slope, _ = floor_input("class2", 8.0, 1000.0, 3, None, "sines", None)
names = tuple(v.name for v in SeatFMU().model_description.modelVariables if v.causality == "output")
out["direct"] = {}
with SeatFMU() as fmu:
    for driver in ("rigid", "one_dof", "two_dof"):
        r = fmu.simulate(t, a, slope, params=presets.parameters("isri", driver), outputs=names)
        out["direct"][driver] = {k: [float(x) for x in v[::400]] for k, v in r.items()}
json.dump(out, open(sys.argv[1], "w"), indent=1)
