/*
 * A tight native master of the paper's closed loop for long and extreme runs
 * (tests/python/test_long_runs.py) and for the sequential masters
 * (tests/python/test_robust_loop.py): it dlopens the two FMUs' shared libraries (plant and
 * controller), resolves the FMI 2.0 functions by name and runs the same discrete loop as
 * suspension_tools.cosim run_loop with the same order of calls at each communication point t_k:
 *   jacobi (default, the designs' loop, loop delay 1):
 *     read controller F(t_k) and plant sensor.a(t_k) and the plant's outputs,
 *     set plant zr = road[k], plant F = F(t_k), controller a = sensor.a(t_k),
 *     doStep(plant), doStep(controller);
 *   plant-first (Gauss-Seidel, loop delay 0):
 *     read the plant's outputs and controller F (computed at the end of the last step),
 *     set plant zr = road[k], plant F, doStep(plant),
 *     read plant sensor.a(t_k+1), set controller a, doStep(controller);
 *   controller-first (Gauss-Seidel, loop delay 0):
 *     read the plant's outputs and plant sensor.a(t_k), set controller a, doStep(controller),
 *     read controller F, set plant zr = road[k], plant F, doStep(plant).
 * It records, per step, head1.az(t_k) and the forces F1..4 applied over step k (run_loop's row
 * k for these columns) as float64 into OUT, and checks every status and that every plant
 * output and force read after an fmi2OK call is finite.
 *
 * With --fmi3 (first option) the same loop runs through the libraries' FMI 3.0 functions
 * (fmi3InstantiateCoSimulation, fmi3EnterInitializationMode, fmi3GetFloat64/fmi3SetFloat64,
 * fmi3SetInt64 for the design, fmi3DoStep, ...; the GUIDs are the instantiationTokens, the
 * resource URI becomes a resource path), through adapters of the FMI 2.0 function types.
 *
 * usage: loop_driver [--fmi3] [--order jacobi|plant-first|controller-first]
 *                    PLANT.so PLANT_GUID CTL.so CTL_GUID CTL_RESOURCE_URI DESIGN FORCE_LIMIT
 *                    ROAD.f64 N OUT.f64 OUT_VRS
 *   ROAD.f64: N x 4 float64 (row-major); OUT_VRS: comma-separated value references of the
 *   plant outputs to check each step.
 * prints one line: steps=K status=S failed_call=NAME nonfinite_ok=M seconds=T
 *   after_get_status=C,P after_nonfinite_ok=A order=O warnings=W
 *   (K steps completed; S the first non-OK status, 0 if none; M the number of non-finite
 *   values read after fmi2OK calls, included A — must be 0; after a refused step (Discard or
 *   Error) the controller's forces and the plant's outputs are read once more: C, P the
 *   statuses of these reads (-1 if not done), A the non-finite values they gave with fmi2OK;
 *   O the order run; W the doSteps that returned fmi2Warning: the step was completed and the
 *   loop goes on, e.g. the plant's tyre lift-off or stroke-stop warning).
 * exit status: 0 ran (see the line), 2 usage or loading error.
 */
#include "../include/dynload.h" /* dlopen/dlsym, or LoadLibrary on Windows */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "../include/fmi2.h" /* FMI 2.0 types and function types */

typedef struct {
    fmi2InstantiateTYPE *Instantiate;
    fmi2FreeInstanceTYPE *FreeInstance;
    fmi2SetupExperimentTYPE *SetupExperiment;
    fmi2EnterInitializationModeTYPE *EnterInitializationMode;
    fmi2ExitInitializationModeTYPE *ExitInitializationMode;
    fmi2TerminateTYPE *Terminate;
    fmi2GetRealTYPE *GetReal;
    fmi2SetRealTYPE *SetReal;
    fmi2SetIntegerTYPE *SetInteger;
    fmi2DoStepTYPE *DoStep;
    fmi2Component c;
} Fmu;

static void logger(fmi2ComponentEnvironment env, fmi2String name, fmi2Status status, fmi2String cat, fmi2String msg, ...) {
    (void)env;
    if (status < fmi2Discard) return;
    char buf[2048];
    va_list ap;
    va_start(ap, msg);
    vsnprintf(buf, sizeof buf, msg, ap);
    va_end(ap);
    fprintf(stderr, "[%s status %d %s] %s\n", name, (int)status, cat, buf);
}
static const fmi2CallbackFunctions CB = {logger, calloc, free, NULL, NULL};

static void *sym(void *lib, const char *name) {
    void *p = dlsym(lib, name);
    if (!p) {
        fprintf(stderr, "missing symbol %s\n", name);
        exit(2);
    }
    return p;
}

/* ---- FMI 3.0 through the FMI 2.0 function types: one table of fmi3 functions per library
   (P: the plant, C: the controller) and one set of adapters per table */
#include "../include/fmi3.h"
typedef struct {
    fmi3InstantiateCoSimulationTYPE *Instantiate;
    fmi3FreeInstanceTYPE *FreeInstance;
    fmi3EnterInitializationModeTYPE *EnterInitializationMode;
    fmi3InstanceTYPE *ExitInitializationMode, *Terminate;
    fmi3GetFloat64TYPE *GetFloat64;
    fmi3SetFloat64TYPE *SetFloat64;
    fmi3SetInt64TYPE *SetInt64;
    fmi3DoStepTYPE *DoStep;
} Fmi3;
static Fmi3 F3_P, F3_C;

static void logger3(void *env, int status, const char *cat, const char *msg) {
    (void)env;
    if (status >= fmi2Discard) fprintf(stderr, "[fmi3 status %d %s] %s\n", status, cat, msg);
}

/* FMI 3.0's resourcePath from an FMI 2.0 resource URI: file:///C:/x -> C:/x/, file:///x -> /x/,
   "" -> NULL (no resources) */
static char RES3[2][4096];
static const char *res_path(const char *uri, int which) {
    if (!uri || strncmp(uri, "file://", 7) != 0) return NULL;
    const char *p = uri + 7;
    if (p[0] == '/' && p[1] && p[2] == ':') p++; /* a drive letter */
    size_t n = strlen(p);
    snprintf(RES3[which], sizeof RES3[which], "%s%s", p, n && p[n - 1] == '/' ? "" : "/");
    return RES3[which];
}

#define FMI3_ADAPTERS(X, W)                                                                                           \
    static fmi2Component X##_instantiate(fmi2String name, fmi2Type type, fmi2String guid, fmi2String res,          \
                                         const fmi2CallbackFunctions *cb, fmi2Boolean visible, fmi2Boolean log) { \
        (void)type;                                                                                                 \
        (void)cb;                                                                                                   \
        return F3_##X.Instantiate(name, guid, res_path(res, W), visible, log, 0, 0, NULL, 0, NULL, logger3, NULL); \
    }                                                                                                               \
    static void X##_free(fmi2Component c) { F3_##X.FreeInstance(c); }                                               \
    static fmi2Status X##_setup(fmi2Component c, fmi2Boolean td, fmi2Real tol, fmi2Real t0, fmi2Boolean sd,       \
                                fmi2Real t1) {                                                                      \
        /* the experiment goes with fmi3EnterInitializationMode (start 0, as the loop sets) */                      \
        (void)c, (void)td, (void)tol, (void)t0, (void)sd, (void)t1;                                                 \
        return fmi2OK;                                                                                              \
    }                                                                                                               \
    static fmi2Status X##_enter(fmi2Component c) {                                                                  \
        return (fmi2Status)F3_##X.EnterInitializationMode(c, 0, 0.0, 0.0, 0, 0.0);                                   \
    }                                                                                                               \
    static fmi2Status X##_exit(fmi2Component c) { return (fmi2Status)F3_##X.ExitInitializationMode(c); }            \
    static fmi2Status X##_terminate(fmi2Component c) { return (fmi2Status)F3_##X.Terminate(c); }                    \
    static fmi2Status X##_get(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Real v[]) {             \
        return (fmi2Status)F3_##X.GetFloat64(c, vr, n, v, n);                                                       \
    }                                                                                                               \
    static fmi2Status X##_set(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Real v[]) {       \
        return (fmi2Status)F3_##X.SetFloat64(c, vr, n, v, n);                                                       \
    }                                                                                                               \
    static fmi2Status X##_set_int(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Integer v[]) { \
        long long w[8];                                                                                             \
        for (size_t i = 0; i < n && i < 8; i++) w[i] = v[i];                                                        \
        return (fmi2Status)F3_##X.SetInt64(c, vr, n, w, n);                                                         \
    }                                                                                                               \
    static fmi2Status X##_step(fmi2Component c, fmi2Real t, fmi2Real h, fmi2Boolean np) {                           \
        bool event, term, early;                                                                                    \
        double last;                                                                                                \
        return (fmi2Status)F3_##X.DoStep(c, t, h, np, &event, &term, &early, &last);                                \
    }
FMI3_ADAPTERS(P, 0)
FMI3_ADAPTERS(C, 1)

static void load(Fmu *f, const char *path, int fmi3, Fmi3 *t3) {
    void *lib = dlopen(path, RTLD_NOW | RTLD_LOCAL);
    if (!lib) {
        fprintf(stderr, "dlopen %s: %s\n", path, dlerror());
        exit(2);
    }
    if (fmi3) {
        *(void **)&t3->Instantiate = sym(lib, "fmi3InstantiateCoSimulation");
        *(void **)&t3->FreeInstance = sym(lib, "fmi3FreeInstance");
        *(void **)&t3->EnterInitializationMode = sym(lib, "fmi3EnterInitializationMode");
        *(void **)&t3->ExitInitializationMode = sym(lib, "fmi3ExitInitializationMode");
        *(void **)&t3->Terminate = sym(lib, "fmi3Terminate");
        *(void **)&t3->GetFloat64 = sym(lib, "fmi3GetFloat64");
        *(void **)&t3->SetFloat64 = sym(lib, "fmi3SetFloat64");
        *(void **)&t3->SetInt64 = sym(lib, "fmi3SetInt64");
        *(void **)&t3->DoStep = sym(lib, "fmi3DoStep");
        int plant = t3 == &F3_P;
        f->Instantiate = plant ? P_instantiate : C_instantiate;
        f->FreeInstance = plant ? P_free : C_free;
        f->SetupExperiment = plant ? P_setup : C_setup;
        f->EnterInitializationMode = plant ? P_enter : C_enter;
        f->ExitInitializationMode = plant ? P_exit : C_exit;
        f->Terminate = plant ? P_terminate : C_terminate;
        f->GetReal = plant ? P_get : C_get;
        f->SetReal = plant ? P_set : C_set;
        f->SetInteger = plant ? P_set_int : C_set_int;
        f->DoStep = plant ? P_step : C_step;
        return;
    }
    *(void **)&f->Instantiate = sym(lib, "fmi2Instantiate");
    *(void **)&f->FreeInstance = sym(lib, "fmi2FreeInstance");
    *(void **)&f->SetupExperiment = sym(lib, "fmi2SetupExperiment");
    *(void **)&f->EnterInitializationMode = sym(lib, "fmi2EnterInitializationMode");
    *(void **)&f->ExitInitializationMode = sym(lib, "fmi2ExitInitializationMode");
    *(void **)&f->Terminate = sym(lib, "fmi2Terminate");
    *(void **)&f->GetReal = sym(lib, "fmi2GetReal");
    *(void **)&f->SetReal = sym(lib, "fmi2SetReal");
    *(void **)&f->SetInteger = sym(lib, "fmi2SetInteger");
    *(void **)&f->DoStep = sym(lib, "fmi2DoStep");
}

static int status = 0;
static const char *failed = "none";
static long nonfinite = 0;

/* records the first non-OK status; returns 1 if the call was fmi2OK */
static int ok(fmi2Status s, const char *what) {
    if (s == fmi2OK) return 1;
    if (!status) {
        status = (int)s;
        failed = what;
    }
    return 0;
}

static long warnings = 0;

/* a doStep: fmi2OK, or fmi2Warning (completed, counted in warnings) */
static int step_ok(fmi2Status s, const char *what) {
    if (s == fmi2Warning) {
        warnings++;
        return 1;
    }
    return ok(s, what);
}

static void finite_check(const double *v, size_t n) {
    for (size_t i = 0; i < n; i++)
        if (!isfinite(v[i])) nonfinite++;
}

enum order { JACOBI, PLANT_FIRST, CONTROLLER_FIRST };
static const char *const ORDER_NAME[] = {"jacobi", "plant-first", "controller-first"};

int main(int argc, char **argv) {
    enum order order = JACOBI;
    int fmi3 = 0;
    if (argc > 1 && strcmp(argv[1], "--fmi3") == 0) {
        fmi3 = 1;
        argv[1] = argv[0];
        argv += 1;
        argc -= 1;
    }
    if (argc > 2 && strcmp(argv[1], "--order") == 0) {
        int found = 0;
        for (int i = 0; i < 3; i++)
            if (strcmp(argv[2], ORDER_NAME[i]) == 0) {
                order = (enum order)i;
                found = 1;
            }
        if (!found) {
            fprintf(stderr, "--order %s: one of jacobi, plant-first, controller-first\n", argv[2]);
            return 2;
        }
        argv[2] = argv[0];
        argv += 2;
        argc -= 2;
    }
    if (argc != 12) {
        fprintf(stderr, "usage: %s [--order jacobi|plant-first|controller-first] PLANT.so PLANT_GUID CTL.so "
                        "CTL_GUID CTL_RES_URI DESIGN FORCE_LIMIT ROAD.f64 N OUT.f64 OUT_VRS\n", argv[0]);
        return 2;
    }
    Fmu p, c;
    load(&p, argv[1], fmi3, &F3_P);
    load(&c, argv[3], fmi3, &F3_C);
    long n = atol(argv[9]);
    double *road = malloc(sizeof(double) * 4 * (size_t)n);
    double *out = calloc((size_t)n * 5, sizeof(double));
    FILE *fr = fopen(argv[8], "rb");
    if (!road || !out || !fr || fread(road, sizeof(double) * 4, (size_t)n, fr) != (size_t)n) {
        fprintf(stderr, "cannot read %ld road rows from %s\n", n, argv[8]);
        return 2;
    }
    fclose(fr);
    fmi2ValueReference ovr[512];
    size_t no = 0;
    for (char *tok = strtok(argv[11], ","); tok && no < 512; tok = strtok(NULL, ",")) ovr[no++] = (fmi2ValueReference)atoi(tok);
    size_t head = no;
    for (size_t i = 0; i < no; i++)
        if (ovr[i] == 23) head = i; /* head1.az */
    if (head == no) {
        fprintf(stderr, "OUT_VRS must contain 23 (head1.az)\n");
        return 2;
    }
    const fmi2ValueReference zr_vr[4] = {0, 1, 2, 3}, pf_vr[4] = {4, 5, 6, 7}, sens_vr[4] = {60, 61, 62, 63};
    const fmi2ValueReference ca_vr[4] = {0, 1, 2, 3}, cf_vr[4] = {4, 5, 6, 7}, design_vr = 8, limit_vr = 10;

    p.c = p.Instantiate("plant", fmi2CoSimulation, argv[2], "", &CB, 0, 0);
    c.c = c.Instantiate("controller", fmi2CoSimulation, argv[4], argv[5], &CB, 0, 0);
    if (!p.c || !c.c) {
        fprintf(stderr, "fmi2Instantiate returned NULL\n");
        return 2;
    }
    fmi2Integer design = atoi(argv[6]);
    fmi2Real limit = atof(argv[7]);
    int good = ok(p.SetupExperiment(p.c, 0, 0.0, 0.0, 0, 0.0), "plant setup") &&
               ok(c.SetupExperiment(c.c, 0, 0.0, 0.0, 0, 0.0), "controller setup") &&
               ok(c.SetInteger(c.c, &design_vr, 1, &design), "set design") &&
               ok(c.SetReal(c.c, &limit_vr, 1, &limit), "set force_limit") &&
               ok(p.EnterInitializationMode(p.c), "plant enter init") &&
               ok(c.EnterInitializationMode(c.c), "controller enter init") &&
               ok(p.ExitInitializationMode(p.c), "plant exit init") &&
               ok(c.ExitInitializationMode(c.c), "controller exit init");
    const double h = 1e-3;
    double f[4], a[4], y[512];
    struct timespec t0, t1;
    clock_gettime(CLOCK_MONOTONIC, &t0);
    long k = 0;
    for (; good && k < n; k++) {
        const double t = (double)k * h;
        if (order == JACOBI) {
            /* read every output, then set every input, then step every FMU */
            if (!ok(c.GetReal(c.c, cf_vr, 4, f), "controller get F") || !ok(p.GetReal(p.c, sens_vr, 4, a), "plant get sensor") ||
                !ok(p.GetReal(p.c, ovr, no, y), "plant get outputs"))
                break;
            finite_check(f, 4);
            finite_check(a, 4);
            finite_check(y, no);
            out[5 * k] = y[head];
            memcpy(out + 5 * k + 1, f, sizeof f);
            if (!ok(p.SetReal(p.c, zr_vr, 4, road + 4 * k), "plant set zr") || !ok(p.SetReal(p.c, pf_vr, 4, f), "plant set F") ||
                !ok(c.SetReal(c.c, ca_vr, 4, a), "controller set a"))
                break;
            if (!step_ok(p.DoStep(p.c, t, h, 1), "plant doStep") || !step_ok(c.DoStep(c.c, t, h, 1), "controller doStep")) break;
            continue;
        }
        /* sequential: the plant's outputs at t_k first (head1.az has no direct feedthrough: the
           same before and after the inputs of step k are set) */
        if (!ok(p.GetReal(p.c, ovr, no, y), "plant get outputs")) break;
        finite_check(y, no);
        out[5 * k] = y[head];
        if (order == PLANT_FIRST) {
            /* the forces computed at the end of the last step act over this one; the controller
               then steps on the plant's new sensor values */
            if (!ok(c.GetReal(c.c, cf_vr, 4, f), "controller get F")) break;
            finite_check(f, 4);
            memcpy(out + 5 * k + 1, f, sizeof f);
            if (!ok(p.SetReal(p.c, zr_vr, 4, road + 4 * k), "plant set zr") || !ok(p.SetReal(p.c, pf_vr, 4, f), "plant set F") ||
                !step_ok(p.DoStep(p.c, t, h, 1), "plant doStep"))
                break;
            if (!ok(p.GetReal(p.c, sens_vr, 4, a), "plant get sensor")) break;
            finite_check(a, 4);
            if (!ok(c.SetReal(c.c, ca_vr, 4, a), "controller set a") || !step_ok(c.DoStep(c.c, t, h, 1), "controller doStep"))
                break;
        } else {
            /* the controller steps first on sensor.a(t_k); its new forces act over [t_k, t_k+1] */
            if (!ok(p.GetReal(p.c, sens_vr, 4, a), "plant get sensor")) break;
            finite_check(a, 4);
            if (!ok(c.SetReal(c.c, ca_vr, 4, a), "controller set a") || !step_ok(c.DoStep(c.c, t, h, 1), "controller doStep") ||
                !ok(c.GetReal(c.c, cf_vr, 4, f), "controller get F"))
                break;
            finite_check(f, 4);
            memcpy(out + 5 * k + 1, f, sizeof f);
            if (!ok(p.SetReal(p.c, zr_vr, 4, road + 4 * k), "plant set zr") || !ok(p.SetReal(p.c, pf_vr, 4, f), "plant set F") ||
                !step_ok(p.DoStep(p.c, t, h, 1), "plant doStep"))
                break;
        }
    }
    clock_gettime(CLOCK_MONOTONIC, &t1);
    /* after a refused step: what do the outputs read now? (an fmi2OK read must be finite) */
    int after_c = -1, after_p = -1;
    long after_nonfinite = 0;
    if (status == fmi2Discard || status == fmi2Error) {
        long before = nonfinite;
        after_c = (int)c.GetReal(c.c, cf_vr, 4, f);
        if (after_c == fmi2OK) finite_check(f, 4);
        after_p = (int)p.GetReal(p.c, ovr, no, y);
        if (after_p == fmi2OK) finite_check(y, no);
        after_nonfinite = nonfinite - before;
    }
    FILE *fo = fopen(argv[10], "wb");
    if (!fo || fwrite(out, sizeof(double) * 5, (size_t)k, fo) != (size_t)k) {
        fprintf(stderr, "cannot write %s\n", argv[10]);
        return 2;
    }
    fclose(fo);
    if (status < fmi2Error) {
        p.Terminate(p.c);
        c.Terminate(c.c);
    }
    if (status < fmi2Fatal) {
        p.FreeInstance(p.c);
        c.FreeInstance(c.c);
    }
    printf("steps=%ld status=%d failed_call=%s nonfinite_ok=%ld seconds=%.3f after_get_status=%d,%d "
           "after_nonfinite_ok=%ld order=%s warnings=%ld fmi=%s\n", k, status, failed, nonfinite,
           (double)(t1.tv_sec - t0.tv_sec) + 1e-9 * (double)(t1.tv_nsec - t0.tv_nsec), after_c, after_p,
           after_nonfinite, ORDER_NAME[order], warnings, fmi3 ? "3.0" : "2.0");
    free(road);
    free(out);
    return 0;
}
