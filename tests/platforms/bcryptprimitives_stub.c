/*
 * Test-environment stand-in for bcryptprimitives.dll, which Wine 8.0 does not provide but
 * every Windows 10 or newer does. Rust's std (x86_64-pc-windows-gnu) imports ProcessPrng from
 * it for its random seeds (HashMap keys); this stub fills the buffer from RtlGenRandom
 * (advapi32 SystemFunction036), which Wine implements. Used only by the wine tests
 * (tests/python/test_platforms.py), never shipped in an FMU.
 */
#include <windows.h>

BOOLEAN WINAPI SystemFunction036(PVOID buffer, ULONG length);

__declspec(dllexport) BOOL WINAPI ProcessPrng(PBYTE data, SIZE_T length) {
    while (length > 0) {
        ULONG n = length > 0x10000000 ? 0x10000000 : (ULONG)length;
        if (!SystemFunction036(data, n)) return FALSE;
        data += n;
        length -= n;
    }
    return TRUE;
}
