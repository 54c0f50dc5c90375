/* A test-only stand-in for Windows' bcryptprimitives.dll, which Wine 8.0 lacks: Rust's std
 * (1.78 and newer) imports ProcessPrng from it, present on Windows 10 and 11. Installed into the
 * test Wine prefix by scripts/test-platforms, never into an FMU. ProcessPrng fills the buffer
 * from RtlGenRandom (advapi32's SystemFunction036). */
#include <windows.h>

BOOLEAN WINAPI SystemFunction036(PVOID buffer, ULONG length);

BOOL WINAPI ProcessPrng(PBYTE data, SIZE_T length) {
    while (length > 0) {
        ULONG chunk = length > 0x7fffffff ? 0x7fffffff : (ULONG)length;
        if (!SystemFunction036(data, chunk)) return FALSE;
        data += chunk;
        length -= chunk;
    }
    return TRUE;
}
