/*
 * Looks variables up by name in a model description with fmuload.h's scan (fmuload_vr), for
 * tests/python/test_fmuload.py, which compares the result with fmpy's reading of the same file.
 *
 * usage: md_lookup MODEL_DESCRIPTION.xml NAME...
 * prints one line "NAME<TAB>VR" per name found, in order.
 * exit status: 0 every name found, 2 usage, an unreadable file or a name not found (reported
 * on stderr).
 */
#include "../include/fmuload.h"

int main(int argc, char **argv) {
    if (argc < 3) {
        fprintf(stderr, "usage: %s MODEL_DESCRIPTION.xml NAME...\n", argv[0]);
        return 2;
    }
    FmuDescription md;
    if (!fmuload_description(&md, argv[1])) return 2;
    int ok = 1;
    for (int i = 2; i < argc; i++) {
        unsigned int vr;
        if (fmuload_vr(&md, argv[i], &vr))
            printf("%s\t%u\n", argv[i], vr);
        else
            ok = 0;
    }
    fmuload_description_free(&md);
    return ok ? 0 : 2;
}
