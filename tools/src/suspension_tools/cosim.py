"""Step-by-step co-simulation of VehiclePassenger.fmu and HinfController.fmu with fmpy's
FMU2Slave, as a user would write it: the paper's closed loop (section 4)."""
import pathlib
import tempfile

import ctypes

import numpy as np
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave, fmi2Real, fmi2ValueReference

DESIGNS = ["Passenger", "SeatPosition", "VehicleCoG", "Occupants"]
#: The paper's three designs (tests whose expected values were measured on them).
PAPER_DESIGNS = DESIGNS[:3]


def collecting_callbacks(log):
    """fmi2CallbackFunctions whose logger appends (status, category, message) to `log`.

    The layer calls the variadic logger with the format "%s" and the message; on x86-64 and
    AArch64 Linux that one variadic char* arrives like a sixth fixed argument (as in
    tests/misuse/fmi2.py). fmpy's addLoggerProxy is not used: it keeps one process-wide
    logger. Keep the returned object alive as long as the instance."""
    from fmpy.fmi2 import fmi2CallbackFunctions, fmi2CallbackLoggerTYPE

    @ctypes.CFUNCTYPE(None, ctypes.c_void_p, ctypes.c_char_p, ctypes.c_int, ctypes.c_char_p,
                      ctypes.c_char_p, ctypes.c_char_p)
    def logger(env, name, status, category, fmt, message):
        log.append((status, category.decode(), message.decode()))

    cb = fmi2CallbackFunctions()
    cb.logger = ctypes.cast(logger, fmi2CallbackLoggerTYPE)
    cb._keep = logger
    return cb


class Slave:
    """An extracted FMU instance with name-based access."""

    def __init__(self, path, name, params=None, log=None):
        """log: None (fmpy's printing logger) or a list that receives every message as
        (status, category, message), with debug logging on."""
        self.md = read_model_description(str(path))
        self.vr = {v.name: v.valueReference for v in self.md.modelVariables}
        self.var = {v.name: v for v in self.md.modelVariables}
        self.dir = extract(str(path), unzipdir=tempfile.mkdtemp(prefix=name))
        self.fmu = FMU2Slave(guid=self.md.guid, unzipDirectory=self.dir,
                             modelIdentifier=self.md.coSimulation.modelIdentifier, instanceName=name)
        if log is None:
            self.fmu.instantiate()
        else:
            self.callbacks = collecting_callbacks(log)
            self.fmu.instantiate(callbacks=self.callbacks, loggingOn=True)
        self._start(params)

    def restart(self, params=None):
        """fmi2Reset, then the parameters and initialization of a new instance (the instance
        and the loaded library are reused)."""
        self.fmu.reset()
        self._start(params)

    def _start(self, params):
        self.fmu.setupExperiment(startTime=0.0)
        for k, v in (params or {}).items():
            t = self.var[k].type
            if t == "Real":
                self.fmu.setReal([self.vr[k]], [float(v)])
            elif t == "Boolean":
                self.fmu.setBoolean([self.vr[k]], [bool(v)])
            else:
                if t == "Enumeration" and isinstance(v, str):
                    v = [i.name for i in self.md.typeDefinitions if i.name == self.var[k].declaredType.name][0] and \
                        [it.name for it in self.var[k].declaredType.items].index(v) + 1
                self.fmu.setInteger([self.vr[k]], [int(v)])
        self.fmu.enterInitializationMode()
        self.fmu.exitInitializationMode()

    def vrs(self, names):
        return [self.vr[n] for n in names]

    def port(self, names):
        """Preallocated ctypes buffers for fast repeated get/set of `names` (fmpy's own
        fmi2GetReal/fmi2SetReal bindings, without its per-call list conversions)."""
        return Port(self.fmu, self.vrs(names))

    def free(self):
        self.fmu.terminate()
        self.fmu.freeInstance()


class Port:
    def __init__(self, fmu, vrs):
        self.fmu, self.n = fmu, len(vrs)
        self.vr = (fmi2ValueReference * self.n)(*vrs)
        self.buf = (fmi2Real * self.n)()
        self.view = np.ctypeslib.as_array(self.buf)

    def get(self):
        self.fmu.fmi2GetReal(self.fmu.component, self.vr, self.n, self.buf)
        return self.view

    def set(self, values):
        self.view[:] = values
        self.fmu.fmi2SetReal(self.fmu.component, self.vr, self.n, self.buf)


#: The masters run_loop can be: how the plant's and the controller's steps are ordered.
#: "jacobi" and "gauss-seidel" exchange every value before stepping either FMU (the loop the
#: designs were synthesized for: one sample between reading a and the force it commands);
#: "plant-first" steps the plant, hands its new outputs to the controller and steps it, then
#: hands the new forces to the plant; "controller-first" steps the controller on the plant's
#: outputs and hands its new forces to the plant before stepping it. Both sequential orders
#: remove the sample of delay (loop delay 0).
ORDERS = ("jacobi", "gauss-seidel", "plant-first", "controller-first")


def run_loop(plant_fmu, controller_fmu, road, design, dt=1e-3, order="jacobi", record=None,
             plant_params=None, controller_params=None, latency=0, sensor=None,
             controller_log=None, instances=None, plant_log=None):
    """Runs the loop over the road samples (N, 4). Returns (names, array (N, len(names))),
    recorded at each communication point t_k: plant outputs as the mean of their values
    just before and just after the exchange (they jump where they depend directly on the held
    inputs), F the forces applied from t_k. design None: passive car (no controller, F = 0).

    order: one of ORDERS. latency: extra samples between the controller's forces and the
    plant (a rig's transport delay; the loop delay becomes 1 + latency for Jacobi).
    sensor: None or f(k, a) -> a', what the controller reads instead of the plant's
    sensor.a1..4 at step k (bias, drift, a lost sample). controller_log: None or a list that
    receives the controller's log messages (Slave's `log`), plant_log the plant's. instances: None (new instances,
    freed at the end) or a dict that keeps them between calls ("plant", "controller": Slaves
    restarted with fmi2Reset and the new parameters, created on first use, not freed)."""
    if order not in ORDERS:
        raise ValueError(f"order {order!r}: one of {ORDERS}")

    def slave(role, path, params, log=None):
        if instances is None:
            return Slave(path, role, params, log=log)
        if role in instances:
            instances[role].restart(params)
        else:
            instances[role] = Slave(path, role, params, log=log)
        return instances[role]

    plant = slave("plant", plant_fmu, plant_params, log=plant_log)
    ctl = None
    if design is not None:
        params = {"design": design}
        params.update(controller_params or {})
        ctl = slave("controller", controller_fmu, params, log=controller_log)
    names = record or [v.name for v in plant.md.modelVariables if v.causality == "output" and v.type == "Real"]
    rec = plant.port(names)
    zr = plant.port(["zr1", "zr2", "zr3", "zr4"])
    pf = plant.port(["F1", "F2", "F3", "F4"])
    sens = plant.port(["sensor.a1", "sensor.a2", "sensor.a3", "sensor.a4"])
    ca = ctl.port(["a1", "a2", "a3", "a4"]) if ctl else None
    cf = ctl.port(["F1", "F2", "F3", "F4"]) if ctl else None
    n = len(road)
    out = np.zeros((n, len(names) + 4))
    pstep, pc = plant.fmu.fmi2DoStep, plant.fmu.component
    cstep, cc = (ctl.fmu.fmi2DoStep, ctl.fmu.component) if ctl else (None, None)
    corrupt = sensor or (lambda k, a: a)
    pipe = [np.zeros(4) for _ in range(latency)]  # forces on their way to the plant

    def to_plant(f):
        pipe.append(np.array(f, dtype=float))
        return pipe.pop(0)

    for k in range(n):
        t = k * dt
        left = rec.get().copy()  # y(t_k^-): state at t_k, inputs of the step just ended
        if ctl is not None and order == "jacobi":
            # read every output, then set every input, then step every FMU
            f = cf.get().copy()
            a = corrupt(k, sens.get().copy())
            zr.set(road[k])
            pf.set(to_plant(f))
            ca.set(a)
        elif ctl is not None and order == "gauss-seidel":
            # Gauss-Seidel exchange: controller -> plant, then the plant's outputs read after
            # its new inputs are set -> controller
            zr.set(road[k])
            pf.set(to_plant(cf.get()))
            ca.set(corrupt(k, sens.get().copy()))
        elif ctl is not None and order == "controller-first":
            # the controller steps first on a(t_k^-); its new forces act over [t_k, t_k+1]
            ca.set(corrupt(k, sens.get().copy()))
            cstep(cc, t, dt, 1)
            zr.set(road[k])
            pf.set(to_plant(cf.get()))
        elif ctl is not None:
            # plant-first: the forces computed at the end of the last step act over this one
            zr.set(road[k])
            pf.set(to_plant(cf.get()))
        else:
            zr.set(road[k])
        # Outputs with direct feedthrough (body-point accelerations, tire deformations) jump
        # at t_k when the held inputs change; record the mean of the two one-sided values
        # y(t_k^-) and y(t_k^+) (trapezoidal sampling of the piecewise-continuous signal, which
        # ISO 2631 weighting of the samples then treats like the continuous signal).
        out[k, :-4] = 0.5 * (left + rec.get())
        if ctl is not None:
            out[k, -4:] = pf.view
        pstep(pc, t, dt, 1)
        if ctl is not None and order == "plant-first":
            ca.set(corrupt(k + 1, sens.get().copy()))
            cstep(cc, t, dt, 1)
        elif ctl is not None and order in ("jacobi", "gauss-seidel"):
            cstep(cc, t, dt, 1)
    if instances is None:
        plant.free()
        if ctl is not None:
            ctl.free()
    return names + ["F1", "F2", "F3", "F4"], out


def against_analytic(y, stats, fs, discard):
    """RMS force and head-1 Wk RMS of a loop record ``y`` (head1.az first, F1..F4 last) after
    ``discard`` s at sample rate ``fs``, and their relative deviations from the analytic
    ``stats`` (a design record's ``rms_force_n`` and ``weighted_rms``, head-1 at index 3):
    (rms_force, head1, e_force, e_head1)."""
    from .ridecomfort import iso2631
    F = y[int(discard * fs):, -4:]
    rms_force = float(np.sqrt(np.mean(F ** 2)))
    head1 = float(iso2631.weighted_rms(y[:, 0], fs, "Wk", discard=discard))
    return rms_force, head1, rms_force / stats["rms_force_n"] - 1, head1 / stats["weighted_rms"][3] - 1
