/*
 * Loads an FMU's shared library on its own platform (natively, under wine or under qemu) and
 * writes what its non-standard export fmi2csModelDescription() generates to OUT and the bytes
 * of its data export fmi2csEmbeddedModelDescription (up to their NUL; what `packaging check`
 * reads from the file without loading it) to EMBEDDED, byte for byte, so that
 * tests/python/test_platforms.py can compare both with the archive's modelDescription.xml.
 * Prints fmi2GetVersion() and fmi2GetTypesPlatform().
 *
 * usage: describe LIB OUT EMBEDDED
 * exit status: 0 written, 2 usage, loading or writing error.
 */
#include <stdio.h>
#include <string.h>

#include "../include/dynload.h"

typedef const char *(*text_fn)(void);

static int write_text(const char *path, const char *text) {
    FILE *f = fopen(path, "wb");
    size_t n = text ? strlen(text) : 0;
    return text && f && fwrite(text, 1, n, f) == n && fclose(f) == 0;
}

static text_fn text(void *lib, const char *name) {
    void *p = dlsym(lib, name);
    text_fn f;
    memcpy(&f, &p, sizeof f);
    return p ? f : NULL;
}

int main(int argc, char **argv) {
    if (argc != 4) {
        fprintf(stderr, "usage: %s LIB OUT EMBEDDED\n", argv[0]);
        return 2;
    }
    void *lib = dlopen(argv[1], RTLD_NOW | RTLD_LOCAL);
    if (!lib) {
        fprintf(stderr, "dlopen %s: %s\n", argv[1], dlerror());
        return 2;
    }
    text_fn md = text(lib, "fmi2csModelDescription"), version = text(lib, "fmi2GetVersion"),
            types = text(lib, "fmi2GetTypesPlatform");
    const char *embedded = (const char *)dlsym(lib, "fmi2csEmbeddedModelDescription");
    if (!md || !version || !types || !embedded) {
        fprintf(stderr, "%s: missing export\n", argv[1]);
        return 2;
    }
    const char *xml = md();
    if (!write_text(argv[2], xml) || !write_text(argv[3], embedded)) {
        fprintf(stderr, "cannot write %s or %s\n", argv[2], argv[3]);
        return 2;
    }
    printf("version=%s types=%s bytes=%zu embedded=%zu\n", version(), types(), strlen(xml),
           strlen(embedded));
    return 0;
}
