/* Random FMI 3.0 call sequences against one model of a co-simulation library, as a hostile
 * master would make them: valid sequences most of the time (plain stepping and event mode, with
 * and without early return, so the run gets deep into stepping and sampling), interleaved with
 * calls in the wrong state, bad value references, huge or mismatched counts, extreme and
 * non-finite values, absurd step sizes, FMU states restored across instances, mutated serialized
 * states, unknown log categories, resets and re-instantiation.
 *
 *   fmi3_fuzz LIBRARY TOKEN SIGNATURE CALLS SEED
 *
 * SIGNATURE has two letters per value reference: type (R, I) and causality (p, i, o, l).
 * Exits 0 after CALLS calls; 3 when a call runs longer than 2 s (a hang); 4 when a call returned
 * fmi3OK with a non-finite Float64 or accepted a huge count; a crash is the process dying.
 * Prints the call count and the status histogram. */
#define _POSIX_C_SOURCE 200809L
#define FUZZ_NAME "fmi3_fuzz"
#include <stdbool.h>
#include "fuzz_common.h"

typedef void *inst_t;
typedef void *state_t;
typedef int status_t;
typedef void (*log_t)(void *, status_t, const char *, const char *);

static inst_t (*instantiate)(const char *, const char *, const char *, bool, bool, bool, bool,
                             const uint32_t *, size_t, void *, log_t, void *);
static status_t (*set_debug_logging)(inst_t, bool, size_t, const char *const *);
static status_t (*enter_init)(inst_t, bool, double, double, bool, double);
static status_t (*exit_init)(inst_t), (*terminate)(inst_t), (*reset)(inst_t),
    (*enter_event)(inst_t), (*enter_step)(inst_t);
static status_t (*update_discrete)(inst_t, bool *, bool *, bool *, bool *, bool *, double *);
static status_t (*get_f64)(inst_t, const uint32_t *, size_t, double *, size_t);
static status_t (*set_f64)(inst_t, const uint32_t *, size_t, const double *, size_t);
static status_t (*get_i32)(inst_t, const uint32_t *, size_t, int32_t *, size_t);
static status_t (*set_i32)(inst_t, const uint32_t *, size_t, const int32_t *, size_t);
static status_t (*get_bool)(inst_t, const uint32_t *, size_t, bool *, size_t);
static status_t (*do_step)(inst_t, double, double, bool, bool *, bool *, bool *, double *);
static status_t (*n_dependencies)(inst_t, uint32_t, size_t *);

static void logger(void *env, status_t status, const char *category, const char *message) {
    (void)env;
    (void)status;
    (void)category;
    (void)strlen(message);
    fuzz_messages++;
}

static fuzz_args_t fa;
static fuzz_driver_t driver;

static void *new_instance(void) {
    const char *tk = below(20) ? fa.id : "{bad-token}";
    bool event_mode = below(2), early = below(2);
    uint32_t req = 0;
    void *c = instantiate(below(30) ? "fuzz" : (below(2) ? "" : NULL), tk, "/tmp/",
                          false, below(2), event_mode, early, below(40) ? NULL : &req,
                          below(40) ? 0 : 1, NULL, below(50) ? logger : NULL, NULL);
    if (c && below(2)) {
        enter_init(c, false, 0.0, 0.0, below(2), 1e3);
        if (below(4)) {
            uint32_t vr = fa.params[below((unsigned)fa.np)];
            if (fa.sig[2 * vr] == 'R') {
                double v = below(3) ? 0.0 : pick_value();
                if (v != 0.0) set_f64(c, &vr, 1, &v, 1);
            }
        }
        exit_init(c);
    }
    return c;
}

/* A master recovers from fmi3Error by resetting (or restoring a state, done by fuzz_run). */
static int restart(void *c) {
    reset(c);
    enter_init(c, false, 0.0, 0.0, false, 0.0);
    return exit_init(c);
}

static int call(void *c, int k, unsigned op) {
    int st = 0;
    bool a = false, b = false, e = false, f = false, g = false;
    double last_time = 0.0;
    if (op < 26 && fa.ni > 0) {
        /* the normal loop: fa.inputs, outputs, a step at the FMU's clock */
        double vals[64];
        for (size_t i = 0; i < fa.ni; i++)
            vals[i] = below(20) ? 14.0 + 10.0 * unit() + (i == 1 ? 60.0 : 0.0) : pick_value();
        st = set_f64(c, fa.inputs, fa.ni, vals, below(30) ? fa.ni : fa.ni + 1);
    } else if (op < 38 && fa.no > 0) {
        double out[64];
        st = get_f64(c, fa.outputs_r, fa.no, out, fa.no);
        fuzz_outputs_finite(st, out, fa.outputs_r, fa.no);
    } else if (op < 52) {
        static const double steps[] = {0.01, 0.01, 0.001, 0.005, 0.003, 1e-5, 0.02, 1e4,
                                       1e300, -1.0, 0.0};
        double h = below(4) ? steps[below(3)] : steps[below(sizeof steps / sizeof steps[0])];
        if (!below(10)) h = unit() * 0.012;
        double t = below(10) ? fuzz_clock[k] : pick_value();
        st = do_step(c, t, h, true, below(40) ? &a : NULL, &b, &e, &last_time);
        if (st == 0) fuzz_clock[k] = last_time;
    } else if (op < 60) {
        /* event mode: enter, update (the sample), back to step mode */
        switch (below(3)) {
        case 0: st = enter_event(c); break;
        case 1: st = update_discrete(c, &a, &b, below(2) ? &e : NULL, &f, &g, &last_time); break;
        default: st = enter_step(c); break;
        }
    } else if (op < 65) {
        uint32_t vr = below(5) ? fa.params[below((unsigned)fa.np)] : (uint32_t)below((unsigned)fa.nvars + 4);
        if (fa.sig[2 * (vr % fa.nvars)] == 'I') {
            int32_t v = (int32_t)below(6) - 1;
            st = set_i32(c, &vr, 1, &v, 1);
        } else {
            double v = pick_value();
            st = set_f64(c, &vr, 1, &v, 1);
        }
    } else if (op < 69) {
        uint32_t vrs[4];
        double out[4];
        int32_t iout[4];
        for (int i = 0; i < 4; i++)
            vrs[i] = below(8) ? below((unsigned)fa.nvars + 2) : 0x7fffffffu;
        size_t n = 1 + below(4);
        st = below(2) ? get_f64(c, vrs, n, out, n) : get_i32(c, vrs, n, iout, n);
    } else if (op < 71) {
        uint32_t vr = 0;
        double v = 0;
        size_t n = fuzz_huge_count();
        st = below(2) ? get_f64(c, &vr, n, &v, n) : set_f64(c, &vr, n, &v, n);
        fuzz_refused(st, "huge count");
    } else if (op < 73) {
        st = below(2) ? get_f64(c, NULL, 1 + below(3), NULL, 2) : set_f64(c, NULL, 2, NULL, 2);
        get_bool(c, NULL, 0, NULL, 0);
        size_t n = 0;
        n_dependencies(c, (uint32_t)below((unsigned)fa.nvars + 2), below(4) ? &n : NULL);
    } else if (op < 78) {
        st = fuzz_state_call(&driver.fns, k, FUZZ_SAVE_RESTORE);
    } else if (op < 83) {
        st = fuzz_state_call(&driver.fns, k, FUZZ_SERIALIZE);
    } else if (op < 88) {
        st = fuzz_state_call(&driver.fns, k, FUZZ_DESERIALIZE_MUTATED);
    } else if (op < 91) {
        const char *cats[] = {"logEvents", "logVerbose", "logAll", "logStatusError", "?"};
        st = set_debug_logging(c, below(2), below(4), cats + below(2));
    } else if (op < 93) {
        st = reset(c);
        fuzz_clock[k] = 0.0;
        if (below(2)) {
            enter_init(c, false, 0.0, 0.0, false, 0.0);
            exit_init(c);
        }
    } else if (op < 95) {
        st = terminate(c);
    } else if (op < 98) {
        st = below(2) ? enter_init(c, below(2), pick_value(), pick_value(), 1, pick_value())
                      : exit_init(c);
    }
    return st;
}

int main(int argc, char **argv) {
    fa = fuzz_args(argc, argv, "TOKEN");
    void *lib = fa.lib;
    *(void **)&instantiate = sym(lib, "fmi3InstantiateCoSimulation");
    *(void **)&set_debug_logging = sym(lib, "fmi3SetDebugLogging");
    *(void **)&enter_init = sym(lib, "fmi3EnterInitializationMode");
    *(void **)&exit_init = sym(lib, "fmi3ExitInitializationMode");
    *(void **)&enter_event = sym(lib, "fmi3EnterEventMode");
    *(void **)&enter_step = sym(lib, "fmi3EnterStepMode");
    *(void **)&update_discrete = sym(lib, "fmi3UpdateDiscreteStates");
    *(void **)&terminate = sym(lib, "fmi3Terminate");
    *(void **)&reset = sym(lib, "fmi3Reset");
    *(void **)&get_f64 = sym(lib, "fmi3GetFloat64");
    *(void **)&set_f64 = sym(lib, "fmi3SetFloat64");
    *(void **)&get_i32 = sym(lib, "fmi3GetInt32");
    *(void **)&set_i32 = sym(lib, "fmi3SetInt32");
    *(void **)&get_bool = sym(lib, "fmi3GetBoolean");
    *(void **)&do_step = sym(lib, "fmi3DoStep");
    static const char *const state_names[7] = {
        "fmi3GetFMUState",        "fmi3SetFMUState",       "fmi3FreeFMUState",
        "fmi3SerializedFMUStateSize", "fmi3SerializeFMUState", "fmi3DeserializeFMUState",
        "fmi3FreeInstance"};
    driver.fns = fuzz_state_functions(lib, state_names);
    *(void **)&n_dependencies = sym(lib, "fmi3GetNumberOfVariableDependencies");

    driver.instantiate = new_instance;
    driver.restart = restart;
    driver.call = call;
    fuzz_run(&driver, fa.calls);
    return 0;
}
