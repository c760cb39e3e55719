"""VehiclePassenger.fmu as an importer sees it: fmpy's validation, and a 10 s step-by-step
FMU2Slave run checked against the Rust library's own state-space response."""
import json
import subprocess
import sys

import numpy as np
from fmpy import read_model_description, extract
from fmpy.fmi2 import FMU2Slave


def test_fmpy_validate_finds_no_problems(plant_fmu):
    r = subprocess.run([sys.executable, "-m", "fmpy", "validate", str(plant_fmu)],
                       capture_output=True, text=True)
    assert "No problems found" in r.stdout, r.stdout + r.stderr


def test_model_description_names_and_dependencies(plant_fmu):
    md = read_model_description(str(plant_fmu))
    names = {v.name: v for v in md.modelVariables}
    for n in ["zr1", "F4", "a1", "cog.az", "cog.roll_acc", "seat1.az", "body2.ay", "head1.az",
              "zs3", "zt4", "vcg", "sensor.a1", "Mb", "Kt", "Cf", "seat1.py", "seat2.occupied",
              "passenger1.kp3", "passenger2.Ihp", "method", "rk4_step"]:
        assert n in names, n
    assert names["Mb"].start == "1900.0" or float(names["Mb"].start) == 1900.0
    assert names["a1"].unit == "m/s2" and names["F1"].unit == "N"
    # Outputs depend on inputs (direct feedthrough) and on continuous states (y = Cx + Du)
    deps = {u.variable.name: [d.name for d in u.dependencies] for u in md.outputs}
    inputs = {v.name for v in md.modelVariables if v.causality == "input"}
    states = {v.derivative.name for v in md.modelVariables if v.derivative is not None}
    assert len(states) == 62
    in_deps = {k: [d for d in ds if d in inputs] for k, ds in deps.items()}
    st_deps = {k: [d for d in ds if d in states] for k, ds in deps.items()}
    assert all(d in inputs or d in states for ds in deps.values() for d in ds), deps
    assert in_deps["a1"] == ["F1", "F2", "F3", "F4"]
    assert in_deps["head1.az"] == []
    assert in_deps["zt2"] == ["zr2"]
    assert st_deps["a1"] and st_deps["head1.az"], (st_deps["a1"], st_deps["head1.az"])
    assert st_deps["zt2"] == ["state.zu2"], st_deps["zt2"]
    # the sampled measurements change only at sample instants: no dependencies at all
    assert all(deps[f"sensor.a{i}"] == [] for i in range(1, 5)), [deps[f"sensor.a{i}"] for i in range(1, 5)]
    assert md.coSimulation.canGetAndSetFMUstate and md.coSimulation.providesDirectionalDerivative
    assert md.defaultExperiment.stepSize == "0.001" or float(md.defaultExperiment.stepSize) == 1e-3


def _inputs(n, dt):
    t = np.arange(n) * dt
    u = np.zeros((n, 8))
    for i, (a, f) in enumerate([(0.01, 1.1), (0.007, 2.3), (0.012, 4.9), (0.004, 6.5)]):
        u[:, i] = a * np.sin(2 * np.pi * f * t + i)
    return t, u


def test_fmu2slave_10s_matches_rust_library_response(plant_fmu, vp_simulate, tmp_path):
    dt, n = 1e-3, 10_000
    t, u = _inputs(n, dt)
    (tmp_path / "in.json").write_text(json.dumps({"dt": dt, "u": u.tolist()}))
    subprocess.run([str(vp_simulate), str(tmp_path / "in.json"), str(tmp_path / "out.json")], check=True)
    ref = json.loads((tmp_path / "out.json").read_text())
    names, yref = ref["names"], np.array(ref["y"])

    md = read_model_description(str(plant_fmu))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    unzipdir = extract(str(plant_fmu), unzipdir=str(tmp_path / "fmu"))
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=unzipdir,
                    modelIdentifier=md.coSimulation.modelIdentifier, instanceName="plant")
    fmu.instantiate()
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()
    in_vrs = [vr[f"zr{i}"] for i in range(1, 5)] + [vr[f"F{i}"] for i in range(1, 5)]
    out_vrs = [vr[nm] for nm in names]
    y = np.zeros_like(yref)
    for k in range(n):
        fmu.setReal(in_vrs, list(u[k]))
        fmu.doStep(currentCommunicationPoint=k * dt, communicationStepSize=dt)
        y[k] = fmu.getReal(out_vrs)
    fmu.terminate()
    fmu.freeInstance()

    assert np.all(np.isfinite(y))
    scale = np.max(np.abs(yref), axis=0)
    active = scale > 0
    rel = np.max(np.abs(y - yref), axis=0)[active] / scale[active]
    assert rel.max() < 1e-12, dict(zip(np.array(names)[active][rel > 1e-12], rel[rel > 1e-12]))
    # The road moves the body: the response is not trivially zero.
    assert scale[names.index("head1.az")] > 0.1


def test_pothole_lift_off_flag_and_warning_through_fmpy(plant_fmu, tmp_path):
    """Open loop (no controller): a 6 cm drop of the road under wheel 1 at t = 0.1 s lifts its
    tyre off. fmpy gets fmi2Warning from that one doStep and one logStatusWarning message; the
    Boolean output wheel1.liftoff is true until the wheel is back on the road."""
    import ctypes
    from fmpy.fmi2 import fmi2CallbackFunctions, fmi2CallbackLoggerTYPE, fmi2OK, fmi2Warning

    md = read_model_description(str(plant_fmu))
    var = {v.name: v for v in md.modelVariables}
    assert (var["wheel1.liftoff"].type, var["wheel1.liftoff"].variability) == ("Boolean", "discrete")
    assert (var["wheel1.stroke_stop"].type, var["wheel1.stroke_stop"].variability) == ("Integer", "discrete")
    assert var["stroke_limit_compression"].variability == "tunable"
    assert float(var["stroke_limit_compression"].start) == 0.08
    assert var["wheel1.static_tyre_deflection"].causality == "calculatedParameter"
    deps = {u.variable.name: [d.name for d in u.dependencies] for u in md.outputs}
    assert deps["wheel1.liftoff"] == [] and deps["wheel4.stroke_stop"] == []

    log = []

    # The layer calls the variadic logger with the format "%s" and the message; on x86-64 and
    # AArch64 Linux that one variadic char* arrives like a sixth fixed argument (as in
    # tests/misuse/fmi2.py). fmpy's addLoggerProxy is not used: it keeps one process-wide
    # logger, which would outlive this test's callback.
    @ctypes.CFUNCTYPE(None, ctypes.c_void_p, ctypes.c_char_p, ctypes.c_int, ctypes.c_char_p,
                      ctypes.c_char_p, ctypes.c_char_p)
    def logger(env, name, status, category, fmt, message):
        assert fmt == b"%s"
        log.append((status, category.decode(), message.decode()))

    cb = fmi2CallbackFunctions()
    cb.logger = ctypes.cast(logger, fmi2CallbackLoggerTYPE)
    unzipdir = extract(str(plant_fmu), unzipdir=str(tmp_path / "fmu"))
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=unzipdir,
                    modelIdentifier=md.coSimulation.modelIdentifier, instanceName="plant")
    fmu.instantiate(callbacks=cb)
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()
    vr = {v.name: v.valueReference for v in md.modelVariables}
    delta = fmu.getReal([vr["wheel1.static_tyre_deflection"]])[0]
    assert abs(delta - 0.02057674) < 1e-8, delta
    flags = [vr[f"wheel{i}.liftoff"] for i in range(1, 5)]
    stops = [vr[f"wheel{i}.stroke_stop"] for i in range(1, 5)]
    dt, n = 1e-3, 400
    status, lifted, zt1 = [], [], []
    for k in range(n):
        if k == 100:
            fmu.setReal([vr["zr1"]], [-0.06])
        status.append(fmu.fmi2DoStep(fmu.component, k * dt, dt, 1))
        lifted.append(fmu.getBoolean(flags))
        assert fmu.getInteger(stops) == [0, 0, 0, 0], k
        zt1.append(fmu.getReal([vr["zt1"]])[0])
    fmu.terminate()
    fmu.freeInstance()

    assert [k for k, s in enumerate(status) if s != fmi2OK] == [100]
    assert status[100] == fmi2Warning
    on = [k for k in range(n) if lifted[k][0]]
    assert on[0] == 100 and on == list(range(100, on[-1] + 1)), on
    assert 100 < on[-1] < 200, "back on the road within 0.1 s"
    assert all(zt1[k] < -delta for k in on) and all(zt1[k] >= -delta for k in range(n) if k not in on)
    assert not any(any(f[1:]) for f in lifted), "only wheel 1 lifts off"
    warnings = [m for s, c, m in log if s == fmi2Warning]
    assert len(warnings) == 1, log
    assert [c for s, c, m in log if s == fmi2Warning] == ["logStatusWarning"]
    assert "wheel 1 (front-left) tyre lifted off at t = 0.101000 s" in warnings[0], warnings[0]
