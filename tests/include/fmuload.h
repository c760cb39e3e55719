/*
 * The FMU loader of the project's native importers (tests/cosim/loop_driver.c,
 * tests/native/fmu_harness.c, tests/platforms/describe.c, bench/fmu_bench.c): one header, C99,
 * libc and libdl only (LoadLibrary on Windows), so that the same sources build for linux64,
 * aarch64-linux and win64 (mingw-w64).
 *
 *   FmuLibrary lib;
 *   if (!fmuload_open(&lib, "binaries/linux64/VehiclePassenger.so")) exit(2);
 *   Fmi2Functions f;
 *   if (!fmuload_fmi2(&lib, &f, FMULOAD_COSIMULATION)) exit(2);
 *
 *   FmuDescription md;
 *   unsigned int vr;
 *   if (!fmuload_description(&md, "modelDescription.xml") ||
 *       !fmuload_vr(&md, "head1.az", &vr)) exit(2);
 *
 * Libraries: fmuload_open / fmuload_close, fmuload_function (one function by name),
 * fmuload_data (the address of an exported data symbol), fmuload_fmi2 / fmuload_fmi3 (a whole
 * table: FMI 2.0's common functions (section 2.1) plus those of Co-Simulation (4.2) and/or
 * Model Exchange (3.2), every function the standard requires an FMU of that kind to export;
 * FMI 3.0: the functions the harnesses call, grouped the same way).
 *
 * Model descriptions: fmuload_description reads modelDescription.xml (FMI 2.0 or 3.0) into
 * memory; fmuload_vr looks a variable's valueReference up by its name. The scan is a small XML
 * tokenizer, not a validating parser: it skips comments, processing instructions, CDATA and
 * DOCTYPE, reads attributes in either quote, decodes the five predefined entities and
 * character references in names, and takes as a model variable every element inside
 * <ModelVariables> with both a name and a valueReference attribute (FMI 2.0 <ScalarVariable>,
 * FMI 3.0 <Float64>, <Int64>, <Enumeration>, ...; not the nested <Real>, <Dimension>, <Alias>).
 *
 * Every function reports a failure on stderr, naming the file and what is missing, and returns
 * 0 (1 on success); the caller chooses the exit status. All functions are static inline: a
 * program may include the header once and use any subset of it.
 */
#ifndef FMULOAD_H
#define FMULOAD_H

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#ifdef _WIN32
#include <windows.h>
#else
#include <dlfcn.h>
#endif

#include "fmi2.h"
#include "fmi3.h"

/* ---------------------------------------------------------------- shared libraries */

typedef struct {
    void *handle;     /* dlopen handle or HMODULE; NULL when not loaded */
    const char *path; /* as passed to fmuload_open (not copied) */
} FmuLibrary;

/* Loads the shared library at path (RTLD_NOW | RTLD_LOCAL; on Windows with the library's own
   folder searched for its dependencies, LOAD_WITH_ALTERED_SEARCH_PATH). */
static inline int fmuload_open(FmuLibrary *lib, const char *path) {
    lib->path = path;
#ifdef _WIN32
    HMODULE h = LoadLibraryExA(path, NULL, LOAD_WITH_ALTERED_SEARCH_PATH);
    if (!h) {
        DWORD code = GetLastError();
        char msg[256] = "";
        FormatMessageA(FORMAT_MESSAGE_FROM_SYSTEM | FORMAT_MESSAGE_IGNORE_INSERTS, NULL, code, 0, msg,
                       (DWORD)sizeof msg, NULL);
        size_t n = strlen(msg);
        while (n > 0 && (msg[n - 1] == '\n' || msg[n - 1] == '\r' || msg[n - 1] == ' ')) msg[--n] = 0;
        fprintf(stderr, "cannot load %s: LoadLibrary error %lu %s\n", path, (unsigned long)code, msg);
    }
    lib->handle = (void *)h;
#else
    lib->handle = dlopen(path, RTLD_NOW | RTLD_LOCAL);
    if (!lib->handle) {
        const char *e = dlerror();
        fprintf(stderr, "cannot load %s: %s\n", path, e ? e : "dlopen failed");
    }
#endif
    return lib->handle != NULL;
}

/* Unloads the library; the functions resolved from it are no longer valid. */
static inline void fmuload_close(FmuLibrary *lib) {
    if (!lib->handle) return;
#ifdef _WIN32
    FreeLibrary((HMODULE)lib->handle);
#else
    dlclose(lib->handle);
#endif
    lib->handle = NULL;
}

/* The address of the exported data symbol name, NULL (no message) if there is none. */
static inline const void *fmuload_data(const FmuLibrary *lib, const char *name) {
#ifdef _WIN32
    FARPROC p = GetProcAddress((HMODULE)lib->handle, name);
    const void *q;
    memcpy(&q, &p, sizeof q);
    return q;
#else
    return dlsym(lib->handle, name);
#endif
}

/* Stores the exported function name in the function pointer at fn (size: its size, see
   FMULOAD_FUNCTION); reports a missing export. The copy through memcpy is how ISO C allows an
   object pointer (dlsym's result) to become a function pointer. */
static inline int fmuload_function(const FmuLibrary *lib, const char *name, void *fn, size_t size) {
#ifdef _WIN32
    FARPROC p = GetProcAddress((HMODULE)lib->handle, name);
#else
    void *p = dlsym(lib->handle, name);
#endif
    if (!p || size != sizeof p) {
        fprintf(stderr, "%s: %s %s\n", lib->path, p ? "wrong pointer size for" : "missing export", name);
        return 0;
    }
    memcpy(fn, &p, sizeof p);
    return 1;
}

/* FMULOAD_FUNCTION(&lib, "fmi2DoStep", f.DoStep): resolves one function into a pointer variable. */
#define FMULOAD_FUNCTION(lib, name, ptr) fmuload_function((lib), (name), (void *)&(ptr), sizeof(ptr))

/* the kinds of fmuload_fmi2 / fmuload_fmi3 (the common functions are always resolved) */
enum { FMULOAD_COSIMULATION = 1, FMULOAD_MODEL_EXCHANGE = 2 };

/* ---------------------------------------------------------------- FMI 2.0 */

#define FMULOAD_FMI2_COMMON(X)                                                                     \
    X(GetTypesPlatform) X(GetVersion) X(SetDebugLogging) X(Instantiate) X(FreeInstance)            \
    X(SetupExperiment) X(EnterInitializationMode) X(ExitInitializationMode) X(Terminate) X(Reset)  \
    X(GetReal) X(GetInteger) X(GetBoolean) X(GetString) X(SetReal) X(SetInteger) X(SetBoolean)     \
    X(SetString) X(GetFMUstate) X(SetFMUstate) X(FreeFMUstate) X(SerializedFMUstateSize)           \
    X(SerializeFMUstate) X(DeSerializeFMUstate) X(GetDirectionalDerivative)
#define FMULOAD_FMI2_COSIMULATION(X)                                                               \
    X(SetRealInputDerivatives) X(GetRealOutputDerivatives) X(DoStep) X(CancelStep) X(GetStatus)    \
    X(GetRealStatus) X(GetIntegerStatus) X(GetBooleanStatus) X(GetStringStatus)
#define FMULOAD_FMI2_MODEL_EXCHANGE(X)                                                             \
    X(EnterEventMode) X(NewDiscreteStates) X(EnterContinuousTimeMode) X(CompletedIntegratorStep)   \
    X(SetTime) X(SetContinuousStates) X(GetDerivatives) X(GetEventIndicators)                      \
    X(GetContinuousStates) X(GetNominalsOfContinuousStates)

/* One pointer per FMI 2.0 function, named without the prefix: f.DoStep is fmi2DoStep. */
typedef struct {
#define FMULOAD_FIELD2(name) fmi2##name##TYPE *name;
    FMULOAD_FMI2_COMMON(FMULOAD_FIELD2)
    FMULOAD_FMI2_COSIMULATION(FMULOAD_FIELD2)
    FMULOAD_FMI2_MODEL_EXCHANGE(FMULOAD_FIELD2)
#undef FMULOAD_FIELD2
} Fmi2Functions;

/* Resolves the common FMI 2.0 functions and those of kinds (FMULOAD_COSIMULATION |
   FMULOAD_MODEL_EXCHANGE); the others stay NULL. Reports every missing export; returns 1 if
   none is missing. */
static inline int fmuload_fmi2(const FmuLibrary *lib, Fmi2Functions *f, int kinds) {
    int missing = 0;
    memset(f, 0, sizeof *f);
#define FMULOAD_RESOLVE2(name) missing += !FMULOAD_FUNCTION(lib, "fmi2" #name, f->name);
    FMULOAD_FMI2_COMMON(FMULOAD_RESOLVE2)
    if (kinds & FMULOAD_COSIMULATION) {
        FMULOAD_FMI2_COSIMULATION(FMULOAD_RESOLVE2)
    }
    if (kinds & FMULOAD_MODEL_EXCHANGE) {
        FMULOAD_FMI2_MODEL_EXCHANGE(FMULOAD_RESOLVE2)
    }
#undef FMULOAD_RESOLVE2
    if (missing) fprintf(stderr, "%s: %d FMI 2.0 functions missing\n", lib->path, missing);
    return missing == 0;
}

/* ---------------------------------------------------------------- FMI 3.0 */

#define FMULOAD_FMI3_COMMON(X)                                                                     \
    X(FreeInstance) X(EnterInitializationMode) X(ExitInitializationMode) X(Terminate)              \
    X(UpdateDiscreteStates) X(GetFloat64) X(SetFloat64) X(SetInt64) X(GetFMUState) X(SetFMUState)  \
    X(FreeFMUState) X(SerializedFMUStateSize) X(SerializeFMUState) X(DeserializeFMUState)
#define FMULOAD_FMI3_COSIMULATION(X) X(InstantiateCoSimulation) X(DoStep)
#define FMULOAD_FMI3_MODEL_EXCHANGE(X)                                                             \
    X(InstantiateModelExchange) X(EnterContinuousTimeMode) X(SetTime) X(SetContinuousStates)       \
    X(GetContinuousStateDerivatives) X(GetContinuousStates)

/* One pointer per FMI 3.0 function the harnesses call: f.DoStep is fmi3DoStep. */
typedef struct {
#define FMULOAD_FIELD3(name) fmi3##name##TYPE *name;
    FMULOAD_FMI3_COMMON(FMULOAD_FIELD3)
    FMULOAD_FMI3_COSIMULATION(FMULOAD_FIELD3)
    FMULOAD_FMI3_MODEL_EXCHANGE(FMULOAD_FIELD3)
#undef FMULOAD_FIELD3
} Fmi3Functions;

/* As fmuload_fmi2, for the FMI 3.0 functions of Fmi3Functions. */
static inline int fmuload_fmi3(const FmuLibrary *lib, Fmi3Functions *f, int kinds) {
    int missing = 0;
    memset(f, 0, sizeof *f);
#define FMULOAD_RESOLVE3(name) missing += !FMULOAD_FUNCTION(lib, "fmi3" #name, f->name);
    FMULOAD_FMI3_COMMON(FMULOAD_RESOLVE3)
    if (kinds & FMULOAD_COSIMULATION) {
        FMULOAD_FMI3_COSIMULATION(FMULOAD_RESOLVE3)
    }
    if (kinds & FMULOAD_MODEL_EXCHANGE) {
        FMULOAD_FMI3_MODEL_EXCHANGE(FMULOAD_RESOLVE3)
    }
#undef FMULOAD_RESOLVE3
    if (missing) fprintf(stderr, "%s: %d FMI 3.0 functions missing\n", lib->path, missing);
    return missing == 0;
}

/* ---------------------------------------------------------------- model descriptions */

typedef struct {
    char *xml;        /* the file's bytes, NUL-terminated */
    size_t size;      /* without the NUL */
    const char *path; /* as passed to fmuload_description (not copied) */
} FmuDescription;

/* Reads the model description at path into memory. */
static inline int fmuload_description(FmuDescription *md, const char *path) {
    md->xml = NULL;
    md->size = 0;
    md->path = path;
    FILE *f = fopen(path, "rb");
    if (!f) {
        fprintf(stderr, "cannot open the model description %s\n", path);
        return 0;
    }
    size_t cap = 1 << 16, n = 0;
    char *buf = malloc(cap);
    while (buf) {
        n += fread(buf + n, 1, cap - n - 1, f);
        if (n < cap - 1) break;
        char *grown = realloc(buf, 2 * cap);
        if (!grown) free(buf);
        buf = grown;
        cap *= 2;
    }
    int failed = !buf || ferror(f);
    fclose(f);
    if (failed) {
        free(buf);
        fprintf(stderr, "cannot read the model description %s\n", path);
        return 0;
    }
    buf[n] = 0;
    md->xml = buf;
    md->size = n;
    return 1;
}

static inline void fmuload_description_free(FmuDescription *md) {
    free(md->xml);
    md->xml = NULL;
    md->size = 0;
}

/* the first occurrence of the NUL-terminated s in [p, end), or NULL */
static inline const char *fmuload__find(const char *p, const char *end, const char *s) {
    size_t n = strlen(s);
    for (; p && (size_t)(end - p) >= n; p++)
        if (memcmp(p, s, n) == 0) return p;
    return NULL;
}

/* [p, end) begins with the NUL-terminated s */
static inline int fmuload__starts(const char *p, const char *end, const char *s) {
    size_t n = strlen(s);
    return (size_t)(end - p) >= n && memcmp(p, s, n) == 0;
}

static inline int fmuload__space(char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r'; }

/* [p, p + n) equals the NUL-terminated s */
static inline int fmuload__is(const char *p, size_t n, const char *s) {
    return strlen(s) == n && memcmp(p, s, n) == 0;
}

/* Whether the attribute value [v, v + n), its entities decoded (&lt; &gt; &amp; &quot; &apos;,
   &#N; and &#xN; as UTF-8), equals the NUL-terminated want. */
static inline int fmuload__value_is(const char *v, size_t n, const char *want) {
    const char *end = v + n;
    size_t w = 0;
    while (v < end) {
        char one[4];
        size_t len = 1;
        if (*v != '&') {
            one[0] = *v++;
        } else {
            const char *semi = memchr(v, ';', (size_t)(end - v));
            if (!semi) return 0;
            const char *e = v + 1;
            size_t en = (size_t)(semi - e);
            if (fmuload__is(e, en, "lt")) one[0] = '<';
            else if (fmuload__is(e, en, "gt")) one[0] = '>';
            else if (fmuload__is(e, en, "amp")) one[0] = '&';
            else if (fmuload__is(e, en, "quot")) one[0] = '"';
            else if (fmuload__is(e, en, "apos")) one[0] = '\'';
            else if (en >= 2 && e[0] == '#') {
                int hex = e[1] == 'x';
                unsigned long c = 0;
                const char *d = e + 1 + hex;
                if (d == semi) return 0;
                for (; d < semi; d++) {
                    int digit = *d >= '0' && *d <= '9'   ? *d - '0'
                                : hex && *d >= 'a' && *d <= 'f' ? *d - 'a' + 10
                                : hex && *d >= 'A' && *d <= 'F' ? *d - 'A' + 10
                                                                : -1;
                    if (digit < 0 || c > 0x10FFFF) return 0;
                    c = c * (hex ? 16 : 10) + (unsigned long)digit;
                }
                if (c == 0 || c > 0x10FFFF) return 0;
                if (c < 0x80) {
                    one[0] = (char)c;
                } else if (c < 0x800) {
                    one[0] = (char)(0xC0 | (c >> 6)), one[1] = (char)(0x80 | (c & 0x3F)), len = 2;
                } else if (c < 0x10000) {
                    one[0] = (char)(0xE0 | (c >> 12)), one[1] = (char)(0x80 | ((c >> 6) & 0x3F));
                    one[2] = (char)(0x80 | (c & 0x3F)), len = 3;
                } else {
                    one[0] = (char)(0xF0 | (c >> 18)), one[1] = (char)(0x80 | ((c >> 12) & 0x3F));
                    one[2] = (char)(0x80 | ((c >> 6) & 0x3F)), one[3] = (char)(0x80 | (c & 0x3F));
                    len = 4;
                }
            } else {
                return 0;
            }
            v = semi + 1;
        }
        if (strncmp(want + w, one, len) != 0) return 0;
        w += len;
    }
    return want[w] == 0;
}

/* Looks up the valueReference of the model variable called name (see the top of the file for
   what counts as one). Reports an unknown name, a name given to two variables, a missing or
   malformed valueReference, a description without <ModelVariables> and malformed markup. */
static inline int fmuload_vr(const FmuDescription *md, const char *name, unsigned int *vr) {
    const char *p = md->xml, *end = md->xml + md->size;
    int in_vars = 0, seen_vars = 0, found = 0;
    unsigned long long value = 0;
    while ((p = memchr(p, '<', (size_t)(end - p))) != NULL) {
        const char *skip_to = NULL, *close = NULL;
        size_t open_len = 2;
        if (fmuload__starts(p, end, "<!--")) skip_to = "-->", open_len = 4;
        else if (fmuload__starts(p, end, "<![CDATA[")) skip_to = "]]>", open_len = 9;
        else if (fmuload__starts(p, end, "<?")) skip_to = "?>";
        else if (fmuload__starts(p, end, "<!")) skip_to = ">";
        if (skip_to) {
            close = fmuload__find(p + open_len, end, skip_to);
            if (!close) break;
            p = close + strlen(skip_to);
            continue;
        }
        /* an element: <name attr="v" ...> or </name> */
        int closing = p + 1 < end && p[1] == '/';
        const char *q = p + 1 + closing, *tag = q;
        while (q < end && !fmuload__space(*q) && *q != '>' && *q != '/') q++;
        size_t tag_len = (size_t)(q - tag);
        const char *vname = NULL, *vref = NULL;
        size_t vname_len = 0, vref_len = 0;
        int self_closing = 0, ok = 0;
        while (q < end) {
            while (q < end && fmuload__space(*q)) q++;
            if (q < end && *q == '>') {
                ok = 1;
                break;
            }
            if (q + 1 < end && q[0] == '/' && q[1] == '>') {
                ok = self_closing = 1;
                q++;
                break;
            }
            const char *attr = q;
            while (q < end && !fmuload__space(*q) && *q != '=' && *q != '>' && *q != '/') q++;
            size_t attr_len = (size_t)(q - attr);
            while (q < end && fmuload__space(*q)) q++;
            if (attr_len == 0 || q >= end || *q != '=') break;
            q++;
            while (q < end && fmuload__space(*q)) q++;
            if (q >= end || (*q != '"' && *q != '\'')) break;
            const char *val = q + 1, *val_end = memchr(val, *q, (size_t)(end - val));
            if (!val_end) break;
            if (fmuload__is(attr, attr_len, "name")) vname = val, vname_len = (size_t)(val_end - val);
            if (fmuload__is(attr, attr_len, "valueReference")) vref = val, vref_len = (size_t)(val_end - val);
            q = val_end + 1;
        }
        if (!ok || tag_len == 0) {
            fprintf(stderr, "%s: malformed markup at byte %lu\n", md->path, (unsigned long)(p - md->xml));
            return 0;
        }
        if (fmuload__is(tag, tag_len, "ModelVariables")) {
            in_vars = !closing && !self_closing;
            seen_vars = 1;
        } else if (in_vars && !closing && vname && vref && fmuload__value_is(vname, vname_len, name)) {
            unsigned long long v = 0;
            size_t i = 0;
            for (; i < vref_len && vref[i] >= '0' && vref[i] <= '9' && v <= 0xFFFFFFFFULL; i++)
                v = v * 10 + (unsigned long long)(vref[i] - '0');
            if (vref_len == 0 || i != vref_len || v > 0xFFFFFFFFULL) {
                fprintf(stderr, "%s: variable \"%s\": valueReference \"%.*s\" is not an unsigned 32-bit integer\n",
                        md->path, name, (int)vref_len, vref);
                return 0;
            }
            if (found) {
                fprintf(stderr, "%s: two model variables are called \"%s\"\n", md->path, name);
                return 0;
            }
            found = 1;
            value = v;
        }
        p = q + 1;
    }
    if (p != NULL) {
        fprintf(stderr, "%s: unterminated comment, CDATA section or declaration\n", md->path);
        return 0;
    }
    if (!seen_vars) {
        fprintf(stderr, "%s: no <ModelVariables> element (not an FMI model description?)\n", md->path);
        return 0;
    }
    if (!found) {
        fprintf(stderr, "%s: no model variable called \"%s\"\n", md->path, name);
        return 0;
    }
    *vr = (unsigned int)value;
    return 1;
}

/* fmuload_vr for n names into vrs[0..n); reports every name it cannot look up. */
static inline int fmuload_vrs(const FmuDescription *md, const char *const names[], size_t n,
                              unsigned int vrs[]) {
    int ok = 1;
    for (size_t i = 0; i < n; i++) ok &= fmuload_vr(md, names[i], &vrs[i]);
    return ok;
}

#endif /* FMULOAD_H */
