/*
 * A tight native master of the paper's closed loop for long and extreme runs
 * (tests/python/test_long_runs.py) and for the sequential masters
 * (tests/python/test_robust_loop.py): it loads the two FMUs' shared libraries (plant and
 * controller) and resolves their FMI 2.0 functions through tests/include/fmuload.h, looks the
 * value references of the exchanged variables up by name in the two model descriptions
 * (plant: zr1..4, F1..4, sensor.a1..4, head1.az; controller: a1..4, F1..4, design,
 * force_limit) and runs the same discrete loop as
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
 *                    PLANT.so PLANT_MD PLANT_GUID CTL.so CTL_MD CTL_GUID CTL_RESOURCE_URI
 *                    DESIGN FORCE_LIMIT ROAD.f64 N OUT.f64 OUT_VRS
 *   PLANT_MD, CTL_MD: the FMUs' modelDescription.xml (FMI 2.0 or 3.0: the value references are
 *   the same); ROAD.f64: N x 4 float64 (row-major); OUT_VRS: comma-separated value references
 *   of the plant outputs to check each step (head1.az among them).
 * prints one line: steps=K status=S failed_call=NAME nonfinite_ok=M seconds=T
 *   after_get_status=C,P after_nonfinite_ok=A order=O warnings=W
 *   (K steps completed; S the first non-OK status, 0 if none; M the number of non-finite
 *   values read after fmi2OK calls, included A — must be 0; after a refused step (Discard or
 *   Error) the controller's forces and the plant's outputs are read once more: C, P the
 *   statuses of these reads (-1 if not done), A the non-finite values they gave with fmi2OK;
 *   O the order run; W the doSteps that returned fmi2Warning: the step was completed and the
 *   loop goes on, e.g. the plant's tyre lift-off or stroke-stop warning).
 * exit status: 0 ran (see the line), 2 usage or loading error (a library, a function, a model
 * description or a variable name that cannot be found; reported on stderr).
 */
#define _POSIX_C_SOURCE 200809L /* clock_gettime */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "../include/fmuload.h" /* the library, its FMI 2.0 and 3.0 functions, value references */

/* The loop calls the FMI 2.0 functions f.Instantiate, f.SetupExperiment, ..., f.DoStep of f:
   the library's own (FMI 2.0), or the adapters below over its FMI 3.0 functions (--fmi3). */
typedef struct {
    Fmi2Functions f;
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

/* ---- FMI 3.0 through the FMI 2.0 function types: one table of fmi3 functions per library
   (P: the plant, C: the controller) and one set of adapters per table */
static Fmi3Functions F3_P, F3_C;

static void logger3(fmi3InstanceEnvironment env, fmi3Status status, fmi3String cat, fmi3String msg) {
    (void)env;
    if (status >= fmi3Discard) fprintf(stderr, "[fmi3 status %d %s] %s\n", (int)status, cat, msg);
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
        return F3_##X.InstantiateCoSimulation(name, guid, res_path(res, W), visible != 0, log != 0, 0, 0, NULL, 0, \
                                              NULL, logger3, NULL);                                               \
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
        fmi3Int64 w[8];                                                                                             \
        for (size_t i = 0; i < n && i < 8; i++) w[i] = v[i];                                                        \
        return (fmi2Status)F3_##X.SetInt64(c, vr, n, w, n);                                                         \
    }                                                                                                               \
    static fmi2Status X##_step(fmi2Component c, fmi2Real t, fmi2Real h, fmi2Boolean np) {                           \
        bool event, term, early;                                                                                    \
        double last;                                                                                                \
        return (fmi2Status)F3_##X.DoStep(c, t, h, np != 0, &event, &term, &early, &last);                           \
    }
FMI3_ADAPTERS(P, 0)
FMI3_ADAPTERS(C, 1)

/* Loads the library at path and fills f->f with its FMI 2.0 functions, or (fmi3) with the
   adapters over its FMI 3.0 functions in t3 (F3_P or F3_C); exits with status 2 on an error. */
static void load(Fmu *f, const char *path, int fmi3, Fmi3Functions *t3) {
    FmuLibrary lib;
    if (!fmuload_open(&lib, path)) exit(2);
    if (!fmi3) {
        if (!fmuload_fmi2(&lib, &f->f, FMULOAD_COSIMULATION)) exit(2);
        return;
    }
    if (!fmuload_fmi3(&lib, t3, FMULOAD_COSIMULATION)) exit(2);
    memset(&f->f, 0, sizeof f->f);
    int plant = t3 == &F3_P;
    f->f.Instantiate = plant ? P_instantiate : C_instantiate;
    f->f.FreeInstance = plant ? P_free : C_free;
    f->f.SetupExperiment = plant ? P_setup : C_setup;
    f->f.EnterInitializationMode = plant ? P_enter : C_enter;
    f->f.ExitInitializationMode = plant ? P_exit : C_exit;
    f->f.Terminate = plant ? P_terminate : C_terminate;
    f->f.GetReal = plant ? P_get : C_get;
    f->f.SetReal = plant ? P_set : C_set;
    f->f.SetInteger = plant ? P_set_int : C_set_int;
    f->f.DoStep = plant ? P_step : C_step;
}

/* The value references of names[0..n) in the model description at path; exits with status 2
   if the file cannot be read or a name is not a variable of it. */
static void lookup(const char *path, const char *const names[], size_t n, fmi2ValueReference vr[]) {
    FmuDescription md;
    if (!fmuload_description(&md, path)) exit(2);
    int ok = fmuload_vrs(&md, names, n, vr);
    fmuload_description_free(&md);
    if (!ok) exit(2);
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
    if (argc != 14) {
        fprintf(stderr, "usage: %s [--fmi3] [--order jacobi|plant-first|controller-first] PLANT.so PLANT_MD "
                        "PLANT_GUID CTL.so CTL_MD CTL_GUID CTL_RES_URI DESIGN FORCE_LIMIT ROAD.f64 N OUT.f64 "
                        "OUT_VRS\n", argv[0]);
        return 2;
    }
    /* the arguments after the options */
    const char *plant_lib = argv[1], *plant_md = argv[2], *plant_guid = argv[3];
    const char *ctl_lib = argv[4], *ctl_md = argv[5], *ctl_guid = argv[6], *ctl_res = argv[7];
    const char *design_arg = argv[8], *limit_arg = argv[9], *road_path = argv[10], *n_arg = argv[11];
    const char *out_path = argv[12];
    char *out_vrs = argv[13];

    /* the value references of the exchanged variables, by name */
    static const char *const PLANT_NAMES[] = {"zr1", "zr2", "zr3", "zr4", "F1", "F2", "F3", "F4",
                                              "sensor.a1", "sensor.a2", "sensor.a3", "sensor.a4", "head1.az"};
    static const char *const CTL_NAMES[] = {"a1", "a2", "a3", "a4", "F1", "F2", "F3", "F4", "design", "force_limit"};
    fmi2ValueReference pv[13], cv[10];
    lookup(plant_md, PLANT_NAMES, 13, pv);
    lookup(ctl_md, CTL_NAMES, 10, cv);
    const fmi2ValueReference *zr_vr = pv, *pf_vr = pv + 4, *sens_vr = pv + 8, head_vr = pv[12];
    const fmi2ValueReference *ca_vr = cv, *cf_vr = cv + 4, design_vr = cv[8], limit_vr = cv[9];

    Fmu p, c;
    load(&p, plant_lib, fmi3, &F3_P);
    load(&c, ctl_lib, fmi3, &F3_C);
    long n = atol(n_arg);
    double *road = malloc(sizeof(double) * 4 * (size_t)n);
    double *out = calloc((size_t)n * 5, sizeof(double));
    FILE *fr = fopen(road_path, "rb");
    if (!road || !out || !fr || fread(road, sizeof(double) * 4, (size_t)n, fr) != (size_t)n) {
        fprintf(stderr, "cannot read %ld road rows from %s\n", n, road_path);
        return 2;
    }
    fclose(fr);
    fmi2ValueReference ovr[512];
    size_t no = 0;
    for (char *tok = strtok(out_vrs, ","); tok && no < 512; tok = strtok(NULL, ",")) ovr[no++] = (fmi2ValueReference)atoi(tok);
    size_t head = no;
    for (size_t i = 0; i < no; i++)
        if (ovr[i] == head_vr) head = i;
    if (head == no) {
        fprintf(stderr, "OUT_VRS must contain %u (head1.az)\n", head_vr);
        return 2;
    }

    p.c = p.f.Instantiate("plant", fmi2CoSimulation, plant_guid, "", &CB, 0, 0);
    c.c = c.f.Instantiate("controller", fmi2CoSimulation, ctl_guid, ctl_res, &CB, 0, 0);
    if (!p.c || !c.c) {
        fprintf(stderr, "fmi2Instantiate returned NULL\n");
        return 2;
    }
    fmi2Integer design = atoi(design_arg);
    fmi2Real limit = atof(limit_arg);
    int good = ok(p.f.SetupExperiment(p.c, 0, 0.0, 0.0, 0, 0.0), "plant setup") &&
               ok(c.f.SetupExperiment(c.c, 0, 0.0, 0.0, 0, 0.0), "controller setup") &&
               ok(c.f.SetInteger(c.c, &design_vr, 1, &design), "set design") &&
               ok(c.f.SetReal(c.c, &limit_vr, 1, &limit), "set force_limit") &&
               ok(p.f.EnterInitializationMode(p.c), "plant enter init") &&
               ok(c.f.EnterInitializationMode(c.c), "controller enter init") &&
               ok(p.f.ExitInitializationMode(p.c), "plant exit init") &&
               ok(c.f.ExitInitializationMode(c.c), "controller exit init");
    const double h = 1e-3;
    double f[4], a[4], y[512];
    struct timespec t0, t1;
    clock_gettime(CLOCK_MONOTONIC, &t0);
    long k = 0;
    for (; good && k < n; k++) {
        const double t = (double)k * h;
        if (order == JACOBI) {
            /* read every output, then set every input, then step every FMU */
            if (!ok(c.f.GetReal(c.c, cf_vr, 4, f), "controller get F") || !ok(p.f.GetReal(p.c, sens_vr, 4, a), "plant get sensor") ||
                !ok(p.f.GetReal(p.c, ovr, no, y), "plant get outputs"))
                break;
            finite_check(f, 4);
            finite_check(a, 4);
            finite_check(y, no);
            out[5 * k] = y[head];
            memcpy(out + 5 * k + 1, f, sizeof f);
            if (!ok(p.f.SetReal(p.c, zr_vr, 4, road + 4 * k), "plant set zr") || !ok(p.f.SetReal(p.c, pf_vr, 4, f), "plant set F") ||
                !ok(c.f.SetReal(c.c, ca_vr, 4, a), "controller set a"))
                break;
            if (!step_ok(p.f.DoStep(p.c, t, h, 1), "plant doStep") || !step_ok(c.f.DoStep(c.c, t, h, 1), "controller doStep")) break;
            continue;
        }
        /* sequential: the plant's outputs at t_k first (head1.az has no direct feedthrough: the
           same before and after the inputs of step k are set) */
        if (!ok(p.f.GetReal(p.c, ovr, no, y), "plant get outputs")) break;
        finite_check(y, no);
        out[5 * k] = y[head];
        if (order == PLANT_FIRST) {
            /* the forces computed at the end of the last step act over this one; the controller
               then steps on the plant's new sensor values */
            if (!ok(c.f.GetReal(c.c, cf_vr, 4, f), "controller get F")) break;
            finite_check(f, 4);
            memcpy(out + 5 * k + 1, f, sizeof f);
            if (!ok(p.f.SetReal(p.c, zr_vr, 4, road + 4 * k), "plant set zr") || !ok(p.f.SetReal(p.c, pf_vr, 4, f), "plant set F") ||
                !step_ok(p.f.DoStep(p.c, t, h, 1), "plant doStep"))
                break;
            if (!ok(p.f.GetReal(p.c, sens_vr, 4, a), "plant get sensor")) break;
            finite_check(a, 4);
            if (!ok(c.f.SetReal(c.c, ca_vr, 4, a), "controller set a") || !step_ok(c.f.DoStep(c.c, t, h, 1), "controller doStep"))
                break;
        } else {
            /* the controller steps first on sensor.a(t_k); its new forces act over [t_k, t_k+1] */
            if (!ok(p.f.GetReal(p.c, sens_vr, 4, a), "plant get sensor")) break;
            finite_check(a, 4);
            if (!ok(c.f.SetReal(c.c, ca_vr, 4, a), "controller set a") || !step_ok(c.f.DoStep(c.c, t, h, 1), "controller doStep") ||
                !ok(c.f.GetReal(c.c, cf_vr, 4, f), "controller get F"))
                break;
            finite_check(f, 4);
            memcpy(out + 5 * k + 1, f, sizeof f);
            if (!ok(p.f.SetReal(p.c, zr_vr, 4, road + 4 * k), "plant set zr") || !ok(p.f.SetReal(p.c, pf_vr, 4, f), "plant set F") ||
                !step_ok(p.f.DoStep(p.c, t, h, 1), "plant doStep"))
                break;
        }
    }
    clock_gettime(CLOCK_MONOTONIC, &t1);
    /* after a refused step: what do the outputs read now? (an fmi2OK read must be finite) */
    int after_c = -1, after_p = -1;
    long after_nonfinite = 0;
    if (status == fmi2Discard || status == fmi2Error) {
        long before = nonfinite;
        after_c = (int)c.f.GetReal(c.c, cf_vr, 4, f);
        if (after_c == fmi2OK) finite_check(f, 4);
        after_p = (int)p.f.GetReal(p.c, ovr, no, y);
        if (after_p == fmi2OK) finite_check(y, no);
        after_nonfinite = nonfinite - before;
    }
    FILE *fo = fopen(out_path, "wb");
    if (!fo || fwrite(out, sizeof(double) * 5, (size_t)k, fo) != (size_t)k) {
        fprintf(stderr, "cannot write %s\n", out_path);
        return 2;
    }
    fclose(fo);
    if (status < fmi2Error) {
        p.f.Terminate(p.c);
        c.f.Terminate(c.c);
    }
    if (status < fmi2Fatal) {
        p.f.FreeInstance(p.c);
        c.f.FreeInstance(c.c);
    }
    printf("steps=%ld status=%d failed_call=%s nonfinite_ok=%ld seconds=%.3f after_get_status=%d,%d "
           "after_nonfinite_ok=%ld order=%s warnings=%ld fmi=%s\n", k, status, failed, nonfinite,
           (double)(t1.tv_sec - t0.tv_sec) + 1e-9 * (double)(t1.tv_nsec - t0.tv_nsec), after_c, after_p,
           after_nonfinite, ORDER_NAME[order], warnings, fmi3 ? "3.0" : "2.0");
    free(road);
    free(out);
    return 0;
}
