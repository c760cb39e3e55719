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

#include "../include/fmuload.h" /* the library, its exports */

typedef const char *(*text_fn)(void);

static int write_text(const char *path, const char *text) {
    FILE *f = fopen(path, "wb");
    size_t n = text ? strlen(text) : 0;
    return text && f && fwrite(text, 1, n, f) == n && fclose(f) == 0;
}

static text_fn text(const FmuLibrary *lib, const char *name) {
    text_fn f = NULL;
    return FMULOAD_FUNCTION(lib, name, f) ? f : NULL;
}

int main(int argc, char **argv) {
    if (argc != 4) {
        fprintf(stderr, "usage: %s LIB OUT EMBEDDED\n", argv[0]);
        return 2;
    }
    FmuLibrary lib;
    if (!fmuload_open(&lib, argv[1])) return 2;
    text_fn md = text(&lib, "fmi2csModelDescription"), version = text(&lib, "fmi2GetVersion"),
            types = text(&lib, "fmi2GetTypesPlatform");
    const char *embedded = (const char *)fmuload_data(&lib, "fmi2csEmbeddedModelDescription");
    if (!embedded) fprintf(stderr, "%s: missing export fmi2csEmbeddedModelDescription\n", argv[1]);
    if (!md || !version || !types || !embedded) return 2;
    const char *xml = md();
    if (!write_text(argv[2], xml) || !write_text(argv[3], embedded)) {
        fprintf(stderr, "cannot write %s or %s\n", argv[2], argv[3]);
        return 2;
    }
    printf("version=%s types=%s bytes=%zu embedded=%zu\n", version(), types(), strlen(xml),
           strlen(embedded));
    return 0;
}
