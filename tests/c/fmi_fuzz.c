/* Random FMI 2.0 call sequences against one model of a co-simulation library, as a hostile
 * master would make them: valid sequences most of the time (so the run gets deep into stepping),
 * interleaved with calls in the wrong state, bad value references, huge counts, extreme and
 * non-finite values, absurd step sizes, FMU states restored across instances, mutated serialized
 * states, unknown log categories, resets and re-instantiation.
 *
 *   fmi_fuzz LIBRARY GUID SIGNATURE CALLS SEED
 *
 * SIGNATURE has two letters per value reference: type (R, I) and causality (p, i, o, l).
 * Exits 0 after CALLS calls; 3 when a call runs longer than 2 s (a hang); 4 when a call returned
 * fmi2OK with a non-finite Real; a crash is the process dying. Prints the call count and the
 * status histogram. */
#define _POSIX_C_SOURCE 200809L
#define FUZZ_NAME "fmi_fuzz"
#include <stdarg.h>
#include "fuzz_common.h"

typedef void *comp_t;
typedef void *state_t;
typedef int status_t;
typedef void (*logger_t)(void *, const char *, status_t, const char *, const char *, ...);
typedef struct {
    logger_t logger;
    void *(*allocate)(size_t, size_t);
    void (*free_memory)(void *);
    void *step_finished;
    void *env;
} callbacks_t;

static comp_t (*instantiate)(const char *, int, const char *, const char *, const callbacks_t *,
                             int, int);
static status_t (*set_debug_logging)(comp_t, int, size_t, const char *const *);
static status_t (*setup_experiment)(comp_t, int, double, double, int, double);
static status_t (*enter_init)(comp_t), (*exit_init)(comp_t), (*terminate)(comp_t),
    (*reset)(comp_t);
static status_t (*get_real)(comp_t, const unsigned *, size_t, double *);
static status_t (*set_real)(comp_t, const unsigned *, size_t, const double *);
static status_t (*get_integer)(comp_t, const unsigned *, size_t, int *);
static status_t (*set_integer)(comp_t, const unsigned *, size_t, const int *);
static status_t (*get_boolean)(comp_t, const unsigned *, size_t, int *);
static status_t (*do_step)(comp_t, double, double, int);
static status_t (*get_real_status)(comp_t, int, double *);

static void logger(void *env, const char *name, status_t status, const char *category,
                   const char *format, ...) {
    (void)env;
    (void)name;
    (void)status;
    (void)category;
    char buf[4096];
    va_list ap;
    va_start(ap, format);
    vsnprintf(buf, sizeof buf, format, ap);
    va_end(ap);
    fuzz_messages++;
}

static fuzz_args_t fa;
static fuzz_driver_t driver;
static callbacks_t cb = {logger, calloc, free, NULL, NULL};

static void *new_instance(void) {
    const char *g = below(20) ? fa.id : "{bad-guid}";
    void *c = instantiate(below(30) ? "fuzz" : "", below(30) ? 1 : 0, g, "file:///tmp",
                          below(50) ? &cb : NULL, 0, (int)below(2));
    if (c && below(2)) {
        setup_experiment(c, 0, 0.0, 0.0, (int)below(2), 1e3);
        enter_init(c);
        if (below(4)) {
            unsigned vr = fa.params[below((unsigned)fa.np)];
            if (fa.sig[2 * vr] == 'R') {
                double v = below(3) ? 0.0 : pick_value();
                if (v != 0.0) set_real(c, &vr, 1, &v);
            }
        }
        exit_init(c);
    }
    return c;
}

/* A master recovers from fmi2Error by resetting (or restoring a state, done by fuzz_run). */
static int restart(void *c) {
    reset(c);
    setup_experiment(c, 0, 0.0, 0.0, 0, 0.0);
    enter_init(c);
    return exit_init(c);
}

static int call(void *c, int k, unsigned op) {
    int st = 0;
    if (op < 30 && fa.ni > 0) {
        /* the normal loop: inputs, outputs, a step of 0.01 at the FMU's clock */
        double vals[64];
        for (size_t i = 0; i < fa.ni; i++)
            vals[i] = below(20) ? 14.0 + 10.0 * unit() + (i == 1 ? 60.0 : 0.0) : pick_value();
        st = set_real(c, fa.inputs, fa.ni, vals);
    } else if (op < 45 && fa.no > 0) {
        double out[64];
        st = get_real(c, fa.outputs_r, fa.no, out);
        fuzz_outputs_finite(st, out, fa.outputs_r, fa.no);
    } else if (op < 60) {
        static const double steps[] = {0.01, 0.01, 0.01, 0.005, 0.003, 1e-5, 0.02, 1e4,
                                       1e300, -1.0, 0.0};
        double h = below(4) ? steps[below(3)] : steps[below(sizeof steps / sizeof steps[0])];
        if (!below(10)) h = unit() * 0.012;
        double t = below(10) ? fuzz_clock[k] : pick_value();
        st = do_step(c, t, h, 1);
        if (st == 0) fuzz_clock[k] = t + h;
        if (st == 0 && below(4) == 0) get_real_status(c, 2, &fuzz_clock[k]);
    } else if (op < 66) {
        unsigned vr = below(5) ? fa.params[below((unsigned)fa.np)] : (unsigned)below((unsigned)fa.nvars + 4);
        if (fa.sig[2 * (vr % fa.nvars)] == 'I') {
            int v = (int)below(6) - 1;
            st = set_integer(c, &vr, 1, &v);
        } else {
            double v = pick_value();
            st = set_real(c, &vr, 1, &v);
        }
    } else if (op < 70) {
        unsigned vrs[4];
        double out[4];
        int iout[4];
        for (int i = 0; i < 4; i++) vrs[i] = below((unsigned)fa.nvars + 2);
        st = below(2) ? get_real(c, vrs, 1 + below(4), out) : get_integer(c, vrs, 1 + below(4), iout);
    } else if (op < 72) {
        unsigned vr = 0;
        double v = 0;
        size_t n = fuzz_huge_count();
        st = below(2) ? get_real(c, &vr, n, &v) : set_real(c, &vr, n, &v);
        fuzz_refused(st, "huge count");
    } else if (op < 74) {
        st = below(2) ? get_real(c, NULL, 1 + below(3), NULL) : set_real(c, NULL, 2, NULL);
        get_boolean(c, NULL, 0, NULL);
    } else if (op < 79) {
        st = fuzz_state_call(&driver.fns, k, FUZZ_SAVE_RESTORE);
    } else if (op < 84) {
        st = fuzz_state_call(&driver.fns, k, FUZZ_SERIALIZE);
    } else if (op < 89) {
        st = fuzz_state_call(&driver.fns, k, FUZZ_DESERIALIZE_MUTATED);
    } else if (op < 92) {
        const char *cats[] = {"logEvents", "logVerbose", "logAll", "logStatusError", "?"};
        st = set_debug_logging(c, (int)below(2), below(4), cats + below(2));
    } else if (op < 94) {
        st = reset(c);
        fuzz_clock[k] = 0.0;
        if (below(2)) {
            setup_experiment(c, 0, 0.0, 0.0, 0, 0.0);
            enter_init(c);
            exit_init(c);
        }
    } else if (op < 96) {
        st = terminate(c);
        double t;
        get_real_status(c, 2, &t);
    } else if (op < 98) {
        st = below(2) ? setup_experiment(c, 0, 0.0, pick_value(), 1, pick_value())
                      : (below(2) ? enter_init(c) : exit_init(c));
    }
    return st;
}

int main(int argc, char **argv) {
    fa = fuzz_args(argc, argv, "GUID");
    void *lib = fa.lib;
    *(void **)&instantiate = sym(lib, "fmi2Instantiate");
    *(void **)&set_debug_logging = sym(lib, "fmi2SetDebugLogging");
    *(void **)&setup_experiment = sym(lib, "fmi2SetupExperiment");
    *(void **)&enter_init = sym(lib, "fmi2EnterInitializationMode");
    *(void **)&exit_init = sym(lib, "fmi2ExitInitializationMode");
    *(void **)&terminate = sym(lib, "fmi2Terminate");
    *(void **)&reset = sym(lib, "fmi2Reset");
    *(void **)&get_real = sym(lib, "fmi2GetReal");
    *(void **)&set_real = sym(lib, "fmi2SetReal");
    *(void **)&get_integer = sym(lib, "fmi2GetInteger");
    *(void **)&set_integer = sym(lib, "fmi2SetInteger");
    *(void **)&get_boolean = sym(lib, "fmi2GetBoolean");
    *(void **)&do_step = sym(lib, "fmi2DoStep");
    static const char *const state_names[7] = {
        "fmi2GetFMUstate",        "fmi2SetFMUstate",       "fmi2FreeFMUstate",
        "fmi2SerializedFMUstateSize", "fmi2SerializeFMUstate", "fmi2DeSerializeFMUstate",
        "fmi2FreeInstance"};
    driver.fns = fuzz_state_functions(lib, state_names);
    *(void **)&get_real_status = sym(lib, "fmi2GetRealStatus");

    driver.instantiate = new_instance;
    driver.restart = restart;
    driver.call = call;
    fuzz_run(&driver, fa.calls);
    return 0;
}
