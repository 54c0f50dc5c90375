/* The FMU boundary under callgrind: a controller FMU alone, fed the measurements of a recorded
 * closed loop, the way a master calls it per sample: set the inputs, read u, step. Run by
 * scripts/bench_instructions.py with --toggle-collect on the FMI calls, so the count is what
 * the calls cost (the native controller step included), per sample.
 *
 *   fmu_calls 2|3 LIBRARY GUID IN_VRS U_VR STEP FILE
 *
 * IN_VRS: the inputs' value references, comma-separated; FILE: one sample per line, the
 * inputs' values separated by spaces. Exits 0 when every call succeeded. */
#include <dlfcn.h>
#include <stdbool.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "../../tests/c/fmi_callbacks.h"

#define MAX_IN 8
#define FAIL(...)                                                                                  \
    do {                                                                                           \
        fprintf(stderr, "fmu_calls: " __VA_ARGS__);                                               \
        fprintf(stderr, "\n");                                                                     \
        exit(1);                                                                                   \
    } while (0)

typedef void (*fn_t)(void);
static void *lib;
static fn_t need(const char *name) {
    void *p = dlsym(lib, name);
    if (!p) FAIL("missing symbol %s", name);
    fn_t f;
    memcpy(&f, &p, sizeof f);
    return f;
}
static void check(int status, const char *what) {
    if (status != 0) FAIL("%s returned status %d", what, status);
}


typedef int (*set2_t)(void *, const unsigned *, size_t, const double *);
typedef int (*get2_t)(void *, const unsigned *, size_t, double *);
typedef int (*step2_t)(void *, double, double, int);
typedef int (*set3_t)(void *, const uint32_t *, size_t, const double *, size_t);
typedef int (*get3_t)(void *, const uint32_t *, size_t, double *, size_t);
typedef int (*step3_t)(void *, double, double, bool, bool *, bool *, bool *, double *);

int main(int argc, char **argv) {
    if (argc != 8) FAIL("usage: fmu_calls 2|3 LIBRARY GUID IN_VRS U_VR STEP FILE");
    int version = atoi(argv[1]);
    lib = dlopen(argv[2], RTLD_NOW | RTLD_LOCAL);
    if (!lib) FAIL("cannot open %s: %s", argv[2], dlerror());
    unsigned in_vr[MAX_IN];
    size_t n_in = 0;
    for (char *s = argv[4]; *s && n_in < MAX_IN;) {
        char *end;
        in_vr[n_in++] = (unsigned)strtoul(s, &end, 10);
        s = *end == ',' ? end + 1 : end;
    }
    unsigned u_vr = (unsigned)strtoul(argv[5], NULL, 10);
    double h = atof(argv[6]);
    FILE *samples = fopen(argv[7], "r");
    if (!samples) FAIL("cannot read %s", argv[7]);
    void *c;
    fmi2_callbacks cb = {fmi2_logger, calloc, free, NULL, NULL};
    if (version == 2) {
        void *(*inst)(const char *, int, const char *, const char *, const fmi2_callbacks *, int,
                      int) = (void *(*)(const char *, int, const char *, const char *,
                                        const fmi2_callbacks *, int, int))need("fmi2Instantiate");
        c = inst("controller", 1, argv[3], "file:///nonexistent", &cb, 0, 0);
        if (!c) FAIL("fmi2Instantiate failed");
        check(((int (*)(void *, int, double, double, int, double))need("fmi2SetupExperiment"))(
                  c, 0, 0.0, 0.0, 0, 0.0),
              "fmi2SetupExperiment");
        check(((int (*)(void *))need("fmi2EnterInitializationMode"))(c), "enter");
        check(((int (*)(void *))need("fmi2ExitInitializationMode"))(c), "exit");
    } else {
        void *(*inst)(const char *, const char *, const char *, bool, bool, bool, bool,
                      const uint32_t *, size_t, void *,
                      void (*)(void *, int, const char *, const char *), void *) =
            (void *(*)(const char *, const char *, const char *, bool, bool, bool, bool,
                       const uint32_t *, size_t, void *,
                       void (*)(void *, int, const char *, const char *),
                       void *))need("fmi3InstantiateCoSimulation");
        c = inst("controller", argv[3], "/nonexistent", false, false, false, false, NULL, 0, NULL,
                 fmi3_log, NULL);
        if (!c) FAIL("fmi3InstantiateCoSimulation failed");
        check(((int (*)(void *, bool, double, double, bool, double))need(
                  "fmi3EnterInitializationMode"))(c, false, 0.0, 0.0, false, 0.0),
              "enter");
        check(((int (*)(void *))need("fmi3ExitInitializationMode"))(c), "exit");
    }
    set2_t set2 = version == 2 ? (set2_t)need("fmi2SetReal") : NULL;
    get2_t get2 = version == 2 ? (get2_t)need("fmi2GetReal") : NULL;
    step2_t step2 = version == 2 ? (step2_t)need("fmi2DoStep") : NULL;
    set3_t set3 = version == 3 ? (set3_t)need("fmi3SetFloat64") : NULL;
    get3_t get3 = version == 3 ? (get3_t)need("fmi3GetFloat64") : NULL;
    step3_t step3 = version == 3 ? (step3_t)need("fmi3DoStep") : NULL;
    double in[MAX_IN], u = 0.0, t = 0.0;
    long k = 0;
    for (;; k++) {
        size_t got = 0;
        while (got < n_in && fscanf(samples, "%lf", &in[got]) == 1) got++;
        if (got < n_in) break;
        if (version == 2) {
            check(set2(c, in_vr, n_in, in), "fmi2SetReal");
            check(get2(c, &u_vr, 1, &u), "fmi2GetReal");
            check(step2(c, t, h, 1), "fmi2DoStep");
        } else {
            bool event = false, terminate = false, early = false;
            double last = 0.0;
            check(set3(c, in_vr, n_in, in, n_in), "fmi3SetFloat64");
            check(get3(c, &u_vr, 1, &u, 1), "fmi3GetFloat64");
            check(step3(c, t, h, true, &event, &terminate, &early, &last), "fmi3DoStep");
        }
        t = (double)(k + 1) * h;
    }
    printf("%ld samples, last u = %.17g\n", k, u);
    return 0;
}
