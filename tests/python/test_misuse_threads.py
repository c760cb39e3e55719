"""Threads through the raw FMI 2.0 ctypes binding (tests/misuse/fmi2.py), on every FMU of
tests/misuse/harness.py's PROFILES: 8 instances on 8 Python threads against the same runs done
serially (bit for bit), two threads calling one instance at once, and a logger that calls back
into its instance. The table of cases is in tests/misuse/README.md.
"""
import ctypes as C
import pathlib
import sys
import threading


sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1] / "misuse"))
import fmi2  # noqa: E402
import harness  # noqa: E402
from cases import (ERROR, errors, f64s, OK, PLANT, recovers, u32s)  # noqa: E402
from cases import ctx  # noqa: E402,F401 (fixtures)


# ---------------------------------------------------------------------------------------------
# Threads: 8 instances on 8 threads (ctypes releases the GIL during foreign calls) give
# bit-identical results to the same runs done serially.

N_THREADS, N_STEPS = 8, 1500
# The shipped Passenger controller is open-loop unstable (an unstable pair with |z| = 1.024;
# the closed loop is stable): driven open loop its forces pass 1e6 N after ~360 samples (one
# fmi2Warning: not in its loop) and overflow after ~1100 (fmi2Discard). The controller's threads
# run stays below both.
N_STEPS_CONTROLLER = 300


def _trajectory(inst, prof, phase):
    assert inst.init() == OK
    names = list(prof.inputs)
    outs = inst.md.names("output", "Real")
    ys = []
    for k in range(N_STEPS if prof is PLANT else N_STEPS_CONTROLLER):
        assert inst.set_real(names, [harness.input_value(prof, n, k + 37 * phase) for n in names]) == OK
        assert inst.step(k * prof.step, prof.step) == OK
        s, y = inst.get_real(outs)
        assert s == OK
        ys.append(y)
    assert inst.terminate() == OK
    return ys


def test_threads_bit_identical_to_serial(ctx):
    serial = []
    for p in range(N_THREADS):
        i = ctx.new()
        serial.append(_trajectory(i, ctx.prof, p))
        i.free()
    insts = [ctx.new(name=f"thread{p}") for p in range(N_THREADS)]
    results = [None] * N_THREADS
    failures = []
    barrier = threading.Barrier(N_THREADS)

    def work(p):
        try:
            barrier.wait()
            results[p] = _trajectory(insts[p], ctx.prof, p)
        except BaseException as e:  # noqa: BLE001 - reported below
            failures.append((p, repr(e)))

    threads = [threading.Thread(target=work, args=(p,)) for p in range(N_THREADS)]
    for t in threads:
        t.start()
    for t in threads:
        t.join(timeout=120)
    assert not failures, failures
    for p in range(N_THREADS):
        assert results[p] == serial[p], f"thread {p} differs from its serial run"
        assert not errors(insts[p].log), insts[p].log_text()
    # different phases give different runs (the comparison is not trivial)
    assert serial[0] != serial[1]
    for i in insts:
        i.free()


def test_concurrent_calls_on_one_instance_are_refused_not_raced(ctx):
    """Two threads calling the same instance at once (forbidden by FMI, done by buggy
    importers): each call either runs or gets fmi2Error from the instance lock; no crash, no
    state change by a refused call, the instance keeps working."""
    i = ctx.ready()
    statuses = [[], []]
    barrier = threading.Barrier(2)

    def hammer(k):
        barrier.wait()
        for n in range(3000):
            if k == 0:
                statuses[k].append(i.set_real([ctx.inp], [1e-3 * (n % 7)]))
            else:
                statuses[k].append(i.get_real([ctx.out, ctx.inp])[0])

    ts = [threading.Thread(target=hammer, args=(k,)) for k in range(2)]
    for t in ts:
        t.start()
    for t in ts:
        t.join(timeout=60)
    flat = statuses[0] + statuses[1]
    assert len(flat) == 6000 and set(flat) <= {OK, ERROR}, set(flat)
    assert i.step(ctx.prof.step, ctx.prof.step) == OK, i.log_text()
    recovers(ctx, i)


def test_reentrant_call_from_the_logger_is_refused(ctx):
    """A logger that calls back into the instance it is logging for gets fmi2Error (the
    instance is locked) instead of a deadlock or a data race."""
    lib, md = ctx.lib, ctx.md
    seen = []
    comp = {}

    @fmi2.LOGGER
    def logger(env, name, status, category, fmt, arg):
        c = comp.get("c")
        if c and not seen:
            seen.append((lib.GetReal(c, u32s(md.vr(ctx.out)), 1, f64s(0)), lib.Reset(c)))

    cb = fmi2.CallbackFunctions()
    cb.logger = logger
    res = ctx.fmu.resource_uri.encode()
    c = lib.Instantiate(b"reentrant", 1, md.guid.encode(), res, C.byref(cb), 0, 0)
    assert c
    comp["c"] = c
    assert lib.DoStep(c, 0.0, ctx.prof.step, 1) == ERROR  # logs: the logger calls back
    comp.clear()
    assert seen == [(ERROR, ERROR)]
    assert lib.Reset(c) == OK
    lib.FreeInstance(c)
