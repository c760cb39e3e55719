"""Second and third masters of the paper's closed loop, to compare with fmpy's Jacobi loop
(suspension_tools.cosim ``run_loop``):

* ``libcosim_run``: the Open Simulation Platform's libcosim (PyPI ``libcosimpy``) loads the
  loop from an OspSystemStructure.xml (tests/cosim/OspSystemStructure.xml) or from an SSP
  archive / .ssd (dist/ClosedLoop.ssp, built by tests/cosim/ssp.py), its fixed-step algorithm
  steps both FMUs at 1 ms, and the road samples are fed each step through libcosim's override
  manipulator (libcosim cannot read arrays).
* ``fmpy_ssp_run``: fmpy 0.3.32's SSP runner ``fmpy.ssp.simulation.simulate_ssp`` on the
  archive.

Record conventions. fmpy's ``run_loop`` row k holds the outputs at t_k (before step k; for
outputs without direct feedthrough, like sensor.a1..4 and head1.az, the two one-sided values
there are equal) and the forces applied over step k. libcosim's observers and fmpy's SSP
runner give the values after step k, i.e. at t_{k+1}: their row k is ``run_loop``'s row k+1.
"""
from __future__ import annotations

import ctypes
import pathlib
import re
import shutil
import tempfile
import zipfile

import numpy as np

HERE = pathlib.Path(__file__).resolve().parent
OSP_CONFIG = HERE / "OspSystemStructure.xml"
DT = 1e-3
NS_PER_S = 1_000_000_000

#: value references (VehiclePassenger / HinfController modelDescription.xml)
PLANT_ZR = [0, 1, 2, 3]
PLANT_REC = {"sensor.a1": 60, "sensor.a2": 61, "sensor.a3": 62, "sensor.a4": 63, "head1.az": 23}
CTL_F = {"F1": 4, "F2": 5, "F3": 6, "F4": 7}
CTL_DESIGN_VR = 8
REC_NAMES = list(PLANT_REC) + list(CTL_F)
DESIGN_VALUE = {"Passenger": 1, "SeatPosition": 2, "VehicleCoG": 3, "Occupants": 4}


def integer_design_copy(controller_fmu, out_dir):
    """A copy of the controller FMU whose modelDescription declares ``design`` as an Integer
    (1..3) instead of an Enumeration: libcosim 0.0.6 drops FMI 2.0 Enumeration variables, so
    this is the only way to choose another design than the default (1 = Passenger) in it. The
    binary is the same (an importer sets enumerations through fmi2SetInteger anyway)."""
    out = pathlib.Path(out_dir) / pathlib.Path(controller_fmu).name
    with zipfile.ZipFile(controller_fmu) as zin, zipfile.ZipFile(out, "w", zipfile.ZIP_DEFLATED) as zout:
        for item in zin.infolist():
            data = zin.read(item.filename)
            if item.filename == "modelDescription.xml":
                s, n = re.subn(r'<Enumeration declaredType="ControllerDesign" start="(\d)"/>',
                               r'<Integer start="\1" min="1" max="3"/>', data.decode())
                assert n == 1, "design variable not found in the controller's modelDescription"
                data = s.encode()
            zout.writestr(item, data)
    return out


def write_osp_config(out_dir, plant_fmu, controller_fmu, design=None):
    """An OspSystemStructure.xml like tests/cosim/OspSystemStructure.xml in ``out_dir`` for the
    given FMUs (absolute paths) and, if ``design`` is given, an Integer initial value of the
    controller's design (needs ``integer_design_copy``)."""
    s = OSP_CONFIG.read_text()
    s = s.replace('source="../../dist/VehiclePassenger.fmu"', f'source="{pathlib.Path(plant_fmu).resolve()}"')
    ctl = f'source="{pathlib.Path(controller_fmu).resolve()}" stepSize="0.001"'
    if design is None:
        s = s.replace('source="../../dist/HinfController.fmu" stepSize="0.001"', ctl)
    else:
        s = s.replace('<Simulator name="controller" source="../../dist/HinfController.fmu" stepSize="0.001"/>',
                      f'<Simulator name="controller" {ctl}>\n      <InitialValues>\n'
                      f'        <InitialValue variable="design"><Integer value="{DESIGN_VALUE[design]}"/></InitialValue>\n'
                      f'      </InitialValues>\n    </Simulator>')
    p = pathlib.Path(out_dir) / "OspSystemStructure.xml"
    p.write_text(s)
    return p


def _libcosim():
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    log_output_level(CosimLogLevel.ERROR)  # silence libcosim's "Enumeration ... ignored" warnings
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimManipulator import CosimManipulator
    from libcosimpy.CosimObserver import CosimObserver
    return CosimExecution, CosimManipulator, CosimObserver


def libcosim_run(config, road, ssp=False, extract_dir=None):
    """Runs len(road) steps of 1 ms in libcosim. ``config``: an OspSystemStructure.xml, or with
    ``ssp=True`` an .ssp archive (its SystemStructure.ssd) or a .ssd file (a variant; an .ssp
    variant is extracted to ``extract_dir`` first when ``config`` is "ARCHIVE.ssp:NAME.ssd").
    Before step k the override manipulator sets plant.zr1..4 = road[k]. Returns (names, y)
    with y[k] the values after step k (sensor.a1..4, head1.az of the plant, F1..4 of the
    controller) and the execution's status."""
    CosimExecution, CosimManipulator, CosimObserver = _libcosim()
    config = str(config)
    if ssp:
        if ":" in config:
            archive, ssd_name = config.split(":", 1)
            d = pathlib.Path(extract_dir or tempfile.mkdtemp(prefix="ssp-"))
            with zipfile.ZipFile(archive) as z:
                z.extractall(d)
            config = str(d / ssd_name)
        ex = CosimExecution.from_ssp_file(config, step_size=int(round(DT * NS_PER_S)))
    else:
        ex = CosimExecution.from_osp_config_file(config)
    plant = ex.slave_index_from_instance_name("plant")
    ctl = ex.slave_index_from_instance_name("controller")
    assert plant is not None and ctl is not None, [s.name for s in ex.slave_infos()]
    man = CosimManipulator.create_override()
    assert ex.add_manipulator(man)
    obs = CosimObserver.create_last_value()
    assert ex.add_observer(obs)

    # the libcosimpy calls, bound once (its methods rebuild ctypes prototypes on every call)
    from libcosimpy._internal import libcosimc
    lib = libcosimc()
    set_real = lib.cosim_manipulator_slave_set_real
    get_real = lib.cosim_observer_slave_get_real
    zr_vr = (ctypes.c_uint32 * 4)(*PLANT_ZR)
    zr_val = (ctypes.c_double * 4)()
    p_vr = (ctypes.c_uint32 * len(PLANT_REC))(*PLANT_REC.values())
    p_val = (ctypes.c_double * len(PLANT_REC))()
    c_vr = (ctypes.c_uint32 * 4)(*CTL_F.values())
    c_val = (ctypes.c_double * 4)()
    man_ptr, obs_ptr = man.ptr(), obs.ptr()
    set_real.argtypes = [ctypes.c_void_p, ctypes.c_int, ctypes.c_void_p, ctypes.c_size_t, ctypes.c_void_p]
    get_real.argtypes = set_real.argtypes
    set_real.restype = get_real.restype = ctypes.c_int
    man_addr = ctypes.cast(man_ptr, ctypes.c_void_p)
    obs_addr = ctypes.cast(obs_ptr, ctypes.c_void_p)

    road = np.asarray(road, dtype=float)
    n = len(road)
    y = np.zeros((n, len(REC_NAMES)))
    zr_view = np.ctypeslib.as_array(zr_val)
    for k in range(n):
        zr_view[:] = road[k]
        if set_real(man_addr, plant, zr_vr, 4, zr_val) != 0:
            raise RuntimeError("libcosim: setting the road override failed")
        if not ex.step():
            raise RuntimeError(f"libcosim: step {k} failed: {ex.status()}")
        if get_real(obs_addr, plant, p_vr, len(PLANT_REC), p_val) != 0 or \
                get_real(obs_addr, ctl, c_vr, 4, c_val) != 0:
            raise RuntimeError("libcosim: reading the observer failed")
        y[k, :len(PLANT_REC)] = p_val
        y[k, len(PLANT_REC):] = c_val
    status = ex.status()
    return REC_NAMES, y, status


def fmpy_ssp_run(ssp_file, n_steps, design="Passenger", road=None, constant_road=None):
    """fmpy 0.3.32's ``simulate_ssp`` on the archive for ``n_steps`` steps of 1 ms.

    fmpy's runner ignores the SSD's ParameterBindings: the design's parameter set is read from
    the archive's resources/DESIGN.ssv and passed as ``parameter_set`` with component-qualified
    names (controller.design, ...). Road: ``constant_road`` (4 values) is applied as start
    values of plant.zr1..4 (inputs, held since no connector drives them); ``road`` (N, 4) needs
    an archive built with system-level road inputs (ssp.build(..., road_inputs=True)) and is
    passed as fmpy's ``input`` functions of time. fmpy then sets system inputs at the start of
    a step but transfers them to the plant only with the connections after the step, so the
    plant sees road[k-1] over step k (0 over step 0). Returns (names, y) with y[k] after step k."""
    from fmpy.ssp.simulation import simulate_ssp
    from fmpy.ssp.ssd import ParameterSet, Parameter, read_ssv

    ps = read_ssv(str(ssp_file), resource=f"resources/{design}.ssv")
    full = ParameterSet(name=ps.name)
    for p in ps.parameters:
        q = Parameter(name=f"controller.{p.name}")
        q.type, q.value = p.type, p.value
        full.parameters.append(q)
    if constant_road is not None:
        for i, v in enumerate(constant_road, 1):
            q = Parameter(name=f"plant.zr{i}")
            q.type, q.value = "Real", repr(float(v))
            full.parameters.append(q)
    inputs = {}
    if road is not None:
        road = np.asarray(road, dtype=float)
        for i in range(4):
            col = road[:, i]
            inputs[f"zr{i + 1}"] = (lambda c: lambda t: float(c[int(round(t / DT))]))(col)
    # stop_time slightly below n_steps*DT so that fmpy's `while time < stop_time` (time += step)
    # runs exactly n_steps steps despite the rounding of the accumulated time
    res = simulate_ssp(str(ssp_file), start_time=0.0, stop_time=(n_steps - 0.5) * DT, step_size=DT,
                       parameter_set=full, input=inputs)
    cols = [f"plant.{n}" for n in PLANT_REC] + [f"controller.{n}" for n in CTL_F]
    y = np.column_stack([res[c] for c in cols])
    assert y.shape[0] == n_steps, y.shape
    return REC_NAMES, y


def rel_error(y, yref):
    """max |y - yref| / max |yref| per column (columns where yref is all zero: absolute)."""
    scale = np.max(np.abs(yref), axis=0)
    err = np.max(np.abs(y - yref), axis=0)
    return np.where(scale > 0, err / np.where(scale > 0, scale, 1.0), err)


def fmpy_reference(plant_fmu, controller_fmu, road, design="Passenger", order="jacobi"):
    """fmpy's Jacobi loop (suspension_tools.cosim run_loop) recording the same columns."""
    from suspension_tools.cosim import run_loop
    names, y = run_loop(str(plant_fmu), str(controller_fmu), road, design, order=order,
                        record=list(PLANT_REC))
    assert names == REC_NAMES, names
    return names, y


def fmpy_loop_libcosim_times(plant_fmu, controller_fmu, road, design="Passenger"):
    """fmpy's Jacobi loop exactly as run_loop, but with libcosim's time arithmetic: integer
    nanoseconds, communication point t_k = k*10^6 ns / 1e9 and step size t_{k+1} - t_k in
    double (which differs from 0.001 in the last bits from k = 8 on). Returns y with
    libcosim_run's rows (values after step k)."""
    from suspension_tools.cosim import Slave
    p = Slave(str(plant_fmu), "plant")
    c = Slave(str(controller_fmu), "controller", {"design": design})
    rec, zr = p.port(list(PLANT_REC)), p.port(["zr1", "zr2", "zr3", "zr4"])
    pf, sens = p.port(["F1", "F2", "F3", "F4"]), p.port(["sensor.a1", "sensor.a2", "sensor.a3", "sensor.a4"])
    ca, cf = c.port(["a1", "a2", "a3", "a4"]), c.port(list(CTL_F))
    y = np.zeros((len(road), len(REC_NAMES)))
    step_ns = int(round(DT * NS_PER_S))
    for k in range(len(road)):
        f, a = cf.get().copy(), sens.get().copy()
        zr.set(road[k])
        pf.set(f)
        ca.set(a)
        t0, t1 = (k * step_ns) / NS_PER_S, ((k + 1) * step_ns) / NS_PER_S
        p.fmu.fmi2DoStep(p.fmu.component, t0, t1 - t0, 1)
        c.fmu.fmi2DoStep(c.fmu.component, t0, t1 - t0, 1)
        y[k, :len(PLANT_REC)] = rec.get()
        y[k, len(PLANT_REC):] = cf.get()
    p.free()
    c.free()
    return y


def cleanup(path):
    shutil.rmtree(path, ignore_errors=True)
