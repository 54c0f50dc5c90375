/* The C test programs' check: prints the failed condition's message and counts it; a program
 * exits 0 only when `failures` is 0. */
#ifndef DOBSCC_TEST_CHECK_H
#define DOBSCC_TEST_CHECK_H

#include <stdio.h>

static int failures = 0;
#define CHECK(cond, ...)                           \
    do {                                           \
        if (!(cond)) {                             \
            fprintf(stderr, "FAIL: " __VA_ARGS__); \
            fprintf(stderr, "\n");                 \
            failures++;                            \
        }                                          \
    } while (0)

#endif
