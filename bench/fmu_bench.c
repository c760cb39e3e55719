/*
 * Native benchmark harness for VehiclePassenger.fmu and HinfController.fmu.
 *
 * Like an importer it loads the extracted FMU shared libraries and resolves the FMI 2.0
 * functions by name (tests/include/fmuload.h, shared with tests/native/fmu_harness.c). It measures, in one process:
 *   - ns per fmi2DoStep of the plant (exact ZOH / rk4, 1..4 occupied seats) and of the
 *     controller (each design), ns per fmi2SetReal / fmi2GetReal of the exchanged variables;
 *   - the bare arithmetic of those steps (dense matrix-vector products of the same sizes as
 *     plain C loops, no BLAS), so that FMU/bare ratios come from the same run;
 *   - heap calls per FMI call: malloc/calloc/realloc/posix_memalign/aligned_alloc/memalign/free
 *     are defined here and forward to glibc's __libc_* entry points; the executable is linked
 *     with -rdynamic so the dlopened libraries bind to these definitions;
 *   - the Jacobi closed loop plant + controller (real-time factor at 1 ms steps).
 * Timing: clock_gettime(CLOCK_MONOTONIC) around chunks of CHUNK calls (inputs are changed
 * between chunks, outside the timed region, so the states stay excited and never decay into
 * subnormal numbers); one warm-up repetition; REPS repetitions; median and min per call.
 * Output: one JSON document on stdout (bench/run.py collects it).
 *
 * usage: fmu_bench KEY=VALUE...   (run.py passes all of them)
 *   plant_so= plant_guid= plant_in=vr,.. (zr1..4,F1..4) plant_out=vr,.. (sensor.a1..4)
 *   plant_seats=vr,.. (seat1..4.occupied) plant_method=vr plant_rk4=vr
 *   ctl_so= ctl_guid= ctl_res=file:///.../resources ctl_in=vr,.. ctl_out=vr,.. ctl_design=vr
 *   n_designs=3 reps=10 max_steps=100000 target_s=0.12 only=plant,ctl,bare,loop,alloc
 */
#define _GNU_SOURCE
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

/* ---------------- heap-call counting (interposition) ---------------- */
extern void *__libc_malloc(size_t);
extern void *__libc_calloc(size_t, size_t);
extern void *__libc_realloc(void *, size_t);
extern void *__libc_memalign(size_t, size_t);
extern void __libc_free(void *);

static volatile long n_alloc, n_free;

void *malloc(size_t n) {
    n_alloc++;
    return __libc_malloc(n);
}
void *calloc(size_t a, size_t b) {
    n_alloc++;
    return __libc_calloc(a, b);
}
void *realloc(void *p, size_t n) {
    n_alloc++;
    return __libc_realloc(p, n);
}
void free(void *p) {
    if (p) n_free++;
    __libc_free(p);
}
int posix_memalign(void **pp, size_t al, size_t n) {
    n_alloc++;
    void *p = __libc_memalign(al, n);
    if (!p) return ENOMEM;
    *pp = p;
    return 0;
}
void *aligned_alloc(size_t al, size_t n) {
    n_alloc++;
    return __libc_memalign(al, n);
}
void *memalign(size_t al, size_t n) {
    n_alloc++;
    return __libc_memalign(al, n);
}

/* ---------------- FMI 2.0 ---------------- */
#include "../tests/include/fmuload.h" /* the library and its FMI 2.0 functions */

typedef Fmi2Functions Api;

static Api P, C; /* plant, controller */
static int n_log_errors;
static int last_states = -1; /* parsed from the plant's "initialized: N states" message */

static void logger(fmi2ComponentEnvironment env, fmi2String name, fmi2Status status,
                   fmi2String category, fmi2String message, ...) {
    char buf[2048];
    va_list ap;
    va_start(ap, message);
    vsnprintf(buf, sizeof buf, message, ap);
    va_end(ap);
    (void)env;
    const char *s = strstr(buf, "initialized: ");
    if (s) sscanf(s, "initialized: %d states", &last_states);
    if (status >= fmi2Discard) {
        n_log_errors++;
        fprintf(stderr, "log [%d] %s %s: %s\n", (int)status, category, name, buf);
    }
}
static const fmi2CallbackFunctions CB = {logger, calloc, free, NULL, NULL};

static void die(const char *fmt, ...) {
    va_list ap;
    va_start(ap, fmt);
    vfprintf(stderr, fmt, ap);
    va_end(ap);
    fputc('\n', stderr);
    exit(2);
}

static void check(fmi2Status s, const char *what) {
    if (s != fmi2OK) die("%s returned status %d", what, (int)s);
}

/* the FMI 2.0 co-simulation functions of the library so (a missing one is reported) */
static void load(Api *a, const char *so) {
    FmuLibrary lib;
    if (!fmuload_open(&lib, so) || !fmuload_fmi2(&lib, a, FMULOAD_COSIMULATION)) die("cannot use %s", so);
}

/* ---------------- arguments ---------------- */
static int g_argc;
static char **g_argv;
static const char *arg(const char *key, const char *def) {
    size_t k = strlen(key);
    for (int i = 1; i < g_argc; i++)
        if (!strncmp(g_argv[i], key, k) && g_argv[i][k] == '=') return g_argv[i] + k + 1;
    if (!def) die("missing argument %s=", key);
    return def;
}
static int vrs(const char *key, fmi2ValueReference *out, int max) {
    const char *s = arg(key, NULL);
    int n = 0;
    while (*s && n < max) {
        char *e;
        out[n++] = (fmi2ValueReference)strtoul(s, &e, 10);
        s = *e == ',' ? e + 1 : e;
    }
    return n;
}
static int want(const char *what) {
    const char *o = arg("only", "plant,ctl,bare,loop,alloc");
    return strstr(o, what) != NULL;
}

/* ---------------- timing ---------------- */
static double now_ns(void) {
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec * 1e9 + ts.tv_nsec;
}

#define CHUNK 1000
#define MAXREPS 64
static int REPS = 10;
static long MAX_STEPS = 100000, MIN_STEPS = 4000;
static double TARGET_S = 0.12;

typedef struct {
    double median, min, max;
    long steps, reps;
    double allocs_per_call, frees_per_call;
    long calls_total; /* including calibration and warm-up (for per-call callgrind costs) */
} Stat;

static int cmpd(const void *a, const void *b) {
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* A benchmark: `prepare(ctx, chunk)` runs untimed between chunks (new inputs), `op(ctx, k)`
   is the timed call. */
typedef void (*PrepFn)(void *, long);
typedef void (*OpFn)(void *, long);

static double run_chunks(void *ctx, PrepFn prep, OpFn op, long steps, long *k0) {
    double total = 0;
    long k = *k0;
    for (long done = 0; done < steps; done += CHUNK) {
        if (prep) prep(ctx, k / CHUNK);
        double t0 = now_ns();
        for (long i = 0; i < CHUNK; i++) op(ctx, k++);
        total += now_ns() - t0;
    }
    *k0 = k;
    return total / steps;
}

static Stat measure(void *ctx, PrepFn prep, OpFn op, long *k) {
    Stat s = {0};
    long kstart = *k;
    /* calibrate: steps per repetition for ~TARGET_S, within [MIN_STEPS, MAX_STEPS] */
    double t1 = run_chunks(ctx, prep, op, 2 * CHUNK, k);
    long steps = (long)(TARGET_S * 1e9 / t1);
    if (steps > MAX_STEPS) steps = MAX_STEPS;
    if (steps < MIN_STEPS) steps = MIN_STEPS;
    steps = (steps + CHUNK - 1) / CHUNK * CHUNK;
    run_chunks(ctx, prep, op, steps / 2 > CHUNK ? steps / 2 : CHUNK, k); /* warm-up */
    double v[MAXREPS];
    long a0 = n_alloc, f0 = n_free;
    for (int r = 0; r < REPS; r++) v[r] = run_chunks(ctx, prep, op, steps, k);
    long na = n_alloc - a0, nf = n_free - f0;
    qsort(v, REPS, sizeof v[0], cmpd);
    s.median = REPS % 2 ? v[REPS / 2] : 0.5 * (v[REPS / 2 - 1] + v[REPS / 2]);
    s.min = v[0];
    s.max = v[REPS - 1];
    s.steps = steps;
    s.reps = REPS;
    /* heap calls over all timed calls; the prep functions make no heap calls themselves
       but call fmi2SetReal, which is counted separately and found to be allocation-free */
    s.allocs_per_call = (double)na / ((double)steps * REPS);
    s.frees_per_call = (double)nf / ((double)steps * REPS);
    s.calls_total = *k - kstart;
    return s;
}

static int first_entry = 1;
static void emit(const char *group, const char *name, const char *extra, Stat s) {
    printf("%s\n    {\"group\": \"%s\", \"name\": \"%s\", %s%s\"median_ns\": %.3f, \"min_ns\": %.3f, "
           "\"max_ns\": %.3f, \"steps_per_rep\": %ld, \"reps\": %ld, \"allocs_per_call\": %.6g, "
           "\"frees_per_call\": %.6g, \"calls_total\": %ld}",
           first_entry ? "" : ",", group, name, extra ? extra : "", extra && *extra ? ", " : "",
           s.median, s.min, s.max, s.steps, s.reps, s.allocs_per_call, s.frees_per_call,
           s.calls_total);
    first_entry = 0;
    fflush(stdout);
    fprintf(stderr, "  %-6s %-40s median %10.1f ns  min %10.1f ns  allocs/call %.3g\n", group, name,
            s.median, s.min, s.allocs_per_call);
}

/* ---------------- inputs ---------------- */
/* road [m] and force [N] inputs, smooth and bounded, different per channel */
static double road(long k, int i) { return 0.01 * sin(0.0063 * k + 1.3 * i) + 0.002 * sin(0.11 * k + i); }
static double force(long k, int i) { return 200.0 * sin(0.0041 * k + 0.7 * i) + 50.0 * cos(0.07 * k + i); }
static double accel(long k, int i) { return 1.5 * sin(0.0057 * k + 0.9 * i) + 0.3 * sin(0.13 * k + i); }
/* the closed loop reads its road from a table (no libm call inside the timed loop step) */
#define ROAD_N 4096
static double ROAD[ROAD_N][4];
static void road_table(void) {
    for (int k = 0; k < ROAD_N; k++)
        for (int i = 0; i < 4; i++) ROAD[k][i] = road(k, i);
}

/* ---------------- FMU instances ---------------- */
static const char *PG, *PSO, *CG, *CSO, *CRES;
static fmi2ValueReference P_IN[8], P_OUT[4], P_SEAT[4], P_METHOD, P_RK4, C_IN[4], C_OUT[4], C_DES;
static const double H = 1e-3;

typedef struct {
    fmi2Component c;
    double t;
    double in[8], out[4];
    double tab[64][8]; /* input values cycled through by the set benchmarks */
    int n_states;
    int design; /* controller */
} Fmu;

static Fmu plant_new(int method, double rk4_step, int seats) {
    Fmu f = {0};
    long a0 = n_alloc;
    f.c = P.Instantiate("plant", fmi2CoSimulation, PG, NULL, &CB, 0, 0);
    if (!f.c) die("plant fmi2Instantiate returned NULL");
    if (a0 == n_alloc) die("heap interposition not effective: fmi2Instantiate made no counted malloc");
    check(P.SetupExperiment(f.c, 0, 0.0, 0.0, 0, 0.0), "plant fmi2SetupExperiment");
    int m = method;
    check(P.SetInteger(f.c, &P_METHOD, 1, &m), "plant set method");
    if (method == 2) check(P.SetReal(f.c, &P_RK4, 1, &rk4_step), "plant set rk4_step");
    fmi2Boolean occ[4];
    for (int i = 0; i < 4; i++) occ[i] = i < seats;
    check(P.SetBoolean(f.c, P_SEAT, 4, occ), "plant set seatk.occupied");
    check(P.EnterInitializationMode(f.c), "plant fmi2EnterInitializationMode");
    last_states = -1;
    check(P.ExitInitializationMode(f.c), "plant fmi2ExitInitializationMode");
    /* the info message is only sent with loggingOn; otherwise n = 14 + 12 passengers */
    f.n_states = last_states > 0 ? last_states : 14 + 12 * seats;
    for (int j = 0; j < 64; j++)
        for (int i = 0; i < 8; i++) f.tab[j][i] = i < 4 ? road(j * 37, i) : force(j * 37, i - 4);
    /* one step so that every lazily built cache (the ZOH discretization for h) exists */
    check(P.DoStep(f.c, f.t, H, 1), "plant fmi2DoStep");
    f.t += H;
    return f;
}

static void ctl_init(Fmu *f) {
    check(C.SetupExperiment(f->c, 0, 0.0, 0.0, 0, 0.0), "controller fmi2SetupExperiment");
    check(C.SetInteger(f->c, &C_DES, 1, &f->design), "controller set design");
    check(C.EnterInitializationMode(f->c), "controller fmi2EnterInitializationMode");
    check(C.ExitInitializationMode(f->c), "controller fmi2ExitInitializationMode");
}

static Fmu ctl_new(int design) {
    Fmu f = {0};
    f.design = design;
    f.c = C.Instantiate("controller", fmi2CoSimulation, CG, CRES, &CB, 0, 0);
    if (!f.c) die("controller fmi2Instantiate returned NULL");
    ctl_init(&f);
    for (int j = 0; j < 64; j++)
        for (int i = 0; i < 4; i++) f.tab[j][i] = accel(j * 37, i);
    check(C.DoStep(f.c, f.t, H, 1), "controller fmi2DoStep");
    f.t += H;
    return f;
}

static void free_fmu(Api *a, Fmu *f) {
    a->Terminate(f->c);
    a->FreeInstance(f->c);
}

/* plant ops */
static void p_prep(void *x, long j) {
    Fmu *f = x;
    for (int i = 0; i < 8; i++) f->in[i] = i < 4 ? road(j * 97, i) : force(j * 97, i - 4);
    check(P.SetReal(f->c, P_IN, 8, f->in), "plant fmi2SetReal");
}
static void p_step(void *x, long k) {
    Fmu *f = x;
    (void)k;
    if (P.DoStep(f->c, f->t, H, 1) != fmi2OK) die("plant fmi2DoStep failed at t=%g", f->t);
    f->t += H;
}
static void p_set(void *x, long k) {
    Fmu *f = x;
    if (P.SetReal(f->c, P_IN, 8, f->tab[k & 63]) != fmi2OK) die("plant fmi2SetReal failed");
}
static void p_get(void *x, long k) {
    Fmu *f = x;
    (void)k;
    if (P.GetReal(f->c, P_OUT, 4, f->out) != fmi2OK) die("plant fmi2GetReal failed");
}
/* controller ops */
static void c_prep(void *x, long j) {
    Fmu *f = x;
    /* The Passenger controller is open-loop unstable (|z| = 1.88, see the designs' record
       controller_pole_bound): driven alone its state overflows after ~1100 samples. So each
       chunk starts from the zero state (fmi2Reset + initialization, untimed; its heap calls
       are not counted, so allocs/step stays the count of the timed doSteps). */
    long a0 = n_alloc, f0 = n_free;
    check(C.Reset(f->c), "controller fmi2Reset");
    ctl_init(f);
    f->t = 0.0;
    n_alloc = a0;
    n_free = f0;
    for (int i = 0; i < 4; i++) f->in[i] = accel(j * 97, i);
    check(C.SetReal(f->c, C_IN, 4, f->in), "controller fmi2SetReal");
}
static void c_step(void *x, long k) {
    Fmu *f = x;
    (void)k;
    if (C.DoStep(f->c, f->t, H, 1) != fmi2OK) die("controller fmi2DoStep failed at t=%g", f->t);
    f->t += H;
}
static void c_set(void *x, long k) {
    Fmu *f = x;
    if (C.SetReal(f->c, C_IN, 4, f->tab[k & 63]) != fmi2OK) die("controller fmi2SetReal failed");
}
static void c_get(void *x, long k) {
    Fmu *f = x;
    (void)k;
    if (C.GetReal(f->c, C_OUT, 4, f->out) != fmi2OK) die("controller fmi2GetReal failed");
}

/* closed loop, Jacobi exchange */
typedef struct {
    Fmu *p, *c;
    double t;
    double a[4], F[4], pin[8];
} Loop;
static void loop_step(void *x, long k) {
    Loop *l = x;
    if (P.GetReal(l->p->c, P_OUT, 4, l->a) != fmi2OK) die("loop: plant get");
    if (C.GetReal(l->c->c, C_OUT, 4, l->F) != fmi2OK) die("loop: controller get");
    for (int i = 0; i < 4; i++) {
        l->pin[i] = ROAD[k & (ROAD_N - 1)][i];
        l->pin[4 + i] = l->F[i];
    }
    if (P.SetReal(l->p->c, P_IN, 8, l->pin) != fmi2OK) die("loop: plant set");
    if (C.SetReal(l->c->c, C_IN, 4, l->a) != fmi2OK) die("loop: controller set");
    if (P.DoStep(l->p->c, l->t, H, 1) != fmi2OK) die("loop: plant step at t=%g", l->t);
    if (C.DoStep(l->c->c, l->t, H, 1) != fmi2OK) die("loop: controller step at t=%g", l->t);
    l->t += H;
}

/* ---------------- bare arithmetic ---------------- */
/* the kernels of bare_kernels.c, one set per compiler-flag variant */
typedef void (*MvFn)(int, int, const double *, const double *, double *, int);
#define DECL(sfx)                                                                            \
    void mv_dot##sfx(int, int, const double *restrict, const double *restrict,             \
                     double *restrict, int);                                                \
    void mv_axpy##sfx(int, int, const double *restrict, const double *restrict,            \
                      double *restrict, int);
DECL(_o2)
DECL(_o3)
DECL(_native)
static const struct {
    const char *name, *flags;
    int axpy;
    MvFn fn;
} VARIANTS[] = {
    {"O2-dot", "-O2", 0, mv_dot_o2},
    {"O2-axpy", "-O2", 1, mv_axpy_o2},
    {"O3-axpy", "-O3", 1, mv_axpy_o3},
    {"native-axpy", "-O3 -march=native", 1, mv_axpy_native},
};
#define N_VARIANTS 4

/* Row-major dense matrices, straightforward loops. Two loop orders of the same products:
   "dot": y_i = sum_j M_ij x_j (a reduction per row; without -ffast-math gcc keeps the
   sequential sum, i.e. scalar code), "axpy": y += x_j M[:,j] over a column-major copy (what
   nalgebra's gemv does; gcc -O2 vectorizes the inner loop). */
typedef struct {
    int n, m, p;       /* states, inputs, outputs */
    double *A, *B;     /* n x n, n x m (row-major), and column-major copies At, Bt */
    double *At, *Bt;
    double *Cm, *Dm;   /* p x n, p x m row-major; Ct, Dt column-major */
    double *Ct, *Dt;
    double *x, *xn, *u, *y;
    int order;         /* 0 ZOH plant: x <- A x + B u, then y = C x + D u (outputs after the step)
                          1 controller: y = C x + D u, then x <- A x + B u */
    int rk4_sub;       /* >0: rk4 with this many sub-steps per call instead of ZOH */
    double *k1, *k2, *k3, *k4, *xt, *bu;
    int axpy;
    MvFn fn;
    double hs;
} Bare;

static double urand(unsigned *s) {
    *s = *s * 1664525u + 1013904223u;
    return ((*s >> 8) / 16777216.0) * 2 - 1;
}
static double *vec(int n) { return calloc(n > 0 ? n : 1, sizeof(double)); }

static Bare bare_new(int n, int m, int p, int order, int var, int rk4_sub) {
    Bare b = {.n = n, .m = m, .p = p, .order = order, .axpy = VARIANTS[var].axpy,
              .fn = VARIANTS[var].fn, .rk4_sub = rk4_sub};
    unsigned s = 12345u + n;
    b.A = vec(n * n), b.B = vec(n * m), b.At = vec(n * n), b.Bt = vec(n * m);
    b.Cm = vec(p * n), b.Dm = vec(p * m), b.Ct = vec(p * n), b.Dt = vec(p * m);
    /* a contraction (row sums of |A| < 0.9) for ZOH/controller; for rk4 a stable continuous
       A = -I + small coupling, with h = 1e-3 / sub */
    for (int i = 0; i < n; i++)
        for (int j = 0; j < n; j++) {
            double v = rk4_sub ? (i == j ? -50.0 : 5.0 * urand(&s) / n) : 0.9 * urand(&s) / n;
            b.A[i * n + j] = v, b.At[j * n + i] = v;
        }
    for (int i = 0; i < n; i++)
        for (int j = 0; j < m; j++) {
            double v = urand(&s);
            b.B[i * m + j] = v, b.Bt[j * n + i] = v;
        }
    for (int i = 0; i < p; i++) {
        for (int j = 0; j < n; j++) {
            double v = urand(&s);
            b.Cm[i * n + j] = v, b.Ct[j * p + i] = v;
        }
        for (int j = 0; j < m; j++) {
            double v = urand(&s);
            b.Dm[i * m + j] = v, b.Dt[j * p + i] = v;
        }
    }
    b.x = vec(n), b.xn = vec(n), b.u = vec(m), b.y = vec(p);
    b.k1 = vec(n), b.k2 = vec(n), b.k3 = vec(n), b.k4 = vec(n), b.xt = vec(n), b.bu = vec(n);
    b.hs = rk4_sub ? 1e-3 / rk4_sub : 0;
    return b;
}


static void mv(const Bare *b, int r, int c, const double *M, const double *Mt, const double *x,
               double *y, int acc) {
    b->fn(r, c, b->axpy ? Mt : M, x, y, acc);
}

static void bare_prep(void *x, long j) {
    Bare *b = x;
    for (int i = 0; i < b->m; i++) b->u[i] = b->m == 8 ? (i < 4 ? road(j * 97, i) : force(j * 97, i - 4) * 1e-3)
                                                     : accel(j * 97, i);
}
static void bare_step(void *x, long k) {
    Bare *b = x;
    int n = b->n, m = b->m, p = b->p;
    (void)k;
    if (b->rk4_sub) {
        /* the FMU's rk4: bu = B u once, then per sub-step 4 products A x and the axpys */
        mv(b, n, m, b->B, b->Bt, b->u, b->bu, 0);
        double h = b->hs;
        for (int s = 0; s < b->rk4_sub; s++) {
            double *ks[4] = {b->k1, b->k2, b->k3, b->k4};
            const double cs[4] = {0, 0.5 * h, 0.5 * h, h};
            for (int q = 0; q < 4; q++) {
                const double *src = q == 0 ? b->x : b->xt;
                if (q > 0)
                    for (int i = 0; i < n; i++) b->xt[i] = b->x[i] + cs[q] * ks[q - 1][i];
                for (int i = 0; i < n; i++) ks[q][i] = b->bu[i];
                mv(b, n, n, b->A, b->At, src, ks[q], 1);
            }
            for (int i = 0; i < n; i++)
                b->x[i] += h / 6.0 * (b->k1[i] + 2.0 * b->k2[i] + 2.0 * b->k3[i] + b->k4[i]);
        }
        mv(b, p, n, b->Cm, b->Ct, b->x, b->y, 0);
        mv(b, p, m, b->Dm, b->Dt, b->u, b->y, 1);
        return;
    }
    if (b->order == 1) {
        mv(b, p, n, b->Cm, b->Ct, b->x, b->y, 0);
        mv(b, p, m, b->Dm, b->Dt, b->u, b->y, 1);
    }
    mv(b, n, n, b->A, b->At, b->x, b->xn, 0);
    mv(b, n, m, b->B, b->Bt, b->u, b->xn, 1);
    double *t = b->x;
    b->x = b->xn;
    b->xn = t;
    if (b->order == 0) {
        mv(b, p, n, b->Cm, b->Ct, b->x, b->y, 0);
        mv(b, p, m, b->Dm, b->Dt, b->u, b->y, 1);
    }
}
static double bare_check(const Bare *b) {
    double s = 0;
    for (int i = 0; i < b->n; i++) s += b->x[i];
    for (int i = 0; i < b->p; i++) s += b->y[i];
    return s;
}

/* ---------------- main ---------------- */
int main(int argc, char **argv) {
    g_argc = argc, g_argv = argv;
    REPS = atoi(arg("reps", "10"));
    if (REPS < 1 || REPS > MAXREPS) die("reps must be in 1..%d", MAXREPS);
    MAX_STEPS = atol(arg("max_steps", "100000"));
    MIN_STEPS = atol(arg("min_steps", "4000"));
    if (MIN_STEPS > MAX_STEPS) MIN_STEPS = MAX_STEPS;
    TARGET_S = atof(arg("target_s", "0.12"));
    int n_designs = atoi(arg("n_designs", "3"));
    const char *seat_list = arg("seats", "1,2,3,4");
    double checksum = 0;

    printf("{\n  \"harness\": \"bench/fmu_bench.c\",\n  \"chunk\": %d,\n  \"results\": [", CHUNK);

    if (want("plant") || want("loop")) {
        PSO = arg("plant_so", NULL), PG = arg("plant_guid", NULL);
        vrs("plant_in", P_IN, 8), vrs("plant_out", P_OUT, 4), vrs("plant_seats", P_SEAT, 4);
        P_METHOD = atoi(arg("plant_method", NULL)), P_RK4 = atoi(arg("plant_rk4", NULL));
        load(&P, PSO);
    }
    if (want("ctl") || want("loop")) {
        CSO = arg("ctl_so", NULL), CG = arg("ctl_guid", NULL), CRES = arg("ctl_res", NULL);
        vrs("ctl_in", C_IN, 4), vrs("ctl_out", C_OUT, 4);
        C_DES = atoi(arg("ctl_design", NULL));
        load(&C, CSO);
    }

    char extra[256];
    if (want("plant")) {
        struct { int method; double rk4; const char *name; } methods[] = {
            {1, 0, "exact"}, {2, 1e-3, "rk4_1ms"}, {2, 2.5e-4, "rk4_0.25ms"}};
        const char *mlist = arg("methods", "exact,rk4_1ms,rk4_0.25ms");
        for (int mi = 0; mi < 3; mi++)
            for (int seats = 1; seats <= 4; seats++) {
                if (!strstr(mlist, methods[mi].name)) continue;
                char sc[4] = {(char)('0' + seats), 0};
                if (!strstr(seat_list, sc)) continue;
                Fmu f = plant_new(methods[mi].method, methods[mi].rk4, seats);
                long k = 0;
                char name[64];
                snprintf(extra, sizeof extra,
                         "\"method\": \"%s\", \"seats\": %d, \"n\": %d, \"rk4_step\": %g",
                         methods[mi].name, seats, f.n_states, methods[mi].rk4);
                snprintf(name, sizeof name, "doStep %s seats=%d", methods[mi].name, seats);
                emit("plant", name, extra, measure(&f, p_prep, p_step, &k));
                if (mi == 0 && (seats == 1 || seats == 4)) {
                    snprintf(name, sizeof name, "SetReal zr1..4,F1..4 seats=%d", seats);
                    emit("plant", name, extra, measure(&f, NULL, p_set, &k));
                    snprintf(name, sizeof name, "GetReal sensor.a1..4 seats=%d", seats);
                    emit("plant", name, extra, measure(&f, NULL, p_get, &k));
                }
                checksum += f.out[0];
                free_fmu(&P, &f);
            }
    }
    if (want("ctl")) {
        int d0 = atoi(arg("design0", "1"));
        for (int d = d0; d <= n_designs; d++) {
            Fmu f = ctl_new(d);
            long k = 0;
            char name[64];
            snprintf(extra, sizeof extra, "\"design\": %d", d);
            snprintf(name, sizeof name, "doStep design=%d", d);
            emit("ctl", name, extra, measure(&f, c_prep, c_step, &k));
            if (d == d0) {
                emit("ctl", "SetReal a1..4", extra, measure(&f, NULL, c_set, &k));
                emit("ctl", "GetReal F1..4", extra, measure(&f, NULL, c_get, &k));
            }
            free_fmu(&C, &f);
        }
    }
    if (want("bare")) {
        /* plant exact: n = 14 + 12 passengers states, 8 inputs, 4 sensor rows; plant rk4 with
           1 and 4 sub-steps; controller: n_K states, 4 in/out (and other orders, for the
           scaling fit) */
        int nk = atoi(arg("ctl_order", "61"));
        double ts = TARGET_S;
        TARGET_S = atof(arg("bare_target_s", "0.05"));
        for (int var = 0; var < N_VARIANTS; var++) {
            const char *lo = VARIANTS[var].name;
            char name[96];
            for (int pas = 1; pas <= 4; pas++) {
                int n = 14 + 12 * pas;
                Bare b = bare_new(n, 8, 4, 0, var, 0);
                long k = 0;
                snprintf(extra, sizeof extra, "\"kernel\": \"plant_exact\", \"variant\": \"%s\", \"flags\": \"%s\", \"n\": %d, \"seats\": %d", lo, VARIANTS[var].flags, n, pas);
                snprintf(name, sizeof name, "plant exact n=%d (%s)", n, lo);
                emit("bare", name, extra, measure(&b, bare_prep, bare_step, &k));
                checksum += bare_check(&b);
                for (int sub = 1; sub <= 4; sub *= 4) {
                    Bare r = bare_new(n, 8, 4, 0, var, sub);
                    k = 0;
                    snprintf(extra, sizeof extra, "\"kernel\": \"plant_rk4\", \"variant\": \"%s\", \"flags\": \"%s\", \"n\": %d, \"seats\": %d, \"substeps\": %d", lo, VARIANTS[var].flags, n, pas, sub);
                    snprintf(name, sizeof name, "plant rk4 x%d n=%d (%s)", sub, n, lo);
                    emit("bare", name, extra, measure(&r, bare_prep, bare_step, &k));
                    checksum += bare_check(&r);
                }
            }
            int sizes[] = {nk, 16, 31, 46, 91, 121};
            for (int si = 0; si < 6; si++) {
                int n = sizes[si];
                if (si > 0 && n == nk) continue;
                Bare b = bare_new(n, 4, 4, 1, var, 0);
                long k = 0;
                snprintf(extra, sizeof extra, "\"kernel\": \"controller\", \"variant\": \"%s\", \"flags\": \"%s\", \"n\": %d", lo, VARIANTS[var].flags, n);
                snprintf(name, sizeof name, "controller n=%d (%s)", n, lo);
                emit("bare", name, extra, measure(&b, bare_prep, bare_step, &k));
                checksum += bare_check(&b);
            }
        }
        TARGET_S = ts;
    }
    if (want("loop")) {
        road_table();
        /* Jacobi loop: design d with the default plant (seats 1 and 2 occupied), plus design 1
           with 1 and 4 occupied seats */
        int cfg[][2] = {{1, 2}, {2, 2}, {3, 2}, {1, 1}, {1, 4}};
        for (int ci = 0; ci < 5; ci++) {
            int d = cfg[ci][0], seats = cfg[ci][1];
            char sc[4] = {(char)('0' + seats), 0};
            if (d > n_designs || !strstr(arg("loop_seats", "1,2,4"), sc)) continue;
            Fmu p = plant_new(1, 0, seats), c = ctl_new(d);
            if (p.t != c.t) die("time mismatch");
            Loop l = {.p = &p, .c = &c, .t = p.t};
            long k = 0;
            char name[64];
            snprintf(extra, sizeof extra, "\"design\": %d, \"seats\": %d, \"n\": %d", d, seats, p.n_states);
            snprintf(name, sizeof name, "Jacobi loop step design=%d seats=%d", d, seats);
            emit("loop", name, extra, measure(&l, NULL, loop_step, &k));
            checksum += l.a[0];
            free_fmu(&P, &p);
            free_fmu(&C, &c);
        }
    }
    printf("\n  ],\n  \"log_errors\": %d,\n  \"checksum\": %.17g\n}\n", n_log_errors, checksum);
    return n_log_errors ? 1 : 0;
}
