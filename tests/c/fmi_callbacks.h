/* The FMI 2.0 callback structure and silent loggers of both versions, for the C masters
 * (tests/c/fmi_master.c, benches/c/fmu_calls.c). */
#ifndef DOBSCC_FMI_CALLBACKS_H
#define DOBSCC_FMI_CALLBACKS_H

#include <stddef.h>

typedef struct {
    void (*logger)(void *, const char *, int, const char *, const char *, ...);
    void *(*allocate)(size_t, size_t);
    void (*free_memory)(void *);
    void *step_finished;
    void *env;
} fmi2_callbacks;

static void fmi2_logger(void *env, const char *n, int s, const char *c, const char *f, ...) {
    (void)env, (void)n, (void)s, (void)c, (void)f;
}

static void fmi3_log(void *env, int status, const char *category, const char *message) {
    (void)env, (void)status, (void)category, (void)message;
}

#endif
