/*
 * Loads an FMU's shared library on its own platform (natively, under wine or under qemu) and
 * writes what its non-standard export fmi2csModelDescription() returns to OUT, byte for
 * byte, so that tests/python/test_platforms.py can compare the binary's embedded description
 * with the archive's modelDescription.xml. Prints fmi2GetVersion() and fmi2GetTypesPlatform().
 *
 * usage: describe LIB OUT
 * exit status: 0 written, 2 usage, loading or writing error.
 */
#include <stdio.h>
#include <string.h>

#include "../include/dynload.h"

typedef const char *(*text_fn)(void);

static text_fn text(void *lib, const char *name) {
    void *p = dlsym(lib, name);
    text_fn f;
    memcpy(&f, &p, sizeof f);
    return p ? f : NULL;
}

int main(int argc, char **argv) {
    if (argc != 3) {
        fprintf(stderr, "usage: %s LIB OUT\n", argv[0]);
        return 2;
    }
    void *lib = dlopen(argv[1], RTLD_NOW | RTLD_LOCAL);
    if (!lib) {
        fprintf(stderr, "dlopen %s: %s\n", argv[1], dlerror());
        return 2;
    }
    text_fn md = text(lib, "fmi2csModelDescription"), version = text(lib, "fmi2GetVersion"),
            types = text(lib, "fmi2GetTypesPlatform");
    if (!md || !version || !types) {
        fprintf(stderr, "%s: missing export\n", argv[1]);
        return 2;
    }
    const char *xml = md();
    FILE *f = fopen(argv[2], "wb");
    if (!xml || !f || fwrite(xml, 1, strlen(xml), f) != strlen(xml) || fclose(f) != 0) {
        fprintf(stderr, "cannot write %s\n", argv[2]);
        return 2;
    }
    printf("version=%s types=%s bytes=%zu\n", version(), types(), strlen(xml));
    return 0;
}
