"""The FMU in libcosim (libcosimpy), a second, independent importer: the
same held input gives the same outputs as under fmpy, at any step size.
(libcosim's fixed-step algorithm keeps one step size per run; variable
steps within one run are tested through fmpy in test_fmu_physics.py.)"""

import libcosimpy  # noqa: F401  (test extra; a missing importer must fail, not skip)
import numpy as np

from seatfmu import presets


def run_libcosim(fmu_file, a, step_ns, params):
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimManipulator import CosimManipulator
    from libcosimpy.CosimObserver import CosimObserver
    from libcosimpy.CosimSlave import CosimLocalSlave

    log_output_level(CosimLogLevel.WARNING)
    execution = CosimExecution.from_step_size(step_size=step_ns)
    index = execution.add_local_slave(local_slave=CosimLocalSlave(fmu_path=str(fmu_file), instance_name="seat"))
    refs = {(v.name.decode() if isinstance(v.name, bytes) else v.name): v.reference
            for v in execution.slave_variables(index)}
    for name, value in params.items():
        if isinstance(value, float):
            assert execution.real_initial_value(index, refs[name], value), name
        else:  # the coded parameters (driver, damper_mount, ...) are plain Integers
            assert execution.integer_initial_value(index, refs[name], int(value)), name
    manipulator = CosimManipulator.create_override()
    execution.add_manipulator(manipulator=manipulator)
    observer = CosimObserver.create_last_value()
    execution.add_observer(observer=observer)
    out = []
    for value in a:
        manipulator.slave_real_values(index, [refs["a_floor"]], [float(value)])
        execution.step()
        out.append(observer.last_real_values(index, [refs["a_seat"], refs["travel"], refs["F_friction"]]))
    assert execution.status().error_code == 0
    return np.array(out)


def test_libcosim_gives_the_fmpy_outputs(fmu_file, seat):
    params = presets.parameters("isri")
    params.update({"K1A": 5200.0, "FCD": 24.0})  # start values overridden through libcosim
    rng = np.random.default_rng(4)
    a = np.repeat(rng.normal(0, 3.0, 300), 10)  # 3 s, held over 10 ms blocks
    cosim = run_libcosim(fmu_file, a, 1_000_000, params)
    t = np.arange(len(a) + 1) * 1e-3
    ours = seat.simulate(t, a, params=params, outputs=("a_seat", "travel", "F_friction"))
    for j, name in enumerate(("a_seat", "travel", "F_friction")):
        scale = np.abs(ours[name]).max()
        # not bitwise: libcosim counts time in integer nanoseconds
        assert np.abs(cosim[:, j] - ours[name][1:]).max() < 1e-8 * scale, name


def test_libcosim_step_size_does_not_change_the_answer(fmu_file):
    """The same input (held over 10 ms blocks) at 1 ms and 10 ms libcosim
    steps: equal at the shared times within the integrator's tolerance."""
    params = presets.parameters("isri")
    rng = np.random.default_rng(5)
    blocks = rng.normal(0, 4.0, 200)
    fine = run_libcosim(fmu_file, np.repeat(blocks, 10), 1_000_000, params)
    coarse = run_libcosim(fmu_file, blocks, 10_000_000, params)
    for j in range(2):
        scale = np.abs(fine[:, j]).max()
        assert np.abs(fine[9::10, j] - coarse[:, j]).max() < 1e-5 * scale


def test_libcosim_sets_the_driver_and_gets_the_two_dof_result(fmu_file, seat):
    """driver is an Integer, which libcosim sets (it ignored the former
    Enumeration): with the 2-DOF preset's values it gives fmpy's 2-DOF run,
    and differs from the rigid load's."""
    params = presets.parameters("sifra", "two_dof")
    assert params["driver"] == 3
    rng = np.random.default_rng(6)
    a = np.repeat(rng.normal(0, 3.0, 200), 10)
    cosim = run_libcosim(fmu_file, a, 1_000_000, params)
    t = np.arange(len(a) + 1) * 1e-3
    ours = seat.simulate(t, a, params=params, outputs=("a_seat", "travel", "F_friction"))
    rigid = seat.simulate(t, a, params=presets.parameters("sifra"), outputs=("a_seat",))
    scale = np.abs(ours["a_seat"]).max()
    assert np.abs(cosim[:, 0] - ours["a_seat"][1:]).max() < 1e-8 * scale
    assert np.abs(cosim[:, 1] - ours["travel"][1:]).max() < 1e-8 * np.abs(ours["travel"]).max()
    assert np.abs(cosim[:, 0] - rigid["a_seat"][1:]).max() > 1e-2 * scale
