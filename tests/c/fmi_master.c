/* A small FMI co-simulation master, portable to Windows (LoadLibrary) and Linux (dlopen): runs a
 * controller FMU against a plant FMU from one shared library through FMI 2.0 or FMI 3.0, the
 * way a master steps them (read the plant's outputs, set the controller's inputs, read u, set
 * the plant's input, step both), and prints what a second build on another platform must print
 * too: every 100th sample with 17 digits, a state saved mid-run, serialized, deserialized into
 * fresh instances and run to the end again (the same numbers), and a wrong GUID refused.
 *
 *   fmi_master 2|3 LIBRARY CTRL_GUID PLANT_GUID CTRL_VRS PLANT_VRS STEPS STEP
 *
 * CTRL_VRS: "u,in_1,...,in_n" (the controller's output u, then its inputs); PLANT_VRS:
 * "u,out_1,...,out_n" (the plant's input u, then the outputs wired to those inputs, in order).
 * Exits 0 when every call succeeded and the restored run matched. */
#include <stdarg.h>
#include <stdbool.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi_callbacks.h"

/* Any function: ISO C converts between function pointer types, not to or from void *. */
typedef void (*fn_t)(void);

#ifdef _WIN32
#include <windows.h>
static void *open_library(const char *path) { return (void *)LoadLibraryA(path); }
static fn_t symbol(void *lib, const char *name) {
    return (fn_t)GetProcAddress((HMODULE)lib, name);
}
#else
#include <dlfcn.h>
static void *open_library(const char *path) { return dlopen(path, RTLD_NOW | RTLD_LOCAL); }
static fn_t symbol(void *lib, const char *name) {
    void *p = dlsym(lib, name);
    fn_t f;
    memcpy(&f, &p, sizeof f);
    return f;
}
#endif

#define MAX_VRS 16
#define FAIL(...)                                                                                  \
    do {                                                                                           \
        fprintf(stderr, "fmi_master: " __VA_ARGS__);                                              \
        fprintf(stderr, "\n");                                                                     \
        exit(1);                                                                                   \
    } while (0)

static void *lib;
static fn_t need(const char *name) {
    fn_t p = symbol(lib, name);
    if (!p) FAIL("missing symbol %s", name);
    return p;
}

static size_t parse_vrs(const char *s, unsigned *out) {
    size_t n = 0;
    while (*s && n < MAX_VRS) {
        char *end;
        out[n++] = (unsigned)strtoul(s, &end, 10);
        s = *end == ',' ? end + 1 : end;
    }
    return n;
}

/* ---- one FMI version behind a common face ------------------------------------------------ */
typedef struct {
    void *(*instantiate)(const char *guid, const char *name);
    void (*init)(void *c);
    void (*get)(void *c, const unsigned *vr, size_t n, double *v);
    void (*set)(void *c, const unsigned *vr, size_t n, const double *v);
    void (*step)(void *c, double t, double h);
    /* Serialized state into buf (returns its size), and back into c. */
    size_t (*save)(void *c, char *buf, size_t cap);
    void (*load)(void *c, const char *buf, size_t size);
    void (*release)(void *c);
} fmi_t;

static void check(int status, const char *what) {
    if (status != 0) FAIL("%s returned status %d", what, status);
}

/* FMI 2.0 */
static fmi2_callbacks fmi2_cb = {fmi2_logger, calloc, free, NULL, NULL};

static void *fmi2_instantiate(const char *guid, const char *name) {
    void *(*f)(const char *, int, const char *, const char *, const fmi2_callbacks *, int, int) =
        (void *(*)(const char *, int, const char *, const char *, const fmi2_callbacks *, int,
                   int))need("fmi2Instantiate");
    return f(name, 1, guid, "file:///nonexistent", &fmi2_cb, 0, 0);
}
static void fmi2_init(void *c) {
    int (*setup)(void *, int, double, double, int, double) =
        (int (*)(void *, int, double, double, int, double))need("fmi2SetupExperiment");
    int (*enter)(void *) = (int (*)(void *))need("fmi2EnterInitializationMode");
    int (*leave)(void *) = (int (*)(void *))need("fmi2ExitInitializationMode");
    check(setup(c, 0, 0.0, 0.0, 0, 0.0), "fmi2SetupExperiment");
    check(enter(c), "fmi2EnterInitializationMode");
    check(leave(c), "fmi2ExitInitializationMode");
}
static void fmi2_get(void *c, const unsigned *vr, size_t n, double *v) {
    int (*f)(void *, const unsigned *, size_t, double *) =
        (int (*)(void *, const unsigned *, size_t, double *))need("fmi2GetReal");
    check(f(c, vr, n, v), "fmi2GetReal");
}
static void fmi2_set(void *c, const unsigned *vr, size_t n, const double *v) {
    int (*f)(void *, const unsigned *, size_t, const double *) =
        (int (*)(void *, const unsigned *, size_t, const double *))need("fmi2SetReal");
    check(f(c, vr, n, v), "fmi2SetReal");
}
static void fmi2_step(void *c, double t, double h) {
    int (*f)(void *, double, double, int) = (int (*)(void *, double, double, int))need("fmi2DoStep");
    check(f(c, t, h, 1), "fmi2DoStep");
}
static size_t fmi2_save(void *c, char *buf, size_t cap) {
    int (*get)(void *, void **) = (int (*)(void *, void **))need("fmi2GetFMUstate");
    int (*size)(void *, void *, size_t *) =
        (int (*)(void *, void *, size_t *))need("fmi2SerializedFMUstateSize");
    int (*ser)(void *, void *, char *, size_t) =
        (int (*)(void *, void *, char *, size_t))need("fmi2SerializeFMUstate");
    int (*release)(void *, void **) = (int (*)(void *, void **))need("fmi2FreeFMUstate");
    void *state = NULL;
    size_t n = 0;
    check(get(c, &state), "fmi2GetFMUstate");
    check(size(c, state, &n), "fmi2SerializedFMUstateSize");
    if (n > cap) FAIL("serialized state of %zu bytes exceeds %zu", n, cap);
    check(ser(c, state, buf, n), "fmi2SerializeFMUstate");
    check(release(c, &state), "fmi2FreeFMUstate");
    return n;
}
static void fmi2_load(void *c, const char *buf, size_t n) {
    int (*de)(void *, const char *, size_t, void **) =
        (int (*)(void *, const char *, size_t, void **))need("fmi2DeSerializeFMUstate");
    int (*set)(void *, void *) = (int (*)(void *, void *))need("fmi2SetFMUstate");
    int (*release)(void *, void **) = (int (*)(void *, void **))need("fmi2FreeFMUstate");
    void *state = NULL;
    check(de(c, buf, n, &state), "fmi2DeSerializeFMUstate");
    check(set(c, state), "fmi2SetFMUstate");
    check(release(c, &state), "fmi2FreeFMUstate");
}
static void fmi2_release(void *c) {
    int (*term)(void *) = (int (*)(void *))need("fmi2Terminate");
    void (*f)(void *) = (void (*)(void *))need("fmi2FreeInstance");
    check(term(c), "fmi2Terminate");
    f(c);
}
static const fmi_t FMI2 = {fmi2_instantiate, fmi2_init, fmi2_get,  fmi2_set,
                           fmi2_step,        fmi2_save, fmi2_load, fmi2_release};

/* FMI 3.0 */
static void *fmi3_instantiate(const char *token, const char *name) {
    void *(*f)(const char *, const char *, const char *, bool, bool, bool, bool, const uint32_t *,
               size_t, void *, void (*)(void *, int, const char *, const char *), void *) =
        (void *(*)(const char *, const char *, const char *, bool, bool, bool, bool,
                   const uint32_t *, size_t, void *,
                   void (*)(void *, int, const char *, const char *),
                   void *))need("fmi3InstantiateCoSimulation");
    return f(name, token, "/nonexistent", false, false, false, false, NULL, 0, NULL, fmi3_log,
             NULL);
}
static void fmi3_init(void *c) {
    int (*enter)(void *, bool, double, double, bool, double) =
        (int (*)(void *, bool, double, double, bool, double))need("fmi3EnterInitializationMode");
    int (*leave)(void *) = (int (*)(void *))need("fmi3ExitInitializationMode");
    check(enter(c, false, 0.0, 0.0, false, 0.0), "fmi3EnterInitializationMode");
    check(leave(c), "fmi3ExitInitializationMode");
}
static void fmi3_get(void *c, const unsigned *vr, size_t n, double *v) {
    int (*f)(void *, const uint32_t *, size_t, double *, size_t) =
        (int (*)(void *, const uint32_t *, size_t, double *, size_t))need("fmi3GetFloat64");
    check(f(c, vr, n, v, n), "fmi3GetFloat64");
}
static void fmi3_set(void *c, const unsigned *vr, size_t n, const double *v) {
    int (*f)(void *, const uint32_t *, size_t, const double *, size_t) =
        (int (*)(void *, const uint32_t *, size_t, const double *, size_t))need("fmi3SetFloat64");
    check(f(c, vr, n, v, n), "fmi3SetFloat64");
}
static void fmi3_step(void *c, double t, double h) {
    int (*f)(void *, double, double, bool, bool *, bool *, bool *, double *) =
        (int (*)(void *, double, double, bool, bool *, bool *, bool *, double *))need("fmi3DoStep");
    bool event = false, terminate = false, early = false;
    double last = 0.0;
    check(f(c, t, h, true, &event, &terminate, &early, &last), "fmi3DoStep");
    if (terminate || early) FAIL("fmi3DoStep asked to terminate or returned early at t = %g", t);
}
static size_t fmi3_save(void *c, char *buf, size_t cap) {
    int (*get)(void *, void **) = (int (*)(void *, void **))need("fmi3GetFMUState");
    int (*size)(void *, void *, size_t *) =
        (int (*)(void *, void *, size_t *))need("fmi3SerializedFMUStateSize");
    int (*ser)(void *, void *, char *, size_t) =
        (int (*)(void *, void *, char *, size_t))need("fmi3SerializeFMUState");
    int (*release)(void *, void **) = (int (*)(void *, void **))need("fmi3FreeFMUState");
    void *state = NULL;
    size_t n = 0;
    check(get(c, &state), "fmi3GetFMUState");
    check(size(c, state, &n), "fmi3SerializedFMUStateSize");
    if (n > cap) FAIL("serialized state of %zu bytes exceeds %zu", n, cap);
    check(ser(c, state, buf, n), "fmi3SerializeFMUState");
    check(release(c, &state), "fmi3FreeFMUState");
    return n;
}
static void fmi3_load(void *c, const char *buf, size_t n) {
    int (*de)(void *, const char *, size_t, void **) =
        (int (*)(void *, const char *, size_t, void **))need("fmi3DeserializeFMUState");
    int (*set)(void *, void *) = (int (*)(void *, void *))need("fmi3SetFMUState");
    int (*release)(void *, void **) = (int (*)(void *, void **))need("fmi3FreeFMUState");
    void *state = NULL;
    check(de(c, buf, n, &state), "fmi3DeserializeFMUState");
    check(set(c, state), "fmi3SetFMUState");
    check(release(c, &state), "fmi3FreeFMUState");
}
static void fmi3_release(void *c) {
    int (*term)(void *) = (int (*)(void *))need("fmi3Terminate");
    void (*f)(void *) = (void (*)(void *))need("fmi3FreeInstance");
    check(term(c), "fmi3Terminate");
    f(c);
}
static const fmi_t FMI3 = {fmi3_instantiate, fmi3_init, fmi3_get,  fmi3_set,
                           fmi3_step,        fmi3_save, fmi3_load, fmi3_release};

/* ---- the closed loop ----------------------------------------------------------------------- */
static unsigned ctrl_vr[MAX_VRS], plant_vr[MAX_VRS];
static size_t n_wired;

/* Steps k0..k1 of the loop; prints every 100th sample when `print`; returns the last u. */
static double run(const fmi_t *f, void *ctrl, void *plant, long k0, long k1, double h, int print) {
    double y[MAX_VRS], u = 0.0;
    for (long k = k0; k < k1; k++) {
        double t = (double)k * h;
        f->get(plant, plant_vr + 1, n_wired, y);
        f->set(ctrl, ctrl_vr + 1, n_wired, y);
        f->get(ctrl, ctrl_vr, 1, &u);
        f->set(plant, plant_vr, 1, &u);
        if (print && k % 100 == 0) {
            printf("t %.17g u %.17g", t, u);
            for (size_t i = 0; i < n_wired; i++) printf(" %.17g", y[i]);
            printf("\n");
        }
        f->step(ctrl, t, h);
        f->step(plant, t, h);
    }
    return u;
}

int main(int argc, char **argv) {
    if (argc != 9)
        FAIL("usage: fmi_master 2|3 LIBRARY CTRL_GUID PLANT_GUID CTRL_VRS PLANT_VRS STEPS STEP");
    const fmi_t *f = strcmp(argv[1], "3") == 0 ? &FMI3 : &FMI2;
    lib = open_library(argv[2]);
    if (!lib) FAIL("cannot load %s", argv[2]);
    size_t nc = parse_vrs(argv[5], ctrl_vr), np = parse_vrs(argv[6], plant_vr);
    if (nc != np || nc < 2) FAIL("CTRL_VRS and PLANT_VRS must pair up");
    n_wired = nc - 1;
    long steps = atol(argv[7]);
    double h = atof(argv[8]);

    printf("wrong guid refused %d\n", f->instantiate("{not-a-guid}", "wrong") == NULL);
    void *ctrl = f->instantiate(argv[3], "ctrl"), *plant = f->instantiate(argv[4], "plant");
    if (!ctrl || !plant) FAIL("instantiation failed");
    f->init(ctrl);
    f->init(plant);
    long half = steps / 2;
    run(f, ctrl, plant, 0, half, h, 1);
    static char saved_ctrl[1 << 20], saved_plant[1 << 20];
    size_t sc = f->save(ctrl, saved_ctrl, sizeof saved_ctrl);
    size_t sp = f->save(plant, saved_plant, sizeof saved_plant);
    printf("state bytes %zu %zu\n", sc, sp);
    double u_end = run(f, ctrl, plant, half, steps, h, 1);
    double y_end[MAX_VRS];
    f->get(plant, plant_vr + 1, n_wired, y_end);

    /* The saved state in fresh instances, run to the end again. */
    void *ctrl2 = f->instantiate(argv[3], "ctrl2"), *plant2 = f->instantiate(argv[4], "plant2");
    if (!ctrl2 || !plant2) FAIL("second instantiation failed");
    f->init(ctrl2);
    f->init(plant2);
    f->load(ctrl2, saved_ctrl, sc);
    f->load(plant2, saved_plant, sp);
    double u_again = run(f, ctrl2, plant2, half, steps, h, 0);
    double y_again[MAX_VRS];
    f->get(plant2, plant_vr + 1, n_wired, y_again);
    int same = u_again == u_end && memcmp(y_end, y_again, n_wired * sizeof(double)) == 0;
    printf("restored run matches %d\n", same);
    printf("final u %.17g", u_end);
    for (size_t i = 0; i < n_wired; i++) printf(" %.17g", y_end[i]);
    printf("\n");
    f->release(ctrl);
    f->release(plant);
    f->release(ctrl2);
    f->release(plant2);
    return same ? 0 : 1;
}
