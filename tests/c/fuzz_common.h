/* What the FMI 2.0 and FMI 3.0 fuzz drivers share: the random numbers, the hang alarm, symbol
 * lookup, the pool of hostile values, the arguments and the signature's value references.
 * Define FUZZ_NAME (the driver's name in messages) before including it. */
#ifndef DOBSCC_FUZZ_COMMON_H
#define DOBSCC_FUZZ_COMMON_H

#include <dlfcn.h>
#include <math.h>
#include <signal.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

static uint64_t rng;
static uint64_t next_u64(void) {
    rng ^= rng << 13;
    rng ^= rng >> 7;
    rng ^= rng << 17;
    return rng;
}
static unsigned below(unsigned n) { return (unsigned)(next_u64() % n); }
static double unit(void) { return (double)(next_u64() >> 11) / 9007199254740992.0; }

static void on_alarm(int sig) {
    (void)sig;
    static const char msg[] = FUZZ_NAME ": HANG (a call ran longer than 2 s)\n";
    if (write(2, msg, sizeof msg - 1) < 0) _exit(5);
    _exit(3);
}

static void *sym(void *lib, const char *name) {
    void *p = dlsym(lib, name);
    if (!p) {
        fprintf(stderr, FUZZ_NAME ": missing symbol %s\n", name);
        exit(2);
    }
    return p;
}

static double pick_value(void) {
    static const double pool[] = {0.0, 1.0, -1.0, 2.0, 20.0, 100.0, 14.0, 0.01, 0.1, 1650.0,
                                  1e-12, 1e12, 1e300, -1e300, 5e-324, 1e-300, 0.5, 9.0};
    switch (below(8)) {
    case 0: return NAN;
    case 1: return below(2) ? INFINITY : -INFINITY;
    case 2: return (unit() - 0.5) * 200.0;
    default: return pool[below(sizeof pool / sizeof pool[0])];
    }
}

#define INSTANCES 3
#define BLOB 65536

/* The command line LIBRARY ID SIGNATURE CALLS SEED, and the value references of the signature
 * (two letters per reference: type R/I, causality p/i/o/l) by what they are. */
typedef struct {
    void *lib;
    const char *id, *sig;
    long calls;
    size_t nvars, ni, no, np;
    uint32_t inputs[64], outputs_r[64], params[128];
} fuzz_args_t;

static fuzz_args_t fuzz_args(int argc, char **argv, const char *id_name) {
    fuzz_args_t a = {0};
    if (argc != 6) {
        fprintf(stderr, "usage: " FUZZ_NAME " LIBRARY %s SIGNATURE CALLS SEED\n", id_name);
        exit(2);
    }
    a.lib = dlopen(argv[1], RTLD_NOW | RTLD_LOCAL);
    if (!a.lib) {
        fprintf(stderr, FUZZ_NAME ": %s\n", dlerror());
        exit(2);
    }
    a.id = argv[2];
    a.sig = argv[3];
    a.calls = atol(argv[4]);
    rng = strtoull(argv[5], NULL, 10) * 2654435761u + 88172645463325252ull;
    a.nvars = strlen(a.sig) / 2;
    if (a.nvars == 0) {
        fprintf(stderr, FUZZ_NAME ": empty signature\n");
        exit(2);
    }
    for (size_t i = 0; i < a.nvars && i < 128; i++) {
        char t = a.sig[2 * i], c = a.sig[2 * i + 1];
        if (c == 'i' && a.ni < 64) a.inputs[a.ni++] = (uint32_t)i;
        if (c == 'o' && t == 'R' && a.no < 64) a.outputs_r[a.no++] = (uint32_t)i;
        if (c == 'p') a.params[a.np++] = (uint32_t)i;
    }
    if (a.np == 0) a.params[a.np++] = 0;
    signal(SIGALRM, on_alarm);
    return a;
}

#endif
