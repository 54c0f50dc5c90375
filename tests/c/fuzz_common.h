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

/* The FMU state functions and fmiFreeInstance: the same C signatures in FMI 2.0 and 3.0. */
typedef struct {
    int (*get)(void *, void **), (*set)(void *, void *), (*free)(void *, void **);
    int (*size)(void *, void *, size_t *);
    int (*serialize)(void *, void *, unsigned char *, size_t);
    int (*deserialize)(void *, const unsigned char *, size_t, void **);
    void (*free_instance)(void *);
} fuzz_states_t;

/* names: get, set, free, size, serialize, deserialize, free instance. */
static fuzz_states_t fuzz_state_functions(void *lib, const char *const names[7]) {
    fuzz_states_t f;
    *(void **)&f.get = sym(lib, names[0]);
    *(void **)&f.set = sym(lib, names[1]);
    *(void **)&f.free = sym(lib, names[2]);
    *(void **)&f.size = sym(lib, names[3]);
    *(void **)&f.serialize = sym(lib, names[4]);
    *(void **)&f.deserialize = sym(lib, names[5]);
    *(void **)&f.free_instance = sym(lib, names[6]);
    return f;
}

/* The instances under test, their saved FMU states and clocks, and the log messages seen. */
static void *fuzz_inst[INSTANCES];
static void *fuzz_states[INSTANCES];
static double fuzz_clock[INSTANCES];
static long fuzz_messages = 0;

/* The last serialized state, for the deserialize calls. */
static unsigned char fuzz_blob[BLOB];
static size_t fuzz_blob_len = 0;

enum { FUZZ_SAVE_RESTORE, FUZZ_SERIALIZE, FUZZ_DESERIALIZE_MUTATED };

/* One FMU-state call on instance k: save its state or restore another instance's (fine for the
 * same model, refused otherwise), serialize its state (sometimes into too small a buffer), or
 * deserialize a mutated copy of the last serialized state and restore it. */
static int fuzz_state_call(const fuzz_states_t *f, int k, int what) {
    void **inst = fuzz_inst, **states = fuzz_states;
    void *c = inst[k];
    int st = 0;
    if (what == FUZZ_SAVE_RESTORE) {
        int j = (int)below(INSTANCES);
        if (below(2)) {
            st = f->get(c, &states[k]);
        } else if (states[j] && inst[j]) {
            st = f->set(c, states[j]);
        }
    } else if (what == FUZZ_SERIALIZE) {
        if (states[k]) {
            size_t n = 0;
            st = f->size(c, states[k], &n);
            if (st == 0 && n <= BLOB) {
                st = f->serialize(c, states[k], fuzz_blob, below(10) ? n : n / 2);
                if (st == 0) fuzz_blob_len = n;
            }
        }
    } else if (fuzz_blob_len > 0) {
        static unsigned char mutated[BLOB];
        memcpy(mutated, fuzz_blob, fuzz_blob_len);
        size_t len = fuzz_blob_len;
        switch (below(4)) {
        case 0: break;
        case 1: mutated[below((unsigned)len)] ^= (unsigned char)(1u << below(8)); break;
        case 2: len = below((unsigned)len); break;
        default: {
            /* overwrite one payload double and leave the checksum stale */
            if (len < 48) break;
            size_t at = 24 + 8 * below((unsigned)((len - 32) / 8));
            double v = pick_value();
            memcpy(mutated + at, &v, 8);
        }
        }
        void *s = NULL;
        st = f->deserialize(c, mutated, len, &s);
        if (st == 0 && s) {
            st = f->set(c, s);
            f->free(c, &s);
        }
    }
    return st;
}

/* Exits 4 when an OK read returned a non-finite output. */
static void fuzz_outputs_finite(int st, const double *out, const uint32_t *vrs, size_t n) {
    if (st != 0) return;
    for (size_t i = 0; i < n; i++)
        if (!isfinite(out[i])) {
            fprintf(stderr, FUZZ_NAME ": output vr %u = %g with status OK\n", vrs[i], out[i]);
            exit(4);
        }
}

/* Exits 4 when a call with an element count of 2^33 or SIZE_MAX / 4 was accepted. */
static size_t fuzz_huge_count(void) { return below(2) ? ((size_t)1 << 33) : (SIZE_MAX / 4); }
static void fuzz_refused(int st, const char *what) {
    if (st == 0) {
        fprintf(stderr, FUZZ_NAME ": %s accepted\n", what);
        exit(4);
    }
}

/* What a driver states: its FMU-state functions, a new instance (perhaps initialized, perhaps
 * NULL), a restart after an error (reset and initialize again: the status of the last call), and
 * one random call on instance k for op in [0, 98) (op 98 and 99 free the instance). */
typedef struct {
    fuzz_states_t fns;
    void *(*instantiate)(void);
    int (*restart)(void *c);
    int (*call)(void *c, int k, unsigned op);
} fuzz_driver_t;

/* CALLS random calls over the instances, as a master that sometimes errs would make them: a new
 * instance where there is none, a recovery from an error (restoring a saved state or
 * restarting), else the driver's call; each under the 2 s alarm. Then every instance is freed
 * and the call count and status histogram printed. */
static void fuzz_run(const fuzz_driver_t *d, long calls) {
    int last[INSTANCES] = {0};
    long histogram[5] = {0};
    long done = 0;
    while (done < calls) {
        int k = (int)below(INSTANCES);
        void *c = fuzz_inst[k];
        int st = 0;
        unsigned op = below(100);
        alarm(2);
        if (c && last[k] >= 3 && below(3)) {
            if (fuzz_states[k] && below(2)) {
                last[k] = d->fns.set(c, fuzz_states[k]);
            } else {
                fuzz_clock[k] = 0.0;
                last[k] = d->restart(c);
            }
        } else if (!c) {
            fuzz_clock[k] = 0.0;
            fuzz_inst[k] = d->instantiate();
        } else {
            if (op < 98) {
                st = d->call(c, k, op);
            } else {
                if (fuzz_states[k]) d->fns.free(c, &fuzz_states[k]);
                d->fns.free_instance(c);
                fuzz_inst[k] = NULL;
                fuzz_states[k] = NULL;
            }
            last[k] = st;
            if (st >= 0 && st <= 4) histogram[st]++;
        }
        alarm(0);
        done++;
    }
    for (int k = 0; k < INSTANCES; k++)
        if (fuzz_inst[k]) {
            if (fuzz_states[k]) d->fns.free(fuzz_inst[k], &fuzz_states[k]);
            d->fns.free_instance(fuzz_inst[k]);
        }
    printf(FUZZ_NAME ": %ld calls, status ok %ld warning %ld discard %ld error %ld fatal %ld, %ld log messages\n",
           done, histogram[0], histogram[1], histogram[2], histogram[3], histogram[4], fuzz_messages);
}

#endif
