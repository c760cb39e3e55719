/*
 * A minimal native FMI 2.0 co-simulation importer for memory checking (run under valgrind by
 * tests/python/test_memory.py). It loads an FMU's shared library and resolves every function
 * by name (tests/include/fmuload.h), as an importer does, then runs
 *   cycles N : N x (instantiate, setup, enter, exit, 10 steps, terminate, free)
 *   misuse   : a representative subset of the misuse cases of tests/python/test_misuse_*.py
 *              (among them a Model Exchange instance, which refuses fmi2DoStep)
 *   states   : M x (get, size, serialize, deserialize, set, free FMU states)
 *   me       : N/10 x a Model Exchange instance (instantiate, initialize, event iteration,
 *              10 explicit Euler steps through the ME functions with an event in between,
 *              terminate, free), NX continuous states
 *   fmi3     : N/10 x the same co-simulation cycle through the FMI 3.0 functions
 *              (fmi3InstantiateCoSimulation, ..., fmi3DoStep, FMU state, fmi3FreeInstance)
 *              and an FMI 3.0 Model Exchange instance
 * and checks every status. No dependencies beyond libc and libdl.
 *
 * usage: fmu_harness LIB.so GUID IN_VR OUT_VR STEP CYCLES STATE_CYCLES [RESOURCE_URI]
 * environment: FMU_HARNESS_DLCLOSE=1 dlclose the library at the end; FMU_HARNESS_VERBOSE=1
 *   print every log message; FMU_HARNESS_NX=n the number of continuous states (default 0).
 * exit status: 0 all checks passed, 1 a check failed, 2 usage/loading error.
 */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "../include/fmuload.h" /* the library, its FMI 2.0 and FMI 3.0 functions */

/* every FMI 2.0 function (common, Co-Simulation, Model Exchange) and the FMI 3.0 functions the
   fmi3 phase calls */
static Fmi2Functions F;
static Fmi3Functions F3;

static long n_log, n_failed;
static int verbose;

static void logger(fmi2ComponentEnvironment env, fmi2String name, fmi2Status status,
                   fmi2String category, fmi2String message, ...) {
    char buf[4096];
    va_list ap;
    va_start(ap, message);
    vsnprintf(buf, sizeof buf, message, ap);
    va_end(ap);
    (void)env;
    n_log++;
    if (verbose)
        fprintf(stderr, "  log [%d] %s %s: %s\n", (int)status, category, name, buf);
}

static const fmi2CallbackFunctions CB = {logger, calloc, free, NULL, NULL};
static const fmi2CallbackFunctions CB_NOLOG = {NULL, calloc, free, NULL, NULL};

static const char *GUID, *RES;
static fmi2ValueReference VR_IN, VR_OUT;
static double H;

#define CHECK(expr, want)                                                                    \
    do {                                                                                     \
        int got_ = (int)(expr);                                                              \
        if (got_ != (int)(want)) {                                                           \
            fprintf(stderr, "%s:%d: %s returned %d, expected %d\n", __FILE__, __LINE__, #expr, \
                    got_, (int)(want));                                                      \
            n_failed++;                                                                      \
        }                                                                                    \
    } while (0)

static fmi2Component inst(const char *name, const fmi2CallbackFunctions *cb) {
    fmi2Component c = F.Instantiate(name, fmi2CoSimulation, GUID, RES, cb, 0, 0);
    if (!c) {
        fprintf(stderr, "fmi2Instantiate(%s) returned NULL\n", name);
        exit(1);
    }
    return c;
}

static void init(fmi2Component c) {
    CHECK(F.SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), fmi2OK);
    CHECK(F.EnterInitializationMode(c), fmi2OK);
    CHECK(F.ExitInitializationMode(c), fmi2OK);
}

static double run(fmi2Component c, int steps) {
    double y = NAN;
    for (int k = 0; k < steps; k++) {
        double u = 0.01 * sin(7.0 * k * H);
        CHECK(F.SetReal(c, &VR_IN, 1, &u), fmi2OK);
        CHECK(F.DoStep(c, k * H, H, 1), fmi2OK);
    }
    CHECK(F.GetReal(c, &VR_OUT, 1, &y), fmi2OK);
    return y;
}

static void cycles(long n) {
    double first = NAN;
    for (long i = 0; i < n; i++) {
        fmi2Component c = inst("cycle", (i % 2) ? &CB : &CB_NOLOG);
        init(c);
        double y = run(c, 10);
        if (i == 0)
            first = y;
        else if (y != first) {
            fprintf(stderr, "cycle %ld: output %.17g differs from the first cycle's %.17g\n", i,
                    y, first);
            n_failed++;
        }
        CHECK(F.Terminate(c), fmi2OK);
        F.FreeInstance(c);
    }
    fprintf(stderr, "cycles: %ld done\n", n);
}

static void misuse(void) {
    fmi2ValueReference bad = 999999;
    double x = 0, nan = NAN;
    int i = 0;
    fmi2String s = NULL;
    fmi2FMUstate st = NULL;

    /* NULL component */
    CHECK(F.DoStep(NULL, 0, H, 1), fmi2Error);
    CHECK(F.GetReal(NULL, &VR_OUT, 1, &x), fmi2Error);
    CHECK(F.Reset(NULL), fmi2Error);
    F.FreeInstance(NULL);

    /* instantiate */
    if (F.Instantiate("bad", fmi2CoSimulation, "{wrong}", RES, &CB, 0, 0) != NULL) n_failed++;
    /* a Model Exchange instance: created, refuses the co-simulation fmi2DoStep, freed */
    fmi2Component me = F.Instantiate("me", fmi2ModelExchange, GUID, RES, &CB, 0, 0);
    if (me == NULL) {
        fprintf(stderr, "fmi2Instantiate(me, fmi2ModelExchange) returned NULL\n");
        n_failed++;
    } else {
        CHECK(F.DoStep(me, 0, H, 1), fmi2Error);
        F.FreeInstance(me);
    }
    if (F.Instantiate(NULL, fmi2CoSimulation, GUID, RES, &CB, 0, 0) != NULL) n_failed++;
    if (F.Instantiate("x", fmi2CoSimulation, GUID, RES, NULL, 0, 0) != NULL) n_failed++;
    /* a malformed resource location: the plant ignores it, an FMU with resources refuses */
    fmi2Component c = F.Instantiate("debug", fmi2CoSimulation, GUID, "not a uri", &CB, 0, 1);
    if (c) F.FreeInstance(c);

    c = inst("misuse", &CB);
    /* wrong state */
    CHECK(F.DoStep(c, 0, H, 1), fmi2Error);
    CHECK(F.Reset(c), fmi2OK);
    CHECK(F.ExitInitializationMode(c), fmi2Error);
    CHECK(F.Reset(c), fmi2OK);
    init(c);
    CHECK(F.EnterInitializationMode(c), fmi2Error);
    CHECK(F.Reset(c), fmi2OK);
    init(c);
    /* NULL arrays with n > 0, unknown value references, wrong types */
    CHECK(F.GetReal(c, NULL, 2, &x), fmi2Error);
    CHECK(F.Reset(c), fmi2OK);
    init(c);
    CHECK(F.SetReal(c, &VR_IN, 1, NULL), fmi2Error);
    CHECK(F.Reset(c), fmi2OK);
    init(c);
    CHECK(F.GetReal(c, &bad, 1, &x), fmi2Error);
    CHECK(F.GetInteger(c, &VR_OUT, 1, &i), fmi2Error);
    CHECK(F.GetBoolean(c, &bad, 1, &i), fmi2Error);
    CHECK(F.GetString(c, &VR_OUT, 1, &s), fmi2Error);
    CHECK(F.Reset(c), fmi2OK);
    init(c);
    /* non-finite input, bad steps, time gaps */
    CHECK(F.SetReal(c, &VR_IN, 1, &nan), fmi2Error);
    CHECK(F.Reset(c), fmi2OK);
    init(c);
    CHECK(F.DoStep(c, 0, -H, 1), fmi2Error);
    CHECK(F.Reset(c), fmi2OK);
    init(c);
    CHECK(F.DoStep(c, 0, NAN, 1), fmi2Error);
    CHECK(F.Reset(c), fmi2OK);
    init(c);
    CHECK(F.DoStep(c, 5.0, H, 1), fmi2Error);
    CHECK(F.Reset(c), fmi2OK);
    init(c);
    /* unsupported, logging */
    CHECK(F.CancelStep(c), fmi2Error);
    CHECK(F.EnterEventMode(c), fmi2Error);
    CHECK(F.Reset(c), fmi2OK);
    const fmi2String cats[] = {"logNope%s%n", NULL};
    CHECK(F.SetDebugLogging(c, 1, 1, cats), fmi2Error);
    CHECK(F.Reset(c), fmi2OK);
    CHECK(F.SetDebugLogging(c, 1, 2, cats), fmi2Error);
    CHECK(F.Reset(c), fmi2OK);
    CHECK(F.SetDebugLogging(c, 1, 0, NULL), fmi2OK);
    init(c);
    /* FMU state: garbage, truncated, NULL */
    char junk[600];
    for (int k = 0; k < (int)sizeof junk; k++) junk[k] = (char)(k * 7919 % 251);
    CHECK(F.DeSerializeFMUstate(c, junk, sizeof junk, &st), fmi2Error);
    CHECK(F.Reset(c), fmi2OK);
    memcpy(junk, "FMI2CSst", 8);
    CHECK(F.DeSerializeFMUstate(c, junk, sizeof junk, &st), fmi2Error);
    CHECK(F.Reset(c), fmi2OK);
    CHECK(F.DeSerializeFMUstate(c, NULL, 10, &st), fmi2Error);
    CHECK(F.Reset(c), fmi2OK);
    CHECK(F.GetFMUstate(c, NULL), fmi2Error);
    CHECK(F.Reset(c), fmi2OK);
    CHECK(F.SetFMUstate(c, NULL), fmi2Error);
    CHECK(F.Reset(c), fmi2OK);
    init(c);
    CHECK(F.GetFMUstate(c, &st), fmi2OK);
    size_t n = 0;
    CHECK(F.SerializedFMUstateSize(c, st, &n), fmi2OK);
    char *buf = malloc(n);
    CHECK(F.SerializeFMUstate(c, st, buf, n - 1), fmi2Error);
    CHECK(F.Reset(c), fmi2OK);
    CHECK(F.SerializeFMUstate(c, st, buf, n), fmi2OK);
    fmi2FMUstate st2 = NULL;
    CHECK(F.DeSerializeFMUstate(c, buf, n / 2, &st2), fmi2Error);
    if (st2) n_failed++;
    CHECK(F.FreeFMUstate(c, &st), fmi2OK);
    free(buf);
    /* after terminate, after error: the allowed calls work */
    CHECK(F.Reset(c), fmi2OK);
    init(c);
    CHECK(F.Terminate(c), fmi2OK);
    CHECK(F.DoStep(c, 0, H, 1), fmi2Error);
    CHECK(F.GetReal(c, &VR_OUT, 1, &x), fmi2OK);
    /* back to a working run */
    CHECK(F.Reset(c), fmi2OK);
    init(c);
    double y = run(c, 10);
    if (!isfinite(y)) n_failed++;
    F.FreeInstance(c);

    /* freed in the error state, with a NULL logger */
    c = inst("nolog", &CB_NOLOG);
    CHECK(F.DoStep(c, 0, H, 1), fmi2Error);
    F.FreeInstance(c);
    fprintf(stderr, "misuse: done\n");
}

static size_t NX;

/* One Model Exchange instance: initialization, the event iteration, 10 Euler steps of h/10
   through the ME functions with an event after the fifth, terminate, free. */
static void me_cycle(const fmi2CallbackFunctions *cb) {
    fmi2Component c = F.Instantiate("me", fmi2ModelExchange, GUID, RES, cb, 0, 0);
    if (!c) {
        fprintf(stderr, "fmi2Instantiate(me, fmi2ModelExchange) returned NULL\n");
        n_failed++;
        return;
    }
    fmi2EventInfo e;
    double *x = calloc(NX + 1, sizeof(double)), *dx = calloc(NX + 1, sizeof(double));
    double *nom = calloc(NX + 1, sizeof(double));
    CHECK(F.GetNominalsOfContinuousStates(c, nom, NX), fmi2OK);
    init(c);
    CHECK(F.NewDiscreteStates(c, &e), fmi2OK);
    CHECK(F.EnterContinuousTimeMode(c), fmi2OK);
    double dt = H / 10;
    for (int k = 0; k < 10; k++) {
        double u = 0.01 * sin(7.0 * k * dt);
        CHECK(F.SetReal(c, &VR_IN, 1, &u), fmi2OK);
        CHECK(F.SetTime(c, k * dt), fmi2OK);
        CHECK(F.GetContinuousStates(c, x, NX), fmi2OK);
        CHECK(F.GetDerivatives(c, dx, NX), fmi2OK);
        for (size_t i = 0; i < NX; i++)
            x[i] += dt * dx[i];
        CHECK(F.SetContinuousStates(c, x, NX), fmi2OK);
        fmi2Boolean ev = 1, term = 1;
        CHECK(F.CompletedIntegratorStep(c, 1, &ev, &term), fmi2OK);
        if (k == 5) {
            CHECK(F.EnterEventMode(c), fmi2OK);
            CHECK(F.NewDiscreteStates(c, &e), fmi2OK);
            CHECK(F.EnterContinuousTimeMode(c), fmi2OK);
        }
    }
    double y = NAN;
    CHECK(F.GetReal(c, &VR_OUT, 1, &y), fmi2OK);
    if (!isfinite(y)) {
        fprintf(stderr, "ME run: output %g is not finite\n", y);
        n_failed++;
    }
    CHECK(F.DoStep(c, 0, H, 1), fmi2Error);
    CHECK(F.Reset(c), fmi2OK);
    F.FreeInstance(c);
    free(x);
    free(dx);
    free(nom);
}

static void me_cycles(long n) {
    for (long i = 0; i < n; i++)
        me_cycle((i % 2) ? &CB : &CB_NOLOG);
    fprintf(stderr, "me: %ld done\n", n);
}

static void logger3(fmi3InstanceEnvironment env, fmi3Status status, fmi3String category,
                    fmi3String message) {
    (void)env;
    n_log++;
    if (verbose)
        fprintf(stderr, "  log3 [%d] %s: %s\n", (int)status, category, message);
}

/* The resource directory of RES (file:///path/ URI) as FMI 3.0's resourcePath, or NULL. */
static char RES_PATH[4096];
static const char *res_path(void) {
    if (!RES || strncmp(RES, "file://", 7) != 0)
        return NULL;
    snprintf(RES_PATH, sizeof RES_PATH, "%s/", RES + 7);
    return RES_PATH;
}

static void fmi3_cycles(long n) {
    double first = NAN;
    for (long i = 0; i < n; i++) {
        void *c = F3.InstantiateCoSimulation("cs3", GUID, res_path(), 0, 0, 0, 0, NULL, 0, NULL,
                                             (i % 2) ? logger3 : NULL, NULL);
        if (!c) {
            fprintf(stderr, "fmi3InstantiateCoSimulation returned NULL\n");
            n_failed++;
            return;
        }
        CHECK(F3.EnterInitializationMode(c, 0, 0, 0, 0, 0), 0);
        CHECK(F3.ExitInitializationMode(c), 0);
        bool ev, term, early;
        double last = NAN, y = NAN;
        for (int k = 0; k < 10; k++) {
            double u = 0.01 * sin(7.0 * k * H);
            CHECK(F3.SetFloat64(c, &VR_IN, 1, &u, 1), 0);
            CHECK(F3.DoStep(c, k * H, H, 1, &ev, &term, &early, &last), 0);
        }
        CHECK(F3.GetFloat64(c, &VR_OUT, 1, &y, 1), 0);
        if (i == 0)
            first = y;
        else if (y != first) {
            fprintf(stderr, "fmi3 cycle %ld: output %.17g differs from %.17g\n", i, y, first);
            n_failed++;
        }
        void *s = NULL, *s2 = NULL;
        size_t size = 0;
        CHECK(F3.GetFMUState(c, &s), 0);
        CHECK(F3.SerializedFMUStateSize(c, s, &size), 0);
        unsigned char *buf = malloc(size);
        CHECK(F3.SerializeFMUState(c, s, buf, size), 0);
        CHECK(F3.DeserializeFMUState(c, buf, size, &s2), 0);
        CHECK(F3.SetFMUState(c, s2), 0);
        CHECK(F3.FreeFMUState(c, &s), 0);
        CHECK(F3.FreeFMUState(c, &s2), 0);
        free(buf);
        CHECK(F3.Terminate(c), 0);
        CHECK(F3.GetFloat64(c, &VR_OUT, 1, &y, 2), 3); /* nValues != nvr: fmi3Error */
        F3.FreeInstance(c);
        /* Model Exchange */
        void *m = F3.InstantiateModelExchange("me3", GUID, res_path(), 0, 0, NULL, logger3);
        if (!m) {
            fprintf(stderr, "fmi3InstantiateModelExchange returned NULL\n");
            n_failed++;
            return;
        }
        double *x = calloc(NX + 1, sizeof(double)), *dx = calloc(NX + 1, sizeof(double));
        bool need, nom, val, def;
        double next;
        CHECK(F3.EnterInitializationMode(m, 0, 0, 0, 0, 0), 0);
        CHECK(F3.ExitInitializationMode(m), 0);
        CHECK(F3.UpdateDiscreteStates(m, &need, &term, &nom, &val, &def, &next), 0);
        CHECK(F3.EnterContinuousTimeMode(m), 0);
        for (int k = 0; k < 5; k++) {
            CHECK(F3.SetTime(m, k * H / 10), 0);
            CHECK(F3.GetContinuousStates(m, x, NX), 0);
            CHECK(F3.GetContinuousStateDerivatives(m, dx, NX), 0);
            for (size_t j = 0; j < NX; j++)
                x[j] += H / 10 * dx[j];
            CHECK(F3.SetContinuousStates(m, x, NX), 0);
        }
        CHECK(F3.Terminate(m), 0);
        F3.FreeInstance(m);
        free(x);
        free(dx);
    }
    fprintf(stderr, "fmi3: %ld done\n", n);
}

static void states(long m) {
    fmi2Component a = inst("stateA", &CB);
    fmi2Component b = inst("stateB", &CB);
    init(a);
    init(b);
    run(a, 5);
    fmi2FMUstate keep = NULL;
    for (long i = 0; i < m; i++) {
        fmi2FMUstate s = NULL, s2 = NULL;
        size_t n = 0;
        CHECK(F.GetFMUstate(a, &s), fmi2OK);
        CHECK(F.GetFMUstate(a, &s), fmi2OK); /* overwrite in place */
        CHECK(F.SerializedFMUstateSize(a, s, &n), fmi2OK);
        char *buf = malloc(n);
        CHECK(F.SerializeFMUstate(a, s, buf, n), fmi2OK);
        CHECK(F.DeSerializeFMUstate(b, buf, n, &s2), fmi2OK);
        CHECK(F.SetFMUstate(b, s2), fmi2OK);
        if (i % 10 == 0) {
            /* deserialize into an existing state object */
            CHECK(F.DeSerializeFMUstate(b, buf, n, &keep), fmi2OK);
        }
        CHECK(F.FreeFMUstate(a, &s), fmi2OK);
        CHECK(F.FreeFMUstate(b, &s2), fmi2OK);
        free(buf);
    }
    CHECK(F.SetFMUstate(b, keep), fmi2OK);
    CHECK(F.FreeFMUstate(b, &keep), fmi2OK);
    /* b is now where a is: the next step gives the same output on both */
    double ya = NAN, yb = NAN;
    CHECK(F.DoStep(a, 5 * H, H, 1), fmi2OK);
    CHECK(F.DoStep(b, 5 * H, H, 1), fmi2OK);
    CHECK(F.GetReal(a, &VR_OUT, 1, &ya), fmi2OK);
    CHECK(F.GetReal(b, &VR_OUT, 1, &yb), fmi2OK);
    if (ya != yb || !isfinite(ya)) {
        fprintf(stderr, "restored state differs: %.17g vs %.17g\n", ya, yb);
        n_failed++;
    }
    F.FreeInstance(a);
    F.FreeInstance(b);
    fprintf(stderr, "states: %ld done\n", m);
}

int main(int argc, char **argv) {
    if (argc < 8) {
        fprintf(stderr,
                "usage: %s LIB.so GUID IN_VR OUT_VR STEP CYCLES STATE_CYCLES [RESOURCE_URI]\n",
                argv[0]);
        return 2;
    }
    verbose = getenv("FMU_HARNESS_VERBOSE") != NULL;
    FmuLibrary lib;
    if (!fmuload_open(&lib, argv[1]) ||
        !fmuload_fmi2(&lib, &F, FMULOAD_COSIMULATION | FMULOAD_MODEL_EXCHANGE) ||
        !fmuload_fmi3(&lib, &F3, FMULOAD_COSIMULATION | FMULOAD_MODEL_EXCHANGE))
        return 2;
    GUID = argv[2];
    VR_IN = (fmi2ValueReference)strtoul(argv[3], NULL, 10);
    VR_OUT = (fmi2ValueReference)strtoul(argv[4], NULL, 10);
    H = strtod(argv[5], NULL);
    long n_cycles = strtol(argv[6], NULL, 10), n_states = strtol(argv[7], NULL, 10);
    RES = argc > 8 ? argv[8] : NULL;

    NX = getenv("FMU_HARNESS_NX") ? strtoul(getenv("FMU_HARNESS_NX"), NULL, 10) : 0;

    cycles(n_cycles);
    misuse();
    states(n_states);
    me_cycles(n_cycles / 10 + 1);
    fmi3_cycles(n_cycles / 10 + 1);
    /* Unloading is optional: Rust keeps its once-per-process data (the variable table, the
       generated XML) in statics that are never dropped, so after dlclose valgrind reports them
       as "definitely lost" - a constant per load, not per instance (see test_memory.py). */
    if (getenv("FMU_HARNESS_DLCLOSE"))
        fmuload_close(&lib);
    fprintf(stderr, "harness: %ld checks failed, %ld log messages\n", n_failed, n_log);
    return n_failed ? 1 : 0;
}
