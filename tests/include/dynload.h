/*
 * dlopen/dlsym/dlerror on POSIX, and the same three names over LoadLibraryA/GetProcAddress on
 * Windows, so that the native masters (tests/cosim/loop_driver.c, tests/platforms/describe.c)
 * build for linux64, aarch64-linux and win64 (mingw-w64) from one source.
 */
#ifndef DYNLOAD_H
#define DYNLOAD_H
#ifdef _WIN32
#include <stdio.h>
#include <string.h>
#include <windows.h>
#define RTLD_NOW 0
#define RTLD_LOCAL 0
static char dynload_error[64];
static void *dlopen(const char *path, int flags) {
    (void)flags;
    /* LOAD_WITH_ALTERED_SEARCH_PATH: the DLL's own folder is searched for its dependencies */
    HMODULE h = LoadLibraryExA(path, NULL, LOAD_WITH_ALTERED_SEARCH_PATH);
    if (!h) snprintf(dynload_error, sizeof dynload_error, "LoadLibrary error %lu", (unsigned long)GetLastError());
    return (void *)h;
}
static void *dlsym(void *lib, const char *name) {
    FARPROC p = GetProcAddress((HMODULE)lib, name);
    void *q;
    memcpy(&q, &p, sizeof q);
    return q;
}
static const char *dlerror(void) { return dynload_error; }
#else
#include <dlfcn.h>
#endif
#endif
